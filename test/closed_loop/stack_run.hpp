// A closed-loop run of the stack against the simulator, started by the launcher, watched from
// the test process over DDS (ground truth, estimates, commands, modes), for the closed-loop tests
// of the estimator, the supervisor and the controllers.
#pragma once

#include <signal.h>

#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/msg/actuator.h"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"
#include "ascento/msg/sim.h"
#include "ascento/testing/process.hpp"

namespace ascento::closed_loop {

namespace fw = ascento::fw;
namespace msg = ascento::msg;

struct Sample {
  msg::GroundTruth truth;
  msg::StateEstimate estimate;
  msg::ActuatorCommand command;
  bool has_truth = false, has_estimate = false, has_command = false;
};

struct RunOptions {
  std::string name = "run";
  bool composed = false;              // the components in one container process
  double duration_s = 10;
  std::string initial_state = "standing";
  std::uint64_t seed = 1;
  std::vector<std::string> sim_params;          // "key: value" lines for the simulator process
  std::vector<std::string> stack_params;        // for every component process
  std::string operator_timeline;                // YAML flow sequence; empty: no operator
  bool enable_without_operator = true;          // supervisor.setpoint.enable_on_start
  bool estimator_fatal = true;                  // its death brings the deployment down
  std::vector<std::string> extra_processes;     // YAML process entries, already indented
};

class Watcher : public fw::Node {
 public:
  Watcher(fw::Context& ctx) : Node(ctx, "closed_loop_test") {
    subscribe<msg::GroundTruth>("ground_truth", [this](const msg::GroundTruth& g, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mu);
      auto& s = steps[g.header().stamp_ns()];
      s.truth = g;
      s.has_truth = true;
    });
    subscribe<msg::StateEstimate>("state_estimate", [this](const msg::StateEstimate& e, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mu);
      auto& s = steps[e.header().stamp_ns()];
      s.estimate = e;
      s.has_estimate = true;
    });
    subscribe<msg::ActuatorCommand>("actuator_command", [this](const msg::ActuatorCommand& c, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mu);
      auto& s = steps[c.header().stamp_ns()];
      s.command = c;
      s.has_command = true;
    });
    subscribe<msg::RobotMode>("robot_mode", [this](const msg::RobotMode& m, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mu);
      modes.push_back(m);
    });
  }
  std::mutex mu;
  std::map<std::int64_t, Sample> steps;
  std::vector<msg::RobotMode> modes;
};

inline std::string read_file(const std::string& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Writes the deployment, starts the launcher; the caller waits for `launcher` to exit.
class StackRun {
 public:
  explicit StackRun(const RunOptions& o) : o_(o) {
    dir_ = ascento::testing::make_temp_dir("closed-loop-" + o.name);
    std::ostringstream y;
    const char* stack_cfg = "[config/robot.yaml, config/controllers.yaml]";
    y << "deployment:\n  name: " << o.name << "\n  qos_variant: reliable\n  processes:\n";
    auto params = [&](const std::vector<std::string>& v) {
      std::string s = "      params:\n        supervisor.setpoint.enable_on_start: \"" +
                      std::string(o.operator_timeline.empty() && o.enable_without_operator ? "true" : "false") +
                      "\"\n";
      for (const auto& p : v) s += "        " + p + "\n";
      return s;
    };
    std::string after;
    if (o.composed) {
      y << "    - name: stack\n      executable: ascento_container\n      nodes: [estimator, lqr, supervisor]\n"
        << "      config: " << stack_cfg << "\n" << params(o.stack_params);
      after = "[stack";
    } else {
      for (const char* n : {"estimator", "lqr", "supervisor"}) {
        y << "    - name: " << n << "\n      executable: ascento_" << n << "\n      config: " << stack_cfg << "\n";
        if (std::string(n) == "estimator" && !o.estimator_fatal) y << "      fatal: false\n";
        if (std::string(n) == "supervisor") y << params(o.stack_params);
      }
      after = "[estimator, lqr, supervisor";
    }
    if (!o.operator_timeline.empty()) {
      std::ofstream(dir_ + "/operator.yaml") << "operator_script:\n  timeline: " << o.operator_timeline << "\n";
      y << "    - name: operator\n      executable: ascento_operator_script\n      args: [--sim-time]\n"
        << "      config: [" << dir_ << "/operator.yaml]\n";
      after += ", operator";
    }
    for (const auto& e : o.extra_processes) y << e;
    y << "    - name: simulator\n      executable: ascento_sim\n      after: " << after << "]\n"
      << "      ends_deployment: true\n"
      << "      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/flat.yaml, "
         "sim/initial_states.yaml]\n"
      << "      params:\n"
      << "        simulator.duration_s: \"" << o.duration_s << "\"\n"
      << "        simulator.seed: \"" << o.seed << "\"\n"
      << "        simulator.initial_state: " << o.initial_state << "\n"
      << "        simulator.lockstep.expect_readers.ground_truth: \"1\"\n"
      << "        simulator.lockstep.expect_readers.imu: \"1\"\n";
    for (const auto& p : o.sim_params) y << "        " << p << "\n";
    file_ = dir_ + "/deployment.yaml";
    std::ofstream(file_) << y.str();
  }

  // Starts the launcher and the in-test watcher; blocks until the deployment ends.
  int run(const std::function<void(StackRun&)>& during = {}) {
    fw::ContextOptions co{.process_name = "closed_loop_test", .domain_id = fw::resolve_domain_id()};
    co.qos_variant = "reliable";
    ctx_ = std::make_unique<fw::Context>(co);
    watcher_ = std::make_unique<Watcher>(*ctx_);
    watcher_->activate();
    launcher_.emplace(ascento::testing::ChildProcess::spawn(
        {ascento::testing::bin_path("ascento-launch"), file_, "--log-dir", dir_ + "/log", "--quiet"}));
    if (during) during(*this);
    const auto rc = launcher_->wait_for_exit(900);
    if (!rc) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    watcher_->shutdown();
    return *rc;
  }

  Watcher& watcher() { return *watcher_; }
  std::string log(const std::string& process) const { return read_file(dir_ + "/log/" + process + ".log"); }
  std::string launch_log() const { return read_file(dir_ + "/log/launch.log"); }
  // The simulator's final JSON figures.
  std::string figure(const std::string& key) const {
    std::smatch m;
    const std::string s = log("simulator");
    if (!std::regex_search(s, m, std::regex("\"" + key + "\": \"?([-0-9a-f.]+)"))) return "";
    return m[1];
  }
  // pid of a process from the launcher's log.
  pid_t pid_of(const std::string& process) const {
    std::smatch m;
    const std::string s = launch_log();
    if (!std::regex_search(s, m, std::regex("started " + process + " \\(pid ([0-9]+)\\)"))) return -1;
    return std::stoi(m[1]);
  }
  const std::string& dir() const { return dir_; }

 private:
  RunOptions o_;
  std::string dir_, file_;
  std::unique_ptr<fw::Context> ctx_;
  std::unique_ptr<Watcher> watcher_;
  std::optional<ascento::testing::ChildProcess> launcher_;
};

}  // namespace ascento::closed_loop
