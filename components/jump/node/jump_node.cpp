// The jump node: one `ctrl/jump` proposal per `state_estimate`, stamped with the estimate's
// stamp, active only while the jump runs; a `maneuver_status` sample at each phase change.
//
// Inputs: `state_estimate` (drives the loop), `robot_mode` (the jump starts when the mode becomes
// JUMPING), `jump_params` (the latest sample; invalid ones are refused and counted), `tof` (the
// latest sample, used while no older than jump.trigger.tof_max_age_s against the estimate's stamp).
// The core runs on the estimate's receive thread, as the LQR node does: an update takes well under
// a microsecond.
#include <algorithm>
#include <cmath>
#include <cstring>

#include "ascento/framework/registry.hpp"
#include "ascento/jump/jump_controller.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"
#include "ascento/msg/operator.h"
#include "ascento/msg/sensors.h"

namespace ascento::jump {

static_assert(static_cast<int>(Phase::kIdle) == msg::JUMP_PHASE_IDLE);
static_assert(static_cast<int>(Phase::kRetract) == msg::JUMP_PHASE_RETRACT);
static_assert(static_cast<int>(Phase::kTrigger) == msg::JUMP_PHASE_TRIGGER);
static_assert(static_cast<int>(Phase::kExtract) == msg::JUMP_PHASE_EXTRACT);
static_assert(static_cast<int>(Phase::kFlight) == msg::JUMP_PHASE_FLIGHT);
static_assert(static_cast<int>(Phase::kLand) == msg::JUMP_PHASE_LAND);
static_assert(static_cast<int>(Phase::kDone) == msg::JUMP_PHASE_DONE);
static_assert(static_cast<int>(Phase::kAborted) == msg::JUMP_PHASE_ABORTED);
static_assert(kModeBalancing == msg::MODE_BALANCING && kModeJumping == msg::MODE_JUMPING);
static_assert(kOwnNone == msg::OWN_NONE && kOwnHips == msg::OWN_HIPS);
static_assert(kHipDisabled == msg::HIP_MODE_DISABLED && kHipTorque == msg::HIP_MODE_TORQUE &&
              kHipImpedance == msg::HIP_MODE_IMPEDANCE &&
              kWheelDisabled == msg::WHEEL_MODE_DISABLED);
static_assert(kManeuverJump == msg::MANEUVER_JUMP);
static_assert(static_cast<int>(Result::kRefused) == msg::MANEUVER_RESULT_REFUSED &&
              static_cast<int>(Result::kAborted) == msg::MANEUVER_RESULT_ABORTED &&
              static_cast<int>(Result::kSucceeded) == msg::MANEUVER_RESULT_SUCCEEDED);
static_assert(static_cast<int>(Preset::kOntoStep) == msg::JUMP_PRESET_ONTO_STEP);

namespace {

class JumpNode final : public fw::Node {
 public:
  struct Params {
    model::RobotParams robot;
    JumpConfig config;
  };

  static Params load_params(const params::Tree& tree, const std::string& name) {
    Params p;
    p.robot = model::load_robot_params(tree.section("robot"));
    p.config = load_jump_config(tree.section(name == "jump" ? "jump" : name), p.robot);
    return p;
  }

  JumpNode(fw::Context& ctx, std::string name, const Params& p)
      : Node(ctx, std::move(name)),
        core_(p.robot, p.config),
        tof_max_age_ns_(static_cast<std::int64_t>(p.config.tof_max_age_s * 1e9)),
        out_(create_publisher<msg::ControlProposal>("ctrl/jump")),
        status_out_(create_publisher<msg::ManeuverStatus>("maneuver_status")) {
    subscribe<msg::RobotMode>(
        "robot_mode", [this](const msg::RobotMode& m, const fw::SampleMeta&) { mode_ = m.mode(); });
    subscribe<msg::JumpParams>("jump_params",
                               [this](const msg::JumpParams& j, const fw::SampleMeta&) {
                                 JumpRequest r;
                                 r.preset = static_cast<Preset>(j.preset());
                                 r.height_m = j.height_m();
                                 r.forward_velocity_m_s = j.forward_velocity_m_s();
                                 r.trigger_distance_m = j.trigger_distance_m();
                                 if (!core_.set_request(r)) count_rejected_input();
                               });
    subscribe<msg::Tof>("tof", [this](const msg::Tof& t, const fw::SampleMeta&) {
      float nearest = 0;
      bool any = false;
      const int n = std::min<int>(t.num_sensors(), msg::TOF_MAX_SENSORS);
      for (int i = 0; i < n; ++i) {
        const float d = t.distance_m()[i];
        if ((t.valid_mask() >> i & 1) && std::isfinite(d) && d >= 0 && (!any || d < nearest)) {
          nearest = d;
          any = true;
        }
      }
      tof_valid_ = any;
      tof_distance_m_ = nearest;
      tof_stamp_ns_ = t.header().stamp_ns();
    });
    subscribe<msg::StateEstimate>(
        "state_estimate", [this](const msg::StateEstimate& e, const fw::SampleMeta&) { step(e); },
        fw::SubscribeOptions::loop_driver());
    proposal_.controller(msg::CONTROLLER_JUMP);
    status_.maneuver(msg::MANEUVER_JUMP);
  }

 private:
  void step(const msg::StateEstimate& e) {
    JumpInput in;
    in.stamp_ns = e.header().stamp_ns();
    in.mode = mode_;
    in.theta_rad = e.theta_rad();
    in.theta_dot_rad_s = e.theta_dot_rad_s();
    in.v_m_s = e.v_m_s();
    for (int i = 0; i < 2; ++i) {
      in.hip_position_rad[i] = e.hip_position_rad()[i];
      in.hip_velocity_rad_s[i] = e.hip_velocity_rad_s()[i];
      in.hip_torque_nm[i] = e.hip_torque_nm()[i];
    }
    in.ground_contact = e.ground_contact();
    in.resting_position = e.resting_position();
    const std::int64_t age = in.stamp_ns - tof_stamp_ns_;
    in.tof_valid = tof_valid_ && age >= 0 && age <= tof_max_age_ns_;
    in.tof_distance_m = tof_distance_m_;
    const JumpOutput o = core_.update(in);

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
      status_.phase(static_cast<std::uint8_t>(o.status.phase));
      status_.previous_phase(static_cast<std::uint8_t>(o.status.previous_phase));
      status_.result(static_cast<std::uint8_t>(o.status.result));
      status_.value(o.status.value);
      status_.detail(o.status.detail.data());
      status_out_.publish(status_);
    }
  }

  JumpController core_;
  std::int64_t tof_max_age_ns_;
  fw::Publisher<msg::ControlProposal>& out_;
  fw::Publisher<msg::ManeuverStatus>& status_out_;
  std::uint8_t mode_ = msg::MODE_STARTUP;
  bool tof_valid_ = false;
  float tof_distance_m_ = 0;
  std::int64_t tof_stamp_ns_ = 0;
  msg::ControlProposal proposal_;
  msg::ManeuverStatus status_;
};

}  // namespace

ASCENTO_REGISTER_NODE(
    JumpNode, "jump",
    "jump controller: ctrl/jump and maneuver_status from state_estimate and robot_mode");

}  // namespace ascento::jump
