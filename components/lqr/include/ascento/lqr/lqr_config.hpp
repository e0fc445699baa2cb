// The LQR component's parameters: section `lqr:` of config/controllers.yaml.
#pragma once

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::lqr {

// Six diagonal weights (paper IV-A): Q on x = [theta - theta_eq, theta_dot, v, omega] in
// (1/rad^2, s^2/rad^2, s^2/m^2, s^2/rad^2), R on the wheel torques (1/Nm^2); with integral
// action a seventh, q_position (1/m^2), on p = integral of (v - v_ref) dt (how far the robot is
// ahead of the position its velocity reference implies).
struct LqrWeights {
  double q_theta = 0, q_theta_dot = 0, q_v = 0, q_omega = 0;
  double r_left = 0, r_right = 0;
  double q_position = 0;  // used by the integral design only
};

// Integral action while balancing (section `integral`, optional: without it the paper's
// four-state LQR runs in every mode). Its own design, with its own weights: holding a sustained
// force takes a stiffer loop than the paper's weights give, and the paper's design stays in use
// where the integral does not run (jumping: wheels in the air).
struct IntegralConfig {
  bool enabled = false;
  LqrWeights weights;    // all seven, q_position > 0
  double limit_m = 0.6;  // [0.001, 5]: |p| is clamped to this (m)
  // [0, 10] m/s^2: while the filtered reference accelerates faster than this, p is held: the
  // feed-forward and the state feedback track a manoeuvre, the integral is for what persists.
  double hold_above_accel_m_s2 = 0.05;
};

struct HeightControllerConfig {
  double height_rate_m_s = 0.2;  // (0, 2]: rate limit of the commanded leg height
  double hip_rate_rad_s = 3.0;   // (0, hip max speed]: rate limit of the hip targets
};

// The velocity reference the LQR tracks: the setpoint's v through a critically damped
// second-order filter (both poles at -1/smoothing_s) whose acceleration is limited to
// accel_max_m_s2; that acceleration is fed forward as the lean and torque that accelerate the
// linear model at that rate (GainPoint::accel_feedforward).
struct ReferenceConfig {
  double smoothing_s = 0.15;    // [0.05, 2] s
  double accel_max_m_s2 = 2.0;  // [0.1, 10] m/s^2; above the supervisor's ramp (1.5)
};

struct LqrConfig {
  double period_s = 0.001;  // control period (0, 0.05]: ZOH discretisation step
  int heights = 10;         // [2, 64] design heights, equally spaced over the range
  LqrWeights weights;
  IntegralConfig integral;
  ReferenceConfig reference;
  double torque_limit_nm = 3.5;  // (0, wheel motor peak]: per-wheel saturation
  HeightControllerConfig height;
};

// Reads and validates `lqr`. Throws ascento::params::ConfigError ("file:line: lqr.key: reason")
// for a missing/unknown key, a negative Q weight, an R weight <= 0 (R not positive definite),
// a torque limit above the robot's wheel motor peak, a hip rate above its speed limit or an
// integral limit outside [0.001, 5] m, an integral.weights.q_position <= 0, a reference smoothing
// outside [0.05, 2] s or a reference acceleration limit outside [0.1, 10] m/s^2. The sections
// integral and reference are optional.
LqrConfig load_lqr_config(const ascento::params::Node& lqr, const model::RobotParams& robot);

}  // namespace ascento::lqr
