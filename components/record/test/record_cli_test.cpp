// The command-line tools: ascento-info on intact and damaged files, ascento-topic echo / pub /
// hz / list over DDS, ascento-record's options.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>
#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <thread>

#include "ascento/framework/context.hpp"
#include "ascento/mcap/reader.hpp"
#include "ascento/mcap/writer.hpp"
#include "ascento/msg/idl_util.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/record/raw_dds.hpp"
#include "ascento/testing/process.hpp"
#include "dds_test_util.hpp"

namespace ascento::record {
namespace {

using testing::ChildProcess;
namespace fdds = eprosima::fastdds::dds;

using test::spawn_dds;
using test::test_domain;

std::vector<std::byte> payload(const std::string& type, const std::string& yaml) {
  return cdr::encode(*TypeCatalog::embedded().at(type).type, YAML::Load(yaml));
}

class Cli : public ::testing::Test {
 protected:
  void SetUp() override { dir_ = testing::make_temp_dir("record_cli"); }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // imu_n Imu and se_n StateEstimate messages, 1 ms apart, in small chunks.
  std::string write_file(const std::string& name, int imu_n, int se_n, mcap::Compression c) {
    std::string path = dir_ + "/" + name;
    mcap::WriterOptions o;
    o.compression = c;
    o.chunk_size_bytes = 2000;
    mcap::Writer w(path, o);
    const auto imu_s =
        w.add_schema("ascento::msg::Imu", "omgidl", msg::flattened_idl("sensors.idl"));
    const auto se_s =
        w.add_schema("ascento::msg::StateEstimate", "omgidl", msg::flattened_idl("estimate.idl"));
    const auto imu = w.add_channel(imu_s, "rt/imu", "cdr");
    const auto se = w.add_channel(se_s, "rt/state_estimate", "cdr");
    for (int i = 0; i < std::max(imu_n, se_n); ++i) {
      const std::uint64_t t = 1'000'000'000ull + i * 1'000'000ull;
      const std::string h =
          "{header: {stamp_ns: " + std::to_string(t) + ", seq: " + std::to_string(i) + "}}";
      if (i < imu_n) w.write(imu, t, t, payload("ascento::msg::Imu", h));
      if (i < se_n) w.write(se, t, t, payload("ascento::msg::StateEstimate", h));
    }
    return path;
  }

  std::string dir_;
};

TEST_F(Cli, EverySubcommandAnswersSummaryAndHelp) {
  for (const std::string exe :
       {"ascento-record", "ascento-play", "ascento-topic", "ascento-info"}) {
    auto s = ChildProcess::spawn({testing::bin_path(exe), "--summary"});
    ASSERT_EQ(s.wait_for_exit(10), 0) << exe;
    const std::string out = s.stdout_text();
    EXPECT_FALSE(out.empty()) << exe;
    EXPECT_EQ(std::count(out.begin(), out.end(), '\n'), 1) << exe << ": " << out;
    auto h = ChildProcess::spawn({testing::bin_path(exe), "--help"});
    ASSERT_EQ(h.wait_for_exit(10), 0) << exe;
    EXPECT_NE(h.stdout_text().find("usage: ascento"), std::string::npos) << exe;
  }
  auto bad = spawn_dds({testing::bin_path("ascento-topic"), "frobnicate"});
  EXPECT_EQ(bad.wait_for_exit(10), 64);
  EXPECT_NE(bad.stderr_text().find("unknown command 'frobnicate'"), std::string::npos);
}

TEST_F(Cli, InfoPrintsTopicsCountsDurationCompression) {
  const std::string file = write_file("info.mcap", 30, 20, mcap::Compression::kZstd);
  auto p = ChildProcess::spawn({testing::bin_path("ascento-info"), file});
  ASSERT_EQ(p.wait_for_exit(10), 0) << p.stderr_text();
  const std::string out = p.stdout_text();
  EXPECT_NE(out.find("messages:  50\n"), std::string::npos) << out;
  EXPECT_NE(out.find("duration:  0.029 s"), std::string::npos) << out;
  EXPECT_NE(out.find("zstd"), std::string::npos) << out;
  EXPECT_TRUE(
      std::regex_search(out, std::regex(R"(rt/imu +30 msgs .*ascento::msg::Imu \[omgidl/cdr\])")))
      << out;
  EXPECT_TRUE(std::regex_search(
      out, std::regex(R"(rt/state_estimate +20 msgs .*ascento::msg::StateEstimate)")))
      << out;
}

TEST_F(Cli, InfoOnATruncatedFileNamesTheDamageAndCountsWhatPrecedesIt) {
  const std::string file = write_file("cut.mcap", 200, 0, mcap::Compression::kLz4);
  const auto size = std::filesystem::file_size(file);
  std::filesystem::resize_file(file, size * 6 / 10);
  // What the library reads before the cut (the complete chunks) is what info must count.
  const auto reader = mcap::Reader::open(file);
  std::uint64_t readable = 0;
  auto it = reader.messages();
  while (it.next()) ++readable;
  ASSERT_GT(readable, 0u);
  ASSERT_LT(readable, 200u);
  auto p = ChildProcess::spawn({testing::bin_path("ascento-info"), file});
  EXPECT_EQ(p.wait_for_exit(10), 1);
  EXPECT_NE(p.stdout_text().find("messages:  " + std::to_string(readable) + "\n"),
            std::string::npos)
      << p.stdout_text();
  const std::string err = p.stderr_text();
  EXPECT_NE(err.find(file + ": damaged"), std::string::npos) << err;
  EXPECT_NE(err.find("truncated"), std::string::npos) << err;

  // Not MCAP at all.
  const std::string junk = dir_ + "/junk.mcap";
  { std::ofstream(junk) << "this is not a recording"; }
  auto j = ChildProcess::spawn({testing::bin_path("ascento-info"), junk});
  EXPECT_EQ(j.wait_for_exit(10), 1);
  EXPECT_NE(j.stderr_text().find(junk), std::string::npos) << j.stderr_text();
  auto missing = ChildProcess::spawn({testing::bin_path("ascento-info"), dir_ + "/absent.mcap"});
  EXPECT_EQ(missing.wait_for_exit(10), 1);
  EXPECT_NE(missing.stderr_text().find("absent.mcap"), std::string::npos) << missing.stderr_text();
}

TEST_F(Cli, TopicPubAndEchoRoundTrip) {
  auto echo = spawn_dds(
      {testing::bin_path("ascento-topic"), "echo", "imu", "--count", "3", "--timeout", "30"});
  auto pub =
      spawn_dds({testing::bin_path("ascento-topic"), "pub", "imu",
                 "{temperature_c: 42.5, angular_velocity_rad_s: [1, -2.25, 3e-9], status: 4}",
                 "--rate", "20", "--count", "400"});
  ASSERT_EQ(echo.wait_for_exit(40), 0) << echo.stderr_text();
  pub.send_signal(SIGINT);
  EXPECT_EQ(pub.wait_for_exit(10), 0) << pub.stderr_text();
  const auto docs = YAML::LoadAll(echo.stdout_text());
  ASSERT_EQ(docs.size(), 3u) << echo.stdout_text();
  long last_seq = -1;
  for (const auto& d : docs) {
    EXPECT_EQ(d["temperature_c"].as<double>(), 42.5);
    EXPECT_EQ(d["angular_velocity_rad_s"][1].as<double>(), -2.25);
    EXPECT_EQ(d["angular_velocity_rad_s"][2].as<double>(), 3e-9);
    EXPECT_EQ(d["status"].as<int>(), 4);
    EXPECT_EQ(d["sample_counter"].as<int>(), 0);
    EXPECT_GT(d["header"]["stamp_ns"].as<long long>(), 0);
    EXPECT_GT(d["header"]["seq"].as<long>(), last_seq);
    last_seq = d["header"]["seq"].as<long>();
  }
  auto bad = spawn_dds({testing::bin_path("ascento-topic"), "pub", "imu", "{status: 70000}"});
  EXPECT_EQ(bad.wait_for_exit(10), 1);
  EXPECT_NE(bad.stderr_text().find("status"), std::string::npos) << bad.stderr_text();
}

TEST_F(Cli, TopicHzAndList) {
  auto pub = spawn_dds({testing::bin_path("ascento-topic"), "pub", "wheel_state", "{}", "--rate",
                        "50", "--count", "0", "--wait-readers", "0"});
  auto hz = spawn_dds({testing::bin_path("ascento-topic"), "hz", "wheel_state", "--count", "60",
                       "--timeout", "30"});
  ASSERT_EQ(hz.wait_for_exit(40), 0) << hz.stderr_text();
  std::smatch m;
  const std::string out = hz.stdout_text();
  // The reception rate depends on the machine's load; the stamps are the publisher's schedule
  // (stamp + i / rate), so their rate is exact.
  ASSERT_TRUE(std::regex_search(
      out, m,
      std::regex(R"(final average rate: ([0-9.]+) Hz .* window: 60  stamp rate: ([0-9.]+) Hz)")))
      << out;
  EXPECT_GT(std::stod(m[1]), 0.0) << out;
  EXPECT_EQ(m[2], "50.000") << out;
  auto list = spawn_dds({testing::bin_path("ascento-topic"), "list", "--wait", "3"});
  ASSERT_EQ(list.wait_for_exit(20), 0) << list.stderr_text();
  const std::string l = list.stdout_text();
  ASSERT_TRUE(std::regex_search(
      l, m, std::regex(R"(\nwheel_state +ascento::msg::WheelState +1000 +control +(\d+) +(\d+))")))
      << l;
  EXPECT_EQ(m[1], "1") << l;
  EXPECT_TRUE(std::regex_search(l, std::regex(R"(\nimu +ascento::msg::Imu +1000 +control +0 +0)")))
      << l;
  pub.send_signal(SIGINT);
  EXPECT_EQ(pub.wait_for_exit(10), 0);
}

// `topic latency` prints the histograms a node's heartbeats carry: pong's loop callback on imu and
// the delivery of imu to it, counted since its activation.
TEST_F(Cli, TopicLatencyTablesEveryNodesHistograms) {
  auto pong = spawn_dds({testing::bin_path("ascento_pong")});
  auto pub = spawn_dds({testing::bin_path("ascento-topic"), "pub", "imu", "{}", "--rate", "200",
                        "--count", "0", "--wait-readers", "1", "--wait-timeout", "30"});
  std::string out;
  const std::regex row(R"(\npong +callback +imu +(\d+) +(\d+) +(\d+) +(\d+) +[0-9.]+\n)");
  const std::regex delivery(R"(\npong +delivery +imu +(\d+) )");
  std::smatch m;
  // Until pong has taken samples (discovery first); each call listens 1 s.
  for (int attempt = 0; attempt < 20; ++attempt) {
    auto lat = spawn_dds({testing::bin_path("ascento-topic"), "latency", "--wait", "1"});
    ASSERT_EQ(lat.wait_for_exit(20), 0) << lat.stderr_text();
    out = lat.stdout_text();
    if (std::regex_search(out, m, row) && std::stol(m[1]) > 0) break;
  }
  ASSERT_TRUE(std::regex_search(out, m, row)) << out;
  EXPECT_GT(std::stol(m[1]), 0) << out;
  EXPECT_LE(std::stol(m[2]), std::stol(m[3])) << out;  // p50 <= p99 <= p99.9
  EXPECT_LE(std::stol(m[3]), std::stol(m[4])) << out;
  EXPECT_TRUE(std::regex_search(out, m, delivery)) << out;
  EXPECT_NE(out.find("node "), std::string::npos) << out;
  pub.send_signal(SIGINT);
  EXPECT_EQ(pub.wait_for_exit(10), 0);
  pong.send_signal(SIGINT);
  EXPECT_EQ(pong.wait_for_exit(10), 0) << pong.stderr_text();
  auto none = spawn_dds({testing::bin_path("ascento-topic"), "latency", "--wait", "0.3"});
  EXPECT_EQ(none.wait_for_exit(20), 1);
  EXPECT_NE(none.stderr_text().find("no heartbeat"), std::string::npos) << none.stderr_text();
}

TEST_F(Cli, RecordCommandRecordsTheChosenTopics) {
  const std::string file = dir_ + "/cli.mcap";
  auto rec = spawn_dds({testing::bin_path("ascento-record"), "-o", file, "-t", "imu",
                        "--compression", "none", "--duration", "3"});
  ASSERT_TRUE(
      testing::wait_until([&] { return rec.stdout_text().find("ready") != std::string::npos; }, 20))
      << rec.stderr_text();
  auto pub_imu = spawn_dds(
      {testing::bin_path("ascento-topic"), "pub", "imu", "{}", "--rate", "100", "--count", "0"});
  auto pub_other = spawn_dds({testing::bin_path("ascento-topic"), "pub", "tof", "{}", "--rate",
                              "100", "--count", "0", "--wait-readers", "0"});
  ASSERT_EQ(rec.wait_for_exit(20), 0) << rec.stderr_text();
  pub_imu.send_signal(SIGINT);
  pub_other.send_signal(SIGINT);
  const auto reader = mcap::Reader::open(file);
  const auto info = reader.info();
  ASSERT_EQ(info.channels.size(), 1u);
  EXPECT_EQ(info.channels[0].channel.topic, "rt/imu");
  EXPECT_GT(info.channels[0].message_count, 50u);
  EXPECT_TRUE(info.chunks_by_compression.count(""));
  auto bad = spawn_dds({testing::bin_path("ascento-record"), "-o", file, "-t", "nothing*"});
  EXPECT_EQ(bad.wait_for_exit(20), 1);
  EXPECT_NE(bad.stderr_text().find("select no manifest topic"), std::string::npos)
      << bad.stderr_text();
  // No writer of the topics it must hear: never ready, exit 1 naming the topic.
  auto unheard = spawn_dds({testing::bin_path("ascento-record"), "-o", dir_ + "/unheard.mcap", "-t",
                            "imu,goal", "--ready-topics", "goal", "--ready-timeout", "1"});
  EXPECT_EQ(unheard.wait_for_exit(20), 1);
  EXPECT_EQ(unheard.stdout_text().find("ready"), std::string::npos) << unheard.stdout_text();
  EXPECT_NE(unheard.stderr_text().find("no writer of goal matched"), std::string::npos)
      << unheard.stderr_text();
  auto badc = spawn_dds({testing::bin_path("ascento-record"), "--compression", "gzip"});
  EXPECT_EQ(badc.wait_for_exit(20), 2);
  EXPECT_NE(badc.stderr_text().find("compression"), std::string::npos) << badc.stderr_text();
}

}  // namespace
}  // namespace ascento::record

namespace ascento::record {
namespace {

TEST_F(Cli, RecorderReportsSequenceGapsOfAWriter) {
  const std::string file = dir_ + "/gaps.mcap";
  auto rec = spawn_dds({testing::bin_path("ascento-record"), "-o", file, "-t", "jump_params"});
  ASSERT_TRUE(
      testing::wait_until([&] { return rec.stdout_text().find("ready") != std::string::npos; }, 20))
      << rec.stderr_text();
  // Two DDS writers of one participant with one header source_id (a second operator tool, or a
  // forged header): writer A's seq runs 5..9, then 20..24 (10..19 are missing); writer B's runs
  // 0..9 in between. Gaps are counted per DDS writer: 10, none from the interleaving.
  {
    fw::Context ctx(test::context_options("gap_writers"));
    const auto& info = ctx.manifest().at("jump_params");
    const auto& entry = TypeCatalog::embedded().at(info.type);
    auto* topic =
        ctx.topic(info.dds_name, fdds::TypeSupport(new RawType(info.dds_type, entry.max_payload)));
    auto* publisher = ctx.participant()->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    auto* a = publisher->create_datawriter_with_profile(topic, ctx.writer_profile(info.qos));
    auto* b = publisher->create_datawriter_with_profile(topic, ctx.writer_profile(info.qos));
    ASSERT_TRUE(a && b);
    ASSERT_TRUE(testing::wait_until(
        [&] {
          fdds::PublicationMatchedStatus sa, sb;
          a->get_publication_matched_status(sa);
          b->get_publication_matched_status(sb);
          return sa.current_count >= 1 && sb.current_count >= 1;
        },
        20));
    std::this_thread::sleep_for(std::chrono::milliseconds(300));  // the reader's side matches too
    auto sample = [](int seq, double height) {
      RawSample s;
      s.bytes = payload("ascento::msg::JumpParams",
                        "{header: {stamp_ns: 1, source_id: 77, seq: " + std::to_string(seq) +
                            "}, height_m: " + std::to_string(height) + "}");
      return s;
    };
    for (int i = 0; i < 10; ++i) {
      RawSample sa = sample(i < 5 ? 5 + i : 15 + i, 0.1), sb = sample(i, 0.2);
      ASSERT_TRUE(a->write(&sa));
      ASSERT_TRUE(b->write(&sb));
    }
    a->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
    b->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(5, 0));
    publisher->delete_datawriter(a);
    publisher->delete_datawriter(b);
    ctx.participant()->delete_publisher(publisher);
  }
  rec.send_signal(SIGINT);
  ASSERT_EQ(rec.wait_for_exit(20), 0) << rec.stderr_text();
  const std::string out = rec.stdout_text();
  // What the summary must say follows from what reached the file (a sample lost on the way
  // adds to the gaps, and is counted too).
  // Writer A's samples carry height 0.1, B's 0.2: the file says which writer wrote each.
  const auto reader = mcap::Reader::open(file);
  std::map<bool, std::vector<std::uint32_t>> seqs;
  std::size_t total = 0;
  auto it = reader.messages();
  while (const auto* m = it.next()) {
    const YAML::Node v =
        cdr::decode(*TypeCatalog::embedded().at("ascento::msg::JumpParams").type, m->data);
    seqs[v["height_m"].as<double>() < 0.15].push_back(cdr::read_header(m->data)->seq);
    ++total;
  }
  ASSERT_EQ(seqs[true].size() + seqs[false].size(), total);
  std::uint64_t gaps = 0;
  for (const auto& [is_a, s] : seqs) {
    ASSERT_GE(s.size(), 2u);
    for (std::size_t i = 1; i < s.size(); ++i) {
      ASSERT_GT(s[i], s[i - 1]);
      gaps += s[i] - s[i - 1] - 1;
    }
  }
  EXPECT_GE(gaps, 10u);
  const std::string n = std::to_string(total), g = std::to_string(gaps);
  EXPECT_NE(out.find("\"written\": " + n + ","), std::string::npos) << out;
  EXPECT_NE(out.find("\"seq_gaps\": " + g + ","), std::string::npos) << out;
  EXPECT_NE(out.find("\"lost_total\": " + g + "}"), std::string::npos) << out;
  bool found = false;
  for (const auto& md : reader.metadata()) {
    if (md.name != "ascento.recorder_summary") continue;
    found = true;
    EXPECT_EQ(md.metadata.at("seq_gaps"), g);
    EXPECT_EQ(md.metadata.at("topic.rt/jump_params"),
              "received=" + n + " written=" + n + " dds_lost=0 seq_gaps=" + g);
  }
  EXPECT_TRUE(found);
}

TEST_F(Cli, RecordSplitsByDurationIntoFilesThatEachRead) {
  const std::string file = dir_ + "/split.mcap";
  auto rec = spawn_dds({testing::bin_path("ascento-record"), "-o", file, "-t", "imu",
                        "--compression", "zstd", "--split-duration", "0.5"});
  ASSERT_TRUE(
      testing::wait_until([&] { return rec.stdout_text().find("ready") != std::string::npos; }, 20))
      << rec.stderr_text();
  auto pub = spawn_dds(
      {testing::bin_path("ascento-topic"), "pub", "imu", "{}", "--rate", "100", "--count", "200"});
  ASSERT_EQ(pub.wait_for_exit(30), 0) << pub.stderr_text();
  rec.send_signal(SIGINT);
  ASSERT_EQ(rec.wait_for_exit(20), 0) << rec.stderr_text();
  // 2 s of stamps in files of 0.5 s: at least 4 files, every one intact, all samples in them.
  std::uint64_t total = 0;
  std::size_t files = 0;
  for (int i = 0; std::filesystem::exists(dir_ + "/split_" + (i < 10 ? "00" : "0") +
                                          std::to_string(i) + ".mcap");
       ++i) {
    const auto r =
        mcap::Reader::open(dir_ + "/split_" + (i < 10 ? "00" : "0") + std::to_string(i) + ".mcap");
    const auto info = r.info();
    EXPECT_TRUE(info.problems.empty());
    EXPECT_TRUE(info.summary_used);
    EXPECT_LE(info.end_ns - info.start_ns, 500'000'000u);
    EXPECT_EQ(info.chunks_by_compression.count("zstd"), 1u);
    total += info.message_count;
    ++files;
  }
  EXPECT_GE(files, 4u);
  const std::string out = rec.stdout_text();
  EXPECT_NE(out.find("\"written\": " + std::to_string(total) + ","), std::string::npos) << out;
  EXPECT_GE(total, 190u) << out;
}

}  // namespace
}  // namespace ascento::record
