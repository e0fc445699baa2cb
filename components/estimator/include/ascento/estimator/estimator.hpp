// The state estimator core (paper II-C, IV-A): Kalman filters on the IMU, the wheel encoders and
// the hip encoders, giving what the LQR, the jump and the recovery controllers need.
//
// Filters (details and reasons in src/estimator.cpp):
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
#include "ascento/estimator/types.hpp"
#include "ascento/model/leg_kinematics.hpp"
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
  using Vector3 = Eigen::Vector3d;
  using Vector6 = Eigen::Matrix<double, 6, 1>;
  using Matrix3 = Eigen::Matrix3d;
  using Matrix6 = Eigen::Matrix<double, 6, 6>;

  // Which gyro axes are clipped at full scale, which of them got a substitute rate, and the tilt
  // random walk (rad/sqrt(s)) each adds to the prediction.
  struct GyroSaturation {
    bool any = false;
    std::array<bool, 3> clipped{};
    std::array<bool, 3> substituted{};
    std::array<double, 3> walk_rad_sqrt_s{};
  };

  void initialize(const data::Imu& imu) noexcept;
  void predict_attitude(const Vector3& gyro, double dt,
                        const GyroSaturation* sat = nullptr) noexcept;
  // Axes of `value` at the full scale `range` (within `margin` when the status bit `flagged`).
  static std::array<bool, 3> clipped_axes(const Vector3& value, bool flagged, double range,
                                          double margin) noexcept;
  // Replaces gyro.y by the pitch rate from the wheels and the inertial velocity (bias added back);
  // returns that rate's variance, 0 when it cannot be formed (gyro unchanged then).
  double substitute_pitch_rate(Vector3& gyro, const Vector3& f, const data::WheelState& wh,
                               const Vector3& d, const Vector3& d_dot, double dt) const noexcept;
  void update_gravity(const Vector3& z, double sigma) noexcept;
  void update_yaw_rate(const Vector3& gyro, double omega_wheels) noexcept;
  void update_contact(bool hip_ok, double accel_norm, double dt) noexcept;

  model::RobotParams robot_;
  EstimatorParams p_;
  model::LegKinematics legs_;
  double standing_load_n_ = 0;  // both legs' load standing still

  // Time.
  bool started_ = false;
  std::int64_t last_stamp_ = 0;
  std::int64_t init_stamp_ = 0;
  std::int64_t last_gap_stamp_ = 0;
  bool had_gap_ = false;
  bool gap_candidate_ = false;
  std::int64_t gap_candidate_stamp_ = 0;

  // Attitude EKF.
  Vector3 u_ = Vector3::UnitZ();
  Vector3 bias_ = Vector3::Zero();
  Matrix6 P_ = Matrix6::Identity();
  Vector3 last_gyro_ = Vector3::Zero();
  double since_clip_s_ = 0;   // time since the last sample with a clipped gyro or accel axis
  bool recovering_ = false;   // the tilt covariance is still grown from a clip
  double known_accel_s_ = 0;  // ... and the wheels' acceleration has been known this long

  // Velocity KF and its helpers.
  double w_ = 0, Pw_ = 1;
  double slip_time_ = 0;
  double kin_h_prev_ = 0, kin_v_prev_ = 0;  // kinematic IMU velocity, horizontal and vertical
  bool kin_prev_ok_ = false;
  // Low-passed specific force, known kinematic acceleration and up vector (tilt measurement).
  bool lp_started_ = false;
  Vector3 f_lp_ = Vector3::Zero(), a_lp_ = Vector3::Zero(), u_lp_ = Vector3::UnitZ();

  // Odometry.
  double x_ = 0, y_ = 0, gamma_ = 0, s_ = 0;
  Matrix3 P_odo_ = Matrix3::Zero();

  // Legs.
  double h_ = 0, beta_ = 0, var_h_ = 1;
  double hip_q_mean_ = 0, hip_qd_mean_ = 0;
  std::int64_t last_hip_stamp_ = 0, last_wheel_stamp_ = 0;
  bool hip_seen_ = false, wheel_seen_ = false;

  // Contact and resting.
  double contact_p_ = 1;
  double contact_evidence_ = 1;  // this sample's contact evidence, unsmoothed
  bool contact_ = true;
  double load_ratio_ = 1;
  RestingClassifier resting_;

  bool rejected_pending_ = false;
  std::uint32_t rejected_ = 0;
  Estimate out_;
};

}  // namespace ascento::estimator
