#include "ascento/recovery/recovery_controller.hpp"

namespace ascento::recovery {

RecoveryConfig load_recovery_config(const params::Node& n, const model::RobotParams& robot) {
  using params::in_range;
  RecoveryConfig c;
  const double h_lo = robot.height_min_m, h_hi = robot.height_max_m;
  const double u_max = robot.wheel_motor.peak_torque_nm;
  c.period_s = n.get<double>("period_s", c.period_s, in_range(1e-4, 0.1));
  c.hip_kp_nm_rad = n.get<double>("hip_kp_nm_rad", c.hip_kp_nm_rad, in_range(0.0, 1000.0));
  c.hip_kd_nm_s_rad = n.get<double>("hip_kd_nm_s_rad", c.hip_kd_nm_s_rad, in_range(0.0, 50.0));
  c.crouch_height_m = n.get<double>("crouch_height_m", c.crouch_height_m, in_range(h_lo, h_hi));
  c.roll_limit_rad = n.get<double>("roll_limit_rad", c.roll_limit_rad, in_range(0.05, 1.5));

  const params::Node r = n.child("retract");
  c.retract_duration_s = r.get<double>("duration_s", c.retract_duration_s, in_range(0.01, 5.0));
  c.retract_timeout_s = r.get<double>("timeout_s", c.retract_timeout_s, in_range(0.01, 10.0));
  c.retract_tolerance_rad =
      r.get<double>("tolerance_rad", c.retract_tolerance_rad, in_range(0.001, 0.5));
  c.retract_wheel_damping_nm_s_rad =
      r.get<double>("wheel_damping_nm_s_rad", c.retract_wheel_damping_nm_s_rad, in_range(0.0, 5.0));
  r.reject_unknown_keys();

  const params::Node e = n.child("controlled_extraction");
  c.extraction_height_m = e.get<double>("height_m", c.extraction_height_m, in_range(h_lo, h_hi));
  c.extraction_duration_s =
      e.get<double>("duration_s", c.extraction_duration_s, in_range(0.05, 10.0));
  c.extraction_timeout_s = e.get<double>("timeout_s", c.extraction_timeout_s, in_range(0.01, 10.0));
  c.sitting_tilt_rad = e.get<double>("sitting_tilt_rad", c.sitting_tilt_rad, in_range(0.3, 3.0));
  e.reject_unknown_keys();

  const params::Node a = n.child("apply_torque");
  c.stand_torque_nm = a.get<double>("wheel_torque_nm", c.stand_torque_nm, in_range(0.1, u_max));
  c.coast_tilt_rad = a.get<double>("coast_tilt_rad", c.coast_tilt_rad, in_range(0.0, 1.5));
  c.energy_margin = a.get<double>("energy_margin", c.energy_margin, in_range(0.5, 3.0));
  c.max_rise_rate_rad_s =
      a.get<double>("max_rise_rate_rad_s", c.max_rise_rate_rad_s, in_range(0.1, 10.0));
  c.rate_gain_nm_s_rad =
      a.get<double>("rate_gain_nm_s_rad", c.rate_gain_nm_s_rad, in_range(0.0, 1000.0));
  c.handover_tilt_rad =
      a.get<double>("handover_tilt_rad", c.handover_tilt_rad, in_range(0.01, 0.5));
  c.apply_timeout_s = a.get<double>("timeout_s", c.apply_timeout_s, in_range(0.1, 20.0));
  c.apply_max_speed_m_s = a.get<double>("max_speed_m_s", c.apply_max_speed_m_s, in_range(0.1, 5.0));
  a.reject_unknown_keys();
  if (c.coast_tilt_rad < c.handover_tilt_rad)
    a.fail("coast_tilt_rad", "must be >= handover_tilt_rad");

  const params::Node s = n.child("sit_down");
  c.sit_torque_nm = s.get<double>("wheel_torque_nm", c.sit_torque_nm, in_range(0.0, u_max));
  const std::string dir = s.get<std::string>("direction", "back");
  if (dir != "back" && dir != "front") s.fail("direction", "must be 'back' or 'front'");
  c.sit_backward = dir == "back";
  c.sit_timeout_s = s.get<double>("timeout_s", c.sit_timeout_s, in_range(0.1, 20.0));
  c.rest_rate_rad_s = s.get<double>("rest_rate_rad_s", c.rest_rate_rad_s, in_range(0.01, 5.0));
  c.max_fall_rate_rad_s =
      s.get<double>("max_fall_rate_rad_s", c.max_fall_rate_rad_s, in_range(0.1, 10.0));
  s.reject_unknown_keys();
  n.reject_unknown_keys();
  return c;
}

}  // namespace ascento::recovery
