#include "ascento/mcap/reader.hpp"

#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <iterator>
#include <queue>
#include <set>
#include <stdexcept>
#include <tuple>

#include "ascento/mcap/encoding.hpp"

namespace ascento::mcap {
namespace {

// The record names of the MCAP specification, indexed by opcode - 1 (Opcode::kHeader = 1).
constexpr const char* kOpcodeNames[] = {
    "Header",     "Footer",       "Schema",        "Channel",       "Message",
    "Chunk",      "MessageIndex", "ChunkIndex",    "Attachment",    "AttachmentIndex",
    "Statistics", "Metadata",     "MetadataIndex", "SummaryOffset", "DataEnd"};
static_assert(std::size(kOpcodeNames) == static_cast<std::size_t>(Opcode::kDataEnd));

const char* opcode_name(std::uint8_t op) {
  const auto i = static_cast<std::size_t>(op) - 1;
  return i < std::size(kOpcodeNames) ? kOpcodeNames[i] : "unknown";
}

std::string hex(std::uint32_t v) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%08x", v);
  return b;
}

// A read-only file mapping, unmapped on destruction.
struct Mapping {
  void* addr = nullptr;
  std::size_t size = 0;
  ~Mapping() {
    if (addr) ::munmap(addr, size);
  }
};

}  // namespace

// A unit of message data: a Chunk record, or one Message record outside chunks.
struct Block {
  bool is_chunk = true;
  std::uint64_t offset = 0;  // file offset of the record
  std::uint64_t start_ns = 0, end_ns = 0;
  std::string compression;
  std::uint64_t compressed_size = 0, uncompressed_size = 0;
  bool bad = false;  // known damaged: skip
};

struct Reader::Impl {
  std::vector<std::byte> owned;
  std::unique_ptr<Mapping> mapping;
  std::span<const std::byte> data;
  ReaderOptions options;

  std::string profile, library;
  std::map<std::uint16_t, Schema> schemas;
  std::map<std::uint16_t, Channel> channels;
  std::vector<Metadata> metadata;
  std::vector<Block> blocks;  // in file order
  bool summary_used = false;
  bool have_statistics = false;
  std::uint64_t stat_messages = 0, stat_start = 0, stat_end = 0;
  std::map<std::uint16_t, std::uint64_t> stat_channel_counts;
  std::uint64_t unknown_skipped = 0;
  std::vector<Problem> problems;
  std::set<std::pair<std::uint64_t, std::string>> problem_set;

  void problem(std::uint64_t offset, std::string what) {
    if (problem_set.emplace(offset, what).second) problems.push_back({offset, std::move(what)});
  }

  // Where the summary section lies: [start, end) (end: the SummaryOffset records or the Footer).
  struct SummaryRange {
    std::uint64_t start, end;
  };
  // What the summary's records point at, read once the whole summary was found sound.
  struct Summary {
    std::vector<Block> chunks;
    std::vector<std::pair<std::uint64_t, std::uint64_t>> metadata_at;  // offset, length
  };

  void load();
  bool load_summary();
  bool try_summary();
  std::optional<SummaryRange> read_footer();
  bool summary_record(std::uint8_t op, ByteReader& c, std::uint64_t pos,
                      std::uint64_t summary_start, Summary& out);
  void read_statistics(ByteReader& c);
  bool definition_record(std::uint8_t op, ByteReader& c, std::uint64_t pos);
  void read_indexed_metadata(const std::vector<std::pair<std::uint64_t, std::uint64_t>>& at);
  void check_footer(std::uint64_t pos, ByteReader& c);
  void scan_linear();
  bool scan_record(std::uint8_t op, ByteReader& c, std::uint64_t pos, std::uint64_t after,
                   bool& data_end);
  Block scan_chunk(ByteReader& c, std::uint64_t pos);
  void check_data_end(ByteReader& c, std::uint64_t pos);
  static Metadata parse_metadata(ByteReader& c);
  void parse_header(std::uint64_t pos);
  void add_schema(Schema s, std::uint64_t offset);
  void add_channel(Channel c, std::uint64_t offset);
  static Schema parse_schema(ByteReader& r);
  static Channel parse_channel(ByteReader& r);
  // Checks and decompresses the chunk record at `offset`; nullopt (with a problem) if damaged.
  // `records_base` receives the chunk's records: a view into the file when uncompressed.
  std::optional<std::span<const std::byte>> chunk_records(const Block& b,
                                                          std::vector<std::byte>& storage);
  // Walks the records inside a chunk; calls on_message(record offset in chunk, reader positioned
  // after the opcode and length) for Message records; collects Schema and Channel records.
  template <typename F>
  void walk_chunk(const Block& b, std::span<const std::byte> records, bool collect, F&& on_message);
};

// ---------------------------------------------------------------------------------------------

Schema Reader::Impl::parse_schema(ByteReader& r) {
  Schema s;
  s.id = r.u16("schema.id");
  s.name = r.str("schema.name");
  s.encoding = r.str("schema.encoding");
  const std::uint32_t n = r.u32("schema.data length");
  const auto d = r.bytes(n, "schema.data");
  s.data.assign(d.begin(), d.end());
  return s;
}

Channel Reader::Impl::parse_channel(ByteReader& r) {
  Channel c;
  c.id = r.u16("channel.id");
  c.schema_id = r.u16("channel.schema_id");
  c.topic = r.str("channel.topic");
  c.message_encoding = r.str("channel.message_encoding");
  c.metadata = r.string_map("channel.metadata");
  return c;
}

void Reader::Impl::add_schema(Schema s, std::uint64_t offset) {
  if (s.id == 0) {
    problem(offset, "Schema record with the reserved id 0 ignored");
    return;
  }
  auto [it, inserted] = schemas.try_emplace(s.id, s);
  if (!inserted && (it->second.name != s.name || it->second.encoding != s.encoding ||
                    it->second.data != s.data)) {
    problem(offset, "Schema id " + std::to_string(s.id) + " redefined differently; first kept");
  }
}

void Reader::Impl::add_channel(Channel c, std::uint64_t offset) {
  auto [it, inserted] = channels.try_emplace(c.id, c);
  if (!inserted && (it->second.topic != c.topic || it->second.schema_id != c.schema_id ||
                    it->second.message_encoding != c.message_encoding)) {
    problem(offset, "Channel id " + std::to_string(c.id) + " redefined differently; first kept");
  }
}

void Reader::Impl::parse_header(std::uint64_t pos) {
  ByteReader r(data.subspan(pos), pos);
  const std::uint8_t op = r.u8("opcode");
  const std::uint64_t len = r.u64("record length");
  if (op != static_cast<std::uint8_t>(Opcode::kHeader)) {
    problem(pos, std::string("first record is ") + opcode_name(op) + ", expected Header");
    return;
  }
  ByteReader h(r.bytes(len, "header"), pos + kRecordPrefixBytes);
  profile = h.str("header.profile");
  library = h.str("header.library");
}

void Reader::Impl::load() {
  if (data.empty()) {
    problem(0, "empty file (0 bytes): no MCAP magic");
    return;
  }
  const std::size_t magic_have = std::min(data.size(), kMagic.size());
  for (std::size_t i = 0; i < magic_have; ++i) {
    if (static_cast<std::uint8_t>(data[i]) != kMagic[i]) {
      problem(i, "not an MCAP file: bad magic byte " + std::to_string(i));
      return;
    }
  }
  if (data.size() < kMagic.size()) {
    problem(data.size(), "file ends inside the magic (" + std::to_string(data.size()) +
                             " of 8 bytes): truncated");
    return;
  }
  if (options.use_summary && load_summary()) {
    summary_used = true;
    return;
  }
  scan_linear();
}

bool Reader::Impl::load_summary() {
  if (try_summary()) return true;
  // The summary is absent or let us down: start over from the data section.
  schemas.clear();
  channels.clear();
  metadata.clear();
  blocks.clear();
  have_statistics = false;
  stat_channel_counts.clear();
  unknown_skipped = 0;
  return false;
}

Metadata Reader::Impl::parse_metadata(ByteReader& c) {
  Metadata m;
  m.name = c.str("metadata.name");
  m.metadata = c.string_map("metadata.metadata");
  return m;
}

// The Footer at the end of the file, checked: where the summary is, or nullopt (reading linearly,
// with the reason as a problem where the file is damaged; silently for a file without one).
std::optional<Reader::Impl::SummaryRange> Reader::Impl::read_footer() {
  constexpr std::size_t kTail = kRecordPrefixBytes + kFooterContentBytes + 8;
  if (data.size() < 8 + kTail) return std::nullopt;
  const std::size_t footer = data.size() - kTail;
  for (std::size_t i = 0; i < 8; ++i) {
    if (static_cast<std::uint8_t>(data[data.size() - 8 + i]) != kMagic[i]) return std::nullopt;
  }
  ByteReader f(data.subspan(footer, kTail - 8), footer);
  const std::uint8_t op = f.u8("footer opcode");
  const std::uint64_t len = f.u64("footer length");
  if (op != static_cast<std::uint8_t>(Opcode::kFooter) || len != kFooterContentBytes) {
    problem(footer, "trailing magic present but no Footer record before it; reading linearly");
    return std::nullopt;
  }
  const std::uint64_t summary_start = f.u64("footer.summary_start");
  const std::uint64_t summary_offset_start = f.u64("footer.summary_offset_start");
  const std::uint32_t summary_crc = f.u32("footer.summary_crc");
  if (summary_start == 0) return std::nullopt;  // valid file without a summary
  if (summary_start < 8 || summary_start > footer ||
      (summary_offset_start != 0 &&
       (summary_offset_start < summary_start || summary_offset_start > footer))) {
    problem(footer, "Footer summary offsets point outside the file; reading linearly");
    return std::nullopt;
  }
  if (summary_crc != 0) {
    const std::uint32_t crc =
        crc32(data.subspan(summary_start, footer + kRecordPrefixBytes + 16 - summary_start));
    if (crc != summary_crc) {
      problem(footer, "summary CRC mismatch (stored " + hex(summary_crc) + ", computed " +
                          hex(crc) + "); reading linearly");
      return std::nullopt;
    }
  }
  return SummaryRange{summary_start, summary_offset_start ? summary_offset_start : footer};
}

void Reader::Impl::read_statistics(ByteReader& c) {
  have_statistics = true;
  stat_messages = c.u64("statistics.message_count");
  c.u16("statistics.schema_count");
  c.u32("statistics.channel_count");
  c.u32("statistics.attachment_count");
  c.u32("statistics.metadata_count");
  c.u32("statistics.chunk_count");
  stat_start = c.u64("statistics.message_start_time");
  stat_end = c.u64("statistics.message_end_time");
  const std::uint32_t n = c.u32("statistics.channel_message_counts length");
  ByteReader m(c.bytes(n, "statistics.channel_message_counts"), c.offset() - n);
  while (m.remaining() > 0) {
    const std::uint16_t id = m.u16("channel id");
    stat_channel_counts[id] = m.u64("message count");
  }
}

// A Schema or Channel record, in the summary or the data section: learnt. False for any other.
bool Reader::Impl::definition_record(std::uint8_t op, ByteReader& c, std::uint64_t pos) {
  if (op == static_cast<std::uint8_t>(Opcode::kSchema)) {
    add_schema(parse_schema(c), pos);
  } else if (op == static_cast<std::uint8_t>(Opcode::kChannel)) {
    add_channel(parse_channel(c), pos);
  } else {
    return false;
  }
  return true;
}

// One summary record. False when the summary cannot be trusted (a chunk index pointing outside
// the data section): the caller then reads the file linearly.
bool Reader::Impl::summary_record(std::uint8_t op, ByteReader& c, std::uint64_t pos,
                                  std::uint64_t summary_start, Summary& out) {
  if (definition_record(op, c, pos)) return true;
  switch (static_cast<Opcode>(op)) {
    case Opcode::kStatistics:
      read_statistics(c);
      break;
    case Opcode::kChunkIndex: {
      Block b;
      b.start_ns = c.u64("chunk_index.message_start_time");
      b.end_ns = c.u64("chunk_index.message_end_time");
      b.offset = c.u64("chunk_index.chunk_start_offset");
      const std::uint64_t length = c.u64("chunk_index.chunk_length");
      const std::uint32_t n = c.u32("chunk_index.message_index_offsets length");
      c.bytes(n, "chunk_index.message_index_offsets");
      c.u64("chunk_index.message_index_length");
      b.compression = c.str("chunk_index.compression");
      b.compressed_size = c.u64("chunk_index.compressed_size");
      b.uncompressed_size = c.u64("chunk_index.uncompressed_size");
      if (b.offset < 8 || b.offset > summary_start || length > summary_start - b.offset) {
        problem(pos, "ChunkIndex points outside the data section; reading linearly");
        return false;
      }
      out.chunks.push_back(b);
      break;
    }
    case Opcode::kMetadataIndex: {
      const std::uint64_t off = c.u64("metadata_index.offset");
      const std::uint64_t length = c.u64("metadata_index.length");
      out.metadata_at.emplace_back(off, length);
      break;
    }
    case Opcode::kAttachmentIndex:
    case Opcode::kSummaryOffset:
      break;
    default:
      if (op < 0x01 || op > 0x0F) ++unknown_skipped;
      break;
  }
  return true;
}

// The Metadata records the summary's MetadataIndex points at; a bad pointer skips its record.
void Reader::Impl::read_indexed_metadata(
    const std::vector<std::pair<std::uint64_t, std::uint64_t>>& at) {
  for (const auto& [off, length] : at) {
    if (off < 8 || length < kRecordPrefixBytes || off > data.size() || length > data.size() - off) {
      problem(off, "MetadataIndex points outside the file; record skipped");
      continue;
    }
    ByteReader r(data.subspan(off, length), off);
    if (r.u8("opcode") != static_cast<std::uint8_t>(Opcode::kMetadata)) {
      problem(off, "MetadataIndex does not point at a Metadata record; skipped");
      continue;
    }
    ByteReader c(r.bytes(r.u64("record length"), "metadata"), off + kRecordPrefixBytes);
    metadata.push_back(parse_metadata(c));
  }
}

bool Reader::Impl::try_summary() {
  try {
    const auto range = read_footer();
    if (!range) return false;
    parse_header(8);
    Summary summary;
    std::uint64_t pos = range->start;
    while (pos < range->end) {
      ByteReader r(data.subspan(pos, range->end - pos), pos);
      const std::uint8_t op = r.u8("opcode");
      const std::uint64_t len = r.u64("record length");
      if (len > r.remaining()) {
        problem(pos, "summary record runs past the summary section; reading linearly");
        return false;
      }
      ByteReader c(r.bytes(len, "record"), pos + kRecordPrefixBytes);
      if (!summary_record(op, c, pos, range->start, summary)) return false;
      pos += kRecordPrefixBytes + len;
    }
    // Messages outside chunks are only found by a scan: summaries index chunks only.
    if (summary.chunks.empty() && have_statistics && stat_messages > 0) return false;
    read_indexed_metadata(summary.metadata_at);
    std::sort(summary.chunks.begin(), summary.chunks.end(),
              [](const Block& a, const Block& b) { return a.offset < b.offset; });
    blocks = std::move(summary.chunks);
    return true;
  } catch (const FormatError& e) {
    problem(e.offset(), std::string("malformed summary: ") + e.what() + "; reading linearly");
  }
  return false;
}

// A Chunk record found by the scan: checked now (decompressed, its CRC compared), and the
// schemas and channels defined inside it learnt.
Block Reader::Impl::scan_chunk(ByteReader& c, std::uint64_t pos) {
  Block b;
  b.offset = pos;
  b.start_ns = c.u64("chunk.message_start_time");
  b.end_ns = c.u64("chunk.message_end_time");
  b.uncompressed_size = c.u64("chunk.uncompressed_size");
  c.u32("chunk.uncompressed_crc");
  b.compression = c.str("chunk.compression");
  b.compressed_size = c.u64("chunk.records length");
  c.bytes(b.compressed_size, "chunk.records");
  std::vector<std::byte> storage;
  const auto records = chunk_records(b, storage);
  if (records) {
    walk_chunk(b, *records, true, [](std::uint64_t, ByteReader&) {});
  } else {
    b.bad = true;
  }
  return b;
}

void Reader::Impl::check_data_end(ByteReader& c, std::uint64_t pos) {
  const std::uint32_t stored = c.u32("data_end.data_section_crc");
  if (stored == 0) return;
  const std::uint32_t crc = crc32(data.subspan(0, pos));
  if (crc != stored) {
    problem(pos,
            "data section CRC mismatch (stored " + hex(stored) + ", computed " + hex(crc) + ")");
  }
}

// One record of the linear scan. False after the Footer: the scan is over.
bool Reader::Impl::scan_record(std::uint8_t op, ByteReader& c, std::uint64_t pos,
                               std::uint64_t after, bool& data_end) {
  if (definition_record(op, c, pos)) return true;
  switch (static_cast<Opcode>(op)) {
    case Opcode::kHeader:
      profile = c.str("header.profile");
      library = c.str("header.library");
      break;
    case Opcode::kMessage: {
      Block b;
      b.is_chunk = false;
      b.offset = pos;
      c.u16("message.channel_id");
      c.u32("message.sequence");
      b.start_ns = b.end_ns = c.u64("message.log_time");
      c.u64("message.publish_time");
      blocks.push_back(b);
      break;
    }
    case Opcode::kChunk:
      blocks.push_back(scan_chunk(c, pos));
      break;
    case Opcode::kMetadata:
      metadata.push_back(parse_metadata(c));
      break;
    case Opcode::kDataEnd:
      check_data_end(c, pos);
      data_end = true;
      break;
    case Opcode::kFooter: {
      if (!data_end) problem(pos, "Footer reached without a DataEnd record before it");
      check_footer(pos, c);
      bool magic_ok = data.size() - after >= 8;
      for (std::size_t i = 0; magic_ok && i < 8; ++i) {
        magic_ok = static_cast<std::uint8_t>(data[after + i]) == kMagic[i];
      }
      if (!magic_ok) problem(after, "Footer not followed by the closing magic");
      return false;
    }
    case Opcode::kMessageIndex:
    case Opcode::kChunkIndex:
    case Opcode::kAttachment:
    case Opcode::kAttachmentIndex:
    case Opcode::kStatistics:
    case Opcode::kMetadataIndex:
    case Opcode::kSummaryOffset:
      break;
    default:
      ++unknown_skipped;
      break;
  }
  return true;
}

void Reader::Impl::scan_linear() {
  std::uint64_t pos = 8;
  bool first = true;
  bool data_end = false;
  while (true) {
    const std::uint64_t left = data.size() - pos;
    if (left == 0) {
      problem(pos, data_end ? "file ends after DataEnd without a Footer: truncated"
                            : "file ends without DataEnd and Footer: truncated (a recording cut "
                              "short); every complete record before was read");
      return;
    }
    if (left < kRecordPrefixBytes) {
      problem(pos,
              "truncated record: " + std::to_string(left) + " bytes left, a record header needs 9");
      return;
    }
    ByteReader r(data.subspan(pos), pos);
    const std::uint8_t op = r.u8("opcode");
    const std::uint64_t len = r.u64("record length");
    if (len > r.remaining()) {
      problem(pos, std::string("truncated ") + opcode_name(op) + " record: declares " +
                       std::to_string(len) + " content bytes, only " +
                       std::to_string(r.remaining()) + " remain");
      return;
    }
    const std::uint64_t content_at = pos + kRecordPrefixBytes;
    ByteReader c(r.bytes(len, "record"), content_at);
    if (first && op != static_cast<std::uint8_t>(Opcode::kHeader)) {
      problem(pos, std::string("first record is ") + opcode_name(op) + ", expected Header");
    }
    first = false;
    try {
      if (!scan_record(op, c, pos, content_at + len, data_end)) return;
    } catch (const FormatError& e) {
      // The record's framing is intact, only its content is bad: skip it, keep scanning.
      problem(e.offset(), std::string("malformed ") + opcode_name(op) + " record at offset " +
                              std::to_string(pos) + ": " + e.what());
    }
    pos = content_at + len;
  }
}

// In a linear scan the summary is not used, but its CRC still tells whether the file's tail is
// intact.
void Reader::Impl::check_footer(std::uint64_t pos, ByteReader& c) {
  const std::uint64_t summary_start = c.u64("footer.summary_start");
  c.u64("footer.summary_offset_start");
  const std::uint32_t stored = c.u32("footer.summary_crc");
  if (summary_start > pos) {
    problem(pos, "Footer summary_start " + std::to_string(summary_start) + " lies past the Footer");
    return;
  }
  if (summary_start == 0 || stored == 0) return;
  if (summary_start < 8) {
    problem(pos, "Footer summary_start " + std::to_string(summary_start) + " lies in the magic");
    return;
  }
  const std::uint32_t crc =
      crc32(data.subspan(summary_start, pos + kRecordPrefixBytes + 16 - summary_start));
  if (crc != stored) {
    problem(pos, "summary CRC mismatch (stored " + hex(stored) + ", computed " + hex(crc) + ")");
  }
}

std::optional<std::span<const std::byte>> Reader::Impl::chunk_records(
    const Block& b, std::vector<std::byte>& storage) {
  try {
    ByteReader r(data.subspan(b.offset), b.offset);
    const std::uint8_t op = r.u8("opcode");
    const std::uint64_t len = r.u64("record length");
    if (op != static_cast<std::uint8_t>(Opcode::kChunk)) {
      problem(b.offset, std::string("expected a Chunk record here (per the chunk index), found ") +
                            opcode_name(op));
      return std::nullopt;
    }
    ByteReader c(r.bytes(len, "chunk"), b.offset + kRecordPrefixBytes);
    c.u64("chunk.message_start_time");
    c.u64("chunk.message_end_time");
    const std::uint64_t usize = c.u64("chunk.uncompressed_size");
    const std::uint32_t crc = c.u32("chunk.uncompressed_crc");
    const std::string compression = c.str("chunk.compression");
    const std::uint64_t n = c.u64("chunk.records length");
    const auto packed = c.bytes(n, "chunk.records");
    std::span<const std::byte> records;
    try {
      if (compression.empty()) {
        if (n != usize) {
          problem(b.offset, "uncompressed chunk holds " + std::to_string(n) +
                                " bytes but declares uncompressed_size " + std::to_string(usize));
          return std::nullopt;
        }
        records = packed;
      } else {
        storage = decompress(compression, packed, usize);
        records = storage;
      }
    } catch (const std::exception& e) {
      problem(b.offset, std::string("chunk cannot be decompressed: ") + e.what());
      return std::nullopt;
    }
    if (crc != 0) {
      const std::uint32_t actual = crc32(records);
      if (actual != crc) {
        problem(b.offset, "chunk CRC mismatch (stored " + hex(crc) + ", computed " + hex(actual) +
                              "): chunk skipped");
        return std::nullopt;
      }
    }
    return records;
  } catch (const FormatError& e) {
    problem(e.offset(), std::string("malformed Chunk record at offset ") +
                            std::to_string(b.offset) + ": " + e.what());
    return std::nullopt;
  }
}

template <typename F>
void Reader::Impl::walk_chunk(const Block& b, std::span<const std::byte> records, bool collect,
                              F&& on_message) {
  std::uint64_t pos = 0;
  while (pos < records.size()) {
    ByteReader r(records.subspan(pos), 0);
    if (records.size() - pos < kRecordPrefixBytes) {
      problem(b.offset,
              "chunk records end inside a record header at chunk offset " + std::to_string(pos));
      return;
    }
    const std::uint8_t op = r.u8("opcode");
    const std::uint64_t len = r.u64("record length");
    if (len > r.remaining()) {
      problem(b.offset, std::string(opcode_name(op)) + " record at chunk offset " +
                            std::to_string(pos) + " runs past the end of the chunk");
      return;
    }
    ByteReader c(r.bytes(len, "record"), 0);
    try {
      switch (static_cast<Opcode>(op)) {
        case Opcode::kMessage:
          on_message(pos, c);
          break;
        case Opcode::kSchema:
          if (collect) add_schema(parse_schema(c), b.offset);
          break;
        case Opcode::kChannel:
          if (collect) add_channel(parse_channel(c), b.offset);
          break;
        default:
          if (collect && (op < 0x01 || op > 0x0F)) ++unknown_skipped;
          break;
      }
    } catch (const FormatError& e) {
      problem(b.offset, std::string("malformed ") + opcode_name(op) + " record at chunk offset " +
                            std::to_string(pos) + ": " + e.what());
    }
    pos += kRecordPrefixBytes + len;
  }
}

// ---------------------------------------------------------------------------------------------

Reader Reader::open(const std::filesystem::path& path, ReaderOptions options) {
  auto impl = std::make_shared<Impl>();
  impl->options = options;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) {
    throw std::runtime_error("mcap reader: cannot open " + path.string() + ": " +
                             std::strerror(errno));
  }
  struct stat st {};
  if (::fstat(fd, &st) != 0) {
    const int err = errno;
    ::close(fd);
    throw std::runtime_error("mcap reader: cannot stat " + path.string() + ": " +
                             std::strerror(err));
  }
  if (st.st_size > 0) {
    impl->mapping = std::make_unique<Mapping>();
    impl->mapping->size = static_cast<std::size_t>(st.st_size);
    void* addr = ::mmap(nullptr, impl->mapping->size, PROT_READ, MAP_PRIVATE, fd, 0);
    if (addr == MAP_FAILED) {
      const int err = errno;
      ::close(fd);
      impl->mapping->addr = nullptr;
      throw std::runtime_error("mcap reader: cannot map " + path.string() + ": " +
                               std::strerror(err));
    }
    impl->mapping->addr = addr;
    impl->data = std::span(static_cast<const std::byte*>(addr), impl->mapping->size);
  }
  ::close(fd);
  impl->load();
  return Reader(std::move(impl));
}

Reader Reader::from_bytes(std::vector<std::byte> bytes, ReaderOptions options) {
  auto impl = std::make_shared<Impl>();
  impl->options = options;
  impl->owned = std::move(bytes);
  impl->data = impl->owned;
  impl->load();
  return Reader(std::move(impl));
}

const std::string& Reader::profile() const { return impl_->profile; }
const std::string& Reader::library() const { return impl_->library; }
bool Reader::summary_used() const { return impl_->summary_used; }
const std::map<std::uint16_t, Schema>& Reader::schemas() const { return impl_->schemas; }
const std::map<std::uint16_t, Channel>& Reader::channels() const { return impl_->channels; }
std::vector<Metadata> Reader::metadata() const { return impl_->metadata; }
const std::vector<Problem>& Reader::problems() const { return impl_->problems; }
std::uint64_t Reader::unknown_records_skipped() const { return impl_->unknown_skipped; }

// ---------------------------------------------------------------------------------------------

struct MessageIterator::State {
  struct Loaded {
    std::vector<std::byte> storage;
    std::vector<MessageView> views;
    std::size_t remaining = 0;
  };
  struct Pending {
    std::uint64_t key;  // log time, or 0 in file order
    std::size_t block;  // index in `order`
    std::size_t index;  // in the block's views
    bool operator>(const Pending& o) const {
      return std::tie(key, block, index) > std::tie(o.key, o.block, o.index);
    }
  };

  std::shared_ptr<Reader::Impl> impl;
  ReadFilter filter;
  std::set<std::uint16_t> channel_ids;  // channels passing the topic filter
  std::vector<std::size_t> order;       // blocks to read, in loading order
  std::size_t next_block = 0;
  std::map<std::size_t, std::unique_ptr<Loaded>> loaded;
  std::unique_ptr<Loaded> retired;  // holds the data of the message last returned
  std::priority_queue<Pending, std::vector<Pending>, std::greater<>> heap;
  MessageView current;

  void load(std::size_t slot);
};

void MessageIterator::State::load(std::size_t slot) {
  Block& b = impl->blocks[order[slot]];
  auto l = std::make_unique<Loaded>();
  auto make_view = [&](ByteReader& c, std::uint64_t chunk_offset) {
    const std::uint16_t channel_id = c.u16("message.channel_id");
    MessageView v;
    v.sequence = c.u32("message.sequence");
    v.log_time_ns = c.u64("message.log_time");
    v.publish_time_ns = c.u64("message.publish_time");
    v.data = c.rest();
    v.chunk_offset = chunk_offset;
    if (!channel_ids.count(channel_id)) {
      if (!impl->channels.count(channel_id)) {
        impl->problem(chunk_offset, "message on channel id " + std::to_string(channel_id) +
                                        ", which no Channel record defines: skipped");
      }
      return;
    }
    // Log-time order rests on each block's declared time range (chunk header, chunk index): a
    // message outside it is damage that can put messages out of order, and is said so.
    if (v.log_time_ns < b.start_ns || v.log_time_ns > b.end_ns) {
      impl->problem(chunk_offset, "message at log time " + std::to_string(v.log_time_ns) +
                                      " outside its block's declared range [" +
                                      std::to_string(b.start_ns) + ", " + std::to_string(b.end_ns) +
                                      "]: log-time order is not guaranteed past it");
    }
    if (v.log_time_ns < filter.start_ns || v.log_time_ns > filter.end_ns) return;
    const Channel& ch = impl->channels.at(channel_id);
    v.channel = &ch;
    const auto s = impl->schemas.find(ch.schema_id);
    v.schema = s == impl->schemas.end() ? nullptr : &s->second;
    l->views.push_back(v);
  };
  if (b.is_chunk) {
    const auto records = impl->chunk_records(b, l->storage);
    if (!records) {
      b.bad = true;
      return;
    }
    impl->walk_chunk(b, *records, false,
                     [&](std::uint64_t, ByteReader& c) { make_view(c, b.offset); });
  } else {
    try {
      ByteReader r(impl->data.subspan(b.offset), b.offset);
      r.u8("opcode");
      ByteReader c(r.bytes(r.u64("record length"), "message"), b.offset + kRecordPrefixBytes);
      make_view(c, b.offset);
    } catch (const FormatError& e) {
      impl->problem(e.offset(), std::string("malformed Message record: ") + e.what());
    }
  }
  if (l->views.empty()) return;
  l->remaining = l->views.size();
  const bool by_time = filter.order == ReadOrder::kLogTime;
  for (std::size_t i = 0; i < l->views.size(); ++i) {
    heap.push({by_time ? l->views[i].log_time_ns : 0, slot, i});
  }
  loaded[slot] = std::move(l);
}

MessageIterator::MessageIterator(std::unique_ptr<State> state) : state_(std::move(state)) {}
MessageIterator::~MessageIterator() = default;
MessageIterator::MessageIterator(MessageIterator&&) noexcept = default;
MessageIterator& MessageIterator::operator=(MessageIterator&&) noexcept = default;

const MessageView* MessageIterator::next() {
  State& s = *state_;
  const bool by_time = s.filter.order == ReadOrder::kLogTime;
  // Load every block that may hold a message earlier than the earliest pending one. In file
  // order a block is loaded only when the previous ones are used up.
  while (s.next_block < s.order.size()) {
    if (!s.heap.empty()) {
      if (!by_time) break;
      const Block& b = s.impl->blocks[s.order[s.next_block]];
      if (b.start_ns > s.heap.top().key) break;
    }
    s.load(s.next_block++);
  }
  if (s.heap.empty()) return nullptr;
  const auto top = s.heap.top();
  s.heap.pop();
  auto it = s.loaded.find(top.block);
  State::Loaded& l = *it->second;
  s.current = l.views[top.index];
  if (--l.remaining == 0) {
    s.retired = std::move(it->second);
    s.loaded.erase(it);
  }
  return &s.current;
}

MessageIterator Reader::messages(const ReadFilter& filter) const {
  auto s = std::make_unique<MessageIterator::State>();
  s->impl = impl_;
  s->filter = filter;
  for (const auto& [id, ch] : impl_->channels) {
    if (filter.topics.empty() ||
        std::find(filter.topics.begin(), filter.topics.end(), ch.topic) != filter.topics.end()) {
      s->channel_ids.insert(id);
    }
  }
  for (std::size_t i = 0; i < impl_->blocks.size(); ++i) {
    const Block& b = impl_->blocks[i];
    if (b.bad || b.end_ns < filter.start_ns || b.start_ns > filter.end_ns) continue;
    s->order.push_back(i);
  }
  if (filter.order == ReadOrder::kLogTime) {
    std::stable_sort(s->order.begin(), s->order.end(), [&](std::size_t a, std::size_t b) {
      return impl_->blocks[a].start_ns < impl_->blocks[b].start_ns;
    });
  }
  return MessageIterator(std::move(s));
}

Info Reader::info() const {
  const Impl& m = *impl_;
  Info info;
  info.profile = m.profile;
  info.library = m.library;
  info.file_size = m.data.size();
  std::map<std::uint16_t, std::uint64_t> counts;
  if (m.summary_used && m.have_statistics) {
    info.summary_used = true;
    info.message_count = m.stat_messages;
    info.start_ns = m.stat_start;
    info.end_ns = m.stat_end;
    counts = m.stat_channel_counts;
  } else {
    ReadFilter all;
    all.order = ReadOrder::kFile;
    auto it = messages(all);
    bool first = true;
    while (const MessageView* v = it.next()) {
      ++info.message_count;
      ++counts[v->channel->id];
      if (first) {
        info.start_ns = info.end_ns = v->log_time_ns;
        first = false;
      }
      info.start_ns = std::min(info.start_ns, v->log_time_ns);
      info.end_ns = std::max(info.end_ns, v->log_time_ns);
    }
  }
  for (const Block& b : m.blocks) {
    if (!b.is_chunk) continue;
    ++info.chunk_count;
    ++info.chunks_by_compression[b.compression];
    info.chunk_compressed_bytes += b.compressed_size;
    info.chunk_uncompressed_bytes += b.uncompressed_size;
  }
  for (const auto& [id, ch] : m.channels) {
    ChannelInfo ci;
    ci.channel = ch;
    const auto s = m.schemas.find(ch.schema_id);
    if (s != m.schemas.end()) {
      ci.schema_name = s->second.name;
      ci.schema_encoding = s->second.encoding;
    }
    const auto c = counts.find(id);
    ci.message_count = c == counts.end() ? 0 : c->second;
    info.channels.push_back(std::move(ci));
  }
  for (const auto& md : m.metadata) info.metadata_names.push_back(md.name);
  info.problems = m.problems;
  return info;
}

std::string format_info(const Info& info) {
  std::string out;
  char line[512];
  auto add = [&](const char* fmt, auto... args) {
    std::snprintf(line, sizeof line, fmt, args...);
    out += line;
  };
  const double duration_s = static_cast<double>(info.end_ns - info.start_ns) * 1e-9;
  add("library:   %s\n", info.library.c_str());
  add("profile:   %s\n", info.profile.c_str());
  add("messages:  %llu\n", static_cast<unsigned long long>(info.message_count));
  add("start:     %.9f s\n", static_cast<double>(info.start_ns) * 1e-9);
  add("end:       %.9f s\n", static_cast<double>(info.end_ns) * 1e-9);
  add("duration:  %.3f s\n", duration_s);
  add("chunks:    %llu", static_cast<unsigned long long>(info.chunk_count));
  for (const auto& [name, n] : info.chunks_by_compression) {
    add(", %s: %llu", name.empty() ? "none" : name.c_str(), static_cast<unsigned long long>(n));
  }
  add(" (%.1f kB stored, %.1f kB uncompressed)\n",
      static_cast<double>(info.chunk_compressed_bytes) / 1e3,
      static_cast<double>(info.chunk_uncompressed_bytes) / 1e3);
  out += "channels:\n";
  std::size_t width = 0;
  for (const auto& c : info.channels) width = std::max(width, c.channel.topic.size());
  for (const auto& c : info.channels) {
    const double hz = duration_s > 0 ? static_cast<double>(c.message_count) / duration_s : 0.0;
    add("  (%u) %-*s %8llu msgs (%8.2f Hz)  %s [%s/%s]\n", static_cast<unsigned>(c.channel.id),
        static_cast<int>(width), c.channel.topic.c_str(),
        static_cast<unsigned long long>(c.message_count), hz,
        c.schema_name.empty() ? "(no schema)" : c.schema_name.c_str(), c.schema_encoding.c_str(),
        c.channel.message_encoding.c_str());
  }
  for (const auto& name : info.metadata_names) add("metadata:  %s\n", name.c_str());
  for (const auto& p : info.problems) add("problem:   %s\n", to_string(p).c_str());
  return out;
}

}  // namespace ascento::mcap
