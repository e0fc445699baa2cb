// The simulator's speed in one run: bare physics and SimCore control steps per second (the core
// benchmark bench_sim, run as a child), the simulator node's steps per second with every sensor
// topic published and nobody to wait for (free run), and the real-time factor of a lockstep loop
// with a trivial controller in another process and with it composed into the same process; and
// the real stack on a scenario (stick_hit: balancing, a hit, the recorder and the scripted
// operator) per deployment: every node and the simulator in one process (the CI scenarios'),
// the stack in one container beside the simulator, every component its own process. These
// figures size the scenario suite's CI budget. Prints one JSON object.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>

#include "ascento/testing/process.hpp"

using ascento::testing::bin_path;
using ascento::testing::ChildProcess;

namespace {
std::string field(const std::string& text, const std::string& key) {
  std::smatch m;
  if (!std::regex_search(text, m, std::regex("\"" + key + "\": \"?([-0-9a-f.]+)"))) return "null";
  return m[1];
}

std::vector<std::string> sim_args(const std::string& mode, double duration) {
  std::vector<std::string> a;
  for (const char* c :
       {"config/robot.yaml", "config/controllers.yaml", "config/sim.yaml", "config/simulator.yaml",
        "sim/worlds/flat.yaml", "sim/initial_states.yaml"}) {
    a.emplace_back("--config");
    a.push_back(ascento::testing::source_path(c));
  }
  for (const std::string& p :
       {"simulator.mode=" + mode, "simulator.duration_s=" + std::to_string(duration),
        std::string("simulator.lockstep.expect_readers.wheel_state=0"),
        std::string("simulator.lockstep.expect_readers.hip_state=0")}) {
    a.emplace_back("-p");
    a.push_back(p);
  }
  return a;
}

// stick_hit in deployment `kind`: the report's real-time factor and wall phases as JSON.
std::string scenario_run(const std::string& kind, const std::string& dir) {
  std::string s =
      std::regex_replace(ascento::process::read_text_file(
                             ascento::testing::source_path("test/scenarios/stick_hit.yaml")),
                         std::regex("\n  deployment: [a-z]+"), "\n  deployment: " + kind);
  s = std::regex_replace(s, std::regex("\n  name: stick_hit"), "\n  name: bench_" + kind);
  const std::string file = dir + "/bench_" + kind + ".yaml";
  std::ofstream(file) << s;
  auto p = ChildProcess::spawn(
      {bin_path("ascento"), "scenario", "run", file, "--out", dir, "--no-progress"});
  if (!p.wait_for_exit(600)) return "null";
  const std::string j = ascento::process::read_text_file(dir + "/bench_" + kind + "/report.json");
  std::smatch m;
  std::string phases = "null";
  if (std::regex_search(j, m, std::regex("\"wall_phases_s\": (\\{[^}]*\\})"))) phases = m[1];
  return "{\"real_time_factor\": " + field(j, "real_time_factor") +
         ", \"wall_s\": " + field(j, "wall_s") +
         ", \"pass\": " + (j.find("\"pass\": true") != std::string::npos ? "true" : "false") +
         ", \"wall_phases_s\": " + phases + "}";
}

std::string run_sim(const std::vector<std::string>& argv,
                    const std::vector<std::string>& env = {}) {
  auto p = ChildProcess::spawn(argv, env);
  if (!p.wait_for_exit(600)) return "";
  return p.stdout_text();
}
}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 10.0;
  const std::string core =
      run_sim({std::string(std::getenv("ASCENTO_BUILD_DIR")) + "/bench/bench_sim"});

  auto a = sim_args("freerun", seconds);
  a.insert(a.begin(), bin_path("ascento_sim"));
  const std::string freerun = run_sim(a);

  auto lockstep_run = [&](const std::string& variant) {
    const std::vector<std::string> env = {"ASCENTO_QOS_VARIANT=" + variant};
    auto ctrl = ChildProcess::spawn(
        {bin_path("ascento_sim_standin"), "-p", "standin_controller.mode=trivial"}, env);
    auto b = sim_args("lockstep", seconds);
    b.insert(b.begin(), bin_path("ascento_sim"));
    std::string out = run_sim(b, env);
    ctrl.send_signal(2);
    ctrl.wait_for_exit(10);
    return out;
  };
  // Lockstep deployments run the reliable variant (a lost sample would stall the loop); best
  // effort beside it for the price of that choice.
  const std::string lockstep = lockstep_run("reliable");
  const std::string lockstep_be = lockstep_run("");

  auto c = sim_args("lockstep", seconds);
  for (const char* x : {"--node", "simulator", "--node", "standin_controller", "-p",
                        "standin_controller.mode=trivial"}) {
    c.emplace_back(x);
  }
  c.insert(c.begin(), bin_path("ascento_test_container"));
  const std::string composed = run_sim(c, {"ASCENTO_QOS_VARIANT=reliable"});

  const std::string dir = ascento::testing::make_temp_dir("bench-sim-lockstep");
  const std::string stack_single = scenario_run("composed", dir);
  const std::string stack_container = scenario_run("container", dir);
  const std::string stack_split = scenario_run("split", dir);

  std::printf(
      "{\"benchmark\": \"sim\", \"sim_seconds\": %.1f, \"physics_steps_per_s\": %s, "
      "\"core_control_steps_per_s\": %s, "
      "\"node_freerun_steps_per_s\": %s, \"lockstep_two_process_steps_per_s\": %s, "
      "\"lockstep_two_process_real_time_factor\": %s, \"lockstep_composed_steps_per_s\": %s, "
      "\"lockstep_composed_real_time_factor\": %s, "
      "\"lockstep_two_process_best_effort_steps_per_s\": %s, \"stack_stick_hit\": {"
      "\"single_process\": %s, \"container_and_simulator\": %s, \"every_component_a_process\": "
      "%s}}\n",
      seconds, field(core, "physics_steps_per_s").c_str(),
      field(core, "control_steps_per_s").c_str(), field(freerun, "steps_per_s").c_str(),
      field(lockstep, "steps_per_s").c_str(), field(lockstep, "real_time_factor").c_str(),
      field(composed, "steps_per_s").c_str(), field(composed, "real_time_factor").c_str(),
      field(lockstep_be, "steps_per_s").c_str(), stack_single.c_str(), stack_container.c_str(),
      stack_split.c_str());
  return 0;
}
