#include "ascento/framework/shm_cleanup.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <ctime>
#include <filesystem>
#include <set>

namespace ascento::fw {
namespace fs = std::filesystem;

namespace {

// Low 16 bits of every running pid (from /proc).
std::set<int> running_pid_low_bits() {
  std::set<int> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator("/proc", ec)) {
    const std::string n = e.path().filename().string();
    char* end = nullptr;
    const long pid = std::strtol(n.c_str(), &end, 10);
    if (*end == '\0' && pid > 0) out.insert(static_cast<int>(pid & 0xffff));
  }
  return out;
}

// The pid bits of "fast_datasharing_01.0f.78.fd.1e.26.78.4f.00.00.00.00_0.0.1.3", or -1.
int datasharing_pid_bits(const std::string& name) {
  static const std::string prefix = "fast_datasharing_";
  if (name.rfind(prefix, 0) != 0) return -1;
  unsigned b[6];
  if (std::sscanf(name.c_str() + prefix.size(), "%x.%x.%x.%x.%x.%x", &b[0], &b[1], &b[2], &b[3],
                  &b[4], &b[5]) != 6) {
    return -1;
  }
  return static_cast<int>(b[4] | (b[5] << 8));
}

bool lock_is_free(const fs::path& lock_file) {
  const int fd = ::open(lock_file.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) return false;
  const bool free = ::flock(fd, LOCK_EX | LOCK_NB) == 0;
  if (free) ::flock(fd, LOCK_UN);
  ::close(fd);
  return free;
}

double age_s(const fs::path& p) {
  struct stat st {};
  if (::stat(p.c_str(), &st) != 0) return 0;
  return std::difftime(std::time(nullptr), st.st_mtime);
}

}  // namespace

std::vector<std::string> datasharing_segments_of(int pid, const std::string& dir) {
  std::vector<std::string> out;
  std::error_code ec;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    const std::string n = e.path().filename().string();
    if (datasharing_pid_bits(n) == (pid & 0xffff)) out.push_back(n);
  }
  return out;
}

std::vector<std::string> remove_stale_fastdds_shm(const ShmCleanupOptions& o) {
  std::vector<std::string> removed;
  const auto alive = running_pid_low_bits();
  std::error_code ec;
  std::vector<fs::path> entries;
  for (const auto& e : fs::directory_iterator(o.dir, ec)) entries.push_back(e.path());
  auto remove = [&](const fs::path& p) {
    std::error_code rec;
    if (fs::remove(p, rec)) removed.push_back(p.filename().string());
  };
  for (const auto& p : entries) {
    const std::string n = p.filename().string();
    if (const int bits = datasharing_pid_bits(n); bits >= 0) {
      if (!alive.count(bits)) remove(p);
      continue;
    }
    const std::string el = "_el";
    if (n.rfind("fastrtps_", 0) == 0 && n.size() > el.size() &&
        n.compare(n.size() - el.size(), el.size(), el) == 0) {
      if (age_s(p) < o.min_age_s || !lock_is_free(p)) continue;
      const std::string seg = n.substr(0, n.size() - el.size());
      remove(p.parent_path() / seg);
      remove(p);
      if (seg.rfind("fastrtps_port", 0) == 0) remove(p.parent_path() / ("sem." + seg + "_mutex"));
    }
  }
  // A segment whose lock file is gone has no owner left to hold it (a process killed between
  // creating the two, or a lock file removed above).
  for (const auto& p : entries) {
    const std::string n = p.filename().string();
    if (n.rfind("fastrtps_", 0) != 0 || n.size() < 3 || n.compare(n.size() - 3, 3, "_el") == 0)
      continue;
    std::error_code xec;
    if (fs::exists(p.string() + "_el", xec) || !fs::exists(p, xec) || age_s(p) < o.min_age_s)
      continue;
    remove(p);
    if (n.rfind("fastrtps_port", 0) == 0) remove(p.parent_path() / ("sem." + n + "_mutex"));
  }
  return removed;
}

}  // namespace ascento::fw
