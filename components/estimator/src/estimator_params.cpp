#include "ascento/estimator/estimator_params.hpp"

#include <optional>

namespace ascento::estimator {

namespace p = ascento::params;

EstimatorParams load_estimator_params(const p::Node& n) {
  EstimatorParams e;
  e.period_s = n.get<double>("period_s", e.period_s, p::in_range(1e-5, 0.1));
  e.initializing_s = n.get<double>("initializing_s", e.initializing_s, p::in_range(0, 10));
  e.dropout_hold_s = n.get<double>("dropout_hold_s", e.dropout_hold_s, p::in_range(0, 10));
  e.input_timeout_s = n.get<double>("input_timeout_s", e.input_timeout_s, p::in_range(1e-4, 10));
  e.degraded_theta_sigma_rad =
      n.get<double>("degraded_theta_sigma_rad", e.degraded_theta_sigma_rad, p::in_range(1e-4, 1));
  if (n.has("imu_position_m")) {
    e.imu_position_m = n.require_array<double, 3>("imu_position_m", p::in_range(-1, 1));
  } else {
    n.get<double>("imu_position_m", 0);  // marks the key as known
  }

  const auto noise = n.child("noise");
  auto& ns = e.noise;
  ns.gyro_rad_s = noise.get<double>("gyro_rad_s", ns.gyro_rad_s, p::in_range(1e-6, 1));
  ns.gyro_bias_walk_rad_s2 =
      noise.get<double>("gyro_bias_walk_rad_s2", ns.gyro_bias_walk_rad_s2, p::in_range(0, 1));
  ns.gyro_bias_initial_rad_s = noise.get<double>("gyro_bias_initial_rad_s",
                                                 ns.gyro_bias_initial_rad_s, p::in_range(1e-6, 1));
  ns.accel_m_s2 = noise.get<double>("accel_m_s2", ns.accel_m_s2, p::in_range(1e-3, 50));
  ns.accel_gate_m_s2 =
      noise.get<double>("accel_gate_m_s2", ns.accel_gate_m_s2, p::in_range(0.01, 50));
  ns.accel_process_m_s2 =
      noise.get<double>("accel_process_m_s2", ns.accel_process_m_s2, p::in_range(1e-4, 100));
  ns.wheel_rad_s = noise.get<double>("wheel_rad_s", ns.wheel_rad_s, p::in_range(1e-5, 10));
  ns.yaw_rate_rad_s = noise.get<double>("yaw_rate_rad_s", ns.yaw_rate_rad_s, p::in_range(1e-5, 10));
  ns.hip_rad = noise.get<double>("hip_rad", ns.hip_rad, p::in_range(1e-6, 1));
  ns.accel_comp_tau_s =
      noise.get<double>("accel_comp_tau_s", ns.accel_comp_tau_s, p::in_range(1e-4, 1));
  noise.reject_unknown_keys();

  const auto slip = n.child("slip");
  auto& sl = e.slip;
  sl.gate_sigma = slip.get<double>("gate_sigma", sl.gate_sigma, p::in_range(1, 100));
  sl.gate_min_m_s = slip.get<double>("gate_min_m_s", sl.gate_min_m_s, p::in_range(0, 10));
  sl.yaw_gate_rad_s = slip.get<double>("yaw_gate_rad_s", sl.yaw_gate_rad_s, p::in_range(0.01, 100));
  sl.max_duration_s = slip.get<double>("max_duration_s", sl.max_duration_s, p::in_range(0.001, 10));
  slip.reject_unknown_keys();

  const auto contact = n.child("contact");
  auto& c = e.contact;
  c.add_knee_spring = contact.get<bool>("add_knee_spring", c.add_knee_spring);
  c.load_low = contact.get<double>("load_low", c.load_low, p::in_range(0, 1));
  c.load_high = contact.get<double>("load_high", c.load_high, p::in_range(0, 2));
  c.freefall_low = contact.get<double>("freefall_low", c.freefall_low, p::in_range(0, 1));
  c.freefall_high = contact.get<double>("freefall_high", c.freefall_high, p::in_range(0, 2));
  c.tau_s = contact.get<double>("tau_s", c.tau_s, p::in_range(0, 1));
  c.enter = contact.get<double>("enter", c.enter, p::in_range(0, 1));
  c.leave = contact.get<double>("leave", c.leave, p::in_range(0, 1));
  if (c.load_high <= c.load_low) contact.fail("load_high", "must be > load_low");
  if (c.freefall_high <= c.freefall_low) contact.fail("freefall_high", "must be > freefall_low");
  if (c.enter <= c.leave) contact.fail("enter", "must be > leave (hysteresis)");
  contact.reject_unknown_keys();

  const auto rest = n.child("resting");
  auto& r = e.resting;
  r.still_rate_rad_s =
      rest.get<double>("still_rate_rad_s", r.still_rate_rad_s, p::in_range(1e-3, 10));
  r.leave_rate_rad_s =
      rest.get<double>("leave_rate_rad_s", r.leave_rate_rad_s, p::in_range(1e-3, 50));
  r.dwell_s = rest.get<double>("dwell_s", r.dwell_s, p::in_range(0, 10));
  r.hysteresis_rad = rest.get<double>("hysteresis_rad", r.hysteresis_rad, p::in_range(0, 0.5));
  r.sideways_roll_rad =
      rest.get<double>("sideways_roll_rad", r.sideways_roll_rad, p::in_range(0.1, 1.5));
  r.planking_theta_rad =
      rest.get<double>("planking_theta_rad", r.planking_theta_rad, p::in_range(0.1, 3.0));
  r.sitting_theta_rad =
      rest.get<double>("sitting_theta_rad", r.sitting_theta_rad, p::in_range(-3.0, -0.1));
  r.laying_theta_rad =
      rest.get<double>("laying_theta_rad", r.laying_theta_rad, p::in_range(-3.1, -0.1));
  r.laying_max_height_m =
      rest.get<double>("laying_max_height_m", r.laying_max_height_m, p::in_range(0.05, 2.0));
  r.hysteresis_m = rest.get<double>("hysteresis_m", r.hysteresis_m, p::in_range(0, 0.2));
  if (r.leave_rate_rad_s <= r.still_rate_rad_s)
    rest.fail("leave_rate_rad_s", "must be > still_rate_rad_s");
  if (r.laying_theta_rad >= r.sitting_theta_rad)
    rest.fail("laying_theta_rad", "must be < sitting_theta_rad");
  rest.reject_unknown_keys();

  const auto sat = n.child("saturation");
  auto& sa = e.saturation;
  sa.gyro_range_rad_s =
      sat.get<double>("gyro_range_rad_s", sa.gyro_range_rad_s, p::in_range(0.1, 100));
  sa.range_margin_rad_s =
      sat.get<double>("range_margin_rad_s", sa.range_margin_rad_s, p::in_range(0, 0.5));
  sa.wheel_tilt_walk_rad_sqrt_s = sat.get<double>(
      "wheel_tilt_walk_rad_sqrt_s", sa.wheel_tilt_walk_rad_sqrt_s, p::in_range(0, 10));
  sa.held_tilt_walk_rad_sqrt_s = sat.get<double>("held_tilt_walk_rad_sqrt_s",
                                                 sa.held_tilt_walk_rad_sqrt_s, p::in_range(0, 10));
  sa.accel_range_m_s2 =
      sat.get<double>("accel_range_m_s2", sa.accel_range_m_s2, p::in_range(10, 2000));
  sa.accel_range_margin_m_s2 =
      sat.get<double>("accel_range_margin_m_s2", sa.accel_range_margin_m_s2, p::in_range(0, 5));
  sa.accel_clip_velocity_sigma_m_s = sat.get<double>(
      "accel_clip_velocity_sigma_m_s", sa.accel_clip_velocity_sigma_m_s, p::in_range(0, 10));
  sa.tilt_resume_s = sat.get<double>("tilt_resume_s", sa.tilt_resume_s, p::in_range(0, 1));
  if (sa.range_margin_rad_s >= 0.5 * sa.gyro_range_rad_s)
    sat.fail("range_margin_rad_s", "must be < gyro_range_rad_s / 2");
  sat.reject_unknown_keys();

  const auto lim = n.child("limits");
  auto& l = e.limits;
  l.gyro_max_rad_s = lim.get<double>("gyro_max_rad_s", l.gyro_max_rad_s, p::positive());
  l.accel_max_m_s2 = lim.get<double>("accel_max_m_s2", l.accel_max_m_s2, p::positive());
  l.wheel_speed_max_rad_s =
      lim.get<double>("wheel_speed_max_rad_s", l.wheel_speed_max_rad_s, p::positive());
  l.hip_margin_rad = lim.get<double>("hip_margin_rad", l.hip_margin_rad, p::in_range(0, 3));
  l.max_gap_s = lim.get<double>("max_gap_s", l.max_gap_s, p::in_range(0.001, 3600));
  lim.reject_unknown_keys();
  if (l.max_gap_s <= 2 * e.period_s) lim.fail("max_gap_s", "must be > 2 * period_s");
  // A reading beyond full scale cannot be a clipped one: a malformed-sample limit below the range
  // would reject every saturated sample.
  if (sa.gyro_range_rad_s > l.gyro_max_rad_s)
    sat.fail("gyro_range_rad_s", "must be <= limits.gyro_max_rad_s");
  if (sa.accel_range_m_s2 > l.accel_max_m_s2)
    sat.fail("accel_range_m_s2", "must be <= limits.accel_max_m_s2");

  const auto sync = n.child("sync");
  const auto match = sync.get<std::string>("match", "exact",
                                           [](const std::string& m) -> std::optional<std::string> {
                                             if (m == "exact" || m == "latest") return std::nullopt;
                                             return "must be exact or latest (got '" + m + "')";
                                           });
  e.sync.match = match == "exact" ? MatchMode::kExact : MatchMode::kLatest;
  e.sync.max_age_s = sync.get<double>("max_age_s", e.sync.max_age_s, p::in_range(1e-5, 1));
  e.sync.exact_wait_s =
      sync.get<double>("exact_wait_s", e.sync.exact_wait_s, p::in_range(1e-4, 10));
  sync.reject_unknown_keys();

  n.reject_unknown_keys();
  return e;
}

}  // namespace ascento::estimator
