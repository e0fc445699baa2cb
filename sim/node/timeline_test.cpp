// The per-step timeline of a real lockstep run (ASCENTO_TRACE, `ascento timeline`): the
// simulator and the stand-in controller composed into one process and then in two processes,
// 0.5 s of sim time each. The tool finds every step, the imu and actuator_command hops of every
// step between the two nodes, the physics and the lockstep wait; the simulator thread's
// exclusive times never add up to more than the step's wall time.
#include <gtest/gtest.h>

#include <filesystem>
#include <regex>

#include "ascento/testing/process.hpp"

namespace fs = std::filesystem;
using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::source_path;

namespace {

constexpr int kSteps = 500;  // 0.5 s at 1 kHz
constexpr int kSkip = 10;

std::vector<std::string> sim_args(const std::string& exe, bool with_controller) {
  std::vector<std::string> a = {bin_path(exe)};
  if (exe == "ascento_test_container") {
    for (const char* n : {"--node", "simulator"}) a.emplace_back(n);
    if (with_controller)
      for (const char* n : {"--node", "standin_controller"}) a.emplace_back(n);
  }
  for (const char* c :
       {"config/robot.yaml", "config/controllers.yaml", "config/sim.yaml", "config/simulator.yaml",
        "sim/worlds/flat.yaml", "sim/initial_states.yaml"}) {
    a.emplace_back("--config");
    a.push_back(source_path(c));
  }
  for (const char* p :
       {"simulator.duration_s=0.5", "simulator.lockstep.expect_readers.wheel_state=0",
        "simulator.lockstep.expect_readers.hip_state=0", "simulator.lockstep.end_linger_s=0"}) {
    a.emplace_back("-p");
    a.emplace_back(p);
  }
  return a;
}

std::string timeline_json(const std::string& dir) {
  auto t = ChildProcess::spawn({bin_path("ascento-timeline"), "--json", "--skip",
                                std::to_string(kSkip), "--chrome", dir + "/chrome.json", dir});
  EXPECT_EQ(t.wait_for_exit(120), 0) << t.stderr_text();
  return t.stdout_text();
}

double number(const std::string& text, const std::string& pattern) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex(pattern))) {
    ADD_FAILURE() << "no match for " << pattern << " in " << text.substr(0, 2000);
    return -1;
  }
  return std::stod(m[1]);
}

// The n of a hop and the per-step time of an activity in the tool's JSON.
double hop_n(const std::string& j, const std::string& topic, const std::string& writer,
             const std::string& reader) {
  return number(j, "\\{\"topic\": \"" + topic + "\", \"writer\": \"" + writer +
                       "\", \"reader\": \"" + reader + "\", \"latency\": \\{\"n\": ([0-9]+)");
}
double per_step(const std::string& j, const std::string& node, const std::string& what) {
  return number(
      j, "\"node\": \"" + node + "\", \"what\": \"" + what + "\", \"per_step_us\": ([-0-9.]+)");
}

void check(const std::string& j) {
  const int steps = kSteps - kSkip;
  EXPECT_EQ(number(j, "\"steps\": ([0-9]+)"), steps);
  EXPECT_EQ(hop_n(j, "imu", "simulator", "standin_controller"), steps);
  EXPECT_EQ(hop_n(j, "actuator_command", "standin_controller", "simulator"), steps);
  EXPECT_GT(per_step(j, "simulator", "physics"), 0);
  EXPECT_GT(per_step(j, "standin_controller", "callback imu"), 0);
}

}  // namespace

TEST(Timeline, ComposedRunStepByStep) {
  const std::string dir = ascento::testing::make_temp_dir("timeline-composed");
  auto sim =
      ChildProcess::spawn(sim_args("ascento_test_container", true), {"ASCENTO_TRACE=" + dir});
  ASSERT_EQ(sim.wait_for_exit(120), 0) << sim.stderr_text();
  const std::string j = timeline_json(dir);
  check(j);
  // One thread carries the whole step: what it does exclusively fits in the step.
  const double wall = number(j, "\"step_wall\": \\{\"n\": [0-9]+, \"mean_us\": ([0-9.]+)");
  double on_sim_thread = 0;
  for (const char* what : {"physics", "wait actuator_command", "publish imu", "publish clock",
                           "publish ground_truth", "publish wheel_state", "publish hip_state"})
    on_sim_thread += per_step(j, "simulator", what);
  on_sim_thread += per_step(j, "standin_controller", "callback imu");
  EXPECT_LE(on_sim_thread, 1.02 * wall + 5) << j;
  EXPECT_TRUE(fs::file_size(dir + "/chrome.json") > 1000);
  fs::remove_all(dir);
}

TEST(Timeline, SplitRunAcrossTwoProcesses) {
  const std::string dir = ascento::testing::make_temp_dir("timeline-split");
  const std::vector<std::string> env = {"ASCENTO_TRACE=" + dir, "ASCENTO_QOS_VARIANT=reliable"};
  auto ctrl = ChildProcess::spawn(
      {bin_path("ascento_sim_standin"), "-p", "standin_controller.mode=trivial"}, env);
  auto sim = ChildProcess::spawn(sim_args("ascento_sim", false), env);
  ASSERT_EQ(sim.wait_for_exit(120), 0) << sim.stderr_text();
  ctrl.send_signal(2);
  ASSERT_TRUE(ctrl.wait_for_exit(30).has_value());
  int traces = 0;
  for (const auto& e : fs::directory_iterator(dir)) traces += e.path().extension() == ".trace";
  EXPECT_EQ(traces, 2);
  const std::string j = timeline_json(dir);
  check(j);
  EXPECT_GT(per_step(j, "simulator", "wait actuator_command"), 0);
  fs::remove_all(dir);
}
