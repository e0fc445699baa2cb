// The state estimator core (paper II-C, IV-A): Kalman filters on the IMU, the wheel encoders and
// the hip encoders, giving what the LQR, the jump and the recovery controllers need.
//
// Filters (stages.hpp; details and reasons in src/attitude.cpp, src/stages.cpp):
//  - Attitude EKF, state [u (3), b (3)]: u is the world's up direction in the body frame (unit
//    vector), b the gyro bias (rad/s). Gyro propagation; accelerometer measurement of g u after
//    removing the IMU's kinematic acceleration, used only when in contact and when the
//    compensated specific force has about the length g; yaw rate from the wheels (makes the yaw
//    bias observable) when they roll without slip.
//      theta = atan2(-u_x, u_z) in (-pi, pi]  (full circle, + leaning forward)
//      roll  = asin(u_y) in [-pi/2, pi/2]     (+ left side up)
//    Together they describe every tilt exactly once.
//  - Velocity KF, state w: the forward horizontal velocity of the IMU. Predicted with the
//    accelerometer, measured by the wheels (plus the IMU's lever arm motion). A measurement that
//    disagrees with the inertial prediction beyond a gate is wheel slip: not used (re-anchored
//    after slip.max_duration_s). v = w minus the lever arm term.
//  - Odometry x, y, gamma, s integrated from v and omega, with a 3x3 covariance on x, y, gamma.
//  - h and beta from the hip angles through the leg kinematics; ground contact from the leg load
//    (hip torque through the linkage) and from free fall in the accelerometer.
//  - Resting positions from theta and roll while still, with hysteresis.
//
// update() is noexcept, does not allocate and never propagates non-finite values: malformed
// samples (non-finite, out of the limits, time going backwards, absurd gaps) are rejected and
// counted in Estimate::rejected_inputs.
#pragma once

#include <Eigen/Core>

#include <array>
#include <cstdint>

#include "ascento/estimator/estimator_params.hpp"
#include "ascento/estimator/resting.hpp"
#include "ascento/estimator/stages.hpp"
#include "ascento/estimator/types.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::estimator {

class Estimator {
 public:
  // `robot` as loaded by model::load_robot_params, `params` by load_estimator_params.
  Estimator(const model::RobotParams& robot, const EstimatorParams& params);

  // One IMU sample with the wheel and hip samples of its step. Returns the estimate stamped with
  // the IMU sample's stamp; Estimate::valid is false when the IMU sample was rejected for its
  // stamp (not after the previous one, or an absurd gap ahead): nothing is to be published then.
  // A sample with a good stamp but malformed values is rejected too, yet an estimate (predicted
  // from the last good rates, flagged IMU_DROPOUT | INPUT_REJECTED) is still produced.
  const Estimate& update(const FusedInput& in) noexcept;

  // Forget everything (as constructed).
  void reset() noexcept;

  const Estimate& last() const noexcept { return out_; }
  std::uint32_t rejected_inputs() const noexcept { return rejected_; }

 private:
  struct Step;  // what one step's stages hand each other (estimator.cpp)

  // The stages, in the order update() calls them.
  bool pass_time_gate(const FusedInput& in, Step& s) noexcept;
  void read_imu(const data::Imu& imu, Step& s) const noexcept;
  void legs_and_contact(const FusedInput& in, Step& s) noexcept;
  void attitude(const FusedInput& in, Step& s) noexcept;
  void velocity(Step& s) noexcept;
  void write_outputs(const Step& s) noexcept;  // attitude, velocity, odometry, covariances
  std::uint16_t status(const FusedInput& in, const Step& s) const noexcept;
  void finish(const data::Imu& imu, std::uint16_t status) noexcept;

  void start_filters(const data::Imu& imu) noexcept;
  void count_rejected(Step& s) noexcept;

  model::RobotParams robot_;
  EstimatorParams p_;

  TimeGate time_;
  Legs legs_;
  ContactDetector contact_;
  AttitudeFilter attitude_;
  VelocityFilter velocity_;
  Odometry odometry_;
  RestingClassifier resting_;

  // The last good gyro reading (a malformed or missing sample is predicted from it).
  Eigen::Vector3d last_gyro_ = Eigen::Vector3d::Zero();
  // A hung IMU: samples equal to the one before on all six channels (imu_frozen).
  bool imu_frozen(const FusedInput& in) noexcept;
  std::array<double, 6> last_imu_values_{};
  std::int64_t last_imu_stamp_ = -1;
  int imu_repeats_ = 0;
  int steps_without_imu_ = 0;  // in a row, predicted without a usable IMU sample
  // Input freshness (DEGRADED after input_timeout_s without a usable sample).
  std::int64_t last_hip_stamp_ = 0, last_wheel_stamp_ = 0;
  bool hip_seen_ = false, wheel_seen_ = false;

  bool rejected_pending_ = false;
  std::uint32_t rejected_ = 0;
  Estimate out_;
};

}  // namespace ascento::estimator
