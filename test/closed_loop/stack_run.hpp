// A closed-loop run of the stack against the simulator, started by the launcher, watched from
// the test process over DDS (ground truth, estimates, commands, modes), for the closed-loop tests
// of the estimator, the supervisor and the controllers. The run's deployment is a committed base
// (config/deployments: base_deployment()) with the run's overlay (run_overlay(),
// launch/overlay.hpp), as the scenario runner makes its own.
#pragma once

#include <signal.h>

#include <fstream>
#include <map>
#include <mutex>
#include <regex>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/launch/overlay.hpp"
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"

namespace ascento::closed_loop {

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;
namespace launch = ascento::launch;

struct Sample {
  data::GroundTruth truth;
  data::StateEstimate estimate;
  data::ActuatorCommand command;
  bool has_truth = false, has_estimate = false, has_command = false;
};

// A `jump_params` sample the test publishes (state QoS: transient local, so the jump node gets it
// whenever it joins), as an operator client would.
struct JumpParamsOption {
  bool publish = false;
  data::JumpPreset preset = data::JumpPreset::kOnSpot;
  double height_m = 0;
  double forward_velocity_m_s = 0;
  double trigger_distance_m = 0;
};

struct RunOptions {
  std::string name = "run";
  bool composed = false;  // the components in one container process
  double duration_s = 10;
  std::string initial_state = "standing";
  std::uint64_t seed = 1;
  launch::ParamList sim_params;         // {key, value}: -p on the simulator process
  launch::ParamList stack_params;       // {section.key, value}: to the process hosting the section
  std::string operator_timeline;        // YAML flow sequence; empty: no operator
  bool enable_without_operator = true;  // supervisor.setpoint.enable_on_start
  bool estimator_fatal = true;          // its death brings the deployment down
  std::vector<YAML::Node> extra_processes;  // process entries; the simulator does not wait
  // The maneuver controllers (jump, recovery) deployed too, each its own process (or node of the
  // container when composed); the supervisor then waits for their proposals every step.
  bool maneuvers = false;
  std::string world = "flat";  // sim/worlds/<world>.yaml
  JumpParamsOption jump_params;
};

// The committed deployment a run starts from: with the maneuver controllers or the balancing
// stack alone, the components one process each or composed into one container.
inline std::string base_deployment(const RunOptions& o) {
  if (o.maneuvers)
    return o.composed ? "config/deployments/sim-composed.yaml" : "config/deployments/sim.yaml";
  return o.composed ? "config/deployments/sim-balance-composed.yaml"
                    : "config/deployments/sim-balance.yaml";
}

// What a run changes in its base deployment (launch/overlay.hpp): the simulator's settings, the
// supervisor enabled without an operator, the scripted operator, the extra processes.
inline launch::DeploymentOverlay run_overlay(const RunOptions& o) {
  launch::DeploymentOverlay d;
  d.base = base_deployment(o);
  d.name = o.name;
  const bool enable = o.operator_timeline.empty() && o.enable_without_operator;
  d.params = {{"supervisor.setpoint.enable_on_start", enable ? "true" : "false"}};
  d.params.insert(d.params.end(), o.stack_params.begin(), o.stack_params.end());
  if (!o.estimator_fatal)
    d.non_fatal.push_back({"estimator", {"test/closed_loop/stack_run.hpp", "estimator_fatal"}});
  for (const auto& e : o.extra_processes) d.processes.push_back({e, false});
  if (!o.operator_timeline.empty()) d.operator_script["timeline"] = YAML::Load(o.operator_timeline);
  launch::LockstepSimulator& sim = d.simulator;
  sim.seed = o.seed;
  sim.initial_state = o.initial_state;
  sim.duration_s = o.duration_s;
  sim.world_file = "sim/worlds/" + o.world + ".yaml";
  // The test's watcher reads the ground truth: step 0 waits for it too.
  sim.extra_readers[std::string(topics::kGroundTruth.name)] = 1;
  sim.params = o.sim_params;
  sim.ends_deployment = true;
  d.note = "Written by a closed-loop test (test/closed_loop/stack_run.hpp) for one run.";
  return d;
}

class Watcher : public fw::Node {
 public:
  Watcher(fw::Context& ctx) : Node(ctx, "closed_loop_test") {
    keep_per_step(topics::kGroundTruth, &Sample::truth, &Sample::has_truth);
    keep_per_step(topics::kStateEstimate, &Sample::estimate, &Sample::has_estimate);
    keep_per_step(topics::kActuatorCommand, &Sample::command, &Sample::has_command);
    subscribe(topics::kRobotMode, [this](const data::RobotMode& m, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mu);
      modes.push_back(m);
    });
    subscribe(topics::kManeuverStatus,
              [this](const data::ManeuverStatus& m, const fw::SampleMeta&) {
                std::lock_guard<std::mutex> l(mu);
                maneuvers.push_back(m);
              });
  }
  std::mutex mu;
  std::map<std::int64_t, Sample> steps;
  std::vector<data::RobotMode> modes;
  std::vector<data::ManeuverStatus> maneuvers;
  fw::Publisher<data::JumpParams>& jump_params_publisher() {
    if (jump_params_ == nullptr) jump_params_ = &create_publisher(topics::kJumpParams);
    return *jump_params_;
  }

 private:
  // Each sample of `topic` into steps[its stamp].
  template <class T>
  void keep_per_step(const data::Topic<T>& topic, T Sample::*value, bool Sample::*has) {
    subscribe(topic, [this, value, has](const T& m, const fw::SampleMeta&) {
      std::lock_guard<std::mutex> l(mu);
      Sample& s = steps[m.header.stamp_ns];
      s.*value = m;
      s.*has = true;
    });
  }

  fw::Publisher<data::JumpParams>* jump_params_ = nullptr;
};

// Writes the run's deployment (its base and overlay) into a temporary folder; run() launches it.
class StackRun {
 public:
  explicit StackRun(const RunOptions& o) : o_(o) {
    dir_ = ascento::testing::make_temp_dir("closed-loop-" + o.name);
    file_ =
        launch::write_overlaid_deployment(run_overlay(o), ascento::testing::source_path(""), dir_)
            .file;
  }

  // Starts the launcher and the in-test watcher; blocks until the deployment ends.
  int run(const std::function<void(StackRun&)>& during = {}) {
    fw::ContextOptions co{.process_name = "closed_loop_test", .domain_id = fw::resolve_domain_id()};
    co.qos_variant = "reliable";
    ctx_ = std::make_unique<fw::Context>(co);
    watcher_ = std::make_unique<Watcher>(*ctx_);
    if (o_.jump_params.publish) {
      auto& pub = watcher_->jump_params_publisher();
      data::JumpParams j;
      j.preset = o_.jump_params.preset;
      j.height_m = o_.jump_params.height_m;
      j.forward_velocity_m_s = o_.jump_params.forward_velocity_m_s;
      j.trigger_distance_m = o_.jump_params.trigger_distance_m;
      pub.publish(j);
    }
    watcher_->activate();
    launcher_.emplace(
        ascento::testing::ChildProcess::spawn({ascento::testing::bin_path("ascento-launch"), file_,
                                               "--log-dir", dir_ + "/log", "--quiet"}));
    if (during) during(*this);
    const auto rc = launcher_->wait_for_exit(900);
    if (!rc) return -1;
    std::this_thread::sleep_for(std::chrono::milliseconds(200));
    watcher_->shutdown();
    return *rc;
  }

  Watcher& watcher() { return *watcher_; }
  std::string log(const std::string& process) const {
    return process::read_text_file(dir_ + "/log/" + process + ".log");
  }
  std::string launch_log() const { return process::read_text_file(dir_ + "/log/launch.log"); }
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
    if (!std::regex_search(s, m, std::regex("started " + process + " \\(pid ([0-9]+)\\)")))
      return -1;
    return std::stoi(m[1]);
  }
  const std::string& dir() const { return dir_; }
  // One line per step (ground truth, estimate, command) in dir()/trace.csv, to look at a failed
  // run; returns the path. The caller holds watcher().mu.
  std::string write_trace() const {
    std::string path = dir_ + "/trace.csv";
    std::ofstream f(path);
    f << "t_s,mode,theta,theta_est,theta_dot,v,v_est,x,axle_z,h,q0,q1,q0_est,tau0_est,tau1_est,"
         "contact_l,"
         "contact_r,body_contact,contact_est,resting_est,wheel_tau0,hip_mode0,hip_q_ref0,hip_ff0\n";
    for (const auto& [t, s] : watcher_->steps) {
      if (!s.has_truth) continue;
      const auto& g = s.truth;
      const auto& e = s.estimate;
      const auto& c = s.command.targets;
      f << t / 1e9 << ',' << int(s.has_command ? s.command.mode : 255) << ',' << g.theta_rad << ','
        << e.theta_rad << ',' << g.theta_dot_rad_s << ',' << g.v_m_s << ',' << e.v_m_s << ','
        << g.axle_midpoint_m[0] << ',' << g.axle_midpoint_m[2] << ',' << g.h_m << ','
        << g.hip_position_rad[0] << ',' << g.hip_position_rad[1] << ',' << e.hip_position_rad[0]
        << ',' << e.hip_torque_nm[0] << ',' << e.hip_torque_nm[1] << ',' << g.wheel_contact[0]
        << ',' << g.wheel_contact[1] << ',' << g.body_contact << ',' << e.ground_contact << ','
        << int(e.resting_position) << ',' << c.wheel_torque_nm[0] << ',' << int(c.hip_mode[0])
        << ',' << c.hip_position_rad[0] << ',' << c.hip_torque_ff_nm[0] << '\n';
    }
    return path;
  }

 private:
  RunOptions o_;
  std::string dir_, file_;
  std::unique_ptr<fw::Context> ctx_;
  std::unique_ptr<Watcher> watcher_;
  std::optional<ascento::testing::ChildProcess> launcher_;
};

}  // namespace ascento::closed_loop
