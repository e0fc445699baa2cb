// Files written by the Writer read back identically through both reading paths (summary and
// linear scan), with every compression, and the structure the specification asks for is there.
#include <algorithm>
#include <map>
#include <set>
#include <tuple>

#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include "ascento/mcap/reader.hpp"
#include "ascento/mcap/writer.hpp"
#include "mcap_test_util.hpp"

namespace ascento::mcap::test {
namespace {

struct Written {
  std::uint16_t channel;
  std::uint32_t sequence;
  std::uint64_t log, pub;
  std::vector<std::byte> data;
};

// Three channels at different rates; log times jitter so chunks are not in strict time order.
std::vector<Written> write_sample(Writer& w, int n) {
  const auto s1 = w.add_schema("ascento::msg::Imu", "omgidl", "module ascento { };");
  const auto s2 = w.add_schema("ascento::msg::Tof", "omgidl", "module other { };");
  const auto c0 = w.add_channel(s1, "imu", "cdr", {{"qos", "best_effort"}});
  const auto c1 = w.add_channel(s2, "tof", "cdr");
  const auto c2 = w.add_channel(0, "raw", "octets");
  std::vector<Written> out;
  std::map<std::uint16_t, std::uint32_t> seq;
  for (int i = 0; i < n; ++i) {
    const std::uint16_t ch = i % 5 == 0 ? c1 : (i % 7 == 0 ? c2 : c0);
    const std::uint64_t log = 1'000'000'000ull + i * 1'000'000ull - (i % 3) * 1'500'000ull;
    Written m{ch, seq[ch]++, log, log + 17, payload(ch, i)};
    w.write(m.channel, m.log, m.pub, m.data);
    out.push_back(std::move(m));
  }
  return out;
}

std::vector<Written> read_all(const Reader& r, ReadOrder order) {
  ReadFilter f;
  f.order = order;
  auto it = r.messages(f);
  std::vector<Written> out;
  while (const MessageView* v = it.next()) {
    out.push_back({v->channel->id, v->sequence, v->log_time_ns, v->publish_time_ns,
                   std::vector<std::byte>(v->data.begin(), v->data.end())});
  }
  return out;
}

void expect_same(const std::vector<Written>& a, const std::vector<Written>& b) {
  ASSERT_EQ(a.size(), b.size());
  for (std::size_t i = 0; i < a.size(); ++i) {
    EXPECT_EQ(a[i].channel, b[i].channel) << "message " << i;
    EXPECT_EQ(a[i].sequence, b[i].sequence) << "message " << i;
    EXPECT_EQ(a[i].log, b[i].log) << "message " << i;
    EXPECT_EQ(a[i].pub, b[i].pub) << "message " << i;
    EXPECT_EQ(a[i].data, b[i].data) << "message " << i;
  }
}

class RoundTrip : public ::testing::TestWithParam<Compression> {};

TEST_P(RoundTrip, EveryMessageBackInFileAndTimeOrderThroughBothPaths) {
  TempDir dir;
  const auto path = dir.path() / "rt.mcap";
  WriterOptions o;
  o.compression = GetParam();
  o.chunk_size_bytes = 700;  // many chunks
  std::vector<Written> written;
  {
    Writer w(path, o);
    written = write_sample(w, 400);
    w.close();
    EXPECT_EQ(w.messages_written(), 400u);
    std::uint64_t sum = 0;
    for (const auto& [id, c] : w.counters()) sum += c.messages;
    EXPECT_EQ(sum, 400u);
  }
  auto by_time = written;
  std::stable_sort(by_time.begin(), by_time.end(),
                   [](const Written& a, const Written& b) { return a.log < b.log; });
  ASSERT_FALSE(std::is_sorted(written.begin(), written.end(),
                              [](const Written& a, const Written& b) { return a.log < b.log; }))
      << "the sample must not be in log-time order already";

  for (const bool use_summary : {true, false}) {
    SCOPED_TRACE(use_summary ? "summary" : "linear");
    const Reader r = Reader::open(path, {use_summary});
    EXPECT_TRUE(r.problems().empty()) << to_string(r.problems().front());
    EXPECT_EQ(r.summary_used(), use_summary);
    EXPECT_EQ(r.profile(), "");
    EXPECT_EQ(r.library(), "ascento_mcap");
    ASSERT_EQ(r.schemas().size(), 2u);
    EXPECT_EQ(r.schemas().at(1).name, "ascento::msg::Imu");
    EXPECT_EQ(r.schemas().at(1).encoding, "omgidl");
    ASSERT_EQ(r.channels().size(), 3u);
    EXPECT_EQ(r.channels().at(0).topic, "imu");
    EXPECT_EQ(r.channels().at(0).message_encoding, "cdr");
    EXPECT_EQ(r.channels().at(0).metadata.at("qos"), "best_effort");
    EXPECT_EQ(r.channels().at(2).schema_id, 0);
    expect_same(read_all(r, ReadOrder::kFile), written);
    expect_same(read_all(r, ReadOrder::kLogTime), by_time);

    const Info info = r.info();
    EXPECT_EQ(info.summary_used, use_summary);
    EXPECT_EQ(info.message_count, 400u);
    EXPECT_EQ(info.start_ns, by_time.front().log);
    EXPECT_EQ(info.end_ns, by_time.back().log);
    EXPECT_GT(info.chunk_count, 10u);
    EXPECT_EQ(info.chunks_by_compression.size(), 1u);
    EXPECT_EQ(info.chunks_by_compression.begin()->first, compression_name(GetParam()));
    std::map<std::uint16_t, std::uint64_t> expect_counts;
    for (const auto& m : written) ++expect_counts[m.channel];
    ASSERT_EQ(info.channels.size(), 3u);
    for (const auto& ci : info.channels) {
      EXPECT_EQ(ci.message_count, expect_counts[ci.channel.id]) << ci.channel.topic;
    }
    EXPECT_EQ(info.channels[0].schema_name, "ascento::msg::Imu");
  }
}

TEST(Info, FormatNamesTopicsTypesCountsAndCompression) {
  TempDir dir;
  const auto path = dir.path() / "i.mcap";
  {
    WriterOptions o;
    o.compression = Compression::kLz4;
    o.chunk_size_bytes = 1000;
    Writer w(path, o);
    write_sample(w, 100);
  }
  const std::string text = format_info(Reader::open(path).info());
  EXPECT_NE(text.find("messages:  100\n"), std::string::npos) << text;
  EXPECT_NE(text.find("lz4: "), std::string::npos) << text;
  EXPECT_NE(text.find("(0) imu "), std::string::npos) << text;
  EXPECT_NE(text.find("ascento::msg::Imu [omgidl/cdr]"), std::string::npos) << text;
  EXPECT_NE(text.find("(1) tof "), std::string::npos) << text;
  EXPECT_NE(text.find("(no schema)"), std::string::npos) << text;
  EXPECT_EQ(text.find("problem:"), std::string::npos) << text;
}

INSTANTIATE_TEST_SUITE_P(Compressions, RoundTrip,
                         ::testing::Values(Compression::kNone, Compression::kZstd,
                                           Compression::kLz4),
                         [](const auto& p) {
                           return std::string(
                               p.param == Compression::kNone ? "none" : compression_name(p.param));
                         });

TEST(Structure, RecordsAppearInTheOrderTheSpecificationGives) {
  TempDir dir;
  const auto path = dir.path() / "s.mcap";
  WriterOptions o;
  o.compression = Compression::kNone;
  o.chunk_size_bytes = 300;
  {
    Writer w(path, o);
    write_sample(w, 30);
    w.add_metadata("recording", {{"idl_hash", "0123"}});
  }
  const auto f = read_file(path);
  ASSERT_TRUE(
      std::equal(kMagic.begin(), kMagic.end(), reinterpret_cast<const std::uint8_t*>(f.data())));
  ASSERT_TRUE(std::equal(kMagic.begin(), kMagic.end(),
                         reinterpret_cast<const std::uint8_t*>(f.data() + f.size() - 8)));
  const auto recs = walk_records(f);
  ASSERT_GT(recs.size(), 5u);
  EXPECT_EQ(recs.front().opcode, 0x01);
  EXPECT_EQ(recs.back().opcode, 0x02);
  EXPECT_EQ(recs.back().end, f.size() - 8);
  // Every chunk is followed by MessageIndex records; DataEnd comes once, before the summary.
  std::size_t data_end = 0;
  int chunks = 0;
  for (std::size_t i = 0; i < recs.size(); ++i) {
    if (recs[i].opcode == 0x06) {
      ++chunks;
      ASSERT_LT(i + 1, recs.size());
      EXPECT_EQ(recs[i + 1].opcode, 0x07) << "chunk at " << recs[i].offset;
    }
    if (recs[i].opcode == 0x0F) data_end = i;
  }
  EXPECT_GT(chunks, 3);
  ASSERT_GT(data_end, 0u);
  std::multiset<std::uint8_t> summary;
  for (std::size_t i = data_end + 1; i + 1 < recs.size(); ++i) summary.insert(recs[i].opcode);
  EXPECT_EQ(summary.count(0x03), 2u);                                // schemas
  EXPECT_EQ(summary.count(0x04), 3u);                                // channels
  EXPECT_EQ(summary.count(0x0B), 1u);                                // statistics
  EXPECT_EQ(summary.count(0x08), static_cast<std::size_t>(chunks));  // chunk indexes
  EXPECT_EQ(summary.count(0x0D), 1u);                                // metadata index
  EXPECT_EQ(summary.count(0x0E), 5u);                                // one summary offset per group
  // DataEnd carries the CRC-32 of everything before it.
  ByteReader de(std::span<const std::byte>(f).subspan(recs[data_end].offset + 9, 4), 0);
  EXPECT_EQ(de.u32("crc"), crc32(std::span(f).subspan(0, recs[data_end].offset)));

  const Reader r = Reader::open(path);
  ASSERT_EQ(r.metadata().size(), 1u);
  EXPECT_EQ(r.metadata()[0].name, "recording");
  EXPECT_EQ(r.metadata()[0].metadata.at("idl_hash"), "0123");
}

TEST(Filter, TopicsAndTimeRange) {
  TempDir dir;
  const auto path = dir.path() / "f.mcap";
  std::vector<Written> written;
  {
    WriterOptions o;
    o.chunk_size_bytes = 500;
    Writer w(path, o);
    written = write_sample(w, 200);
  }
  const Reader r = Reader::open(path);
  ReadFilter f;
  f.topics = {"tof"};
  f.start_ns = 1'050'000'000ull;
  f.end_ns = 1'120'000'000ull;
  f.order = ReadOrder::kFile;
  std::vector<Written> expect;
  for (const auto& m : written) {
    if (m.channel == 1 && m.log >= f.start_ns && m.log <= f.end_ns) expect.push_back(m);
  }
  ASSERT_GT(expect.size(), 5u);
  auto it = r.messages(f);
  std::vector<Written> got;
  while (const MessageView* v = it.next()) {
    got.push_back({v->channel->id, v->sequence, v->log_time_ns, v->publish_time_ns,
                   std::vector<std::byte>(v->data.begin(), v->data.end())});
  }
  expect_same(got, expect);
}

TEST(Split, BySizeGivesNumberedFilesEachReadableAlone) {
  TempDir dir;
  WriterOptions o;
  o.chunk_size_bytes = 400;
  o.split_size_bytes = 3000;
  std::vector<Written> written;
  std::vector<std::filesystem::path> files;
  {
    Writer w(dir.path() / "run.mcap", o);
    written = write_sample(w, 300);
    w.close();
    files = w.files();
  }
  ASSERT_GE(files.size(), 3u);
  EXPECT_EQ(files[0].filename(), "run_000.mcap");
  EXPECT_EQ(files[1].filename(), "run_001.mcap");
  std::vector<Written> all;
  for (const auto& p : files) {
    const Reader r = Reader::open(p);
    EXPECT_TRUE(r.problems().empty()) << p;
    EXPECT_TRUE(r.summary_used());
    EXPECT_EQ(r.channels().size(), 3u) << p;
    EXPECT_EQ(r.schemas().size(), 2u) << p;
    const auto part = read_all(r, ReadOrder::kFile);
    EXPECT_FALSE(part.empty()) << p;
    EXPECT_EQ(r.info().message_count, part.size());
    all.insert(all.end(), part.begin(), part.end());
  }
  expect_same(all, written);
}

TEST(Split, ByDurationStartsAFileWhenTheSpanIsReached) {
  TempDir dir;
  WriterOptions o;
  o.split_duration_ns = 50'000'000;  // 50 ms; the sample runs 1 message per ms
  Writer w(dir.path() / "d.mcap", o);
  const auto s = w.add_schema("x", "omgidl", "module x { };");
  const auto c = w.add_channel(s, "t", "cdr");
  for (std::uint32_t i = 0; i < 120; ++i) w.write(c, i * 1'000'000ull, 0, payload(c, i));
  w.close();
  ASSERT_EQ(w.files().size(), 3u);
  const std::uint64_t expect[] = {50, 50, 20};
  for (std::size_t k = 0; k < 3; ++k) {
    const Reader r = Reader::open(w.files()[k]);
    const Info info = r.info();
    EXPECT_EQ(info.message_count, expect[k]) << k;
    EXPECT_EQ(info.start_ns, k * 50'000'000ull) << k;
  }
}

TEST(Writer, RejectsUnknownChannelAndSchema) {
  TempDir dir;
  Writer w(dir.path() / "e.mcap");
  EXPECT_THROW(w.add_channel(3, "t", "cdr"), std::invalid_argument);
  const std::byte b[1] = {};
  EXPECT_THROW(w.write(0, 0, 0, b), std::invalid_argument);
  EXPECT_THROW(Writer(dir.path() / "no_such_dir" / "x.mcap"), std::runtime_error);
}

// A real crash: a child process writes and is killed (no destructor, no close). Every chunk it
// finished is in the file; only the open chunk is lost.
TEST(Writer, ProcessKilledMidRecordingLeavesEveryFinishedChunkReadable) {
  TempDir dir;
  const auto path = dir.path() / "killed.mcap";
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    WriterOptions o;
    o.compression = Compression::kZstd;
    o.chunk_size_bytes = 1u << 30;
    o.chunk_max_duration_ns = 10'000'000;  // chunks of exactly 10 messages (1 per ms)
    Writer w(path, o);
    const auto s = w.add_schema("ascento::msg::Imu", "omgidl", "module m { };");
    const auto c = w.add_channel(s, "imu", "cdr");
    for (std::uint32_t i = 0; i < 95; ++i) w.write(c, i * 1'000'000ull, 0, payload(c, i));
    ::raise(SIGKILL);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << "child did not die as planned";
  const Reader r = Reader::open(path);
  EXPECT_FALSE(r.summary_used());
  EXPECT_FALSE(r.problems().empty());
  const auto got = read_all(r, ReadOrder::kFile);
  ASSERT_EQ(got.size(), 90u) << to_string(r.problems().front());
  for (std::uint32_t i = 0; i < 90; ++i) {
    EXPECT_EQ(got[i].sequence, i);
    EXPECT_EQ(got[i].data, payload(0, i));
  }
  EXPECT_EQ(r.channels().at(0).topic, "imu");
  EXPECT_EQ(r.schemas().at(1).name, "ascento::msg::Imu");
}

TEST(Writer, DiskFullIsAnErrorNamingTheFile) {
  if (!std::filesystem::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  WriterOptions o;
  o.chunk_size_bytes = 64;
  try {
    Writer w("/dev/full", o);
    const auto c = w.add_channel(0, "t", "cdr");
    for (std::uint32_t i = 0; i < 1000; ++i) w.write(c, i, 0, payload(c, i));
    w.close();
    FAIL() << "writing to /dev/full did not fail";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full"), std::string::npos) << e.what();
  }
}

TEST(Writer, ChunkMaxDurationBoundsWhatACrashLoses) {
  TempDir dir;
  WriterOptions o;
  o.chunk_max_duration_ns = 10'000'000;
  o.chunk_size_bytes = 1u << 30;
  o.sync_each_chunk = true;
  Writer w(dir.path() / "c.mcap", o);
  const auto c = w.add_channel(0, "t", "cdr");
  for (std::uint32_t i = 0; i < 100; ++i) w.write(c, i * 1'000'000ull, 0, payload(c, i));
  // Without closing: what is on disk already is what a crash would leave.
  const Reader r = Reader::from_bytes(read_file(w.files()[0]));
  EXPECT_EQ(r.info().message_count, 90u);
  w.close();
}

}  // namespace
}  // namespace ascento::mcap::test
