// MCAP write and read throughput for messages the size of the stack's 1 kHz control topics.
// Prints one JSON object: per compression, write MB/s and messages/s (payload bytes, close
// included), read MB/s and messages/s (open + every message in log-time order), file size.
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <vector>

#include "ascento/mcap/reader.hpp"
#include "ascento/mcap/writer.hpp"

namespace {

using Clock = std::chrono::steady_clock;
using ascento::mcap::Compression;

// Payloads shaped like CDR of Imu / WheelState / HipState: a 4-byte encapsulation header, a
// header (stamp, seq, source) and doubles of slowly varying signals, so compressors see data
// like the real thing (neither noise nor zeros).
std::vector<std::byte> make_payload(std::size_t size, std::uint64_t k, int topic) {
  std::vector<std::byte> p(size);
  const std::uint8_t encap[4] = {0, 1, 0, 0};
  std::memcpy(p.data(), encap, 4);
  const std::int64_t stamp = static_cast<std::int64_t>(k) * 1'000'000;
  std::memcpy(p.data() + 4, &stamp, 8);
  const auto seq = static_cast<std::uint32_t>(k);
  std::memcpy(p.data() + 12, &seq, 4);
  for (std::size_t off = 16, i = 0; off + 8 <= size; off += 8, ++i) {
    const double v = std::sin(0.001 * static_cast<double>(k) * (1 + i) + topic) * (1.0 + i);
    std::memcpy(p.data() + off, &v, 8);
  }
  return p;
}

struct Result {
  double write_mb_s, write_msg_s, read_mb_s, read_msg_s, file_mb;
};

Result run(Compression c, const std::filesystem::path& path, std::uint64_t n) {
  const std::size_t sizes[4] = {92, 132, 132, 180};  // imu, wheel_state, hip_state, estimate
  std::vector<std::vector<std::byte>> payloads;
  for (std::uint64_t k = 0; k < 1000; ++k) payloads.push_back(make_payload(sizes[k % 4], k, k % 4));
  std::uint64_t bytes = 0;
  const auto t0 = Clock::now();
  {
    ascento::mcap::WriterOptions o;
    o.compression = c;
    ascento::mcap::Writer w(path, o);
    std::uint16_t ch[4];
    const auto s = w.add_schema("ascento::msg::Imu", "omgidl", "module ascento { };");
    for (int i = 0; i < 4; ++i) ch[i] = w.add_channel(s, "topic" + std::to_string(i), "cdr");
    for (std::uint64_t k = 0; k < n; ++k) {
      // Each payload differs from the one 1000 messages earlier: refresh the stamp.
      auto& p = payloads[k % 1000];
      const std::int64_t stamp = static_cast<std::int64_t>(k) * 250'000;
      std::memcpy(p.data() + 4, &stamp, 8);
      w.write(ch[k % 4], static_cast<std::uint64_t>(stamp), static_cast<std::uint64_t>(stamp), p);
      bytes += p.size();
    }
    w.close();
  }
  const double tw = std::chrono::duration<double>(Clock::now() - t0).count();
  const auto t1 = Clock::now();
  std::uint64_t read = 0;
  std::uint64_t read_bytes = 0;
  {
    const auto r = ascento::mcap::Reader::open(path);
    auto it = r.messages();
    while (const auto* v = it.next()) {
      ++read;
      read_bytes += v->data.size();
    }
    if (read != n || !r.problems().empty()) {
      std::fprintf(stderr, "bench_mcap: read %llu of %llu messages back\n",
                   static_cast<unsigned long long>(read), static_cast<unsigned long long>(n));
      std::exit(1);
    }
  }
  const double tr = std::chrono::duration<double>(Clock::now() - t1).count();
  const double file_mb = static_cast<double>(std::filesystem::file_size(path)) / 1e6;
  std::filesystem::remove(path);
  return {static_cast<double>(bytes) / 1e6 / tw, static_cast<double>(n) / tw,
          static_cast<double>(read_bytes) / 1e6 / tr, static_cast<double>(read) / tr, file_mb};
}

}  // namespace

int main() {
  const std::uint64_t n = 400'000;  // 100 s of four 1 kHz topics
  const auto dir = std::filesystem::temp_directory_path();
  std::printf("{\"messages\": %llu", static_cast<unsigned long long>(n));
  const std::pair<const char*, Compression> cases[] = {
      {"none", Compression::kNone}, {"zstd", Compression::kZstd}, {"lz4", Compression::kLz4}};
  for (const auto& [name, c] : cases) {
    const Result r = run(c, dir / ("bench_mcap_" + std::string(name) + ".mcap"), n);
    std::printf(
        ", \"%s_write_mb_s\": %.1f, \"%s_write_msg_s\": %.0f, \"%s_read_mb_s\": %.1f, "
        "\"%s_read_msg_s\": %.0f, \"%s_file_mb\": %.2f",
        name, r.write_mb_s, name, r.write_msg_s, name, r.read_mb_s, name, r.read_msg_s, name,
        r.file_mb);
  }
  std::printf("}\n");
  return 0;
}
