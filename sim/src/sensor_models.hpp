// The simulator's sensor models: from the robot's true state at a sample time to the samples
// the hardware drivers publish (Imu, WheelState, HipState, Tof), with the noise, biases,
// saturation, quantisation and rates of the `sim` section (config/sim.yaml) and the sensor
// faults of the disturbance queue. No Bullet: the ToF rays are cast through RayCaster.
// Internal to sim/src; SimCore feeds it every step. No allocation, no exceptions in update().
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <array>
#include <cstdint>

#include "ascento/data/actuator.hpp"
#include "ascento/data/sensors.hpp"
#include "ascento/sim/config.hpp"
#include "ascento/sim/rng.hpp"
#include "disturbance_queue.hpp"

namespace ascento::sim::detail {

// Casts one ray (world frame, m) and returns the fraction of from -> to at its first hit, or a
// negative value if it hits nothing. The robot's own parts are not hit.
class RayCaster {
 public:
  virtual double cast(const Eigen::Vector3d& from_w, const Eigen::Vector3d& to_w) const = 0;

 protected:
  ~RayCaster() = default;
};

// The robot's true state at a sample time. World frame W (z up), body frame B.
struct TrueState {
  std::int64_t t_ns = 0;   // sample time, becomes header.stamp_ns
  std::uint32_t seq = 0;   // header.seq of Imu, WheelState, HipState
  std::uint64_t step = 0;  // control steps since t = 0 (Imu.sample_counter, ToF rate)
  Eigen::Matrix3d body_to_world = Eigen::Matrix3d::Identity();
  Eigen::Vector3d com_velocity_w = Eigen::Vector3d::Zero();  // body CoM velocity, m/s
  Eigen::Vector3d omega_w = Eigen::Vector3d::Zero();         // body angular velocity, rad/s
  Eigen::Vector3d com_b = Eigen::Vector3d::Zero();           // body CoM in B, m
  Eigen::Vector3d ref_point_w = Eigen::Vector3d::Zero();     // origin of B in W, m
  std::array<double, 2> wheel_angle_rad{};  // wheel relative to the shank, per side
  std::array<double, 2> hip_angle_rad{}, hip_velocity_rad_s{};
  std::array<double, 2> hip_torque_nm{}, wheel_torque_nm{};  // the drives' outputs
  data::ActuatorTargets applied{};  // the command the drives execute (modes)
};

class SensorModels {
 public:
  // `seed` seeds the noise; the initial IMU biases (sim.imu.*_bias_std) are drawn here, per
  // axis gyro then accel. `gravity_m_s2` is the specific force at rest.
  SensorModels(const SimConfig& sim, double gravity_m_s2, std::uint64_t seed) noexcept;

  // The samples at x.t_ns. `new_step` is false for the first sample (t = 0, or after placing the
  // robot): no acceleration, no bias walk, the encoder's velocity window filled with the current
  // angle. ToF is sampled only when tof_due(x.step). Draws the same random numbers whatever the
  // state (each channel, each ToF sensor every ToF sample).
  void update(const TrueState& x, const DisturbanceQueue::SensorFaults& faults, bool new_step,
              const RayCaster& rays) noexcept;

  // A ToF sample is taken at control step `step` (every control_rate_hz / tof.rate_hz steps).
  bool tof_due(std::uint64_t step) const noexcept {
    return step % static_cast<std::uint64_t>(tof_every_) == 0;
  }

  const data::Imu& imu() const noexcept { return imu_; }
  const data::WheelState& wheel() const noexcept { return wheel_; }
  const data::HipState& hip() const noexcept { return hip_; }
  const data::Tof& tof() const noexcept { return tof_; }
  const Eigen::Vector3d& gyro_bias() const noexcept { return gyro_bias_; }    // rad/s, B
  const Eigen::Vector3d& accel_bias() const noexcept { return accel_bias_; }  // m/s^2, B

 private:
  static constexpr int kMaxVelocityWindow = 64;
  void update_imu(const TrueState& x, const DisturbanceQueue::SensorFaults& faults,
                  bool new_step) noexcept;
  void update_wheels(const TrueState& x, const DisturbanceQueue::SensorFaults& faults,
                     bool new_step) noexcept;
  void update_hips(const TrueState& x, const DisturbanceQueue::SensorFaults& faults) noexcept;
  void update_tof(const TrueState& x, const DisturbanceQueue::SensorFaults& faults,
                  const RayCaster& rays) noexcept;

  SimConfig cfg_;
  double gravity_m_s2_;
  double dt_;  // control period, s
  int tof_every_;
  Rng rng_;
  // Noise of the ToF sensors past the first two (the mapping ones): a stream of its own, so
  // adding sensors to the mount leaves every other sensor's noise as it was.
  Rng mapping_rng_;
  Eigen::Vector3d gyro_bias_ = Eigen::Vector3d::Zero(), accel_bias_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d imu_vel_prev_ = Eigen::Vector3d::Zero();
  bool imu_dropout_prev_ = false;
  std::array<std::array<double, kMaxVelocityWindow + 1>, 2> enc_hist_{};
  data::Imu imu_;
  data::WheelState wheel_;
  data::HipState hip_;
  data::Tof tof_;
};

}  // namespace ascento::sim::detail
