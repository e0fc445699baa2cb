// The recovery node: one `ctrl/recovery` proposal per `state_estimate`, stamped with the
// estimate's stamp, active only while a stand-up or sit-down runs; a `maneuver_status` sample at
// each phase change. Inputs: `state_estimate` (drives the loop; its resting position chooses the
// stand-up), `robot_mode` (a maneuver starts when the mode becomes STANDING_UP or SITTING_DOWN).
// The core runs on the estimate's receive thread, as in the LQR node.
#include "ascento/framework/registry.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"
#include "ascento/recovery/recovery_controller.hpp"

namespace ascento::recovery {

static_assert(static_cast<int>(Phase::kRetract) == msg::RECOVERY_PHASE_RETRACT);
static_assert(static_cast<int>(Phase::kControlledExtraction) ==
              msg::RECOVERY_PHASE_CONTROLLED_EXTRACTION);
static_assert(static_cast<int>(Phase::kApplyTorque) == msg::RECOVERY_PHASE_APPLY_TORQUE);
static_assert(static_cast<int>(Phase::kHandover) == msg::RECOVERY_PHASE_HANDOVER);
static_assert(static_cast<int>(Phase::kSitDown) == msg::RECOVERY_PHASE_SIT_DOWN);
static_assert(static_cast<int>(Phase::kDone) == msg::RECOVERY_PHASE_DONE);
static_assert(static_cast<int>(Phase::kAborted) == msg::RECOVERY_PHASE_ABORTED);
static_assert(static_cast<int>(Resting::kLaying) == msg::RESTING_LAYING &&
              static_cast<int>(Resting::kSitting) == msg::RESTING_SITTING &&
              static_cast<int>(Resting::kPlanking) == msg::RESTING_PLANKING &&
              static_cast<int>(Resting::kSideways) == msg::RESTING_SIDEWAYS);
static_assert(static_cast<int>(Maneuver::kStandUp) == msg::MANEUVER_STAND_UP &&
              static_cast<int>(Maneuver::kSitDown) == msg::MANEUVER_SIT_DOWN);
static_assert(static_cast<int>(Result::kRefused) == msg::MANEUVER_RESULT_REFUSED &&
              static_cast<int>(Result::kSucceeded) == msg::MANEUVER_RESULT_SUCCEEDED);
static_assert(kModeBalancing == msg::MODE_BALANCING && kModeStandingUp == msg::MODE_STANDING_UP &&
              kModeSittingDown == msg::MODE_SITTING_DOWN);
static_assert(kOwnBoth == msg::OWN_BOTH && kWheelTorque == msg::WHEEL_MODE_TORQUE &&
              kWheelDamping == msg::WHEEL_MODE_DAMPING &&
              kHipImpedance == msg::HIP_MODE_IMPEDANCE);

namespace {

class RecoveryNode final : public fw::Node {
 public:
  struct Params {
    model::RobotParams robot;
    RecoveryConfig config;
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.robot = model::load_robot_params(tree.section("robot"));
    p.config = load_recovery_config(tree.section(name == "recovery" ? "recovery" : name), p.robot);
    return p;
  }

  RecoveryNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        core_(p.robot, p.config),
        out_(create_publisher<msg::ControlProposal>("ctrl/recovery")),
        status_out_(create_publisher<msg::ManeuverStatus>("maneuver_status")) {
    subscribe<msg::RobotMode>(
        "robot_mode", [this](const msg::RobotMode& m, const fw::SampleMeta&) { mode_ = m.mode(); });
    subscribe<msg::StateEstimate>(
        "state_estimate", [this](const msg::StateEstimate& e, const fw::SampleMeta&) { step(e); },
        fw::SubscribeOptions::loop_driver());
    proposal_.controller(msg::CONTROLLER_RECOVERY);
  }

 private:
  void step(const msg::StateEstimate& e) {
    RecoveryInput in;
    in.stamp_ns = e.header().stamp_ns();
    in.mode = mode_;
    in.theta_rad = e.theta_rad();
    in.theta_dot_rad_s = e.theta_dot_rad_s();
    in.v_m_s = e.v_m_s();
    in.roll_rad = e.roll_rad();
    for (int i = 0; i < 2; ++i) {
      in.hip_position_rad[i] = e.hip_position_rad()[i];
      in.hip_velocity_rad_s[i] = e.hip_velocity_rad_s()[i];
    }
    // An unknown code is taken as no resting position (refused unless upright).
    in.resting = e.resting_position() <= msg::RESTING_SIDEWAYS
                     ? static_cast<Resting>(e.resting_position())
                     : Resting::kNone;
    const RecoveryOutput o = core_.update(in);

    const Proposal& p = o.proposal;
    proposal_.header().stamp_ns(in.stamp_ns);
    proposal_.active(p.active);
    proposal_.ownership(p.ownership);
    proposal_.phase(static_cast<std::uint8_t>(p.phase));
    proposal_.request_balance(p.request_balance);
    auto& t = proposal_.targets();
    t.wheel_mode(p.targets.wheel_mode);
    t.wheel_torque_nm(p.targets.wheel_torque_nm);
    t.wheel_damping_nm_s_rad(p.targets.wheel_damping_nm_s_rad);
    t.hip_mode(p.targets.hip_mode);
    t.hip_position_rad(p.targets.hip_position_rad);
    t.hip_velocity_rad_s(p.targets.hip_velocity_rad_s);
    t.hip_torque_ff_nm(p.targets.hip_torque_ff_nm);
    t.hip_kp_nm_rad(p.targets.hip_kp_nm_rad);
    t.hip_kd_nm_s_rad(p.targets.hip_kd_nm_s_rad);
    out_.publish(proposal_);

    if (o.has_status) {
      status_.header().stamp_ns(o.status.stamp_ns);
      status_.maneuver(static_cast<std::uint8_t>(o.status.maneuver));
      status_.phase(static_cast<std::uint8_t>(o.status.phase));
      status_.previous_phase(static_cast<std::uint8_t>(o.status.previous_phase));
      status_.result(static_cast<std::uint8_t>(o.status.result));
      status_.value(o.status.value);
      status_.detail(o.status.detail.data());
      status_out_.publish(status_);
    }
  }

  RecoveryController core_;
  fw::Publisher<msg::ControlProposal>& out_;
  fw::Publisher<msg::ManeuverStatus>& status_out_;
  std::uint8_t mode_ = msg::MODE_STARTUP;
  msg::ControlProposal proposal_;
  msg::ManeuverStatus status_;
};

}  // namespace

ASCENTO_REGISTER_NODE(
    RecoveryNode, "recovery",
    "fall recovery: ctrl/recovery and maneuver_status from state_estimate and robot_mode");

}  // namespace ascento::recovery
