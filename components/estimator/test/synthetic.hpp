// Synthetic truth and sensor streams for the estimator's tests, replay test and benchmark.
//
// The truth is the model's nonlinear pendulum (model::rk4_step) balanced by the project's LQR at a
// fixed leg height, with a random disturbance torque and velocity / yaw-rate references. Sensors
// are synthesised from it the way the robot would see them: the gyro is the body rate in the body
// frame plus bias and noise; the accelerometer is the specific force at the IMU (second
// difference of the IMU's world position, so pitching and turning accelerations are in it) in
// the body frame plus noise; wheel speeds are relative to the body; hip angles give the height
// and hip torques carry the static leg load (minus the knee spring).
#pragma once

#include <limits>

#include <Eigen/Core>

#include <cmath>
#include <cstdint>
#include <functional>
#include <random>
#include <vector>

#include "ascento/estimator/estimator_params.hpp"
#include "ascento/estimator/types.hpp"
#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::estimator::testing {

inline constexpr double kDeg = M_PI / 180.0;  // rad per degree

struct Config {
  model::RobotParams robot;
  EstimatorParams estimator;
};
// config/robot.yaml and config/controllers.yaml (ASCENTO_CONFIG_DIR or the source tree's).
Config load_config();

struct Truth {
  double theta = 0, theta_dot = 0, v = 0, omega = 0, x = 0, y = 0, gamma = 0, s = 0, h = 0;
  bool contact = true;
};

struct Step {
  Truth truth;
  FusedInput in;
};

// White noise as standard deviations per sample (1 kHz), a constant gyro bias and the seed of
// the draws.
struct SensorNoise {
  double gyro_rad_s = 0.003;   // each axis
  double accel_m_s2 = 0.05;    // each axis
  double wheel_rad_s = 0.02;   // each wheel
  double hip_rad = 0.0005;     // each hip angle
  double hip_torque_nm = 0.2;  // each hip torque
  Eigen::Vector3d gyro_bias_rad_s = Eigen::Vector3d::Zero();
  std::uint64_t seed = 1;
  // Gyro full scale: readings beyond it are clipped and flagged IMU_STATUS_GYRO_SATURATED, as the
  // ADIS16460 does (infinite: never).
  double gyro_range_rad_s = std::numeric_limits<double>::infinity();
  // Accelerometer full scale, clipped and flagged IMU_STATUS_ACCEL_SATURATED likewise.
  double accel_range_m_s2 = std::numeric_limits<double>::infinity();
};

struct Scenario {
  double duration_s = 10;
  double height_m = 0.45;
  double disturbance_nm = 0.3;  // std of the low-passed random wheel torque disturbance
  std::function<double(double)> v_ref = [](double) { return 0.0; };
  std::function<double(double)> omega_ref = [](double) { return 0.0; };
  std::int64_t start_stamp_ns = 1'000'000'000;
  // A push: from kick_at_s on, the body's pitch rate grows by kick_rad_s in total, evenly over
  // kick_duration_s (negative kick_at_s: none).
  double kick_at_s = -1;
  double kick_rad_s = 0;
  double kick_duration_s = 0.001;
};

// The closed-loop trajectory at 1 kHz and its sensor samples (one FusedInput per step, complete).
std::vector<Step> simulate(const Config& c, const Scenario& s, const SensorNoise& n);

// Sensor samples of a robot lying still at tilt theta (full circle) and roll (+ left side up),
// legs unloaded at the given height.
// The legs at `hip_angle_rad` (NaN: fully retracted).
FusedInput static_pose(const Config& c, double theta_rad, double roll_rad, std::int64_t stamp_ns,
                       const SensorNoise& n, std::mt19937_64& rng,
                       double hip_angle_rad = std::numeric_limits<double>::quiet_NaN());

// The world's up direction in the body frame at (theta, roll): the convention of the estimator.
Eigen::Vector3d up_in_body(double theta_rad, double roll_rad);

double wrap(double a);  // to (-pi, pi]

}  // namespace ascento::estimator::testing
