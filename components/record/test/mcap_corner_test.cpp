// Hand-built and damaged files: the reader never crashes, reads every complete record before the
// damage, and names the damage with its byte offset.
#include <algorithm>

#include "ascento/mcap/reader.hpp"
#include "ascento/mcap/writer.hpp"
#include "mcap_test_util.hpp"

namespace ascento::mcap::test {
namespace {

using Bytes = std::vector<std::byte>;

ReadFilter file_order() {
  ReadFilter f;
  f.order = ReadOrder::kFile;
  return f;
}

Bytes text(std::string_view s) {
  const auto b = std::as_bytes(std::span(s.data(), s.size()));
  return Bytes(b.begin(), b.end());
}

Bytes record(Opcode op, const Bytes& content) {
  Bytes out;
  ByteWriter w(out);
  w.u8(static_cast<std::uint8_t>(op));
  w.u64(content.size());
  w.bytes(content);
  return out;
}

Bytes message_record(std::uint16_t channel, std::uint32_t seq, std::uint64_t log,
                     const Bytes& data) {
  Bytes c;
  ByteWriter w(c);
  w.u16(channel);
  w.u32(seq);
  w.u64(log);
  w.u64(log + 1);
  w.bytes(data);
  return record(Opcode::kMessage, c);
}

Bytes schema_record(std::uint16_t id, std::string_view name) {
  Bytes c;
  ByteWriter w(c);
  w.u16(id);
  w.str(name);
  w.str("omgidl");
  w.u32(5);
  w.bytes(text("x y z"));
  return record(Opcode::kSchema, c);
}

Bytes channel_record(std::uint16_t id, std::uint16_t schema, std::string_view topic) {
  Bytes c;
  ByteWriter w(c);
  w.u16(id);
  w.u16(schema);
  w.str(topic);
  w.str("cdr");
  w.string_map({{"k", "v"}});
  return record(Opcode::kChannel, c);
}

// A Chunk record of `records`, compressed with `compression` ("", "zstd", "lz4" or anything else,
// stored as given), with a correct CRC unless `crc_override` is set.
Bytes chunk_record(const Bytes& records, std::string_view compression, std::uint64_t t0,
                   std::uint64_t t1, std::optional<std::uint32_t> crc_override = {}) {
  Bytes packed = records;
  if (compression == "zstd") packed = compress(Compression::kZstd, records);
  if (compression == "lz4") packed = compress(Compression::kLz4, records);
  Bytes c;
  ByteWriter w(c);
  w.u64(t0);
  w.u64(t1);
  w.u64(records.size());
  w.u32(crc_override ? *crc_override : crc32(records));
  w.str(compression);
  w.u64(packed.size());
  w.bytes(packed);
  return record(Opcode::kChunk, c);
}

Bytes header_record() {
  Bytes c;
  ByteWriter w(c);
  w.str("");
  w.str("hand-built");
  return record(Opcode::kHeader, c);
}

Bytes magic() {
  Bytes out;
  for (auto b : kMagic) out.push_back(static_cast<std::byte>(b));
  return out;
}

void append(Bytes& a, const Bytes& b) { a.insert(a.end(), b.begin(), b.end()); }

// DataEnd (CRC 0: not computed, allowed by the spec), Footer without summary, magic.
void finish(Bytes& f) {
  Bytes de;
  ByteWriter(de).u32(0);
  append(f, record(Opcode::kDataEnd, de));
  Bytes foot;
  ByteWriter w(foot);
  w.u64(0);
  w.u64(0);
  w.u32(0);
  append(f, record(Opcode::kFooter, foot));
  append(f, magic());
}

struct Got {
  std::string topic;
  std::uint32_t seq;
  std::uint64_t log;
  Bytes data;
};
std::vector<Got> read_all(const Reader& r, ReadOrder order = ReadOrder::kFile) {
  ReadFilter f;
  f.order = order;
  auto it = r.messages(f);
  std::vector<Got> out;
  while (const MessageView* v = it.next()) {
    out.push_back(
        {v->channel->topic, v->sequence, v->log_time_ns, Bytes(v->data.begin(), v->data.end())});
  }
  return out;
}

bool has_problem(const Reader& r, std::string_view needle, std::optional<std::uint64_t> at = {}) {
  for (const auto& p : r.problems()) {
    if (p.what.find(needle) != std::string::npos && (!at || p.offset == *at)) return true;
  }
  return false;
}

std::string all_problems(const Reader& r) {
  std::string s;
  for (const auto& p : r.problems()) s += to_string(p) + "\n";
  return s;
}

TEST(Corner, EmptyFileIsAClearErrorNotACrash) {
  const Reader r = Reader::from_bytes({});
  ASSERT_EQ(r.problems().size(), 1u);
  EXPECT_EQ(r.problems()[0].offset, 0u);
  EXPECT_NE(r.problems()[0].what.find("empty file"), std::string::npos);
  EXPECT_TRUE(read_all(r).empty());
  EXPECT_EQ(r.info().message_count, 0u);
}

TEST(Corner, NotAnMcapFile) {
  const Reader r = Reader::from_bytes(text("PK\x03\x04 this is a zip"));
  EXPECT_TRUE(has_problem(r, "bad magic", 0)) << all_problems(r);
  EXPECT_TRUE(read_all(r).empty());
}

TEST(Corner, MagicAndHeaderOnlyReadsTheHeaderAndReportsTruncation) {
  Bytes f = magic();
  append(f, header_record());
  const Reader r = Reader::from_bytes(f);
  EXPECT_EQ(r.library(), "hand-built");
  EXPECT_TRUE(has_problem(r, "truncated", f.size())) << all_problems(r);
  EXPECT_TRUE(read_all(r).empty());
  EXPECT_EQ(r.info().message_count, 0u);
}

TEST(Corner, UnknownRecordTypesAreSkippedInsideAndOutsideChunks) {
  Bytes f = magic();
  append(f, header_record());
  append(f, record(static_cast<Opcode>(0x42), text("a future record type")));
  append(f, schema_record(1, "ascento::msg::Imu"));
  append(f, channel_record(0, 1, "imu"));
  append(f, record(static_cast<Opcode>(0x90), text("private")));
  Bytes inner = message_record(0, 0, 10, text("first"));
  append(inner, record(static_cast<Opcode>(0x77), text("unknown inside a chunk")));
  append(inner, message_record(0, 1, 20, text("second")));
  append(f, chunk_record(inner, "", 10, 20));
  append(f, message_record(0, 2, 30, text("third, outside chunks")));
  finish(f);
  const Reader r = Reader::from_bytes(f);
  EXPECT_TRUE(r.problems().empty()) << all_problems(r);
  EXPECT_EQ(r.unknown_records_skipped(), 3u);
  const auto got = read_all(r);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].data, text("first"));
  EXPECT_EQ(got[1].data, text("second"));
  EXPECT_EQ(got[2].data, text("third, outside chunks"));
  EXPECT_EQ(got[2].topic, "imu");
}

TEST(Corner, UncompressedZstdAndLz4ChunksInOneFile) {
  Bytes f = magic();
  append(f, header_record());
  append(f, schema_record(1, "s"));
  append(f, channel_record(3, 1, "a"));
  // The second chunk also defines a channel inside itself, as other writers do.
  Bytes c1 = message_record(3, 0, 100, test::payload(3, 0));
  Bytes c2 = channel_record(4, 1, "b");
  append(c2, message_record(4, 0, 50, test::payload(4, 0)));
  append(c2, message_record(3, 1, 200, test::payload(3, 1)));
  Bytes c3 = message_record(3, 2, 150, test::payload(3, 2));
  append(f, chunk_record(c1, "", 100, 100));
  append(f, chunk_record(c2, "zstd", 50, 200));
  append(f, chunk_record(c3, "lz4", 150, 150));
  finish(f);
  const Reader r = Reader::from_bytes(f);
  EXPECT_TRUE(r.problems().empty()) << all_problems(r);
  const auto got = read_all(r, ReadOrder::kLogTime);
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].log, 50u);
  EXPECT_EQ(got[0].topic, "b");
  EXPECT_EQ(got[1].log, 100u);
  EXPECT_EQ(got[2].log, 150u);
  EXPECT_EQ(got[2].data, test::payload(3, 2));
  EXPECT_EQ(got[3].log, 200u);
  EXPECT_EQ(got[3].data, test::payload(3, 1));
  const Info info = r.info();
  EXPECT_EQ(info.chunks_by_compression.at(""), 1u);
  EXPECT_EQ(info.chunks_by_compression.at("zstd"), 1u);
  EXPECT_EQ(info.chunks_by_compression.at("lz4"), 1u);
}

TEST(Corner, BadChunkCrcIsNamedAndOtherChunksStillRead) {
  Bytes f = magic();
  append(f, header_record());
  append(f, channel_record(0, 0, "t"));
  append(f, chunk_record(message_record(0, 0, 1, text("good 1")), "", 1, 1));
  const std::uint64_t bad_at = f.size();
  append(f, chunk_record(message_record(0, 1, 2, text("bad")), "", 2, 2, 0xDEADBEEF));
  append(f, chunk_record(message_record(0, 2, 3, text("good 2")), "zstd", 3, 3));
  finish(f);
  const Reader r = Reader::from_bytes(f);
  EXPECT_TRUE(has_problem(r, "chunk CRC mismatch (stored 0xdeadbeef", bad_at)) << all_problems(r);
  const auto got = read_all(r);
  ASSERT_EQ(got.size(), 2u);
  EXPECT_EQ(got[0].data, text("good 1"));
  EXPECT_EQ(got[1].data, text("good 2"));
}

TEST(Corner, UnsupportedCompressionIsNamed) {
  Bytes f = magic();
  append(f, header_record());
  append(f, channel_record(0, 0, "t"));
  const std::uint64_t at = f.size();
  append(f, chunk_record(message_record(0, 0, 1, text("?")), "brotli", 1, 1));
  append(f, chunk_record(message_record(0, 1, 2, text("ok")), "lz4", 2, 2));
  finish(f);
  const Reader r = Reader::from_bytes(f);
  EXPECT_TRUE(has_problem(r, "unsupported chunk compression 'brotli'", at)) << all_problems(r);
  ASSERT_EQ(read_all(r).size(), 1u);
}

// A chunk declaring a huge uncompressed size must be refused from its frame header, quickly and
// without allocating it.
Bytes bomb_chunk(std::string_view compression, std::uint64_t declared) {
  const Bytes records = message_record(0, 0, 1, text("payload"));
  const Bytes packed = compress(parse_compression(compression), records);
  Bytes c;
  ByteWriter w(c);
  w.u64(1);
  w.u64(1);
  w.u64(declared);
  w.u32(0);
  w.str(compression);
  w.u64(packed.size());
  w.bytes(packed);
  return record(Opcode::kChunk, c);
}

TEST(Corner, HugeDeclaredUncompressedSizeIsRefused) {
  for (const std::string_view comp : {"zstd", "lz4"}) {
    for (const std::uint64_t declared : {std::uint64_t{1} << 40, std::uint64_t{1} << 29}) {
      Bytes f = magic();
      append(f, header_record());
      append(f, channel_record(0, 0, "t"));
      const std::uint64_t at = f.size();
      append(f, bomb_chunk(comp, declared));
      append(f, chunk_record(message_record(0, 1, 2, text("after")), std::string(comp), 2, 2));
      finish(f);
      const Reader r = Reader::from_bytes(f);
      EXPECT_TRUE(has_problem(r, "uncompressed_size", at)) << comp << "\n" << all_problems(r);
      const auto got = read_all(r);
      ASSERT_EQ(got.size(), 1u) << comp;
      EXPECT_EQ(got[0].data, text("after"));
    }
  }
}

TEST(Corner, MessageOnUndefinedChannelIsReportedAndSkipped) {
  Bytes f = magic();
  append(f, header_record());
  append(f, channel_record(0, 0, "t"));
  Bytes inner = message_record(0, 0, 1, text("a"));
  append(inner, message_record(9, 0, 2, text("orphan")));
  append(f, chunk_record(inner, "", 1, 2));
  finish(f);
  const Reader r = Reader::from_bytes(f);
  EXPECT_EQ(read_all(r).size(), 1u);
  EXPECT_TRUE(has_problem(r, "channel id 9")) << all_problems(r);
}

// The Writer's own files, damaged after the fact.
Bytes written_file(Compression c, std::uint64_t chunk_size, int n) {
  TempDir dir;
  const auto path = dir.path() / "w.mcap";
  {
    WriterOptions o;
    o.compression = c;
    o.chunk_size_bytes = chunk_size;
    Writer w(path, o);
    const auto s = w.add_schema("ascento::msg::Imu", "omgidl", "module m { };");
    const auto a = w.add_channel(s, "imu", "cdr");
    const auto b = w.add_channel(s, "imu2", "cdr");
    for (int i = 0; i < n; ++i) {
      const auto ch = i % 3 == 2 ? b : a;
      w.write(ch, 1000 + i, 0, payload(ch, i));
    }
  }
  return read_file(path);
}

class Truncation : public ::testing::TestWithParam<Compression> {};

// Cut at every byte: no crash, exactly the messages of the chunks complete before the cut, in
// order, and a problem naming the truncation.
TEST_P(Truncation, EveryCompleteChunkBeforeTheCutIsRead) {
  const Bytes full = written_file(GetParam(), 120, 16);
  const auto recs = walk_records(full);
  std::vector<std::uint64_t> chunk_ends;
  for (const auto& r : recs) {
    if (r.opcode == 0x06) chunk_ends.push_back(r.end);
  }
  ASSERT_GE(chunk_ends.size(), 4u);
  // Messages per chunk, from the intact file read linearly (checked against the total).
  const Reader whole = Reader::from_bytes(full, {false});
  ASSERT_TRUE(whole.problems().empty()) << all_problems(whole);
  const auto all = read_all(whole);
  ASSERT_EQ(all.size(), 16u);
  std::vector<std::size_t> before_end;  // messages in chunks ending at or before chunk_ends[k]
  {
    ReadFilter f;
    f.order = ReadOrder::kFile;
    auto it = whole.messages(f);
    std::map<std::uint64_t, std::size_t> per_chunk;
    while (const MessageView* v = it.next()) ++per_chunk[v->chunk_offset];
    std::size_t sum = 0;
    for (const auto& [off, n] : per_chunk) before_end.push_back(sum += n);
    ASSERT_EQ(before_end.size(), chunk_ends.size());
  }
  for (std::size_t cut = 0; cut < full.size(); ++cut) {
    const Bytes part(full.begin(), full.begin() + static_cast<std::ptrdiff_t>(cut));
    const Reader r = Reader::from_bytes(part);
    std::size_t expect = 0;
    for (std::size_t k = 0; k < chunk_ends.size(); ++k) {
      if (chunk_ends[k] <= cut) expect = before_end[k];
    }
    const auto got = read_all(r);
    ASSERT_EQ(got.size(), expect) << "cut at " << cut << "\n" << all_problems(r);
    for (std::size_t i = 0; i < got.size(); ++i) {
      ASSERT_EQ(got[i].data, all[i].data) << "cut at " << cut << ", message " << i;
    }
    ASSERT_FALSE(r.problems().empty()) << "cut at " << cut << " went unnoticed";
    ASSERT_FALSE(r.summary_used()) << "cut at " << cut;
    ASSERT_EQ(r.info().message_count, expect) << "cut at " << cut;
  }
}

INSTANTIATE_TEST_SUITE_P(Compressions, Truncation,
                         ::testing::Values(Compression::kNone, Compression::kZstd,
                                           Compression::kLz4),
                         [](const auto& p) {
                           return std::string(
                               p.param == Compression::kNone ? "none" : compression_name(p.param));
                         });

TEST(Damage, FlippedPayloadByteFailsTheChunkCrcThroughTheSummary) {
  Bytes f = written_file(Compression::kNone, 200, 20);
  const auto recs = walk_records(f);
  std::vector<TopRecord> chunks;
  for (const auto& r : recs) {
    if (r.opcode == 0x06) chunks.push_back(r);
  }
  ASSERT_GE(chunks.size(), 3u);
  const TopRecord victim = chunks[1];
  f[victim.end - 3] ^= std::byte{0x5A};  // inside the last message's payload
  std::size_t in_victim = 0;
  {
    // Count the victim's messages with the intact file.
    const Reader intact = Reader::from_bytes(written_file(Compression::kNone, 200, 20));
    auto it = intact.messages(file_order());
    while (const MessageView* v = it.next()) in_victim += v->chunk_offset == victim.offset;
  }
  ASSERT_GT(in_victim, 0u);

  const Reader r = Reader::from_bytes(f);
  EXPECT_TRUE(r.summary_used());
  EXPECT_EQ(read_all(r).size(), 20u - in_victim);
  EXPECT_TRUE(has_problem(r, "chunk CRC mismatch", victim.offset)) << all_problems(r);

  const Reader lin = Reader::from_bytes(f, {false});
  EXPECT_EQ(read_all(lin).size(), 20u - in_victim);
  EXPECT_TRUE(has_problem(lin, "chunk CRC mismatch", victim.offset)) << all_problems(lin);
  EXPECT_TRUE(has_problem(lin, "data section CRC mismatch")) << all_problems(lin);
}

TEST(Damage, CorruptCompressedChunkIsNamed) {
  for (const Compression c : {Compression::kZstd, Compression::kLz4}) {
    Bytes f = written_file(c, 300, 20);
    const auto recs = walk_records(f);
    const auto chunk =
        std::find_if(recs.begin(), recs.end(), [](auto& r) { return r.opcode == 6; });
    ASSERT_NE(chunk, recs.end());
    for (std::uint64_t i = chunk->end - 12; i < chunk->end - 4; ++i) f[i] ^= std::byte{0xFF};
    const Reader r = Reader::from_bytes(f);
    const auto got = read_all(r);  // through the summary, chunks are checked as they are read
    EXPECT_FALSE(r.problems().empty());
    EXPECT_LT(got.size(), 20u) << compression_name(c);
    EXPECT_GT(got.size(), 0u) << compression_name(c);
    bool named = false;
    for (const auto& p : r.problems()) {
      named |= p.offset == chunk->offset && (p.what.find("decompress") != std::string::npos ||
                                             p.what.find("CRC") != std::string::npos);
    }
    EXPECT_TRUE(named) << compression_name(c) << ": " << all_problems(r);
  }
}

TEST(Damage, BadSummaryCrcFallsBackToTheLinearScan) {
  Bytes f = written_file(Compression::kZstd, 300, 30);
  const auto recs = walk_records(f);
  const auto stats =
      std::find_if(recs.begin(), recs.end(), [](auto& r) { return r.opcode == 0x0B; });
  ASSERT_NE(stats, recs.end());
  f[stats->offset + 9] ^= std::byte{1};  // message_count
  const Reader r = Reader::from_bytes(f);
  EXPECT_FALSE(r.summary_used());
  EXPECT_TRUE(has_problem(r, "summary CRC mismatch")) << all_problems(r);
  EXPECT_EQ(read_all(r).size(), 30u);
  EXPECT_EQ(r.info().message_count, 30u);
}

TEST(Damage, OversizedRecordLengthStopsTheScanAfterWhatCameBefore) {
  Bytes f = written_file(Compression::kLz4, 200, 20);
  const auto recs = walk_records(f);
  std::vector<TopRecord> chunks;
  for (const auto& r : recs) {
    if (r.opcode == 0x06) chunks.push_back(r);
  }
  ASSERT_GE(chunks.size(), 3u);
  // Make the third chunk's length absurd, and drop the summary so the scan must walk.
  std::vector<std::byte> len;
  ByteWriter(len).u64(std::uint64_t{1} << 60);
  std::copy(len.begin(), len.end(), f.begin() + static_cast<std::ptrdiff_t>(chunks[2].offset + 1));
  f.resize(f.size() - 8);
  const Reader r = Reader::from_bytes(f);
  EXPECT_TRUE(has_problem(r, "truncated Chunk record", chunks[2].offset)) << all_problems(r);
  const Reader intact = Reader::from_bytes(written_file(Compression::kLz4, 200, 20));
  std::size_t expect = 0;
  auto it = intact.messages(file_order());
  while (const MessageView* v = it.next()) expect += v->chunk_offset < chunks[2].offset;
  EXPECT_EQ(read_all(r).size(), expect);
  EXPECT_GT(expect, 0u);
}

TEST(Reader, MissingFileThrowsNamingThePath) {
  try {
    Reader::open("/nonexistent/dir/x.mcap");
    FAIL() << "no exception";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/dir/x.mcap"), std::string::npos);
  }
}

}  // namespace
}  // namespace ascento::mcap::test

namespace ascento::mcap::test {
namespace {

// Flip each byte of a small file in turn: no crash, nothing read that was not written, and the
// linear scan (which checks every CRC the format has) notices every single flip.
TEST(Damage, EverySingleByteFlipIsHarmlessAndTheLinearScanNoticesIt) {
  for (const Compression c : {Compression::kNone, Compression::kZstd}) {
    SCOPED_TRACE(compression_name(c));
    const Bytes full = written_file(c, 150, 12);
    const auto originals = read_all(Reader::from_bytes(full));
    ASSERT_EQ(originals.size(), 12u);
    // Payloads, times and sequence numbers are covered by chunk CRCs on every path. Topic names
    // come from Channel records, which only the summary CRC (summary path) or the data section
    // CRC (linear path, reported as a problem) protect.
    auto known = [&](const Got& g, bool check_topic) {
      return std::any_of(originals.begin(), originals.end(), [&](const Got& o) {
        return (!check_topic || o.topic == g.topic) && o.seq == g.seq && o.log == g.log &&
               o.data == g.data;
      });
    };
    const auto recs = walk_records(full);
    auto where = [&](std::size_t at) {
      for (const auto& r : recs) {
        if (at >= r.offset && at < r.end) {
          return "record opcode " + std::to_string(r.opcode) + " at " + std::to_string(r.offset) +
                 ", byte " + std::to_string(at - r.offset);
        }
      }
      return std::string("magic");
    };
    for (std::size_t at = 0; at < full.size(); ++at) {
      Bytes f = full;
      f[at] ^= std::byte{0x21};
      for (const bool use_summary : {true, false}) {
        const Reader r = Reader::from_bytes(f, {use_summary});
        const auto got = read_all(r, ReadOrder::kLogTime);
        ASSERT_LE(got.size(), originals.size()) << "flip at " << at;
        for (const auto& g : got) {
          ASSERT_TRUE(known(g, use_summary)) << "flip at " << at << " invented a message";
        }
        if (!use_summary) {
          ASSERT_FALSE(r.problems().empty())
              << "flip at " << at << " (" << where(at) << ") went unnoticed";
        }
      }
    }
  }
}

}  // namespace
}  // namespace ascento::mcap::test
