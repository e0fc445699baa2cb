// The recorder as an expected reader of a lockstep run: config/deployments/sim-recorded.yaml
// (simulator, estimator, LQR, supervisor, operator and the recorder, each its own process) is
// launched as is; the recording must hold every step of every recorded control topic (one
// sample per step, stamps 0, 1 ms, ..., no sequence gap, nothing lost), and replaying it into
// the estimator and LQR cores must reproduce every output the nodes published: the replay
// feeds the cores exactly as the nodes do.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>

#include "ascento/mcap/reader.hpp"
#include "ascento/record/cdr.hpp"
#include "ascento/testing/process.hpp"
#include "replay_check.hpp"

namespace ascento::replay {
namespace {

long long figure(const std::string& log, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(log, m, std::regex("\"" + key + "\": ([0-9]+)"))) return -1;
  return std::stoll(m[1]);
}

TEST(RecordedLockstep, EveryStepOfEveryTopicIsRecordedAndReplaysExactly) {
  const std::string dir = testing::make_temp_dir("recorded-lockstep");
  const std::string deployment = testing::source_path("config/deployments/sim-recorded.yaml");
  // The deployment writes sim-recorded.mcap into the working folder.
  auto launcher = testing::ChildProcess::spawn({"/bin/sh", "-c",
                                                "cd '" + dir + "' && exec '" +
                                                    testing::bin_path("ascento-launch") + "' '" +
                                                    deployment + "' --log-dir log --quiet"});
  const auto rc = launcher.wait_for_exit(600);
  ASSERT_TRUE(rc.has_value()) << "the deployment did not end";
  const std::string sim_log = process::read_text_file(dir + "/log/simulator.log");
  ASSERT_EQ(*rc, 0) << process::read_text_file(dir + "/log/launch.log") << sim_log;
  const long long steps = figure(sim_log, "steps");
  const long long repeats = figure(sim_log, "step0_repeats");
  ASSERT_EQ(steps, 1500) << sim_log;  // simulator.duration_s 1.5 at 1 kHz
  ASSERT_GE(repeats, 0) << sim_log;

  const std::string file = dir + "/sim-recorded.mcap";
  ASSERT_TRUE(std::filesystem::exists(file)) << process::read_text_file(dir + "/log/recorder.log");
  const auto reader = mcap::Reader::open(file);
  std::map<std::string, std::vector<cdr::HeaderFields>> headers;
  {
    mcap::ReadFilter f;
    auto it = reader.messages(f);
    while (const auto* m = it.next()) {
      const auto h = cdr::read_header(m->data);
      ASSERT_TRUE(h.has_value()) << m->channel->topic;
      EXPECT_EQ(m->log_time_ns, static_cast<std::uint64_t>(h->stamp_ns));
      headers[m->channel->topic].push_back(*h);
    }
  }
  EXPECT_TRUE(reader.problems().empty());

  // What to show if a count is off: every topic's count, the recorder's and simulator's lines.
  std::string counts = "steps " + std::to_string(steps) + ", step-0 repeats " +
                       std::to_string(repeats) + "; recorded:";
  for (const auto& [t, h] : headers) counts += " " + t + "=" + std::to_string(h.size());
  counts +=
      "\nrecorder: " + process::read_text_file(dir + "/log/recorder.log") + "simulator: " + sim_log;

  // Sensors: step 0 may have been published again until the chain answered it (the simulator
  // counts the repeats), nothing else twice. The chain's outputs: once per step, from step 0 on.
  const std::set<std::string> sensors = {"rt/imu", "rt/wheel_state", "rt/hip_state"};
  for (const char* topic : {"rt/imu", "rt/wheel_state", "rt/hip_state", "rt/state_estimate",
                            "rt/ctrl/lqr", "rt/setpoint"}) {
    SCOPED_TRACE(topic);
    const auto& h = headers[topic];
    const long long extra = sensors.count(topic) ? repeats : 0;
    ASSERT_EQ(static_cast<long long>(h.size()), steps + extra) << counts;
    std::set<std::int64_t> stamps;
    for (const auto& x : h) stamps.insert(x.stamp_ns);
    ASSERT_EQ(static_cast<long long>(stamps.size()), steps) << counts;
    EXPECT_EQ(*stamps.begin(), 0);
    EXPECT_EQ(*stamps.rbegin(), (steps - 1) * 1'000'000);  // consecutive 1 ms steps, no gap
    for (std::size_t i = 1; i < h.size(); ++i) {
      ASSERT_EQ(h[i].source_id, h[0].source_id);
      ASSERT_EQ(h[i].seq, h[i - 1].seq + 1) << "sequence gap at message " << i;
    }
  }
  EXPECT_GE(headers["rt/robot_mode"].size(), 1u);

  // The recorder's own account: nothing lost.
  std::map<std::string, std::string> summary;
  for (const auto& md : reader.metadata()) {
    if (md.name == "ascento.recorder_summary") summary = {md.metadata.begin(), md.metadata.end()};
  }
  ASSERT_FALSE(summary.empty()) << "no ascento.recorder_summary metadata";
  EXPECT_EQ(summary["lost_total"], "0");
  EXPECT_EQ(summary["dds_lost"], "0");
  EXPECT_EQ(summary["seq_gaps"], "0");
  EXPECT_EQ(summary["queue_drops"], "0");

  // The live run replays exactly.
  const std::string cfg = testing::source_path("config");
  const auto config = load_stack_config({cfg + "/robot.yaml", cfg + "/controllers.yaml"});
  const auto rec = load_recording(file);
  for (const auto& rep : {replay_estimator(rec, config), replay_lqr(rec, config)}) {
    EXPECT_TRUE(rep.ok()) << rep.core << ": " << rep.matched << " of " << rep.recorded
                          << " reproduced; "
                          << (rep.first_difference ? to_string(*rep.first_difference) : "");
  }
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace ascento::replay
