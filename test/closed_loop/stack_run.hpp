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
#include "ascento/testing/process.hpp"
#include "ascento/topics.hpp"

namespace ascento::closed_loop {

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;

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
  std::vector<std::string> sim_params;       // "key: value" lines for the simulator process
  std::vector<std::string> stack_params;     // for every component process
  std::string operator_timeline;             // YAML flow sequence; empty: no operator
  bool enable_without_operator = true;       // supervisor.setpoint.enable_on_start
  bool estimator_fatal = true;               // its death brings the deployment down
  std::vector<std::string> extra_processes;  // YAML process entries, already indented
  // The maneuver controllers (jump, recovery) deployed too, each its own process (or node of the
  // container when composed); the supervisor then waits for their proposals every step.
  bool maneuvers = false;
  std::string world = "flat";  // sim/worlds/<world>.yaml
  JumpParamsOption jump_params;
};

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

// Writes the deployment, starts the launcher; the caller waits for `launcher` to exit.
class StackRun {
 public:
  explicit StackRun(const RunOptions& o) : o_(o) {
    dir_ = ascento::testing::make_temp_dir("closed-loop-" + o.name);
    std::ostringstream y;
    const std::string stack_cfg =
        o.maneuvers && o.composed
            ? "[config/robot.yaml, config/controllers.yaml, config/jump.yaml, config/recovery.yaml]"
            : "[config/robot.yaml, config/controllers.yaml]";
    y << "deployment:\n  name: " << o.name << "\n  qos_variant: reliable\n  processes:\n";
    auto params = [&](const std::vector<std::string>& v) {
      std::string s =
          "      params:\n        supervisor.setpoint.enable_on_start: \"" +
          std::string(o.operator_timeline.empty() && o.enable_without_operator ? "true" : "false") +
          "\"\n";
      if (o.maneuvers) {
        s += "        supervisor.fusion.wait_for_jump: \"true\"\n";
        s += "        supervisor.fusion.wait_for_recovery: \"true\"\n";
      }
      for (const auto& p : v) s += "        " + p + "\n";
      return s;
    };
    std::string after;
    if (o.composed) {
      y << "    - name: stack\n      executable: ascento_container\n      nodes: [estimator, lqr, "
           "supervisor"
        << (o.maneuvers ? ", jump, recovery" : "") << "]\n"
        << "      config: " << stack_cfg << "\n"
        << params(o.stack_params);
      after = "[stack";
    } else {
      for (const char* n : {"estimator", "lqr", "supervisor"}) {
        y << "    - name: " << n << "\n      executable: ascento_" << n
          << "\n      config: " << stack_cfg << "\n";
        if (std::string(n) == "estimator" && !o.estimator_fatal) y << "      fatal: false\n";
        if (std::string(n) == "supervisor") y << params(o.stack_params);
      }
      after = "[estimator, lqr, supervisor";
      if (o.maneuvers) {
        for (const char* n : {"jump", "recovery"}) {
          y << "    - name: " << n << "\n      executable: ascento_" << n
            << "\n      config: [config/robot.yaml, config/" << n << ".yaml]\n";
        }
        after += ", jump, recovery";
      }
    }
    if (!o.operator_timeline.empty()) {
      std::ofstream(dir_ + "/operator.yaml")
          << "operator_script:\n  timeline: " << o.operator_timeline << "\n";
      y << "    - name: operator\n      executable: ascento_operator_script\n      args: "
           "[--sim-time]\n"
        << "      config: [" << dir_ << "/operator.yaml]\n";
      after += ", operator";
    }
    for (const auto& e : o.extra_processes) y << e;
    y << "    - name: simulator\n      executable: ascento_sim\n      after: " << after << "]\n"
      << "      ends_deployment: true\n"
      << "      config: [config/robot.yaml, config/sim.yaml, config/simulator.yaml, sim/worlds/"
      << o.world << ".yaml, sim/initial_states.yaml]\n"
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
    const std::string path = dir_ + "/trace.csv";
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
