// MCAP file format: record types, opcodes and the plain data the writer takes and the reader
// gives. Follows the MCAP specification, major version 0 (https://mcap.dev/spec).
// All integers in a file are little-endian; all times are nanoseconds (uint64, any epoch: the
// stack uses the sample stamp, i.e. sim time or CLOCK_MONOTONIC).
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace ascento::mcap {

// The 8 bytes a file starts and ends with: 0x89 "MCAP" '0' "\r\n" ('0' = major version 0).
inline constexpr std::array<std::uint8_t, 8> kMagic = {0x89, 'M', 'C', 'A', 'P', 0x30, '\r', '\n'};

// Record opcodes of the specification. 0x80-0xFF are reserved for private records; every other
// unknown opcode is skipped by readers (that is how the format grows).
enum class Opcode : std::uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kAttachment = 0x09,
  kAttachmentIndex = 0x0A,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// A record on disk: opcode (1 byte) + content length (uint64) + content.
inline constexpr std::size_t kRecordPrefixBytes = 9;
// Footer content: summary_start u64, summary_offset_start u64, summary_crc u32.
inline constexpr std::size_t kFooterContentBytes = 20;

// Chunk compression. On disk: "" (none), "zstd" (Zstandard frame), "lz4" (LZ4 frame format).
enum class Compression { kNone, kZstd, kLz4 };

// "" / "zstd" / "lz4".
const char* compression_name(Compression c);

// Map<string, string> fields (Channel metadata, Metadata records).
using StringMap = std::map<std::string, std::string>;

// Schema record. id 0 is reserved ("no schema"); the stack writes name = IDL-qualified type name
// ("ascento::msg::Imu"), encoding = "omgidl", data = the flattened IDL text.
struct Schema {
  std::uint16_t id = 0;
  std::string name;
  std::string encoding;
  std::vector<std::byte> data;
};

// Channel record. The stack writes topic = the DDS topic name, message_encoding = "cdr".
struct Channel {
  std::uint16_t id = 0;
  std::uint16_t schema_id = 0;  // 0: messages without a schema
  std::string topic;
  std::string message_encoding;
  StringMap metadata;
};

// Metadata record: a named string map (recording host, IDL hash, ...).
struct Metadata {
  std::string name;
  StringMap metadata;
};

// Something wrong in a file: where (byte offset from the start of the file, of the record or field
// that is damaged) and what. Readers report these instead of throwing, so everything before the
// damage stays readable.
struct Problem {
  std::uint64_t offset = 0;
  std::string what;
};

// "offset N: what", for logs and exceptions.
std::string to_string(const Problem& p);

}  // namespace ascento::mcap
