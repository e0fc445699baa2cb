// The LQR component's parameters: section `lqr:` of config/controllers.yaml.
#pragma once

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::lqr {

// Six diagonal weights (paper IV-A): Q on x = [theta - theta_eq, theta_dot, v, omega] in
// (1/rad^2, s^2/rad^2, s^2/m^2, s^2/rad^2), R on the wheel torques (1/Nm^2).
struct LqrWeights {
  double q_theta = 0, q_theta_dot = 0, q_v = 0, q_omega = 0;
  double r_left = 0, r_right = 0;
};

struct HeightControllerConfig {
  double height_rate_m_s = 0.2;  // (0, 2]: rate limit of the commanded leg height
  double hip_rate_rad_s = 3.0;   // (0, hip max speed]: rate limit of the hip targets
};

struct LqrConfig {
  double period_s = 0.001;  // control period (0, 0.05]: ZOH discretisation step
  int heights = 10;         // [2, 64] design heights, equally spaced over the range
  LqrWeights weights;
  double torque_limit_nm = 3.5;  // (0, wheel motor peak]: per-wheel saturation
  HeightControllerConfig height;
};

// Reads and validates `lqr`. Throws ascento::params::ConfigError ("file:line: lqr.key: reason")
// for a missing/unknown key, a negative Q weight, an R weight <= 0 (R not positive definite),
// a torque limit above the robot's wheel motor peak or a hip rate above its speed limit.
LqrConfig load_lqr_config(const ascento::params::Node& lqr, const model::RobotParams& robot);

}  // namespace ascento::lqr
