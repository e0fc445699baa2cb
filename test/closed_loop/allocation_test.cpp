// No allocation on the 1 kHz path once running: the stack in lockstep against the simulator for
// 11 s, allocations counted per thread by ascento_test_container (ascento_alloc_counter), the
// first 1000 steps and deliveries left out as warm-up. In one process the simulator's step
// thread carries the whole chain (sensors, estimator, LQR, jump, recovery, supervisor, recorder:
// intra-process delivery is a call on the writer's thread), and it must make no allocation over
// 10,000 steps; each node's receive path (its reads and callbacks) is counted too. Between
// processes Fast DDS's own path allocates (bench_sim_lockstep's figures, README). robot_mode goes
// out on change only here: its 10 Hz copy is a reliable write whose bookkeeping allocates inside
// Fast DDS, and its `detail` string is allocated by every reader's deserialization (README,
// "Allocation and locks on the 1 kHz path").
#include <gtest/gtest.h>

#include <regex>
#include <set>
#include <tuple>

#include "ascento/testing/process.hpp"

using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::source_path;

namespace {

std::vector<std::string> container(const std::vector<std::string>& nodes,
                                   const std::vector<std::string>& params) {
  std::vector<std::string> a = {bin_path("ascento_test_container")};
  for (const auto& n : nodes) {
    a.emplace_back("--node");
    a.push_back(n);
  }
  for (const char* c : {"config/robot.yaml", "config/controllers.yaml", "config/jump.yaml",
                        "config/recovery.yaml", "config/sim.yaml", "config/simulator.yaml",
                        "sim/worlds/flat.yaml", "sim/initial_states.yaml"}) {
    a.emplace_back("--config");
    a.push_back(source_path(c));
  }
  for (const auto& p : params) {
    a.emplace_back("-p");
    a.push_back(p);
  }
  return a;
}

// The step thread's figure from the simulator's JSON line: {"steps": N, "allocations": M}.
std::pair<long, long> step_thread(const std::string& out) {
  std::smatch m;
  if (!std::regex_search(out, m,
                         std::regex(R"("step_thread_allocations": \{"steps": ([0-9]+), )"
                                    R"("allocations": ([0-9]+)\})"))) {
    ADD_FAILURE() << "no step_thread_allocations in " << out;
    return {0, -1};
  }
  return {std::stol(m[1]), std::stol(m[2])};
}

// Every node's "receive path: N allocations in M deliveries" line.
std::vector<std::tuple<std::string, long, long>> receive_paths(const std::string& err) {
  std::vector<std::tuple<std::string, long, long>> v;
  static const std::regex re(
      R"(\[([a-z_]+)\] receive path: ([0-9]+) allocations in ([0-9]+) control-topic)");
  for (auto it = std::sregex_iterator(err.begin(), err.end(), re); it != std::sregex_iterator();
       ++it)
    v.emplace_back((*it)[1], std::stol((*it)[2]), std::stol((*it)[3]));
  return v;
}

const std::vector<std::string> kSim = {"simulator.duration_s=11"};
const std::vector<std::string> kSupervisor = {"supervisor.setpoint.enable_on_start=true",
                                              "supervisor.safety.mode_publish_period_steps=100000"};

std::vector<std::string> operator+(std::vector<std::string> a, const std::vector<std::string>& b) {
  a.insert(a.end(), b.begin(), b.end());
  return a;
}

}  // namespace

TEST(Allocation, OneProcessStackStepsWithoutAllocating) {
  const std::string dir = ascento::testing::make_temp_dir("alloc-single");
  const std::vector<std::string> params =
      kSim + kSupervisor + std::vector<std::string>{"recorder.output=" + dir + "/run.mcap"};
  auto p = ChildProcess::spawn(container(
      {"simulator", "estimator", "lqr", "jump", "recovery", "supervisor", "recorder"}, params));
  ASSERT_EQ(p.wait_for_exit(300), 0) << p.stderr_text();
  const auto [steps, allocations] = step_thread(p.stdout_text());
  EXPECT_EQ(steps, 10000);
  EXPECT_EQ(allocations, 0) << "on the step thread, which runs every callback of the chain";
  EXPECT_NE(p.stdout_text().find("\"lost_total\": 0"), std::string::npos) << p.stdout_text();
  std::set<std::string> seen;
  for (const auto& [node, n, deliveries] : receive_paths(p.stderr_text())) {
    seen.insert(node);
    EXPECT_EQ(n, 0) << node << ": " << n << " allocations in " << deliveries << " deliveries";
  }
  for (const char* n : {"estimator", "lqr", "jump", "recovery", "supervisor", "simulator"})
    EXPECT_TRUE(seen.count(n)) << "no receive-path figure of " << n << " in\n" << p.stderr_text();
}
