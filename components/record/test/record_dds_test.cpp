// The recorder against a publisher in another process, and the player into a subscriber, over
// real DDS (the test's own domain).
#include <gtest/gtest.h>

#include <algorithm>

#include <time.h>

#include <csignal>
#include <filesystem>
#include <map>
#include <mutex>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/mcap/writer.hpp"
#include "ascento/msg/idl_util.hpp"
#include "ascento/msg/sensors.h"
#include "ascento/msg/system.h"
#include "ascento/record/cdr.hpp"
#include "ascento/record/replay.hpp"
#include "ascento/testing/process.hpp"
#include "dds_test_util.hpp"

namespace ascento::record {
namespace {

using testing::ChildProcess;

using test::spawn_dds;
using test::test_domain;

std::int64_t realtime_ns() {
  timespec ts{};
  clock_gettime(CLOCK_REALTIME, &ts);
  return ts.tv_sec * 1'000'000'000LL + ts.tv_nsec;
}

std::string json_field(const std::string& text, const std::string& key) {
  const auto p = text.find("\"" + key + "\": ");
  if (p == std::string::npos) return "";
  const auto b = p + key.size() + 4;
  return text.substr(b, text.find_first_of(",}", b) - b);
}

TEST(Recorder, RecordsEverySampleOnceWithStampAndSourceTime) {
  const std::string dir = testing::make_temp_dir("recorder");
  const std::string file = dir + "/rec.mcap";
  const std::string topics = "imu,wheel_state,hip_state,state_estimate,actuator_command";
  constexpr int kCount = 1000;
  auto recorder = spawn_dds({testing::bin_path("ascento_recorder"), "-p", "recorder.output=" + file,
                             "-p", "recorder.include=" + topics, "-p", "recorder.compression=lz4"});
  ASSERT_TRUE(testing::wait_until(
      [&] { return recorder.stdout_text().find("ready") != std::string::npos; }, 20))
      << recorder.stderr_text();
  const std::int64_t before = realtime_ns();
  auto pub = spawn_dds({testing::bin_path("ascento_record_test_publisher"), "-p",
                        "record_test_publisher.topics=" + topics, "-p",
                        "record_test_publisher.count=" + std::to_string(kCount), "-p",
                        "record_test_publisher.rate_hz=1000"});
  ASSERT_EQ(pub.wait_for_exit(60), 0) << pub.stdout_text() << pub.stderr_text();
  const std::int64_t after = realtime_ns();
  std::cout << pub.stdout_text();
  recorder.send_signal(SIGINT);
  ASSERT_EQ(recorder.wait_for_exit(20), 0) << recorder.stderr_text();
  const std::string summary = recorder.stdout_text();
  std::cout << summary;
  EXPECT_EQ(json_field(summary, "lost_total"), "0") << summary;
  EXPECT_EQ(json_field(summary, "queue_drops"), "0");
  EXPECT_EQ(json_field(summary, "written"), std::to_string(5 * kCount));

  const auto reader = mcap::Reader::open(file);
  EXPECT_TRUE(reader.problems().empty());
  const std::uint32_t source = fw::source_id_of("record_test_publisher");
  std::map<std::string, int> counts;
  std::map<std::string, std::uint64_t> last_publish;
  auto it = reader.messages();
  while (const auto* m = it.next()) {
    ASSERT_NE(m->schema, nullptr);
    EXPECT_EQ(m->schema->encoding, "omgidl");
    EXPECT_EQ(m->channel->message_encoding, "cdr");
    const std::string& topic = m->channel->topic;
    EXPECT_EQ(m->schema->data.size(),
              msg::flattened_idl(*msg::idl_file_defining(m->schema->name)).size());
    const auto h = cdr::read_header(m->data);
    ASSERT_TRUE(h);
    const int i = counts[topic]++;
    // Exactly once and in order: the i-th message of a topic is the publisher's sample i.
    ASSERT_EQ(h->seq, static_cast<std::uint32_t>(i)) << topic;
    EXPECT_EQ(h->source_id, source);
    EXPECT_EQ(m->log_time_ns, 1'000'000'000ull + static_cast<std::uint64_t>(i) * 1'000'000ull)
        << topic;
    EXPECT_GE(static_cast<std::int64_t>(m->publish_time_ns), before) << topic;
    EXPECT_LE(static_cast<std::int64_t>(m->publish_time_ns), after) << topic;
    EXPECT_GE(m->publish_time_ns, last_publish[topic]) << topic;
    last_publish[topic] = m->publish_time_ns;
    if (topic == "rt/imu") {
      EXPECT_EQ(m->schema->name, "ascento::msg::Imu");
      msg::Imu imu;
      deserialize_payload(m->data, imu, topic);
      EXPECT_EQ(imu.sample_counter(), static_cast<std::uint32_t>(i));
      EXPECT_EQ(imu.angular_velocity_rad_s()[0], 0.001 * i);
      EXPECT_EQ(imu.angular_velocity_rad_s()[1], -0.002 * i);
      EXPECT_EQ(imu.temperature_c(), 20.0 + 1e-3 * i);
    }
  }
  EXPECT_EQ(counts.size(), 5u);
  for (const auto& [topic, n] : counts) EXPECT_EQ(n, kCount) << topic;
  bool found = false;
  for (const auto& md : reader.metadata()) {
    if (md.name != "ascento.recorder_summary") continue;
    found = true;
    EXPECT_EQ(md.metadata.at("lost_total"), "0");
    EXPECT_EQ(md.metadata.at("written"), std::to_string(5 * kCount));
  }
  EXPECT_TRUE(found);
  std::filesystem::remove_all(dir);
}

// A subscriber in the test process: imu samples and the player's clock, with reception times.
class Sink final : public fw::Node {
 public:
  explicit Sink(fw::Context& ctx) : Node(ctx, "play_sink") {
    subscribe(topics::kImu, [this](const data::Imu& m, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mutex);
      imu.push_back(m);
      imu_at.push_back(fw::monotonic_ns());
    });
    subscribe(topics::kClock, [this](const data::Clock& c, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mutex);
      clock.push_back(c);
    });
  }
  std::mutex mutex;
  std::vector<data::Imu> imu;
  std::vector<std::int64_t> imu_at;
  std::vector<data::Clock> clock;
};

std::vector<std::byte> imu_payload(const msg::Imu& m) {
  msg::ImuPubSubType ts;
  msg::Imu copy = m;
  eprosima::fastrtps::rtps::SerializedPayload_t pl(ts.m_typeSize);
  EXPECT_TRUE(ts.serialize(&copy, &pl));
  const auto* p = reinterpret_cast<const std::byte*>(pl.data);
  return {p, p + pl.length};
}

class Player : public ::testing::Test {
 protected:
  static constexpr int kCount = 100;
  static constexpr std::uint64_t kSpacingNs = 5'000'000;  // 0.5 s of recording

  void SetUp() override {
    dir_ = testing::make_temp_dir("player");
    file_ = dir_ + "/play.mcap";
    mcap::Writer w(file_);
    const auto schema =
        w.add_schema("ascento::msg::Imu", "omgidl", msg::flattened_idl("sensors.idl"));
    const auto ch = w.add_channel(schema, "rt/imu", "cdr");
    for (int i = 0; i < kCount; ++i) {
      msg::Imu m;
      m.header().stamp_ns(static_cast<std::int64_t>(7'000'000'000ull + i * kSpacingNs));
      m.header().seq(static_cast<std::uint32_t>(i));
      m.sample_counter(static_cast<std::uint32_t>(i));
      m.temperature_c(0.5 * i);
      w.write(ch, 7'000'000'000ull + i * kSpacingNs, 1, imu_payload(m));
    }
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Plays the file at `rate` into a Sink; returns the sink's reception span [s].
  double play(const std::string& rate) {
    fw::Context ctx(test::context_options("player_test"));
    Sink sink(ctx);
    sink.activate();
    auto player = spawn_dds(
        {testing::bin_path("ascento-play"), file_, "--rate", rate, "--wait-readers", "1"});
    EXPECT_EQ(player.wait_for_exit(30), 0) << player.stderr_text();
    testing::wait_until(
        [&] {
          std::lock_guard<std::mutex> l(sink.mutex);
          return sink.imu.size() >= static_cast<std::size_t>(kCount);
        },
        2);
    sink.shutdown();
    std::lock_guard<std::mutex> l(sink.mutex);
    EXPECT_EQ(sink.imu.size(), static_cast<std::size_t>(kCount)) << player.stdout_text();
    for (std::size_t i = 0; i < sink.imu.size(); ++i) {
      // Same payloads, in order (a lost sample shows as a jump here).
      EXPECT_EQ(sink.imu[i].sample_counter, i);
      EXPECT_EQ(sink.imu[i].temperature_c, 0.5 * static_cast<double>(i));
      EXPECT_EQ(sink.imu[i].header.stamp_ns,
                static_cast<std::int64_t>(7'000'000'000ull + i * kSpacingNs));
    }
    // The clock follows recorded time.
    EXPECT_GE(sink.clock.size(), 1u);
    for (const auto& c : sink.clock) {
      EXPECT_EQ(c.mode, data::ClockMode::kReplay);
      EXPECT_EQ((c.header.stamp_ns - 7'000'000'000LL) % static_cast<std::int64_t>(kSpacingNs), 0);
    }
    if (rate != "0") {
      // How closely the samples kept the recorded spacing on this machine: a figure, not a
      // criterion (it measures the machine's load as much as the player; the schedule itself is
      // checked exactly in idl_cdr_test, PlaybackSchedule).
      std::vector<std::int64_t> dev;
      for (std::size_t i = 0; i < sink.imu_at.size(); ++i) {
        const std::int64_t due = static_cast<std::int64_t>(i * kSpacingNs / std::stod(rate));
        dev.push_back(std::abs((sink.imu_at[i] - sink.imu_at[0]) - due));
      }
      std::sort(dev.begin(), dev.end());
      std::cout << "{\"rate\": " << rate
                << ", \"p90_timing_error_ms\": " << dev[dev.size() * 9 / 10] * 1e-6
                << ", \"worst_timing_error_ms\": " << dev.back() * 1e-6 << "}\n";
    }
    if (sink.imu_at.empty()) return 0;
    return (sink.imu_at.back() - sink.imu_at.front()) * 1e-9;
  }

  std::string dir_, file_;
};

// Every sample, in order, with the clock in replay mode; the spans are printed as figures.
TEST_F(Player, ReplaysAtTheRecordedRate) {
  std::cout << "{\"rate_1_span_s\": " << play("1") << "}\n";
}

TEST_F(Player, ReplaysAtARateFactor) { std::cout << "{\"rate_2_span_s\": " << play("2") << "}\n"; }

TEST_F(Player, ReplaysAsFastAsPossible) { std::cout << "{\"fast_span_s\": " << play("0") << "}\n"; }

TEST_F(Player, StartOffsetAndTopicFilter) {
  fw::Context ctx(test::context_options("player_test"));
  Sink sink(ctx);
  sink.activate();
  // 0.25 s into a recording of samples 5 ms apart: samples 50..99.
  auto player = spawn_dds({testing::bin_path("ascento-play"), file_, "--rate", "4",
                           "--start-offset", "0.25", "--wait-readers", "1"});
  EXPECT_EQ(player.wait_for_exit(30), 0) << player.stderr_text();
  testing::wait_until(
      [&] {
        std::lock_guard<std::mutex> l(sink.mutex);
        return sink.imu.size() >= 50;
      },
      2);
  {
    std::lock_guard<std::mutex> l(sink.mutex);
    ASSERT_EQ(sink.imu.size(), 50u);
    for (std::size_t i = 0; i < 50; ++i) EXPECT_EQ(sink.imu[i].sample_counter, 50 + i);
  }
  // A filter that leaves nothing to play is an error naming the file.
  auto none = spawn_dds({testing::bin_path("ascento-play"), file_, "-x", "imu"});
  EXPECT_NE(none.wait_for_exit(30), 0);
  EXPECT_NE(none.stderr_text().find("has no selected manifest topic"), std::string::npos)
      << none.stderr_text();
  sink.shutdown();
}

TEST_F(Player, LoopsUntilStopped) {
  fw::Context ctx(test::context_options("player_test"));
  Sink sink(ctx);
  sink.activate();
  auto player = spawn_dds(
      {testing::bin_path("ascento-play"), file_, "--rate", "10", "--loop", "--wait-readers", "1"});
  // Two and a half passes of 50 ms each.
  EXPECT_TRUE(testing::wait_until(
      [&] {
        std::lock_guard<std::mutex> l(sink.mutex);
        return sink.imu.size() >= 250;
      },
      20));
  player.send_signal(SIGINT);
  EXPECT_EQ(player.wait_for_exit(20), 0) << player.stderr_text();
  sink.shutdown();
  std::lock_guard<std::mutex> l(sink.mutex);
  for (std::size_t i = 0; i < 250; ++i) EXPECT_EQ(sink.imu[i].sample_counter, i % kCount) << i;
}

}  // namespace
}  // namespace ascento::record
