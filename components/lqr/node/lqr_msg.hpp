// The LQR node's message mapping: StateEstimate / Setpoint / RobotMode into the core's
// LqrStage, its proposal into a ControlProposal. Shared by the node and the replay tests, so a
// replay feeds the core exactly as the node does. Generated message types only (Fast CDR), no DDS.
#pragma once

#include "ascento/lqr/lqr_stage.hpp"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"

namespace ascento::lqr {

inline StageEstimate stage_estimate_of(const msg::StateEstimate& e) {
  StageEstimate s;
  s.stamp_ns = e.header().stamp_ns();
  s.theta_rad = e.theta_rad();
  s.theta_dot_rad_s = e.theta_dot_rad_s();
  s.v_m_s = e.v_m_s();
  s.omega_rad_s = e.omega_rad_s();
  s.h_m = e.h_m();
  return s;
}

inline StageSetpoint stage_setpoint_of(const msg::Setpoint& s) {
  return StageSetpoint{s.v_m_s(), s.omega_rad_s(), s.h_m()};
}

// Balancing or jumping: the modes in which the LQR's height controller follows the setpoint.
inline bool lqr_in_charge(std::uint8_t mode) {
  return mode == msg::MODE_BALANCING || mode == msg::MODE_JUMPING;
}

// Balancing, and a jump's approach on the ground (retract, trigger: the take-off speed has to
// be reached on a short run-up): the integral state integrates; from the extension on it is
// held (wheels in the air say nothing about where the robot is); any other mode: another
// controller or none, so it is cleared. `phase` is RobotMode.phase, the active maneuver's.
inline IntegralMode lqr_integral_mode(std::uint8_t mode, std::uint8_t phase) {
  if (mode == msg::MODE_BALANCING) return IntegralMode::kIntegrate;
  if (mode == msg::MODE_JUMPING) {
    const bool approach = phase == msg::JUMP_PHASE_RETRACT || phase == msg::JUMP_PHASE_TRIGGER;
    return approach ? IntegralMode::kIntegrate : IntegralMode::kHold;
  }
  return IntegralMode::kReset;
}

// Every field of the proposal but the header's seq and source_id (the publisher's).
inline void to_msg(const StageProposal& p, msg::ControlProposal& out) {
  out.header().stamp_ns(p.stamp_ns);
  out.controller(msg::CONTROLLER_LQR);
  out.active(p.active);
  out.ownership(msg::OWN_BOTH);
  out.phase(p.saturated ? msg::LQR_PHASE_SATURATED : msg::LQR_PHASE_BALANCING);
  out.request_balance(false);
  auto& t = out.targets();
  t.wheel_mode(p.active ? msg::WHEEL_MODE_TORQUE : msg::WHEEL_MODE_DISABLED);
  t.wheel_torque_nm(p.wheel_torque_nm);
  t.wheel_damping_nm_s_rad(0.0);
  t.hip_mode({p.active ? msg::HIP_MODE_POSITION : msg::HIP_MODE_DISABLED,
              p.active ? msg::HIP_MODE_POSITION : msg::HIP_MODE_DISABLED});
  t.hip_position_rad(p.hips.position_rad);
  t.hip_velocity_rad_s(p.hips.velocity_rad_s);
  t.hip_torque_ff_nm(p.hips.torque_ff_nm);
  t.hip_kp_nm_rad({0.0, 0.0});
  t.hip_kd_nm_s_rad({0.0, 0.0});
}

}  // namespace ascento::lqr
