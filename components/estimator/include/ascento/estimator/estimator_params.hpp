// Parameters of the estimator (section `estimator:` of config/controllers.yaml) and their loader.
// Units are SI; every noise figure is a standard deviation.
#pragma once

#include <array>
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
  double max_age_s = 0.005;  // latest mode: |imu stamp - sample stamp| <= this (s), (0, 1]
  // Exact mode: an IMU sample still waiting for its wheel or hip sample after this much wall
  // time is handed out without it (the node's timer). In lockstep nothing else arrives while a
  // step waits, so a sensor dropout would otherwise stall the loop.
  double exact_wait_s = 0.02;
};

struct NoiseParams {
  double gyro_rad_s = 0.005;              // per-sample gyro noise at period_s (rad/s)
  double gyro_bias_walk_rad_s2 = 2e-4;    // bias random walk (rad/s per sqrt(s))
  double gyro_bias_initial_rad_s = 0.05;  // initial bias uncertainty (rad/s)
  double accel_m_s2 = 0.8;          // accelerometer tilt measurement noise incl. unmodelled motion
  double accel_gate_m_s2 = 2.0;     // | |f - a_known| - g | above this: tilt not measured
  double accel_process_m_s2 = 0.5;  // horizontal acceleration noise of the velocity prediction
  double wheel_rad_s = 0.05;        // wheel speed noise (rad/s)
  double yaw_rate_rad_s = 0.05;     // yaw rate from the wheels, noise (rad/s)
  double hip_rad = 0.002;           // hip encoder noise (rad)
  double accel_comp_tau_s = 0.02;   // low-pass of the tilt measurement (s)
};

struct SlipParams {
  double gate_sigma = 5.0;      // innovation beyond this many sigma ...
  double gate_min_m_s = 0.15;   // ... and beyond this (m/s): the wheels slip
  double yaw_gate_rad_s = 0.6;  // wheel vs gyro yaw rate disagreement (rad/s): slip
  double max_duration_s = 0.3;  // longer slip: re-anchor the velocity to the wheels
};

struct ContactParams {
  bool add_knee_spring = true;  // hip torque excludes the knee spring: add it for the leg load
  double load_low = 0.10;       // leg load / standing load below this: no-contact evidence
  double load_high = 0.35;      // above: full contact evidence
  double freefall_low = 0.25;   // |f| / g below this: flight evidence
  double freefall_high = 0.6;   // above: contact evidence
  double tau_s = 0.005;         // smoothing of the contact probability (s)
  double enter = 0.6;           // contact when probability rises above this
  double leave = 0.4;           // no contact when it falls below this
};

struct RestingParams {
  double still_rate_rad_s = 0.15;     // |body rate| below this counts as still
  double leave_rate_rad_s = 1.0;      // above: no longer resting
  double dwell_s = 0.5;               // still and in a region this long: resting
  double hysteresis_rad = 0.15;       // a region is left only this far outside it
  double sideways_roll_rad = 0.9;     // |roll| above: sideways
  double planking_theta_rad = 0.7;    // theta above: planking
  double sitting_theta_rad = -0.7;    // theta below: on the back, sitting ...
  double laying_theta_rad = -1.35;    // ... and below this laying, unless the legs are extended:
  double laying_max_height_m = 0.55;  // leg height from which the wheels reach the floor (sitting)
  double hysteresis_m = 0.03;         // the height bound is left only this far beyond it
};

// Gyro saturation (the ADIS16460 clips at +-100 deg/s and sets IMU_STATUS_GYRO_SATURATED). While
// the pitch axis is clipped its rate comes from the wheel encoders and the inertial velocity; an
// axis with no substitute holds the clipped value. Either way the tilt uncertainty grows as a
// random walk, so the filter re-converges on the accelerometer once the gyro is back in range.
struct SaturationParams {
  double gyro_range_rad_s = 1.745;    // the gyro's full scale (rad/s), <= limits.gyro_max_rad_s
  double range_margin_rad_s = 0.005;  // a flagged axis within this of full scale is clipped (rad/s)
  // Tilt random walk while the pitch rate comes from the wheels (rad/sqrt(s)): the substitute's
  // error (mostly the inertial velocity error over the lever arm) persists over a saturation.
  double wheel_tilt_walk_rad_sqrt_s = 0.1;
  // ... and while an axis holds its clipped value (no substitute: the true rate is beyond it by an
  // unknown amount) (rad/sqrt(s)).
  double held_tilt_walk_rad_sqrt_s = 0.6;
  // Accelerometer full scale (+-5 g) and margin (m/s^2): a clipped axis is replaced by its
  // prediction, and the velocity it hid is uncertain by this much per clipped sample (m/s).
  double accel_range_m_s2 = 49.0;
  double accel_range_margin_m_s2 = 0.1;
  double accel_clip_velocity_sigma_m_s = 0.2;
  // The accelerometer's tilt is used again this long after the last clipped sample (s): the
  // tilt low-pass (noise.accel_comp_tau_s) has forgotten the clipped samples by then.
  double tilt_resume_s = 0.06;
};

struct LimitParams {
  double gyro_max_rad_s = 40.0;  // larger |rate|: the sample is malformed
  double accel_max_m_s2 = 300.0;
  double wheel_speed_max_rad_s = 200.0;
  double hip_margin_rad = 0.3;  // hip angle beyond the mechanical range by this: malformed
  double max_gap_s = 0.5;       // IMU stamps further apart: rejected (absurd gap)
};

struct EstimatorParams {
  double period_s = 0.001;                  // nominal IMU period (s)
  double initializing_s = 0.2;              // INITIALIZING this long after start or a reset (s)
  double dropout_hold_s = 0.05;             // IMU_DROPOUT stays set this long after a gap (s)
  double input_timeout_s = 0.02;            // wheel/hip missing longer: DEGRADED (s)
  double degraded_theta_sigma_rad = 0.035;  // theta sigma above: DEGRADED
  std::array<double, 3> imu_position_m{0, 0, 0};  // IMU in the body frame (m)
  NoiseParams noise;
  SlipParams slip;
  ContactParams contact;
  RestingParams resting;
  SaturationParams saturation;
  LimitParams limits;
  SyncParams sync;
};

// Reads and validates `section` (normally tree.section("estimator")). Throws
// ascento::params::ConfigError "file:line: estimator.key: reason" for a value out of range, a
// wrong type, thresholds out of order, or an unknown key. Every key is optional.
EstimatorParams load_estimator_params(const ascento::params::Node& section);

}  // namespace ascento::estimator
