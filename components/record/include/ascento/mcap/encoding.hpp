// Low-level MCAP encoding: little-endian primitives, length-prefixed strings, maps and arrays,
// CRC-32 and chunk (de)compression. The writer and reader are built on these; tests use them to
// hand-build files, corrupt ones included.
#pragma once

#include <cstddef>
#include <cstdint>
#include <span>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "ascento/mcap/types.hpp"

namespace ascento::mcap {

// CRC-32 as MCAP uses it (IEEE 802.3, reflected polynomial 0xEDB88320, init and final xor
// 0xFFFFFFFF; the zlib crc32). `crc32_update(crc32_update(kCrc32Init, a), b)` then
// `crc32_final` equals crc32 of a followed by b.
inline constexpr std::uint32_t kCrc32Init = 0xFFFFFFFFu;
std::uint32_t crc32_update(std::uint32_t state, std::span<const std::byte> data);
inline std::uint32_t crc32_final(std::uint32_t state) { return state ^ 0xFFFFFFFFu; }
std::uint32_t crc32(std::span<const std::byte> data);

// Thrown by ByteReader when a field runs past the end of its record or is malformed; `offset` is
// the absolute file offset of the field.
class FormatError : public std::runtime_error {
 public:
  FormatError(std::uint64_t offset, const std::string& what)
      : std::runtime_error(what), offset_(offset) {}
  std::uint64_t offset() const { return offset_; }

 private:
  std::uint64_t offset_;
};

// Appends MCAP primitives to a byte vector.
class ByteWriter {
 public:
  explicit ByteWriter(std::vector<std::byte>& out) : out_(out) {}
  void u8(std::uint8_t v);
  void u16(std::uint16_t v);
  void u32(std::uint32_t v);
  void u64(std::uint64_t v);
  void bytes(std::span<const std::byte> b);
  void str(std::string_view s);         // uint32 length + bytes
  void string_map(const StringMap& m);  // uint32 byte length + (str key, str value)...
  // Starts a record: writes opcode and a length placeholder; returns the position to pass to
  // end_record, which fills the content length in.
  std::size_t begin_record(Opcode op);
  void end_record(std::size_t begin);
  std::vector<std::byte>& buffer() { return out_; }

 private:
  std::vector<std::byte>& out_;
};

// Reads MCAP primitives from a span that starts at absolute file offset `base`. Every read is
// bounds-checked and throws FormatError naming the field and its offset.
class ByteReader {
 public:
  ByteReader(std::span<const std::byte> data, std::uint64_t base) : data_(data), base_(base) {}
  std::uint8_t u8(const char* field);
  std::uint16_t u16(const char* field);
  std::uint32_t u32(const char* field);
  std::uint64_t u64(const char* field);
  std::span<const std::byte> bytes(std::size_t n, const char* field);
  std::string str(const char* field);
  StringMap string_map(const char* field);
  std::span<const std::byte> rest() {
    auto r = data_.subspan(pos_);
    pos_ = data_.size();
    return r;
  }
  std::size_t remaining() const { return data_.size() - pos_; }
  std::uint64_t offset() const { return base_ + pos_; }

 private:
  void need(std::size_t n, const char* field) const;
  std::span<const std::byte> data_;
  std::uint64_t base_;
  std::size_t pos_ = 0;
};

// Compresses `in` as a zstd or lz4 frame (kNone copies). `level`: zstd level (1..19; 0 = zstd's
// default). Throws std::runtime_error if the library fails.
std::vector<std::byte> compress(Compression c, std::span<const std::byte> in, int level = 1);
// Decompresses into exactly `uncompressed_size` bytes (at most 1 GiB). `compression` is the
// on-disk name. The size is checked against the frame header before anything is allocated.
// Throws std::runtime_error naming the compression and what went wrong (unknown compression,
// corrupt frame, size differing from `uncompressed_size`).
std::vector<std::byte> decompress(std::string_view compression, std::span<const std::byte> in,
                                  std::uint64_t uncompressed_size);
// Parses "", "zstd", "lz4"; throws std::invalid_argument for anything else.
Compression parse_compression(std::string_view name);

}  // namespace ascento::mcap
