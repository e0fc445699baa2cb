// Parameters of the estimator (section `estimator:` of config/controllers.yaml) and their loader.
// SI units. Each struct's `describe` declares its keys (type, range, unit, meaning): the loader
// and the table in components/estimator/README.md both come from it.
#pragma once

#include <array>
#include <optional>
#include <string>

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::estimator {

enum class MatchMode {
  kExact,   // lockstep: wheel and hip samples of the IMU sample's own stamp
  kLatest,  // hardware: the latest wheel and hip samples no older than max_age_s
};

struct SyncParams {
  MatchMode match = MatchMode::kExact;
  double max_age_s = 0.005;
  // Exact mode without the simulator's announcement of the step (Clock.sensors; a player's
  // clock): an IMU sample still waiting for its wheel or hip sample after this much wall time
  // is handed out without it (the node's timer). In lockstep nothing else arrives while a step
  // waits, so a sensor dropout would otherwise stall the loop. With the announcement the
  // dropout is decided at once and an announced sample is waited for (2 s).
  double exact_wait_s = 0.02;
};
inline auto describe(params::Tag<SyncParams>) {
  using S = SyncParams;
  return params::fields(
      params::choice("match", &S::match,
                     {{"exact", MatchMode::kExact}, {"latest", MatchMode::kLatest}},
                     "exact: lockstep stamp match; latest: newest sample within max_age_s"),
      params::field("max_age_s", &S::max_age_s, params::in_range(1e-5, 1), "s",
                    "latest mode: largest |imu stamp - sample stamp|"),
      params::field("exact_wait_s", &S::exact_wait_s, params::in_range(1e-4, 10), "s",
                    "exact mode, step not announced: wall time an IMU sample waits"));
}

// Every noise figure is a standard deviation.
struct NoiseParams {
  double gyro_rad_s = 0.005;
  double gyro_bias_walk_rad_s2 = 2e-4;
  double gyro_bias_initial_rad_s = 0.05;
  double accel_m_s2 = 0.8;
  double accel_gate_m_s2 = 2.0;
  double accel_gate_leg_speed_m_s = 0.5;
  double accel_process_m_s2 = 0.5;
  double wheel_rad_s = 0.05;
  double yaw_rate_rad_s = 0.05;
  double hip_rad = 0.002;
  double accel_comp_tau_s = 0.02;
};
inline auto describe(params::Tag<NoiseParams>) {
  using N = NoiseParams;
  using params::field;
  using params::in_range;
  return params::fields(
      field("gyro_rad_s", &N::gyro_rad_s, in_range(1e-6, 1), "rad/s",
            "per-sample gyro noise at period_s"),
      field("gyro_bias_walk_rad_s2", &N::gyro_bias_walk_rad_s2, in_range(0, 1), "rad/s/sqrt(s)",
            "gyro bias random walk"),
      field("gyro_bias_initial_rad_s", &N::gyro_bias_initial_rad_s, in_range(1e-6, 1), "rad/s",
            "initial gyro bias uncertainty"),
      field("accel_m_s2", &N::accel_m_s2, in_range(1e-3, 50), "m/s^2",
            "accelerometer tilt measurement noise, unmodelled motion included"),
      field("accel_gate_m_s2", &N::accel_gate_m_s2, in_range(0.01, 50), "m/s^2",
            "| \\|f - a_known\\| - g | above this: tilt not measured"),
      field("accel_gate_leg_speed_m_s", &N::accel_gate_leg_speed_m_s, in_range(0.01, 50), "m/s",
            "the legs moving the IMU faster than this relative to the axle: tilt not measured"),
      field("accel_process_m_s2", &N::accel_process_m_s2, in_range(1e-4, 100), "m/s^2",
            "horizontal acceleration noise of the velocity prediction"),
      field("wheel_rad_s", &N::wheel_rad_s, in_range(1e-5, 10), "rad/s", "wheel speed noise"),
      field("yaw_rate_rad_s", &N::yaw_rate_rad_s, in_range(1e-5, 10), "rad/s",
            "noise of the yaw rate from the wheels"),
      field("hip_rad", &N::hip_rad, in_range(1e-6, 1), "rad", "hip encoder noise"),
      field("accel_comp_tau_s", &N::accel_comp_tau_s, in_range(1e-4, 1), "s",
            "low-pass of the tilt measurement"));
}

struct SlipParams {
  double gate_sigma = 5.0;
  double gate_min_m_s = 0.15;
  double yaw_gate_rad_s = 0.6;
  double max_duration_s = 0.3;
};
inline auto describe(params::Tag<SlipParams>) {
  using S = SlipParams;
  using params::field;
  using params::in_range;
  return params::fields(field("gate_sigma", &S::gate_sigma, in_range(1, 100), "",
                              "wheel innovation beyond this many sigma ..."),
                        field("gate_min_m_s", &S::gate_min_m_s, in_range(0, 10), "m/s",
                              "... and beyond this: the wheels slip"),
                        field("yaw_gate_rad_s", &S::yaw_gate_rad_s, in_range(0.01, 100), "rad/s",
                              "wheel vs gyro yaw rate disagreement above this: slip"),
                        field("max_duration_s", &S::max_duration_s, in_range(0.001, 10), "s",
                              "longer slip: the velocity is re-anchored to the wheels"));
}

struct ContactParams {
  bool add_knee_spring = true;
  double load_low = 0.10;
  double load_high = 0.35;
  double freefall_low = 0.25;
  double freefall_high = 0.6;
  double tau_s = 0.005;
  double enter = 0.6;
  double leave = 0.4;

  std::optional<params::Invalid> validate() const {
    if (load_high <= load_low) return params::Invalid{"load_high", "must be > load_low"};
    if (freefall_high <= freefall_low) {
      return params::Invalid{"freefall_high", "must be > freefall_low"};
    }
    if (enter <= leave) return params::Invalid{"enter", "must be > leave (hysteresis)"};
    return std::nullopt;
  }
};
inline auto describe(params::Tag<ContactParams>) {
  using C = ContactParams;
  using params::field;
  using params::in_range;
  return params::fields(
      field("add_knee_spring", &C::add_knee_spring, "",
            "add the knee spring to the hip torque (which excludes it) for the leg load"),
      field("load_low", &C::load_low, in_range(0, 1), "",
            "leg load / standing load below this: no-contact evidence"),
      field("load_high", &C::load_high, in_range(0, 2), "",
            "leg load / standing load above this: full contact evidence"),
      field("freefall_low", &C::freefall_low, in_range(0, 1), "",
            "\\|f\\| / g below this: flight evidence"),
      field("freefall_high", &C::freefall_high, in_range(0, 2), "",
            "\\|f\\| / g above this: contact evidence"),
      field("tau_s", &C::tau_s, in_range(0, 1), "s", "smoothing of the contact probability"),
      field("enter", &C::enter, in_range(0, 1), "", "contact when the probability rises above"),
      field("leave", &C::leave, in_range(0, 1), "", "no contact when it falls below"));
}

struct RestingParams {
  double still_rate_rad_s = 0.15;
  double leave_rate_rad_s = 1.0;
  double dwell_s = 0.5;
  double hysteresis_rad = 0.15;
  double sideways_roll_rad = 0.9;
  double planking_theta_rad = 0.7;
  double sitting_theta_rad = -0.7;
  double laying_theta_rad = -1.35;
  double laying_max_height_m = 0.55;
  double hysteresis_m = 0.03;

  std::optional<params::Invalid> validate() const {
    if (leave_rate_rad_s <= still_rate_rad_s) {
      return params::Invalid{"leave_rate_rad_s", "must be > still_rate_rad_s"};
    }
    if (laying_theta_rad >= sitting_theta_rad) {
      return params::Invalid{"laying_theta_rad", "must be < sitting_theta_rad"};
    }
    return std::nullopt;
  }
};
inline auto describe(params::Tag<RestingParams>) {
  using R = RestingParams;
  using params::field;
  using params::in_range;
  return params::fields(field("still_rate_rad_s", &R::still_rate_rad_s, in_range(1e-3, 10), "rad/s",
                              "\\|body rate\\| below this counts as still"),
                        field("leave_rate_rad_s", &R::leave_rate_rad_s, in_range(1e-3, 50), "rad/s",
                              "\\|body rate\\| above this: no longer resting"),
                        field("dwell_s", &R::dwell_s, in_range(0, 10), "s",
                              "still and in a region this long: resting"),
                        field("hysteresis_rad", &R::hysteresis_rad, in_range(0, 0.5), "rad",
                              "a region is left only this far outside it"),
                        field("sideways_roll_rad", &R::sideways_roll_rad, in_range(0.1, 1.5), "rad",
                              "\\|roll\\| above this: sideways"),
                        field("planking_theta_rad", &R::planking_theta_rad, in_range(0.1, 3.0),
                              "rad", "theta above this: planking"),
                        field("sitting_theta_rad", &R::sitting_theta_rad, in_range(-3.0, -0.1),
                              "rad", "theta below this: on the back, sitting ..."),
                        field("laying_theta_rad", &R::laying_theta_rad, in_range(-3.1, -0.1), "rad",
                              "... and below this laying, unless the legs are extended"),
                        field("laying_max_height_m", &R::laying_max_height_m, in_range(0.05, 2.0),
                              "m", "leg height from which the wheels reach the floor (sitting)"),
                        field("hysteresis_m", &R::hysteresis_m, in_range(0, 0.2), "m",
                              "the height bound is left only this far beyond it"));
}

// Gyro saturation (the ADIS16460 clips at +-100 deg/s and sets IMU_STATUS_GYRO_SATURATED). While
// the pitch axis is clipped its rate comes from the wheel encoders and the inertial velocity; an
// axis with no substitute holds the clipped value. Either way the tilt uncertainty grows as a
// random walk, so the filter re-converges on the accelerometer once the gyro is back in range.
struct SaturationParams {
  double gyro_range_rad_s = 1.745;
  double range_margin_rad_s = 0.005;
  // While the pitch rate comes from the wheels: the substitute's error (mostly the inertial
  // velocity error over the lever arm) persists over a saturation.
  double wheel_tilt_walk_rad_sqrt_s = 0.1;
  // While an axis holds its clipped value: no substitute, the true rate is beyond it by an
  // unknown amount.
  double held_tilt_walk_rad_sqrt_s = 0.6;
  // A clipped accelerometer axis is replaced by its prediction, and the velocity it hid is
  // uncertain by accel_clip_velocity_sigma_m_s per clipped sample.
  double accel_range_m_s2 = 49.0;
  double accel_range_margin_m_s2 = 0.1;
  double accel_clip_velocity_sigma_m_s = 0.2;
  // The tilt low-pass (noise.accel_comp_tau_s) has forgotten the clipped samples by then.
  double tilt_resume_s = 0.06;

  std::optional<params::Invalid> validate() const {
    if (range_margin_rad_s >= 0.5 * gyro_range_rad_s) {
      return params::Invalid{"range_margin_rad_s", "must be < gyro_range_rad_s / 2"};
    }
    return std::nullopt;
  }
};
inline auto describe(params::Tag<SaturationParams>) {
  using S = SaturationParams;
  using params::field;
  using params::in_range;
  return params::fields(
      field("gyro_range_rad_s", &S::gyro_range_rad_s, in_range(0.1, 100), "rad/s",
            "the gyro's full scale, <= limits.gyro_max_rad_s"),
      field("range_margin_rad_s", &S::range_margin_rad_s, in_range(0, 0.5), "rad/s",
            "a flagged axis within this of full scale is clipped"),
      field("wheel_tilt_walk_rad_sqrt_s", &S::wheel_tilt_walk_rad_sqrt_s, in_range(0, 10),
            "rad/sqrt(s)", "tilt random walk while the pitch rate comes from the wheels"),
      field("held_tilt_walk_rad_sqrt_s", &S::held_tilt_walk_rad_sqrt_s, in_range(0, 10),
            "rad/sqrt(s)", "tilt random walk while an axis holds its clipped value"),
      field("accel_range_m_s2", &S::accel_range_m_s2, in_range(10, 2000), "m/s^2",
            "accelerometer full scale, <= limits.accel_max_m_s2"),
      field("accel_range_margin_m_s2", &S::accel_range_margin_m_s2, in_range(0, 5), "m/s^2",
            "an axis within this of full scale is clipped"),
      field("accel_clip_velocity_sigma_m_s", &S::accel_clip_velocity_sigma_m_s, in_range(0, 10),
            "m/s", "velocity uncertainty added per clipped accelerometer sample"),
      field("tilt_resume_s", &S::tilt_resume_s, in_range(0, 1), "s",
            "the accelerometer's tilt is used again this long after the last clipped sample"));
}

struct LimitParams {
  double gyro_max_rad_s = 40.0;
  double accel_max_m_s2 = 300.0;
  double wheel_speed_max_rad_s = 200.0;
  double hip_margin_rad = 0.3;
  double max_gap_s = 0.5;
  int imu_frozen_repeats = 2;
  int imu_predict_steps = 4;
};
inline auto describe(params::Tag<LimitParams>) {
  using L = LimitParams;
  using params::field;
  return params::fields(
      field("gyro_max_rad_s", &L::gyro_max_rad_s, params::positive(), "rad/s",
            "larger \\|rate\\|: the sample is malformed"),
      field("accel_max_m_s2", &L::accel_max_m_s2, params::positive(), "m/s^2",
            "larger \\|acceleration\\|: the sample is malformed"),
      field("wheel_speed_max_rad_s", &L::wheel_speed_max_rad_s, params::positive(), "rad/s",
            "larger \\|wheel speed\\|: the sample is malformed"),
      field("hip_margin_rad", &L::hip_margin_rad, params::in_range(0, 3), "rad",
            "hip angle beyond the mechanical range by this: malformed"),
      field("max_gap_s", &L::max_gap_s, params::in_range(0.001, 3600), "s",
            "IMU stamps further apart: rejected (absurd gap), > 2 period_s"),
      field("imu_frozen_repeats", &L::imu_frozen_repeats, params::int_in_range(0, 1000), "",
            "IMU samples in a row equal to the one before on all six channels: the IMU hangs, "
            "they are rejected (0: never)"),
      field("imu_predict_steps", &L::imu_predict_steps, params::int_in_range(0, 1000), "",
            "steps in a row predicted without a usable IMU sample (missing, malformed, frozen) "
            "that are still published; later ones are not (dead reckoning)"));
}

struct EstimatorParams {
  double period_s = 0.001;
  double initializing_s = 0.2;
  double dropout_hold_s = 0.05;
  double input_timeout_s = 0.02;
  double degraded_theta_sigma_rad = 0.035;
  std::array<double, 3> imu_position_m{0, 0, 0};
  NoiseParams noise;
  SlipParams slip;
  ContactParams contact;
  RestingParams resting;
  SaturationParams saturation;
  LimitParams limits;
  SyncParams sync;

  std::optional<params::Invalid> validate() const {
    if (limits.max_gap_s <= 2 * period_s) {
      return params::Invalid{"limits.max_gap_s", "must be > 2 * period_s"};
    }
    // A reading beyond full scale cannot be a clipped one: a malformed-sample limit below the
    // range would reject every saturated sample.
    if (saturation.gyro_range_rad_s > limits.gyro_max_rad_s) {
      return params::Invalid{"saturation.gyro_range_rad_s", "must be <= limits.gyro_max_rad_s"};
    }
    if (saturation.accel_range_m_s2 > limits.accel_max_m_s2) {
      return params::Invalid{"saturation.accel_range_m_s2", "must be <= limits.accel_max_m_s2"};
    }
    return std::nullopt;
  }
};
inline auto describe(params::Tag<EstimatorParams>) {
  using E = EstimatorParams;
  using params::field;
  using params::in_range;
  using params::section;
  return params::fields(
      field("period_s", &E::period_s, in_range(1e-5, 0.1), "s", "nominal IMU period"),
      field("initializing_s", &E::initializing_s, in_range(0, 10), "s",
            "INITIALIZING this long after start or a reset"),
      field("dropout_hold_s", &E::dropout_hold_s, in_range(0, 10), "s",
            "IMU_DROPOUT stays set this long after a gap"),
      field("input_timeout_s", &E::input_timeout_s, in_range(1e-4, 10), "s",
            "wheel or hip input missing longer: DEGRADED"),
      field("degraded_theta_sigma_rad", &E::degraded_theta_sigma_rad, in_range(1e-4, 1), "rad",
            "theta sigma above this: DEGRADED"),
      field("imu_position_m", &E::imu_position_m, in_range(-1, 1), "m", "IMU in the body frame"),
      section("noise", &E::noise), section("slip", &E::slip), section("contact", &E::contact),
      section("resting", &E::resting), section("saturation", &E::saturation),
      section("limits", &E::limits), section("sync", &E::sync));
}

// Reads and validates `section` (normally tree.section("estimator")). Throws
// ascento::params::ConfigError "file:line: estimator.key: reason" for a value out of range, a
// wrong type, thresholds out of order, or an unknown key. Every key is optional.
EstimatorParams load_estimator_params(const ascento::params::Node& section);

}  // namespace ascento::estimator
