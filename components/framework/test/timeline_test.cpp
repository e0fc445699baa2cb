// The timeline's analysis (timeline.hpp) on traces made by hand, where every figure is known:
// exclusive times of nested events on one thread, lock waits, hops matched across processes by
// source id, topic and sequence, the step's wall time and real-time factor; and the trace
// reader's errors naming the file and line.
#include "ascento/framework/timeline.hpp"

#include <gtest/gtest.h>

#include <fstream>

#include "ascento/testing/process.hpp"

using namespace ascento::fw;
using trace::Event;
using trace::Kind;

namespace {

constexpr std::int64_t kUs = 1000;

// Two steps of a simulator process (tid 1) and a controller process (tid 7). Step k at stamp
// k ms starts its physics at wall 1000 k us: publish imu (10 us) then wait (300 us), physics
// 100 us... The controller takes imu 40 us after the write starts, waits 5 us for its lock,
// runs 50 us including a 20 us publish of actuator_command.
std::vector<trace::File> two_processes(int steps) {
  trace::File sim, ctrl;
  sim.process = "sim";
  sim.pid = 10;
  sim.labels = {"-", "simulator", "imu", "wait actuator_command", "physics", "actuator_command"};
  ctrl.process = "ctrl";
  ctrl.pid = 20;
  ctrl.labels = {"-", "actuator_command", "controller", "imu"};
  for (int k = 0; k < steps; ++k) {
    const std::int64_t t = 1000 * kUs * k, stamp = 1'000'000LL * k;
    const auto seq = static_cast<std::uint32_t>(k);
    // kind, node, what, t0 / tm / t1 (us after the step's start), writer source id, thread.
    auto at = [&](trace::File& f, Kind kind, std::uint16_t node, std::uint16_t what, int t0, int tm,
                  int t1, std::uint32_t source, std::uint32_t tid) {
      f.events.push_back({.t0_ns = t + t0 * kUs,
                          .tm_ns = t + tm * kUs,
                          .t1_ns = t + t1 * kUs,
                          .stamp_ns = stamp,
                          .seq = kind == Kind::kSpan ? 0 : seq,
                          .source_id = source,
                          .tid = tid,
                          .node = node,
                          .what = what,
                          .kind = kind});
    };
    at(sim, Kind::kPublish, 1, 2, 0, 10, 10, 111, 1);  // imu
    at(sim, Kind::kSpan, 1, 3, 10, 10, 310, 0, 1);     // the wait
    // The command arrives on the simulator's DDS thread (tid 2) during the wait.
    at(sim, Kind::kCallback, 1, 5, 120, 121, 125, 222, 2);
    at(sim, Kind::kSpan, 1, 4, 310, 310, 410, 0, 1);  // physics
    at(ctrl, Kind::kCallback, 2, 3, 40, 45, 95, 111, 7);
    at(ctrl, Kind::kPublish, 2, 1, 70, 90, 90, 222, 7);  // actuator_command
  }
  return {sim, ctrl};
}

const timeline::Activity* find(const timeline::Summary& s, const std::string& node,
                               const std::string& what) {
  for (const auto& a : s.activities)
    if (a.node == node && a.what == what) return &a;
  return nullptr;
}

}  // namespace

TEST(Timeline, StepWallAndExclusiveTimesOfNestedEvents) {
  const auto s = timeline::analyse(two_processes(20), 2);
  EXPECT_EQ(s.steps, 18u);
  EXPECT_NEAR(s.first_stamp_s, 0.002, 1e-12);
  EXPECT_NEAR(s.step_wall.mean_us, 1000.0, 1e-9);
  EXPECT_NEAR(s.real_time_factor, 1.0, 1e-9);
  const auto* cb = find(s, "controller", "callback imu");
  ASSERT_NE(cb, nullptr);
  EXPECT_NEAR(cb->each.p50_us, 30.0, 1e-9) << "50 us after the lock, less the nested 20 us publish";
  EXPECT_EQ(cb->each.n, 18u);
  EXPECT_NEAR(cb->per_step_us, 30.0, 1e-9);
  const auto* lock = find(s, "controller", "lock imu");
  ASSERT_NE(lock, nullptr);
  EXPECT_NEAR(lock->each.max_us, 5.0, 1e-9);
  EXPECT_NEAR(find(s, "controller", "publish actuator_command")->per_step_us, 20.0, 1e-9);
  EXPECT_NEAR(find(s, "simulator", "physics")->per_step_us, 100.0, 1e-9);
  EXPECT_NEAR(find(s, "simulator", "wait actuator_command")->per_step_us, 300.0, 1e-9)
      << "the callback on another thread is not nested in the wait";
  EXPECT_EQ(s.activities.front().what, "wait actuator_command") << "largest first";
}

TEST(Timeline, HopsAreMatchedAcrossProcessesBySourceTopicAndSequence) {
  const auto s = timeline::analyse(two_processes(10), 0);
  ASSERT_EQ(s.hops.size(), 2u);
  const timeline::Hop& imu = s.hops[0].topic == "imu" ? s.hops[0] : s.hops[1];
  const timeline::Hop& cmd = s.hops[0].topic == "imu" ? s.hops[1] : s.hops[0];
  EXPECT_EQ(imu.writer, "simulator");
  EXPECT_EQ(imu.reader, "controller");
  EXPECT_EQ(imu.latency.n, 10u);
  EXPECT_NEAR(imu.latency.p99_us, 40.0, 1e-9);
  EXPECT_EQ(cmd.writer, "controller");
  EXPECT_EQ(cmd.reader, "simulator");
  EXPECT_NEAR(cmd.latency.p50_us, 50.0, 1e-9) << "written at +70 us, taken at +120 us";
  const std::string j = timeline::json(s);
  EXPECT_NE(j.find("\"topic\": \"imu\", \"writer\": \"simulator\", \"reader\": \"controller\""),
            std::string::npos)
      << j;
  const std::string chrome = timeline::chrome_trace(two_processes(1));
  EXPECT_NE(chrome.find("\"name\": \"physics\", \"cat\": \"simulator\", \"ts\": 310.000, "
                        "\"dur\": 100.000, \"pid\": 10, \"tid\": 1"),
            std::string::npos)
      << chrome;
}

TEST(Timeline, WithoutASimulatorActivitiesAreStillListed) {
  auto files = two_processes(3);
  files.erase(files.begin());
  const auto s = timeline::analyse(files, 0);
  EXPECT_EQ(s.steps, 0u);
  ASSERT_NE(find(s, "controller", "callback imu"), nullptr);
  EXPECT_EQ(find(s, "controller", "callback imu")->each.n, 3u);
  EXPECT_NE(timeline::text(s).find("no physics spans"), std::string::npos);
}

TEST(TraceFile, ReaderNamesTheFileAndLineOfWhatIsWrong) {
  const std::string dir = ascento::testing::make_temp_dir("trace");
  auto write = [&](const std::string& name, const std::string& text) {
    std::ofstream(dir + "/" + name) << text;
    return dir + "/" + name;
  };
  const std::string good = write("good.trace",
                                 "ascento-trace 1\nprocess p\npid 5\ndropped 2\nlabels 2\n0 -\n1 "
                                 "imu\nevents 1\n0 1 1 10 20 20 1000 3 77 9\n");
  const trace::File f = trace::read(good);
  EXPECT_EQ(f.process, "p");
  EXPECT_EQ(f.dropped, 2u);
  ASSERT_EQ(f.events.size(), 1u);
  EXPECT_EQ(f.events[0].source_id, 77u);
  EXPECT_EQ(f.events[0].tid, 9u);
  auto error = [](const std::string& path) {
    try {
      trace::read(path);
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_EQ(error(write("a.trace", "something else\n")),
            dir + "/a.trace:1: not an ascento trace (first line 'something else')");
  EXPECT_EQ(error(write("b.trace", "ascento-trace 1\nprocess p\npid x\n")),
            dir + "/b.trace:3: a number expected in 'pid x'");
  EXPECT_EQ(error(write("c.trace",
                        "ascento-trace 1\nprocess p\npid 5\ndropped 0\nlabels 1\n0 -\nevents 2\n"
                        "0 0 0 1 2 3 4 5 6 7\n")),
            dir + "/c.trace:8: ends before the events' end");
  EXPECT_EQ(error(write("d.trace",
                        "ascento-trace 1\nprocess p\npid 5\ndropped 0\nlabels 1\n0 -\nevents 1\n"
                        "0 3 0 1 2 3 4 5 6 7\n")),
            dir + "/d.trace:8: label out of range");
  EXPECT_EQ(error(dir + "/none.trace"), dir + "/none.trace: cannot be read");
}
