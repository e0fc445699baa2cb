// Helpers shared by the MCAP tests: deterministic payloads, a temporary folder, whole-file I/O and
// an independent walk over top-level records (so tests do not trust the reader under test to
// find out what the file holds).
#pragma once

#include <cstddef>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "ascento/mcap/encoding.hpp"

namespace ascento::mcap::test {

// A fresh folder under the system temp dir, removed at the end of the test.
class TempDir {
 public:
  TempDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    path_ = std::filesystem::temp_directory_path() /
            ("ascento_mcap_" + std::string(info->test_suite_name()) + "_" + info->name() + "_" +
             std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~TempDir() { std::filesystem::remove_all(path_); }
  const std::filesystem::path& path() const { return path_; }

 private:
  std::filesystem::path path_;
};

inline std::vector<std::byte> read_file(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::vector<char> c((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  std::vector<std::byte> out(c.size());
  std::memcpy(out.data(), c.data(), c.size());
  return out;
}

inline void write_file(const std::filesystem::path& p, const std::vector<std::byte>& bytes) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(bytes.data()),
            static_cast<std::streamsize>(bytes.size()));
}

// Payload of message `i` on `channel`: length and content depend on both (xorshift bytes).
inline std::vector<std::byte> payload(std::uint16_t channel, std::uint32_t i) {
  std::uint64_t x = 0x9E3779B97F4A7C15ull ^ (std::uint64_t{channel} << 32) ^ i;
  const std::size_t n = 4 + (x % 37) + channel * 3;
  std::vector<std::byte> out(n);
  for (auto& b : out) {
    x ^= x << 13;
    x ^= x >> 7;
    x ^= x << 17;
    b = static_cast<std::byte>(x);
  }
  return out;
}

struct TopRecord {
  std::uint8_t opcode;
  std::uint64_t offset;  // of the opcode byte
  std::uint64_t end;     // one past the record
};

// Top-level records after the magic, until the Footer or the first incomplete record.
inline std::vector<TopRecord> walk_records(const std::vector<std::byte>& f) {
  std::vector<TopRecord> out;
  std::uint64_t pos = 8;
  while (pos + kRecordPrefixBytes <= f.size()) {
    ByteReader r(std::span<const std::byte>(f).subspan(pos), pos);
    const std::uint8_t op = r.u8("op");
    const std::uint64_t len = r.u64("len");
    if (len > r.remaining()) break;
    out.push_back({op, pos, pos + kRecordPrefixBytes + len});
    pos += kRecordPrefixBytes + len;
    if (op == static_cast<std::uint8_t>(Opcode::kFooter)) break;
  }
  return out;
}

}  // namespace ascento::mcap::test
