#include "ascento/framework/process.hpp"

#include <fcntl.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

extern char** environ;

namespace ascento::process {
namespace {

// Lines the child writes to the status pipe: "W text" a warning, "E text" the exec failure.
void report(int fd, char kind, const char* what, int err) noexcept {
  char buf[320];
  const int n = std::snprintf(buf, sizeof(buf), "%c %s: %s\n", kind, what, std::strerror(err));
  if (n > 0) (void)!write(fd, buf, static_cast<std::size_t>(n));
}

// Opens what a stream redirects to, in the child. Returns the fd to dup2, or -1 to leave it.
// Close-on-exec: only the dup2 copy (0, 1, 2) reaches the program, no stray descriptor.
int open_target(const Stream& s, int pipe_write_end, int status_fd) noexcept {
  switch (s.kind) {
    case Stream::Kind::kInherit:
      return -1;
    case Stream::Kind::kPipe:
      return pipe_write_end;
    case Stream::Kind::kNull:
      return open("/dev/null", O_WRONLY | O_CLOEXEC);
    case Stream::Kind::kFile: {
      const int fd = open(s.path.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
      if (fd < 0) report(status_fd, 'W', s.path.c_str(), errno);
      return fd;
    }
  }
  return -1;
}

// The child between fork and exec: async-signal-safe calls only.
[[noreturn]] void exec_child(const SpawnSpec& spec, char* const* argv, char* const* envp,
                             pid_t parent, const int out_pipe[2], const int err_pipe[2],
                             int status_fd) {
  if (spec.own_group) setpgid(0, 0);
  if (spec.die_with_parent) {
    prctl(PR_SET_PDEATHSIG, SIGKILL);
    if (getppid() != parent) _exit(127);  // the parent died before the line above
  }
  sigset_t none;
  sigemptyset(&none);
  sigprocmask(SIG_SETMASK, &none, nullptr);
  const int out = open_target(spec.out, out_pipe[1], status_fd);
  const int err = spec.err_to_out ? out : open_target(spec.err, err_pipe[1], status_fd);
  if (out >= 0) dup2(out, 1);
  if (err >= 0) dup2(err, 2);
  if (spec.stdin_null) {
    const int devnull = open("/dev/null", O_RDONLY | O_CLOEXEC);
    if (devnull >= 0) dup2(devnull, 0);
  }
  if (!spec.cpus.empty()) {
    cpu_set_t set;
    CPU_ZERO(&set);
    for (int cpu : spec.cpus) CPU_SET(cpu, &set);
    if (sched_setaffinity(0, sizeof(set), &set) != 0)
      report(status_fd, 'W', "realtime: CPU affinity not applied", errno);
  }
  if (spec.fifo_priority > 0) {
    sched_param sp{};
    sp.sched_priority = spec.fifo_priority;
    if (sched_setscheduler(0, SCHED_FIFO, &sp) != 0)
      report(status_fd, 'W', "realtime: SCHED_FIFO not applied", errno);
  }
  execve(argv[0], argv, envp);
  report(status_fd, 'E', argv[0], errno);
  _exit(127);
}

std::vector<char*> c_strings(const std::vector<std::string>& v) {
  std::vector<char*> out;
  out.reserve(v.size() + 1);
  for (const auto& s : v) out.push_back(const_cast<char*>(s.c_str()));
  out.push_back(nullptr);
  return out;
}

void close_fd(int& fd) {
  if (fd >= 0) close(fd);
  fd = -1;
}

}  // namespace

std::vector<std::string> environment_with(const std::vector<std::string>& overrides) {
  std::vector<std::string> env;
  for (char** e = environ; *e; ++e) env.emplace_back(*e);
  for (const auto& o : overrides) {
    const auto name = o.substr(0, o.find('=') + 1);
    std::erase_if(env, [&](const std::string& x) { return x.rfind(name, 0) == 0; });
    env.push_back(o);
  }
  return env;
}

Spawned spawn(const SpawnSpec& spec) {
  Spawned r;
  if (spec.argv.empty()) {
    r.error = "nothing to start: empty command line";
    return r;
  }
  const std::vector<std::string> env = spec.inherit_env ? environment_with(spec.env) : spec.env;
  const auto argv = c_strings(spec.argv);
  const auto envp = c_strings(env);
  int out_pipe[2] = {-1, -1}, err_pipe[2] = {-1, -1}, status[2] = {-1, -1};
  const bool out_pipe_used = spec.out.kind == Stream::Kind::kPipe;
  const bool err_pipe_used = !spec.err_to_out && spec.err.kind == Stream::Kind::kPipe;
  if ((out_pipe_used && pipe2(out_pipe, O_CLOEXEC)) ||
      (err_pipe_used && pipe2(err_pipe, O_CLOEXEC)) || pipe2(status, O_CLOEXEC)) {
    r.error = std::string("cannot create pipes for ") + spec.argv[0] + ": " + std::strerror(errno);
    for (int* p : {out_pipe, err_pipe, status}) {
      close_fd(p[0]);
      close_fd(p[1]);
    }
    return r;
  }
  const pid_t parent = getpid();
  const pid_t pid = fork();
  if (pid == 0) exec_child(spec, argv.data(), envp.data(), parent, out_pipe, err_pipe, status[1]);
  close_fd(out_pipe[1]);
  close_fd(err_pipe[1]);
  close_fd(status[1]);
  if (pid < 0) {
    r.error = std::string("fork failed for ") + spec.argv[0] + ": " + std::strerror(errno);
    close_fd(out_pipe[0]);
    close_fd(err_pipe[0]);
    close_fd(status[0]);
    return r;
  }
  // The status pipe is close-on-exec: this read ends at exec or at the child's exit.
  std::string reports;
  char buf[512];
  ssize_t n;
  while ((n = read(status[0], buf, sizeof(buf))) > 0 || (n < 0 && errno == EINTR)) {
    if (n > 0) reports.append(buf, static_cast<std::size_t>(n));
  }
  close_fd(status[0]);
  std::istringstream lines(reports);
  for (std::string line; std::getline(lines, line);) {
    if (line.size() < 2) continue;
    if (line[0] == 'E') {
      r.error = "cannot start " + line.substr(2);
    } else {
      r.warnings.push_back(line.substr(2));
    }
  }
  if (!r.error.empty()) {
    int st = 0;
    waitpid(pid, &st, 0);
    close_fd(out_pipe[0]);
    close_fd(err_pipe[0]);
    return r;
  }
  r.pid = pid;
  r.out_fd = out_pipe[0];
  r.err_fd = spec.err_to_out ? -1 : err_pipe[0];
  return r;
}

int exit_code(int st) {
  if (WIFEXITED(st)) return WEXITSTATUS(st);
  if (WIFSIGNALED(st)) return 128 + WTERMSIG(st);
  return -1;
}

std::optional<int> wait_for_exit(pid_t pid, double timeout_s) {
  const auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
  while (true) {
    int st = 0;
    const pid_t r = waitpid(pid, &st, WNOHANG);
    if (r == pid) return exit_code(st);
    if (r < 0 && errno != EINTR) return -1;  // not our child (already reaped elsewhere)
    if (std::chrono::steady_clock::now() >= end) return std::nullopt;
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
}

std::string read_text_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string make_temp_dir(const std::string& tag) {
  const char* base = std::getenv("TMPDIR");
  std::string tmpl = std::string(base && *base ? base : "/tmp") + "/ascento-" + tag + "-XXXXXX";
  if (!mkdtemp(tmpl.data())) throw std::runtime_error("mkdtemp failed for " + tmpl);
  return tmpl;
}

ChildProcess ChildProcess::spawn(const std::vector<std::string>& argv,
                                 const std::vector<std::string>& extra_env) {
  static int counter = 0;
  ChildProcess c;
  const std::string dir = make_temp_dir("proc");
  c.out_path_ = dir + "/stdout";
  c.err_path_ = dir + "/stderr." + std::to_string(counter++);
  SpawnSpec spec;
  spec.argv = argv;
  spec.env = extra_env;
  spec.out = Stream::file(c.out_path_);
  spec.err = Stream::file(c.err_path_);
  const Spawned s = process::spawn(spec);
  if (!s.started()) throw std::runtime_error(s.error);
  c.pid_ = s.pid;
  return c;
}

ChildProcess::ChildProcess(ChildProcess&& o) noexcept
    : pid_(o.pid_),
      status_(o.status_),
      out_path_(std::move(o.out_path_)),
      err_path_(std::move(o.err_path_)) {
  o.pid_ = -1;
}

ChildProcess& ChildProcess::operator=(ChildProcess&& o) noexcept {
  if (this != &o) {
    this->~ChildProcess();
    pid_ = o.pid_;
    status_ = o.status_;
    out_path_ = std::move(o.out_path_);
    err_path_ = std::move(o.err_path_);
    o.pid_ = -1;
  }
  return *this;
}

ChildProcess::~ChildProcess() {
  if (pid_ > 0 && !status_) {
    ::kill(pid_, SIGKILL);
    int st = 0;
    ::waitpid(pid_, &st, 0);
  }
}

void ChildProcess::send_signal(int sig) const {
  if (pid_ > 0 && !status_) ::kill(pid_, sig);
}

std::optional<int> ChildProcess::wait_for_exit(double timeout_s) {
  if (!status_) status_ = process::wait_for_exit(pid_, timeout_s);
  return status_;
}

bool ChildProcess::running() { return !wait_for_exit(0).has_value(); }

std::string ChildProcess::stdout_text() const { return read_text_file(out_path_); }
std::string ChildProcess::stderr_text() const { return read_text_file(err_path_); }

}  // namespace ascento::process
