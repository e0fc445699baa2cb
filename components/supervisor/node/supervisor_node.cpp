// The supervisor node: binds the supervisor core to its topics.
//
// In:  state_estimate (drives the loop), ctrl/lqr, ctrl/jump, ctrl/recovery, operator_command,
//      heartbeat (IDL hashes of the peers), clock (sim steps, when a simulator runs).
// Out: actuator_command and setpoint (one each per answered step, stamped with the step),
//      robot_mode (on change, on a first rejection, every 100 steps).
// A wall timer (fw::Node::start_wall_timer) bounds waiting on the wall clock (lockstep: seconds;
// real time: milliseconds) and, in real time, detects a silent estimator; the `rt` QoS variant's
// Deadline hook does too.
#include <chrono>
#include <cstdio>

#include "ascento/framework/registry.hpp"
#include "ascento/msg/idl_info.hpp"
#include "ascento/supervisor/supervisor.hpp"
#include "ascento/topics.hpp"

namespace ascento::supervisor {
namespace {

class SupervisorNode final : public fw::Node {
 public:
  struct Params {
    SupervisorParams core;
  };

  // The section named like the node if there is one, else `supervisor`; needs `robot` too.
  static Params load_params(const params::Tree& tree, const std::string& name) {
    return Params{load_supervisor_params(tree, tree.has_section(name) ? name : "supervisor")};
  }

  SupervisorNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        p_(p),
        core_(p.core, msg::kIdlHash),
        cmd_pub_(create_publisher(topics::kActuatorCommand)),
        sp_pub_(create_publisher(topics::kSetpoint)),
        mode_pub_(create_publisher(topics::kRobotMode)) {
    subscribe(topics::kHeartbeat, [this](const data::Heartbeat& hb, const fw::SampleMeta&) {
      put(core_.on_heartbeat(hb));
    });
    // The source of a command, for the one-in-control rule: the writer's DDS participant (no
    // header can forge it) and the node within that process (header.source_id).
    subscribe(topics::kOperatorCommand,
              [this](const data::OperatorCommand& c, const fw::SampleMeta& m) {
                const std::uint64_t source =
                    m.participant ^ (std::uint64_t{c.header.source_id} * 0x9E3779B97F4A7C15ULL);
                put(core_.on_operator(c, source));
                after_input();
              });
    const data::Topic<data::ControlProposal> proposals[kNumSlots] = {
        topics::kCtrlLqr, topics::kCtrlJump, topics::kCtrlRecovery};
    for (int s = 0; s < kNumSlots; ++s) {
      subscribe(proposals[s], [this, s](const data::ControlProposal& c, const fw::SampleMeta&) {
        const auto rejected = core_.counters().rejected_proposals;
        put(core_.on_proposal(static_cast<Slot>(s), c));
        if (core_.counters().rejected_proposals != rejected) count_rejected_input();
        after_input();
      });
    }
    fw::SubscribeOptions est = fw::SubscribeOptions::loop_driver();
    est.on_deadline_missed = [this](const std::string&, std::uint32_t) {
      // Under the callback gate, as every callback. Lockstep counts steps, not wall time; a
      // stopping node has said its last word.
      if (!lockstep_ && state() == data::NodeState::kActive) wall_timeout();
    };
    subscribe(
        topics::kStateEstimate,
        [this](const data::StateEstimate& e, const fw::SampleMeta&) {
          last_estimate_wall_ns_ = fw::monotonic_ns();
          put(core_.on_estimate(e));
          after_input();
        },
        est);
    subscribe(topics::kClock, [this](const data::Clock& c, const fw::SampleMeta&) {
      lockstep_ = c.mode == data::ClockMode::kLockstep;
      if (auto* sc = context().sim_clock()) sc->update(c.header.stamp_ns);
      put(core_.on_clock(c.header.stamp_ns, lockstep_));
      after_input();
      // A new step started: a wait for its inputs starts now.
      if (core_.waiting()) wait_since_ns_ = fw::monotonic_ns();
    });
  }

 protected:
  void on_activate() override {
    last_estimate_wall_ns_ = fw::monotonic_ns();
    start_wall_timer("watchdog", std::chrono::milliseconds(2), [this] { check_wall_time(); });
  }

  // Safe stop is the default: the last word to the drives is the safe command.
  void on_shutdown() override {
    data::ActuatorCommand safe = core_.shutdown_command();
    cmd_pub_.publish(safe);
  }

 private:
  // What the core decided on an input, published in the order it was decided.
  void put(const Output& out) {
    for (const Publication& p : out.publications()) {
      if (p.kind == Publication::Kind::kStep) {
        // The setpoint first: a lockstep simulator starts step k+1 on the command, and the LQR's
        // step k+1 uses this setpoint, so it must be on its way before the command is.
        sp_ = p.step.setpoint;
        sp_pub_.publish(sp_);
        cmd_ = p.step.command;
        if (!cmd_pub_.publish(cmd_)) log_line("actuator_command: write refused by DDS");
      } else {
        mode_ = p.mode;
        mode_pub_.publish(mode_);
      }
    }
    for (const Output::Line& line : out.lines()) log_line(line.data());
    if (out.dropped() != 0) log_line("supervisor output full: entries dropped");
  }

  void log_line(const char* line) {
    std::fprintf(stderr, "[%s] %s\n", name().c_str(), line);
    std::fflush(stderr);
  }

  // Called under the callback gate after every input: starts the wall clock of a wait.
  void after_input() {
    const bool w = core_.waiting();
    if (w && !was_waiting_) wait_since_ns_ = fw::monotonic_ns();
    was_waiting_ = w;
  }

  void wall_timeout() {
    put(core_.on_wall_timeout(clock().now_ns()));
    after_input();
  }

  // Every 2 ms under the callback gate (start_wall_timer).
  void check_wall_time() {
    const std::int64_t now = fw::monotonic_ns();
    const double bound_s = lockstep_ ? p_.core.lockstep_timeout_s : p_.core.realtime_timeout_s;
    const auto bound_ns = static_cast<std::int64_t>(bound_s * 1e9);
    if (core_.waiting() && now - wait_since_ns_ > bound_ns) {
      wall_timeout();
    } else if (!lockstep_ && core_.has_estimate() && now - last_estimate_wall_ns_ > bound_ns) {
      // Real time: the estimator went silent. Re-arms, so the safe command repeats every bound.
      last_estimate_wall_ns_ = now;
      wall_timeout();
    }
  }

  Params p_;
  Supervisor core_;
  fw::Publisher<data::ActuatorCommand>& cmd_pub_;
  fw::Publisher<data::Setpoint>& sp_pub_;
  fw::Publisher<data::RobotMode>& mode_pub_;
  data::ActuatorCommand cmd_;
  data::Setpoint sp_;
  data::RobotMode mode_;
  bool lockstep_ = false;
  bool was_waiting_ = false;
  std::int64_t wait_since_ns_ = 0;
  std::int64_t last_estimate_wall_ns_ = 0;
};

}  // namespace

ASCENTO_REGISTER_NODE(SupervisorNode, "supervisor",
                      "mode manager: fuses proposals per step, owns actuator_command");

}  // namespace ascento::supervisor
