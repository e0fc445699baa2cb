// The estimator node's message mapping: imu, wheel_state, hip_state into the synchronizer's
// samples, an Estimate into a StateEstimate. Shared by the node and the replay tests, so a replay
// feeds the core exactly as the node does. Generated message types only (Fast CDR), no DDS.
#pragma once

#include "ascento/estimator/types.hpp"
#include "ascento/msg/estimate.h"
#include "ascento/msg/sensors.h"

namespace ascento::estimator {

inline ImuSample sample_of(const msg::Imu& m) {
  ImuSample s;
  s.stamp_ns = m.header().stamp_ns();
  s.gyro_rad_s = m.angular_velocity_rad_s();
  s.accel_m_s2 = m.linear_acceleration_m_s2();
  s.status = m.status();
  return s;
}

inline WheelSample sample_of(const msg::WheelState& m) {
  WheelSample s;
  s.stamp_ns = m.header().stamp_ns();
  s.position_rad = m.position_rad();
  s.velocity_rad_s = m.velocity_rad_s();
  s.torque_nm = m.torque_nm();
  s.online = m.drive_state()[0] != msg::DRIVE_STATE_OFFLINE &&
             m.drive_state()[1] != msg::DRIVE_STATE_OFFLINE;
  return s;
}

inline HipSample sample_of(const msg::HipState& m) {
  HipSample s;
  s.stamp_ns = m.header().stamp_ns();
  s.position_rad = m.position_rad();
  s.velocity_rad_s = m.velocity_rad_s();
  s.torque_nm = m.torque_nm();
  s.online = m.drive_state()[0] != msg::DRIVE_STATE_OFFLINE &&
             m.drive_state()[1] != msg::DRIVE_STATE_OFFLINE;
  return s;
}

// Every field but the header's seq and source_id (the publisher's).
inline void to_msg(const Estimate& e, msg::StateEstimate& out) {
  out.header().stamp_ns(e.stamp_ns);
  out.theta_rad(e.theta_rad);
  out.theta_dot_rad_s(e.theta_dot_rad_s);
  out.v_m_s(e.v_m_s);
  out.omega_rad_s(e.omega_rad_s);
  out.h_m(e.h_m);
  out.beta_rad(e.beta_rad);
  out.roll_rad(e.roll_rad);
  out.x_m(e.x_m);
  out.y_m(e.y_m);
  out.gamma_rad(e.gamma_rad);
  out.s_m(e.s_m);
  out.hip_position_rad(e.hip_position_rad);
  out.hip_velocity_rad_s(e.hip_velocity_rad_s);
  out.hip_torque_nm(e.hip_torque_nm);
  out.wheel_velocity_rad_s(e.wheel_velocity_rad_s);
  out.contact_probability(e.contact_probability);
  out.ground_contact(e.ground_contact);
  out.resting_position(static_cast<std::uint8_t>(e.resting_position));
  out.covariance_diag(e.covariance_diag);
  out.status(e.status);
  out.rejected_inputs(e.rejected_inputs);
}

}  // namespace ascento::estimator
