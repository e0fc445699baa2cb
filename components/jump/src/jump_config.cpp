#include "ascento/jump/jump_config.hpp"

#include <cmath>
#include <string>

namespace ascento::jump {
namespace {

using params::in_range;
using params::non_negative;
using params::positive;

PresetConfig load_preset(const params::Node& n, const PresetConfig& d, double max_height) {
  PresetConfig p;
  p.height_m = n.get<double>("height_m", d.height_m, in_range(0.01, max_height));
  p.forward_velocity_m_s =
      n.get<double>("forward_velocity_m_s", d.forward_velocity_m_s, in_range(-2.2, 2.2));
  p.trigger_distance_m =
      n.get<double>("trigger_distance_m", d.trigger_distance_m, in_range(0.0, 5.0));
  n.reject_unknown_keys();
  return p;
}

}  // namespace

JumpConfig load_jump_config(const params::Node& n, const model::RobotParams& robot) {
  JumpConfig c;
  const double h_lo = robot.height_min_m, h_hi = robot.height_max_m;
  const double tau_max = robot.hip_motor.peak_torque_nm;
  c.period_s = n.get<double>("period_s", c.period_s, in_range(1e-4, 0.1));
  c.max_height_m = n.get<double>("max_height_m", c.max_height_m, in_range(0.01, 1.5));
  const PresetConfig spot{0.10, 0.0, 0.0}, driving{0.10, 1.0, 0.0}, step{0.15, 0.8, 0.35};
  const params::Node presets = n.child("presets");
  c.presets[0] = load_preset(presets.child("on_spot"), spot, c.max_height_m);
  c.presets[1] = load_preset(presets.child("while_driving"), driving, c.max_height_m);
  c.presets[2] = load_preset(presets.child("onto_step"), step, c.max_height_m);
  presets.reject_unknown_keys();

  c.start_tilt_max_rad =
      n.get<double>("start_tilt_max_rad", c.start_tilt_max_rad, in_range(0.0, 0.5));
  c.abort_tilt_rad = n.get<double>("abort_tilt_rad", c.abort_tilt_rad, in_range(0.05, 1.5));

  const params::Node r = n.child("retract");
  c.retract_height_m = r.get<double>("height_m", c.retract_height_m, in_range(h_lo, h_hi));
  c.retract_duration_s = r.get<double>("duration_s", c.retract_duration_s, in_range(0.01, 5.0));
  c.retract_tolerance_rad =
      r.get<double>("tolerance_rad", c.retract_tolerance_rad, in_range(0.001, 0.5));
  c.retract_timeout_s = r.get<double>("timeout_s", c.retract_timeout_s, in_range(0.01, 10.0));
  c.hold_kp_nm_rad = r.get<double>("kp_nm_rad", c.hold_kp_nm_rad, in_range(0.0, 1000.0));
  c.hold_kd_nm_s_rad = r.get<double>("kd_nm_s_rad", c.hold_kd_nm_s_rad, in_range(0.0, 50.0));
  r.reject_unknown_keys();

  const params::Node t = n.child("trigger");
  c.velocity_tolerance_m_s =
      t.get<double>("velocity_tolerance_m_s", c.velocity_tolerance_m_s, positive());
  c.trigger_timeout_s = t.get<double>("timeout_s", c.trigger_timeout_s, in_range(0.01, 60.0));
  c.tof_max_age_s = t.get<double>("tof_max_age_s", c.tof_max_age_s, in_range(0.001, 1.0));
  c.tof_position_body_m = t.require_array<double, 3>("tof_position_body_m", in_range(-1.0, 1.0));
  c.tof_direction_body = t.require_array<double, 3>("tof_direction_body", in_range(-1.0, 1.0));
  const auto& d = c.tof_direction_body;
  const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (std::abs(norm - 1.0) > 0.01) {
    t.fail("tof_direction_body", "must be a unit vector (length " + std::to_string(norm) + ")");
  }
  if (!(d[0] > 0.1)) t.fail("tof_direction_body", "must look forward (x > 0.1)");
  for (double& x : c.tof_direction_body) x /= norm;
  c.tof_floor_margin_m =
      t.get<double>("tof_floor_margin_m", c.tof_floor_margin_m, in_range(0.005, 1.0));
  t.reject_unknown_keys();

  const params::Node e = n.child("extract");
  c.takeoff_height_m = e.get<double>("takeoff_height_m", c.takeoff_height_m, in_range(h_lo, h_hi));
  c.sync_kp_nm_rad = e.get<double>("sync_kp_nm_rad", c.sync_kp_nm_rad, in_range(0.0, 2000.0));
  c.sync_ki_nm_rad_s =
      e.get<double>("sync_ki_nm_rad_s", c.sync_ki_nm_rad_s, in_range(0.0, 20000.0));
  c.sync_kd_nm_s_rad = e.get<double>("sync_kd_nm_s_rad", c.sync_kd_nm_s_rad, in_range(0.0, 50.0));
  c.extract_timeout_s = e.get<double>("timeout_s", c.extract_timeout_s, in_range(0.01, 5.0));
  c.apex_margin_m = e.get<double>("apex_margin_m", c.apex_margin_m, in_range(0.0, 0.5));
  c.predict_dt_s = e.get<double>("predict_dt_s", c.predict_dt_s, in_range(1e-6, 1e-3));
  c.min_scale = e.get<double>("min_scale", c.min_scale, in_range(0.0, 1.0));
  e.reject_unknown_keys();
  if (c.takeoff_height_m <= c.retract_height_m + 0.05) {
    e.fail("takeoff_height_m", "must exceed retract.height_m by more than 0.05 m");
  }

  const params::Node f = n.child("flight");
  c.flight_height_m = f.get<double>("height_m", c.flight_height_m, in_range(h_lo, h_hi));
  c.flight_kp_nm_rad = f.get<double>("kp_nm_rad", c.flight_kp_nm_rad, in_range(0.0, 1000.0));
  c.flight_kd_nm_s_rad = f.get<double>("kd_nm_s_rad", c.flight_kd_nm_s_rad, in_range(0.0, 50.0));
  c.contact_min_flight_s =
      f.get<double>("contact_min_flight_s", c.contact_min_flight_s, in_range(0.0, 1.0));
  c.contact_torque_nm =
      f.get<double>("contact_torque_nm", c.contact_torque_nm, in_range(0.1, tau_max));
  c.flight_timeout_s = f.get<double>("timeout_s", c.flight_timeout_s, in_range(0.05, 5.0));
  f.reject_unknown_keys();
  if (c.flight_timeout_s <= c.contact_min_flight_s) {
    f.fail("timeout_s", "must exceed contact_min_flight_s");
  }

  const params::Node l = n.child("land");
  c.land_height_m = l.get<double>("height_m", c.land_height_m, in_range(h_lo, h_hi));
  c.land_kp_nm_rad = l.get<double>("kp_nm_rad", c.land_kp_nm_rad, in_range(0.0, 1000.0));
  c.land_kd_nm_s_rad = l.get<double>("kd_nm_s_rad", c.land_kd_nm_s_rad, in_range(0.0, 50.0));
  c.land_duration_s = l.get<double>("duration_s", c.land_duration_s, in_range(0.001, 5.0));
  l.reject_unknown_keys();
  n.reject_unknown_keys();
  return c;
}

}  // namespace ascento::jump
