// The supervisor node: binds the supervisor core to its topics.
//
// In:  state_estimate (drives the loop), ctrl/lqr, ctrl/jump, ctrl/recovery, operator_command,
//      heartbeat (IDL hashes of the peers), clock (sim steps, when a simulator runs).
// Out: actuator_command and setpoint (one each per answered step, stamped with the step),
//      robot_mode (on change, on a first rejection, every 100 steps).
// A timer thread bounds waiting on the wall clock (lockstep: seconds; real time: milliseconds)
// and, in real time, detects a silent estimator; the `rt` QoS variant's Deadline hook does too.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <thread>

#include "ascento/framework/registry.hpp"
#include "ascento/msg/actuator.h"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"
#include "ascento/msg/idl_info.hpp"
#include "ascento/msg/operator.h"
#include "ascento/msg/system.h"
#include "ascento/supervisor/supervisor.hpp"

namespace ascento::supervisor {
namespace {

namespace m = ascento::msg;

// The core's constants are the IDL's.
static_assert(static_cast<int>(Mode::kStartup) == m::MODE_STARTUP);
static_assert(static_cast<int>(Mode::kResting) == m::MODE_RESTING);
static_assert(static_cast<int>(Mode::kStandingUp) == m::MODE_STANDING_UP);
static_assert(static_cast<int>(Mode::kBalancing) == m::MODE_BALANCING);
static_assert(static_cast<int>(Mode::kJumping) == m::MODE_JUMPING);
static_assert(static_cast<int>(Mode::kSittingDown) == m::MODE_SITTING_DOWN);
static_assert(static_cast<int>(Mode::kSafeStop) == m::MODE_SAFE_STOP);
static_assert(static_cast<int>(Mode::kFault) == m::MODE_FAULT);
static_assert(static_cast<int>(Reason::kStartup) == m::REASON_STARTUP);
static_assert(static_cast<int>(Reason::kOperator) == m::REASON_OPERATOR);
static_assert(static_cast<int>(Reason::kRestingDetected) == m::REASON_RESTING_DETECTED);
static_assert(static_cast<int>(Reason::kUpright) == m::REASON_UPRIGHT);
static_assert(static_cast<int>(Reason::kManeuverDone) == m::REASON_MANEUVER_DONE);
static_assert(static_cast<int>(Reason::kManeuverAborted) == m::REASON_MANEUVER_ABORTED);
static_assert(static_cast<int>(Reason::kEstimateStale) == m::REASON_ESTIMATE_STALE);
static_assert(static_cast<int>(Reason::kProposalStale) == m::REASON_PROPOSAL_STALE);
static_assert(static_cast<int>(Reason::kTiltLimit) == m::REASON_TILT_LIMIT);
static_assert(static_cast<int>(Reason::kProposalInvalid) == m::REASON_PROPOSAL_INVALID);
static_assert(static_cast<int>(Reason::kIdlMismatch) == m::REASON_IDL_MISMATCH);
static_assert(static_cast<int>(Reason::kDisabled) == m::REASON_DISABLED);
static_assert(static_cast<int>(Reason::kNodeRequest) == m::REASON_NODE_REQUEST);
static_assert(kNodeRequestNone == m::NODE_REQUEST_NONE &&
              kNodeRequestSitDown == m::NODE_REQUEST_SIT_DOWN &&
              kNodeRequestSafeStop == m::NODE_REQUEST_SAFE_STOP);
static_assert(static_cast<int>(Controller::kSupervisor) == m::CONTROLLER_SUPERVISOR);
static_assert(static_cast<int>(Controller::kLqr) == m::CONTROLLER_LQR);
static_assert(static_cast<int>(Controller::kJump) == m::CONTROLLER_JUMP);
static_assert(static_cast<int>(Controller::kRecovery) == m::CONTROLLER_RECOVERY);
static_assert(kOwnWheels == m::OWN_WHEELS && kOwnHips == m::OWN_HIPS && kOwnBoth == m::OWN_BOTH);
static_assert(kHipPosition == m::HIP_MODE_POSITION && kHipImpedance == m::HIP_MODE_IMPEDANCE &&
              kHipDamping == m::HIP_MODE_DAMPING && kHipTorque == m::HIP_MODE_TORQUE);
static_assert(kWheelTorque == m::WHEEL_MODE_TORQUE && kWheelDamping == m::WHEEL_MODE_DAMPING &&
              kWheelDisabled == m::WHEEL_MODE_DISABLED);
static_assert(kJumpRetract == m::JUMP_PHASE_RETRACT && kJumpTrigger == m::JUMP_PHASE_TRIGGER &&
              kJumpExtract == m::JUMP_PHASE_EXTRACT && kJumpFlight == m::JUMP_PHASE_FLIGHT &&
              kJumpLand == m::JUMP_PHASE_LAND && kJumpDone == m::JUMP_PHASE_DONE &&
              kJumpAborted == m::JUMP_PHASE_ABORTED);
static_assert(kRecoveryRetract == m::RECOVERY_PHASE_RETRACT &&
              kRecoveryControlledExtraction == m::RECOVERY_PHASE_CONTROLLED_EXTRACTION &&
              kRecoveryApplyTorque == m::RECOVERY_PHASE_APPLY_TORQUE &&
              kRecoveryHandover == m::RECOVERY_PHASE_HANDOVER &&
              kRecoverySitDown == m::RECOVERY_PHASE_SIT_DOWN &&
              kRecoveryDone == m::RECOVERY_PHASE_DONE &&
              kRecoveryAborted == m::RECOVERY_PHASE_ABORTED);
static_assert(kLqrPhaseMax == m::LQR_PHASE_SATURATED);
static_assert(kRestingLaying == m::RESTING_LAYING && kRestingSitting == m::RESTING_SITTING &&
              kRestingPlanking == m::RESTING_PLANKING && kRestingSideways == m::RESTING_SIDEWAYS);
static_assert(kEstimateInitializing == m::ESTIMATE_STATUS_INITIALIZING);
static_assert(kRequestJump == m::REQUEST_JUMP && kRequestStandUp == m::REQUEST_STAND_UP &&
              kRequestSitDown == m::REQUEST_SIT_DOWN);
static_assert(kSourceOperator == m::SETPOINT_SOURCE_OPERATOR);

Targets to_core(const m::ActuatorTargets& t) {
  Targets o;
  o.wheel_mode = t.wheel_mode();
  o.wheel_torque_nm = t.wheel_torque_nm();
  o.wheel_damping_nm_s_rad = t.wheel_damping_nm_s_rad();
  o.hip_mode = t.hip_mode();
  o.hip_position_rad = t.hip_position_rad();
  o.hip_velocity_rad_s = t.hip_velocity_rad_s();
  o.hip_torque_ff_nm = t.hip_torque_ff_nm();
  o.hip_kp_nm_rad = t.hip_kp_nm_rad();
  o.hip_kd_nm_s_rad = t.hip_kd_nm_s_rad();
  return o;
}

void to_msg(const Targets& t, m::ActuatorTargets& o) {
  o.wheel_mode(t.wheel_mode);
  o.wheel_torque_nm(t.wheel_torque_nm);
  o.wheel_damping_nm_s_rad(t.wheel_damping_nm_s_rad);
  o.hip_mode(t.hip_mode);
  o.hip_position_rad(t.hip_position_rad);
  o.hip_velocity_rad_s(t.hip_velocity_rad_s);
  o.hip_torque_ff_nm(t.hip_torque_ff_nm);
  o.hip_kp_nm_rad(t.hip_kp_nm_rad);
  o.hip_kd_nm_s_rad(t.hip_kd_nm_s_rad);
}

class SupervisorNode final : public fw::Node, private Sink {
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
        core_(p.core, m::kIdlHash, *this),
        cmd_pub_(create_publisher<m::ActuatorCommand>("actuator_command")),
        sp_pub_(create_publisher<m::Setpoint>("setpoint")),
        mode_pub_(create_publisher<m::RobotMode>("robot_mode")) {
    subscribe<m::Heartbeat>("heartbeat", [this](const m::Heartbeat& hb, const fw::SampleMeta&) {
      core_.on_heartbeat(hb.header().source_id(), hb.idl_hash(), hb.request(),
                         hb.request_reason().c_str());
    });
    subscribe<m::OperatorCommand>("operator_command",
                                  [this](const m::OperatorCommand& c, const fw::SampleMeta&) {
                                    OperatorInput o;
                                    o.stamp_ns = c.header().stamp_ns();
                                    o.source_id = c.header().source_id();
                                    o.v_m_s = c.v_m_s();
                                    o.omega_rad_s = c.omega_rad_s();
                                    o.h_m = c.h_m();
                                    o.beta_rad = c.beta_rad();
                                    o.enable = c.enable();
                                    o.request = c.request();
                                    o.request_id = c.request_id();
                                    core_.on_operator(o);
                                    after_input();
                                  });
    const char* topics[kNumSlots] = {"ctrl/lqr", "ctrl/jump", "ctrl/recovery"};
    for (int s = 0; s < kNumSlots; ++s) {
      subscribe<m::ControlProposal>(topics[s],
                                    [this, s](const m::ControlProposal& c, const fw::SampleMeta&) {
                                      Proposal q;
                                      q.stamp_ns = c.header().stamp_ns();
                                      q.source_id = c.header().source_id();
                                      q.controller = c.controller();
                                      q.active = c.active();
                                      q.ownership = c.ownership();
                                      q.phase = c.phase();
                                      q.request_balance = c.request_balance();
                                      q.targets = to_core(c.targets());
                                      const auto rejected = core_.counters().rejected_proposals;
                                      core_.on_proposal(static_cast<Slot>(s), q);
                                      if (core_.counters().rejected_proposals != rejected)
                                        count_rejected_input();
                                      after_input();
                                    });
    }
    fw::SubscribeOptions est = fw::SubscribeOptions::loop_driver();
    est.on_deadline_missed = [this](const std::string&, std::uint32_t) {
      std::lock_guard<std::recursive_mutex> l(callback_mutex());
      if (!lockstep_ && !stop_.load()) wall_timeout();  // lockstep counts steps, not wall time
    };
    subscribe<m::StateEstimate>(
        "state_estimate",
        [this](const m::StateEstimate& s, const fw::SampleMeta&) {
          Estimate e;
          e.stamp_ns = s.header().stamp_ns();
          e.source_id = s.header().source_id();
          e.theta_rad = s.theta_rad();
          e.theta_dot_rad_s = s.theta_dot_rad_s();
          e.v_m_s = s.v_m_s();
          e.omega_rad_s = s.omega_rad_s();
          e.h_m = s.h_m();
          e.roll_rad = s.roll_rad();
          e.hip_position_rad = s.hip_position_rad();
          e.hip_velocity_rad_s = s.hip_velocity_rad_s();
          e.ground_contact = s.ground_contact();
          e.resting_position = s.resting_position();
          e.status = s.status();
          last_estimate_wall_ns_ = fw::monotonic_ns();
          core_.on_estimate(e);
          after_input();
        },
        est);
    subscribe<m::Clock>("clock", [this](const m::Clock& c, const fw::SampleMeta&) {
      lockstep_ = c.mode() == m::CLOCK_MODE_LOCKSTEP;
      if (auto* sc = context().sim_clock()) sc->update(c.header().stamp_ns());
      core_.on_clock(c.header().stamp_ns());
      after_input();
      // A new step started: a wait for its inputs starts now.
      if (core_.waiting()) wait_since_ns_ = fw::monotonic_ns();
    });
  }

  ~SupervisorNode() override {
    stop_.store(true);
    if (timer_.joinable()) timer_.join();
  }

 protected:
  void on_activate() override {
    last_estimate_wall_ns_ = fw::monotonic_ns();
    timer_ = std::thread([this] { run_timer(); });
  }

  // Safe stop is the default: the last word to the drives is the safe command.
  void on_shutdown() override {
    stop_.store(true);
    Targets safe;
    safe.wheel_mode = p_.core.safe_wheel_damping ? kWheelDamping : kWheelTorque;
    safe.wheel_damping_nm_s_rad =
        p_.core.safe_wheel_damping ? p_.core.safe_wheel_damping_nm_s_rad : 0;
    for (int i = 0; i < 2; ++i) {
      safe.hip_mode[i] = kHipDamping;
      safe.hip_kd_nm_s_rad[i] = p_.core.safe_hip_damping_nm_s_rad;
    }
    cmd_.header().stamp_ns(core_.last_answered_ns() + 1);
    to_msg(safe, cmd_.targets());
    cmd_.mode(m::MODE_SAFE_STOP);
    cmd_pub_.publish(cmd_);
  }

 private:
  // Sink: what the core decided.
  void on_step(const StepOutput& out) override {
    // The setpoint first: a lockstep simulator starts step k+1 on the command, and the LQR's
    // step k+1 uses this setpoint, so it must be on its way before the command is.
    sp_.header().stamp_ns(out.setpoint.stamp_ns);
    sp_.v_m_s(out.setpoint.v_m_s);
    sp_.omega_rad_s(out.setpoint.omega_rad_s);
    sp_.h_m(out.setpoint.h_m);
    sp_.beta_rad(out.setpoint.beta_rad);
    sp_.enabled(out.setpoint.enabled);
    sp_.source(out.setpoint.source);
    sp_pub_.publish(sp_);
    cmd_.header().stamp_ns(out.stamp_ns);
    to_msg(out.command, cmd_.targets());
    cmd_.mode(static_cast<std::uint8_t>(out.mode));
    if (!cmd_pub_.publish(cmd_)) log_line("actuator_command: write refused by DDS");
  }
  void on_mode(const ModeReport& r) override {
    mode_.header().stamp_ns(r.stamp_ns);
    mode_.mode(static_cast<std::uint8_t>(r.mode));
    mode_.phase(r.phase);
    mode_.wheel_owner(static_cast<std::uint8_t>(r.wheel_owner));
    mode_.hip_owner(static_cast<std::uint8_t>(r.hip_owner));
    mode_.resting_position(r.resting_position);
    mode_.reason(static_cast<std::uint16_t>(r.reason));
    mode_.rejected_proposals(r.rejected_proposals);
    mode_.safety_trips(r.safety_trips);
    mode_.detail(r.detail.data());
    mode_pub_.publish(mode_);
  }
  void on_log(const char* line) override { log_line(line); }

  void log_line(const char* line) {
    std::fprintf(stderr, "[%s] %s\n", name().c_str(), line);
    std::fflush(stderr);
  }

  // Called under the callback mutex after every input: starts the wall clock of a wait.
  void after_input() {
    const bool w = core_.waiting();
    if (w && !was_waiting_) wait_since_ns_ = fw::monotonic_ns();
    was_waiting_ = w;
  }

  void wall_timeout() {
    core_.on_wall_timeout(clock().now_ns());
    after_input();
  }

  void run_timer() {
    while (!stop_.load()) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      std::lock_guard<std::recursive_mutex> l(callback_mutex());
      if (stop_.load()) break;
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
  }

  Params p_;
  Supervisor core_;
  fw::Publisher<m::ActuatorCommand>& cmd_pub_;
  fw::Publisher<m::Setpoint>& sp_pub_;
  fw::Publisher<m::RobotMode>& mode_pub_;
  m::ActuatorCommand cmd_;
  m::Setpoint sp_;
  m::RobotMode mode_;
  bool lockstep_ = false;
  bool was_waiting_ = false;
  std::int64_t wait_since_ns_ = 0;
  std::int64_t last_estimate_wall_ns_ = 0;
  std::atomic<bool> stop_{false};
  std::thread timer_;
};

}  // namespace

ASCENTO_REGISTER_NODE(SupervisorNode, "supervisor",
                      "mode manager: fuses proposals per step, owns actuator_command");

}  // namespace ascento::supervisor
