// The control path on this machine: from the simulator's write of a step's `imu` sample to the
// arrival of the `actuator_command` answering it, through estimator, LQR and supervisor, with the
// simulator in real-time mode at 1 kHz (the robot's timing: the chain runs once per wall
// millisecond). Four deployments in one run: the three components as separate processes or
// composed in one container, each without and with real-time settings for the stack
// (SCHED_FIFO, mlockall, pinned to core 1). The simulator stands in for the drivers and keeps the
// default scheduling: its physics runs right after it writes a step's sensors, and pinned at a
// real-time priority it kept its own receive thread from taking the answer (a 100 us hop). Figures:
// p50, p99, p99.9 and the maximum of every step of the run (default 600 s each: a labelled
// benchmark, not CI).
//   bench_control_path [SECONDS]
// Prints one JSON object. On a virtual machine with a non-preemptive kernel the tail (p99.9,
// maximum) mostly measures the hypervisor and the scheduler tick; `kernel` says which kernel ran.
#include <sys/utsname.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <regex>
#include <string>

#include "ascento/testing/process.hpp"

using ascento::testing::bin_path;
using ascento::testing::ChildProcess;
using ascento::testing::source_path;

namespace {

std::string deployment(bool composed, bool realtime, double seconds) {
  const std::string rt_stack =
      realtime ? "      realtime: {priority: 80, cpus: [1], mlockall: true}\n" : "";
  const std::string cfg = "      config: [" + source_path("config/robot.yaml") + ", " +
                          source_path("config/controllers.yaml") + "]\n";
  std::string d = "deployment:\n  name: control-path\n  qos_variant: rt\n  processes:\n";
  std::string after;
  if (composed) {
    d += "    - name: stack\n      executable: ascento_container\n"
         "      nodes: [estimator, lqr, supervisor]\n" +
         cfg + "      params: {supervisor.setpoint.enable_on_start: \"true\"}\n" + rt_stack;
    after = "[stack]";
  } else {
    for (const char* n : {"estimator", "lqr", "supervisor"}) {
      d += std::string("    - name: ") + n + "\n      executable: ascento_" + n + "\n" + cfg +
           rt_stack;
    }
    d += "      params: {supervisor.setpoint.enable_on_start: \"true\"}\n";
    after = "[estimator, lqr, supervisor]";
  }
  d += "    - name: simulator\n      executable: ascento_sim\n      after: " + after +
       "\n      ends_deployment: true\n      config: [";
  bool first = true;
  for (const char* c : {"config/robot.yaml", "config/sim.yaml", "config/simulator.yaml",
                        "sim/worlds/flat.yaml", "sim/initial_states.yaml"}) {
    d += (first ? "" : ", ") + source_path(c);
    first = false;
  }
  d += "]\n      params: {simulator.mode: realtime, simulator.duration_s: \"" +
       std::to_string(seconds) + "\"}\n";
  return d;
}

// One deployment's figures: the simulator's control_path object, and what the launcher said
// about the real-time settings.
std::string run(bool composed, bool realtime, double seconds, const std::string& dir) {
  const std::string name = std::string(composed ? "composed" : "split") + (realtime ? "_rt" : "");
  const std::string file = dir + "/" + name + ".yaml";
  std::ofstream(file) << deployment(composed, realtime, seconds);
  auto p = ChildProcess::spawn(
      {bin_path("ascento-launch"), file, "--log-dir", dir + "/" + name, "--quiet"});
  if (!p.wait_for_exit(seconds + 120)) return "null";
  const std::string sim = ascento::process::read_text_file(dir + "/" + name + "/simulator.log");
  std::smatch m;
  std::string path = "null";
  if (std::regex_search(sim, m, std::regex("\"control_path\": (\\{[^}]*\\})"))) path = m[1];
  std::string all_logs;
  for (const char* n : {"simulator", "stack", "estimator", "lqr", "supervisor", "launch"})
    all_logs += ascento::process::read_text_file(dir + "/" + name + "/" + n + ".log");
  const bool refused = all_logs.find("refused") != std::string::npos ||
                       all_logs.find("Operation not permitted") != std::string::npos;
  return "{\"control_path\": " + path + ", \"realtime_settings\": \"" +
         (realtime ? (refused ? "asked, refused (see logs)" : "SCHED_FIFO, mlockall, affinity")
                   : "none") +
         "\"}";
}

}  // namespace

int main(int argc, char** argv) {
  const double seconds = argc > 1 ? std::atof(argv[1]) : 600.0;
  const std::string dir = ascento::testing::make_temp_dir("bench-control-path");
  utsname u{};
  uname(&u);
  const std::string split = run(false, false, seconds, dir);
  const std::string split_rt = run(false, true, seconds, dir);
  const std::string composed = run(true, false, seconds, dir);
  const std::string composed_rt = run(true, true, seconds, dir);
  std::printf(
      "{\"benchmark\": \"control_path\", \"seconds_each\": %.0f, \"kernel\": \"%s %s\", "
      "\"split\": %s, \"split_realtime\": %s, \"composed\": %s, \"composed_realtime\": %s, "
      "\"logs\": \"%s\"}\n",
      seconds, u.release, u.version, split.c_str(), split_rt.c_str(), composed.c_str(),
      composed_rt.c_str(), dir.c_str());
  return 0;
}
