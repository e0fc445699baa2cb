// Functional tests of the framework over real Fast DDS between real processes.
#include <gtest/gtest.h>
#include <signal.h>

#include <algorithm>
#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <memory>
#include <regex>
#include <thread>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/framework/shm_cleanup.hpp"
#include "ascento/msg/idl_info.hpp"
#include "ascento/msg/sensors.h"
#include "ascento/testing/process.hpp"

namespace fw = ascento::fw;
namespace msg = ascento::msg;
using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::wait_until;

namespace data = ascento::data;
namespace topics = ascento::topics;

namespace {

bool shared_shm() { return std::getenv("ASCENTO_SHARED_SHM") != nullptr; }

// Fast DDS files in /dev/shm (all of them: the test runs with a private /dev/shm).
std::vector<std::string> fastdds_shm_files() {
  std::vector<std::string> out;
  for (const auto& e : std::filesystem::directory_iterator("/dev/shm")) {
    const auto n = e.path().filename().string();
    if (n.find("fastrtps") != std::string::npos || n.find("fast_datasharing") != std::string::npos)
      out.push_back(n);
  }
  std::sort(out.begin(), out.end());
  return out;
}

std::string joined(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& x : v) s += x + " ";
  return s;
}

double json_number(const std::string& json, const std::string& key) {
  const std::regex re("\"" + key + "\": ([-0-9.]+)");
  std::smatch m;
  if (!std::regex_search(json, m, re)) return std::nan("");
  return std::stod(m[1]);
}

}  // namespace

TEST(DdsFunctional, TwoProcessesExchangeTypedTopicsInOrderAndShutDownCleanly) {
  // This process watches heartbeats of both peers while they run.
  std::vector<data::Heartbeat> beats;
  std::mutex beats_mutex;
  {
    fw::Context ctx(
        fw::ContextOptions{.process_name = "observer", .domain_id = fw::resolve_domain_id()});
    fw::Node observer(ctx, "observer");
    observer.subscribe(topics::kHeartbeat, [&](const data::Heartbeat& hb, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(beats_mutex);
      beats.push_back(hb);
    });
    observer.activate();

    auto pong = ChildProcess::spawn({bin_path("ascento_pong")});
    auto ping = ChildProcess::spawn({bin_path("ascento_ping"), "-p", "ping.count=3000"});
    const auto ping_rc = ping.wait_for_exit(60);
    ASSERT_TRUE(ping_rc.has_value()) << "ping did not finish\n" << ping.stderr_text();
    EXPECT_EQ(*ping_rc, 0) << ping.stderr_text();
    const std::string report = ping.stdout_text();
    EXPECT_EQ(json_number(report, "round_trips"), 3000) << report;
    EXPECT_EQ(json_number(report, "content_errors"), 0) << report;
    EXPECT_EQ(json_number(report, "order_errors"), 0) << report;
    // pong's next heartbeat counts every round trip in its latency histograms (since activation).
    EXPECT_TRUE(wait_until(
        [&] {
          std::lock_guard<std::mutex> l(beats_mutex);
          return std::any_of(beats.begin(), beats.end(), [](const data::Heartbeat& hb) {
            return hb.name == "pong" && hb.latency_count >= 2 && hb.latency[1].count >= 3000;
          });
        },
        5));

    pong.send_signal(SIGINT);
    const auto pong_rc = pong.wait_for_exit(10);
    ASSERT_TRUE(pong_rc.has_value()) << "pong ignored SIGINT";
    EXPECT_EQ(*pong_rc, 0) << pong.stderr_text();
    observer.shutdown();
  }
  // Heartbeats: both peers, with this build's IDL hash, active, with loop statistics.
  bool saw_ping = false, saw_pong_active = false;
  for (const auto& hb : beats) {
    EXPECT_EQ(hb.idl_hash, msg::kIdlHash);
    if (hb.name == "ping") saw_ping = true;
    if (hb.name == "pong" && hb.state == data::NodeState::kActive && hb.loop.cycles > 0) {
      saw_pong_active = true;
      EXPECT_GT(hb.pid, 0u);
    }
  }
  EXPECT_TRUE(saw_ping);
  EXPECT_TRUE(saw_pong_active);
  // Latency histograms since activation, in pong's last heartbeat (after every round trip): its
  // loop callback on `imu`, then the delivery of each subscription.
  const data::Heartbeat* last_pong = nullptr;
  for (const auto& hb : beats) {
    if (hb.name == "pong") last_pong = &hb;
  }
  ASSERT_NE(last_pong, nullptr);
  ASSERT_GE(last_pong->latency_count, 2) << "pong's heartbeat carries no latency histograms";
  const auto& cb = last_pong->latency[0];
  const auto& delivery = last_pong->latency[1];
  EXPECT_EQ(cb.kind, data::Latency::kCallback);
  EXPECT_EQ(cb.topic, "imu");
  EXPECT_EQ(delivery.kind, data::Latency::kDelivery);
  EXPECT_EQ(delivery.topic, "imu");
  for (const data::LatencyStats* l : {&cb, &delivery}) {
    EXPECT_GE(l->count, 3000u) << l->topic.view();
    std::uint64_t binned = 0;
    for (auto b : l->bins) binned += b;
    EXPECT_EQ(binned, l->count) << l->topic.view();
    EXPECT_GT(l->p50_us, 0.0F);
    EXPECT_LE(l->p50_us, l->p99_us);
    EXPECT_LE(l->p99_us, l->p999_us);
    EXPECT_LE(l->p999_us, l->max_us + 1);  // a percentile is its 1 us bucket's upper edge
  }
  EXPECT_EQ(delivery.count, cb.count);
  if (!shared_shm()) {
    EXPECT_EQ(joined(fastdds_shm_files()), "") << "shared-memory files left behind";
  }
}

TEST(DdsFunctional, BadConfigExitsNonZeroWithFileLineBeforeStarting) {
  const auto dir = ascento::testing::make_temp_dir("badcfg");
  const std::string f = dir + "/ping.yaml";
  std::ofstream(f) << "# ping parameters\nping:\n  count: -5\n";
  auto ping = ChildProcess::spawn({bin_path("ascento_ping"), "--config", f});
  const auto rc = ping.wait_for_exit(20);
  ASSERT_TRUE(rc.has_value());
  EXPECT_EQ(*rc, 2);
  EXPECT_NE(ping.stderr_text().find(f + ":3: ping.count: must be in [1, 10000000] (got -5)"),
            std::string::npos)
      << ping.stderr_text();
  // Nothing was started: no participant, no node.
  EXPECT_EQ(ping.stderr_text().find("active"), std::string::npos);

  std::ofstream(f) << "ping:\n  count: 10\n  mdoe: rate\n";
  auto ping2 = ChildProcess::spawn({bin_path("ascento_ping"), "--config", f});
  ASSERT_EQ(ping2.wait_for_exit(20), 2);
  EXPECT_NE(ping2.stderr_text().find(f + ":3: ping.mdoe: unknown key"), std::string::npos)
      << ping2.stderr_text();

  auto ping3 = ChildProcess::spawn({bin_path("ascento_ping"), "-p", "ping.count"});
  ASSERT_EQ(ping3.wait_for_exit(20), 2);
  EXPECT_NE(ping3.stderr_text().find("key.sub=value"), std::string::npos) << ping3.stderr_text();

  auto ping4 = ChildProcess::spawn({bin_path("ascento_ping"), "--frobnicate"});
  ASSERT_EQ(ping4.wait_for_exit(20), 64);
  EXPECT_NE(ping4.stderr_text().find("unknown argument '--frobnicate'"), std::string::npos);
}

TEST(DdsFunctional, PausedReaderDoesNotSlowAControlPathWriter) {
  auto pong = ChildProcess::spawn({bin_path("ascento_pong")});
  fw::Context ctx(
      fw::ContextOptions{.process_name = "flood", .domain_id = fw::resolve_domain_id()});
  fw::Node node(ctx, "flood");
  auto& pub = node.create_publisher(topics::kImu);
  node.activate();
  ASSERT_TRUE(wait_until([&] { return pub.matched_readers() >= 1; }, 20)) << "pong never matched";
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  pong.send_signal(SIGSTOP);  // the reader stops taking samples and acknowledging

  constexpr int kSamples = 20000;
  std::vector<std::int64_t> dt;
  dt.reserve(kSamples);
  data::Imu m;
  const auto start = fw::monotonic_ns();
  for (int i = 0; i < kSamples; ++i) {
    m.header.stamp_ns = i;
    const auto t0 = fw::monotonic_ns();
    pub.publish(m);
    dt.push_back(fw::monotonic_ns() - t0);
  }
  const double total_s = (fw::monotonic_ns() - start) / 1e9;
  std::sort(dt.begin(), dt.end());
  std::printf("paused reader: %d writes in %.3f s, p50 %.1f us, p99 %.1f us, max %.1f us\n",
              kSamples, total_s, dt[kSamples / 2] / 1e3, dt[kSamples * 99 / 100] / 1e3,
              dt.back() / 1e3);
  // A writer that waited for the paused reader would time out (max_blocking_time 1 ms) on each
  // write once its history filled: failed writes, and at least kSamples ms in all.
  EXPECT_EQ(pub.failed_writes(), 0u);
  EXPECT_LT(total_s, kSamples * 1e-3 / 4);
  EXPECT_EQ(pub.matched_readers(), 1);  // still matched: the reader was not dropped to make room

  pong.send_signal(SIGCONT);
  pong.send_signal(SIGINT);
  EXPECT_EQ(pong.wait_for_exit(10), 0);
  node.shutdown();
}

TEST(DdsFunctional, SegmentsOfAKilledProcessAreRemoved) {
  // With the data-sharing variant, so that both kinds of files are left: shared-memory transport
  // segments (reclaimed only by a later participant) and data-sharing segments (by nobody).
  auto pong = ChildProcess::spawn(
      {bin_path("ascento_pong")},
      {"ASCENTO_QOS_VARIANT=ds", "ASCENTO_PARTICIPANT_PROFILE=ascento.participant.shm"});
  const pid_t pid = pong.pid();
  ASSERT_TRUE(wait_until([&] { return !fw::datasharing_segments_of(pid).empty(); }, 20))
      << pong.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  pong.send_signal(SIGKILL);
  ASSERT_EQ(pong.wait_for_exit(10), 128 + SIGKILL);
  EXPECT_FALSE(fw::datasharing_segments_of(pid).empty());
  if (!shared_shm()) {
    EXPECT_NE(joined(fastdds_shm_files()).find("fastrtps_"), std::string::npos);
  }
  const auto removed = fw::remove_stale_fastdds_shm({.dir = "/dev/shm", .min_age_s = 0});
  EXPECT_FALSE(removed.empty());
  EXPECT_TRUE(fw::datasharing_segments_of(pid).empty());
  if (!shared_shm()) {
    EXPECT_EQ(joined(fastdds_shm_files()), "") << "left after cleanup";
  }
}

TEST(DdsFunctional, CleanupLeavesTheSegmentsOfLiveProcessesAlone) {
  auto pong = ChildProcess::spawn(
      {bin_path("ascento_pong")},
      {"ASCENTO_QOS_VARIANT=ds", "ASCENTO_PARTICIPANT_PROFILE=ascento.participant.shm"});
  ASSERT_TRUE(wait_until([&] { return !fw::datasharing_segments_of(pong.pid()).empty(); }, 20));
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const auto before = fastdds_shm_files();
  fw::remove_stale_fastdds_shm({.dir = "/dev/shm", .min_age_s = 0});
  EXPECT_FALSE(fw::datasharing_segments_of(pong.pid()).empty());
  if (!shared_shm()) {
    EXPECT_EQ(joined(fastdds_shm_files()), joined(before));
  }
  // And the live process still shuts down cleanly, removing its own.
  pong.send_signal(SIGINT);
  EXPECT_EQ(pong.wait_for_exit(10), 0);
  if (!shared_shm()) {
    EXPECT_EQ(joined(fastdds_shm_files()), "");
  }
}

TEST(DdsFunctional, TelemetryCopiesAreDownsampled) {
  // imu: 1000 Hz with a 50 Hz telemetry copy (manifest): every 20th sample goes to tm/imu.
  fw::Context ctx(fw::ContextOptions{.process_name = "tm", .domain_id = fw::resolve_domain_id()});
  fw::Node writer(ctx, "writer");
  fw::Node remote(ctx, "remote");
  std::atomic<int> full{0}, tm{0};
  std::vector<std::uint32_t> tm_counters;
  std::mutex mu;
  remote.subscribe(topics::kImu, [&](const data::Imu&, const fw::SampleMeta&) { ++full; });
  fw::SubscribeOptions o;
  o.telemetry = true;
  remote.subscribe(
      topics::kImu,
      [&](const data::Imu& m, const fw::SampleMeta&) {
        std::lock_guard<std::mutex> l(mu);
        tm_counters.push_back(m.sample_counter);
        ++tm;
      },
      o);
  auto& pub = writer.create_publisher(topics::kImu);
  writer.activate();
  remote.activate();
  ASSERT_TRUE(wait_until([&] { return pub.matched_readers() >= 1; }, 10));
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  data::Imu m;
  for (std::uint32_t i = 1; i <= 1000; ++i) {
    m.sample_counter = i;
    pub.publish(m);
    std::this_thread::sleep_for(std::chrono::microseconds(200));
  }
  ASSERT_TRUE(wait_until([&] { return full.load() == 1000; }, 10)) << full.load();
  ASSERT_TRUE(wait_until([&] { return tm.load() == 50; }, 10)) << tm.load();
  std::lock_guard<std::mutex> l(mu);
  for (std::size_t k = 0; k < tm_counters.size(); ++k) EXPECT_EQ(tm_counters[k], 20 * (k + 1));
  remote.shutdown();
  writer.shutdown();
}

TEST(DdsFunctional, DeadlineMissedReportsAStoppedInput) {
  // The rt variant's control readers carry a 10 ms deadline: a writer that stops is reported.
  fw::ContextOptions co{.process_name = "deadline", .domain_id = fw::resolve_domain_id()};
  co.qos_variant = "rt";
  fw::Context ctx(co);
  fw::Node writer(ctx, "writer");
  fw::Node reader(ctx, "reader");
  std::atomic<int> received{0};
  std::atomic<std::uint32_t> missed{0};
  std::string missed_topic;
  fw::SubscribeOptions o;
  o.on_deadline_missed = [&](const std::string& t, std::uint32_t total) {
    missed_topic = t;
    missed.store(total);
  };
  reader.subscribe(
      topics::kImu, [&](const data::Imu&, const fw::SampleMeta&) { ++received; }, o);
  auto& pub = writer.create_publisher(topics::kImu);
  writer.activate();
  reader.activate();
  ASSERT_TRUE(wait_until([&] { return pub.matched_readers() >= 1; }, 10));
  data::Imu m;
  // 1 kHz for 0.3 s: no deadline missed while it flows...
  for (int i = 0; i < 300; ++i) {
    pub.publish(m);
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const auto while_flowing = missed.load();
  // ...then silence: reported within a few deadline periods.
  ASSERT_TRUE(wait_until([&] { return missed.load() > while_flowing; }, 2));
  EXPECT_EQ(missed_topic, "imu");
  EXPECT_GT(received.load(), 250);
  // A loaded machine can stall a 1 ms writer past 10 ms now and then; silence must dominate.
  EXPECT_LE(while_flowing, 5u);
  reader.shutdown();
  writer.shutdown();
}

TEST(DdsFunctional, SimTimeFollowsTheClockTopic) {
  auto pong = ChildProcess::spawn({bin_path("ascento_pong"), "--sim-time"});
  fw::Context ctx(
      fw::ContextOptions{.process_name = "clocksrc", .domain_id = fw::resolve_domain_id()});
  fw::Node src(ctx, "clocksrc");
  std::mutex mu;
  std::vector<std::int64_t> beat_stamps;
  src.subscribe(topics::kHeartbeat, [&](const data::Heartbeat& hb, const fw::SampleMeta&) {
    if (hb.name == "pong") {
      std::lock_guard<std::mutex> l(mu);
      beat_stamps.push_back(hb.header.stamp_ns);
    }
  });
  auto& clock = src.create_publisher(topics::kClock);
  src.activate();
  ASSERT_TRUE(wait_until([&] { return clock.matched_readers() >= 1; }, 20)) << pong.stderr_text();
  data::Clock c;
  c.header.stamp_ns = 42'000'000'000LL;
  // Heartbeats are stamped on the node's clock: sim time once a clock sample arrived. (Best
  // effort: the reader's side may complete matching after the writer's, so publish until seen.)
  ASSERT_TRUE(wait_until(
      [&] {
        clock.publish(c);
        std::lock_guard<std::mutex> l(mu);
        return !beat_stamps.empty() && beat_stamps.back() == 42'000'000'000LL;
      },
      5));
  pong.send_signal(SIGINT);
  EXPECT_EQ(pong.wait_for_exit(10), 0);
  src.shutdown();
}

TEST(DdsFunctional, NodeRequestIsCarriedByEveryHeartbeatUntilCleared) {
  fw::Context ctx(
      fw::ContextOptions{.process_name = "requester", .domain_id = fw::resolve_domain_id()});
  fw::Node node(ctx, "requester");
  EXPECT_EQ(node.make_heartbeat().request, data::NodeRequest::kNone);
  node.set_request(data::NodeRequest::kSitDown, "wheel bus voltage 19.8 V below 21.0 V for 2 s");
  for (int i = 0; i < 2; ++i) {
    const data::Heartbeat hb = node.make_heartbeat();
    EXPECT_EQ(hb.request, data::NodeRequest::kSitDown);
    EXPECT_EQ(hb.request_reason, "wheel bus voltage 19.8 V below 21.0 V for 2 s");
  }
  // string<64>: a longer reason is cut, never refused at publish time.
  node.set_request(data::NodeRequest::kSafeStop, std::string(100, 'x'));
  EXPECT_EQ(node.make_heartbeat().request_reason.size(), 63u);
  node.set_request(data::NodeRequest::kNone, "");
  EXPECT_EQ(node.make_heartbeat().request, data::NodeRequest::kNone);
  EXPECT_EQ(node.make_heartbeat().request_reason, "");
}

// SubscribeOptions::single_writer (what the drivers and the simulator do with actuator_command):
// the first writer heard is the only one, a second writer's samples are refused and counted;
// once the first writer leaves (its participant gone), the next one is heard.
TEST(DdsFunctional, SingleWriterSubscriptionHearsTheFirstWriterUntilItLeaves) {
  const int domain = fw::resolve_domain_id();
  fw::Context rctx(fw::ContextOptions{.process_name = "listener", .domain_id = domain});
  fw::Node listener(rctx, "listener");
  std::atomic<int> from_first{0}, from_second{0};
  auto& sub = listener.subscribe(
      topics::kImu,
      [&](const data::Imu& m, const fw::SampleMeta&) {
        (m.temperature_c == 1.0 ? from_first : from_second).fetch_add(1);
      },
      fw::SubscribeOptions::one_writer());
  auto first_ctx = std::make_unique<fw::Context>(
      fw::ContextOptions{.process_name = "first", .domain_id = domain});
  auto first = std::make_unique<fw::Node>(*first_ctx, "first");
  fw::Context second_ctx(fw::ContextOptions{.process_name = "second", .domain_id = domain});
  fw::Node second(second_ctx, "second");
  auto& pub1 = first->create_publisher(topics::kImu);
  auto& pub2 = second.create_publisher(topics::kImu);
  listener.activate();
  first->activate();
  second.activate();
  ASSERT_TRUE(wait_until(
      [&] {
        return pub1.matched_readers() >= 1 && pub2.matched_readers() >= 1 &&
               sub.matched_writers() >= 2;
      },
      20));
  data::Imu a, b;
  a.temperature_c = 1.0;
  b.temperature_c = 2.0;
  for (int i = 0; i < 50; ++i) {
    a.header.stamp_ns = b.header.stamp_ns = i * 1'000'000LL;
    pub1.publish(a);
    pub2.publish(b);
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  ASSERT_TRUE(wait_until([&] { return from_first.load() >= 50; }, 5)) << from_first.load();
  EXPECT_EQ(from_second.load(), 0);
  EXPECT_GE(sub.refused_writer_samples(), 50u);
  EXPECT_GE(listener.make_heartbeat().loop.rejected_inputs, 50u);
  // The first writer's participant leaves: the second writer is heard from its next sample on.
  first->shutdown();
  first.reset();
  first_ctx.reset();
  ASSERT_TRUE(wait_until([&] { return sub.matched_writers() == 1; }, 20));
  ASSERT_TRUE(wait_until(
      [&] {
        pub2.publish(b);
        return from_second.load() > 0;
      },
      5));
  second.shutdown();
  listener.shutdown();
}
