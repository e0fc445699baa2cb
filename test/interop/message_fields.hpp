// Every field of the stack's message types, in IDL declaration order, for a visitor: the
// interoperability tests fill messages with it (mcap_interop_writer) and print recorded ones as
// JSON (mcap_interop_dump). `fields(m, v)` calls v.field("name", m.name()) for each member and
// v.nested("name", m.name(), fn) for each nested struct; `m` may be const.
// Keep in step with idl/*.idl: check_mcap.js fails on a field decoded from the IDL but missing
// here, or the other way round.
#pragma once

#include <type_traits>

#include "ascento/msg/actuator.h"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"
#include "ascento/msg/header.h"
#include "ascento/msg/operator.h"
#include "ascento/msg/sensors.h"
#include "ascento/msg/sim.h"
#include "ascento/msg/system.h"

namespace ascento::interop {

namespace msg = ascento::msg;

#define ASCENTO_F(name) f.field(#name, m.name())

template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::Header>
void fields(M& m, V& f) {
  ASCENTO_F(stamp_ns);
  ASCENTO_F(seq);
  ASCENTO_F(source_id);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::Imu>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(angular_velocity_rad_s);
  ASCENTO_F(linear_acceleration_m_s2);
  ASCENTO_F(temperature_c);
  ASCENTO_F(sample_counter);
  ASCENTO_F(status);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::WheelState>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(position_rad);
  ASCENTO_F(velocity_rad_s);
  ASCENTO_F(torque_nm);
  ASCENTO_F(bus_voltage_v);
  ASCENTO_F(statusword);
  ASCENTO_F(error_code);
  ASCENTO_F(drive_state);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::HipState>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(position_rad);
  ASCENTO_F(velocity_rad_s);
  ASCENTO_F(torque_nm);
  ASCENTO_F(temperature_c);
  ASCENTO_F(error_code);
  ASCENTO_F(mode);
  ASCENTO_F(drive_state);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::Tof>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(distance_m);
  ASCENTO_F(valid_mask);
  ASCENTO_F(num_sensors);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::StateEstimate>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(theta_rad);
  ASCENTO_F(theta_dot_rad_s);
  ASCENTO_F(v_m_s);
  ASCENTO_F(omega_rad_s);
  ASCENTO_F(h_m);
  ASCENTO_F(beta_rad);
  ASCENTO_F(roll_rad);
  ASCENTO_F(x_m);
  ASCENTO_F(y_m);
  ASCENTO_F(gamma_rad);
  ASCENTO_F(s_m);
  ASCENTO_F(hip_position_rad);
  ASCENTO_F(hip_velocity_rad_s);
  ASCENTO_F(hip_torque_nm);
  ASCENTO_F(wheel_velocity_rad_s);
  ASCENTO_F(contact_probability);
  ASCENTO_F(ground_contact);
  ASCENTO_F(resting_position);
  ASCENTO_F(covariance_diag);
  ASCENTO_F(status);
  ASCENTO_F(rejected_inputs);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::ActuatorTargets>
void fields(M& m, V& f) {
  ASCENTO_F(wheel_mode);
  ASCENTO_F(wheel_torque_nm);
  ASCENTO_F(wheel_damping_nm_s_rad);
  ASCENTO_F(hip_mode);
  ASCENTO_F(hip_position_rad);
  ASCENTO_F(hip_velocity_rad_s);
  ASCENTO_F(hip_torque_ff_nm);
  ASCENTO_F(hip_kp_nm_rad);
  ASCENTO_F(hip_kd_nm_s_rad);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::ControlProposal>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(controller);
  ASCENTO_F(active);
  ASCENTO_F(ownership);
  ASCENTO_F(phase);
  ASCENTO_F(request_balance);
  f.nested("targets", m.targets(), [](auto& t, auto& ff) { fields(t, ff); });
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::ActuatorCommand>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  f.nested("targets", m.targets(), [](auto& t, auto& ff) { fields(t, ff); });
  ASCENTO_F(mode);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::Setpoint>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(v_m_s);
  ASCENTO_F(omega_rad_s);
  ASCENTO_F(h_m);
  ASCENTO_F(beta_rad);
  ASCENTO_F(enabled);
  ASCENTO_F(source);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::RobotMode>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(mode);
  ASCENTO_F(phase);
  ASCENTO_F(wheel_owner);
  ASCENTO_F(hip_owner);
  ASCENTO_F(resting_position);
  ASCENTO_F(reason);
  ASCENTO_F(rejected_proposals);
  ASCENTO_F(safety_trips);
  ASCENTO_F(detail);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::LoopStats>
void fields(M& m, V& f) {
  ASCENTO_F(cycles);
  ASCENTO_F(period_mean_us);
  ASCENTO_F(period_jitter_us);
  ASCENTO_F(period_max_us);
  ASCENTO_F(exec_mean_us);
  ASCENTO_F(exec_max_us);
  ASCENTO_F(overruns);
  ASCENTO_F(rejected_inputs);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::Heartbeat>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(name);
  ASCENTO_F(host);
  ASCENTO_F(pid);
  ASCENTO_F(state);
  ASCENTO_F(idl_hash);
  f.nested("loop", m.loop(), [](auto& l, auto& ff) { fields(l, ff); });
  ASCENTO_F(request);
  ASCENTO_F(request_reason);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::Disturbance>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(id);
  ASCENTO_F(kind);
  ASCENTO_F(sensor);
  ASCENTO_F(start_ns);
  ASCENTO_F(duration_ns);
  ASCENTO_F(vector);
  ASCENTO_F(point_body_m);
  ASCENTO_F(magnitude);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::Path>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(goal_id);
  ASCENTO_F(num_points);
  ASCENTO_F(x_m);
  ASCENTO_F(y_m);
  ASCENTO_F(speed_m_s);
}
template <class M, class V>
requires std::is_same_v<std::remove_const_t<M>, msg::GroundTruth>
void fields(M& m, V& f) {
  f.nested("header", m.header(), [](auto& h, auto& ff) { fields(h, ff); });
  ASCENTO_F(position_m);
  ASCENTO_F(orientation_xyzw);
  ASCENTO_F(linear_velocity_m_s);
  ASCENTO_F(angular_velocity_rad_s);
  ASCENTO_F(theta_rad);
  ASCENTO_F(theta_dot_rad_s);
  ASCENTO_F(v_m_s);
  ASCENTO_F(omega_rad_s);
  ASCENTO_F(h_m);
  ASCENTO_F(roll_rad);
  ASCENTO_F(gamma_rad);
  ASCENTO_F(axle_midpoint_m);
  ASCENTO_F(hip_position_rad);
  ASCENTO_F(wheel_velocity_rad_s);
  ASCENTO_F(wheel_contact);
  ASCENTO_F(body_contact);
  ASCENTO_F(lowest_point_z_m);
  ASCENTO_F(highest_point_z_m);
  ASCENTO_F(external_force_n);
  ASCENTO_F(payload_kg);
  ASCENTO_F(active_disturbances);
  ASCENTO_F(linkage_closure_error_m);
}
#undef ASCENTO_F

}  // namespace ascento::interop
