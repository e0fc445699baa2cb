#include "sensor_models.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::sim::detail {
namespace {
constexpr double kPi = 3.14159265358979323846;
using data::Sensor;
constexpr std::size_t sensor_index(Sensor s) { return data::to_underlying(s); }
}  // namespace

SensorModels::SensorModels(const SimConfig& sim, double gravity_m_s2, std::uint64_t seed) noexcept
    : cfg_(sim),
      gravity_m_s2_(gravity_m_s2),
      dt_(1e-9 * static_cast<double>(std::llround(1e9 / sim.control_rate_hz))),
      tof_every_(std::max(1, static_cast<int>(std::lround(sim.control_rate_hz / sim.tof.rate_hz)))),
      rng_(seed),
      mapping_rng_(seed ^ 0x746f662d6d6170ULL) {
  for (int i = 0; i < 3; ++i) {
    gyro_bias_[i] = rng_.normal(sim.imu.gyro_bias_std_rad_s) + sim.model_error.gyro_bias_rad_s[i];
    accel_bias_[i] = rng_.normal(sim.imu.accel_bias_std_m_s2) + sim.model_error.accel_bias_m_s2[i];
  }
}

void SensorModels::update(const TrueState& x, const DisturbanceQueue::SensorFaults& faults,
                          bool new_step, const RayCaster& rays) noexcept {
  // The order of the models is the order of their random draws.
  update_imu(x, faults, new_step);
  update_wheels(x, faults, new_step);
  update_hips(x, faults);
  if (tof_due(x.step)) update_tof(x, faults, rays);
}

// Gyro and specific force at the sensor's mounting point, body frame.
void SensorModels::update_imu(const TrueState& x, const DisturbanceQueue::SensorFaults& faults,
                              bool new_step) noexcept {
  const auto& extra_noise = faults.extra_noise;
  const auto& bias_vec = faults.bias_vector;
  const auto& bias_mag = faults.bias_magnitude;
  const bool imu_dropped = faults.imu_dropped;
  const double dt = dt_;
  const Eigen::Matrix3d& R = x.body_to_world;
  const Eigen::Vector3d& omega = x.omega_w;
  const Eigen::Vector3d r_imu = R * (cfg_.imu.position_body_m - x.com_b);
  const Eigen::Vector3d v_imu = x.com_velocity_w + omega.cross(r_imu);
  const Eigen::Vector3d acc =
      new_step ? Eigen::Vector3d((v_imu - imu_vel_prev_) / dt) : Eigen::Vector3d::Zero();
  imu_vel_prev_ = v_imu;
  const Eigen::Vector3d f = R.transpose() * (acc + Eigen::Vector3d(0, 0, gravity_m_s2_));
  const Eigen::Vector3d w = R.transpose() * omega;
  if (new_step) {
    const double sq = std::sqrt(dt);
    for (int i = 0; i < 3; ++i) {
      gyro_bias_[i] += rng_.normal(cfg_.imu.gyro_bias_walk_rad_s_sqrt_s * sq);
      accel_bias_[i] += rng_.normal(cfg_.imu.accel_bias_walk_m_s2_sqrt_s * sq);
    }
  }
  const auto held_gyro = imu_.angular_velocity_rad_s;
  const auto held_accel = imu_.linear_acceleration_m_s2;
  const std::size_t si = sensor_index(Sensor::kImu);
  imu_.header.stamp_ns = x.t_ns;
  imu_.header.seq = x.seq;
  // The first sample after a dropout tells the reader that samples were lost.
  imu_.status =
      imu_dropout_prev_ && !imu_dropped ? data::ImuStatus::kSampleMissed : data::ImuStatus::kOk;
  imu_dropout_prev_ = imu_dropped;
  for (int i = 0; i < 3; ++i) {
    double g = w[i] + gyro_bias_[i] + rng_.normal(cfg_.imu.gyro_noise_std_rad_s) +
               bias_vec[sensor_index(Sensor::kImu)][i] +
               rng_.normal(extra_noise[sensor_index(Sensor::kImu)]);
    double a = f[i] + accel_bias_[i] + rng_.normal(cfg_.imu.accel_noise_std_m_s2) +
               bias_mag[sensor_index(Sensor::kImu)] +
               rng_.normal(extra_noise[sensor_index(Sensor::kImu)]);
    g += faults.spike[si];
    a += faults.spike[si];
    if (std::abs(g) > cfg_.imu.gyro_range_rad_s) {
      g = std::copysign(cfg_.imu.gyro_range_rad_s, g);
      imu_.status |= data::ImuStatus::kGyroSaturated;
    }
    if (std::abs(a) > cfg_.imu.accel_range_m_s2) {
      a = std::copysign(cfg_.imu.accel_range_m_s2, a);
      imu_.status |= data::ImuStatus::kAccelSaturated;
    }
    imu_.angular_velocity_rad_s[i] = g;
    imu_.linear_acceleration_m_s2[i] = a;
  }
  // A hung sensor repeats its last reading, a dead one reads zeros; the noise above is drawn
  // all the same, so the random sequence does not depend on the faults.
  if (faults.stuck[si] || faults.zero[si]) {
    imu_.status &= static_cast<std::uint16_t>(
        ~(data::ImuStatus::kGyroSaturated | data::ImuStatus::kAccelSaturated));
    if (faults.zero[si]) {
      imu_.angular_velocity_rad_s = {};
      imu_.linear_acceleration_m_s2 = {};
    } else {
      imu_.angular_velocity_rad_s = held_gyro;
      imu_.linear_acceleration_m_s2 = held_accel;
    }
  }
  imu_.temperature_c = cfg_.imu.temperature_c;
  imu_.sample_counter = static_cast<std::uint32_t>(x.step);
}

// Wheel encoders: quantised angle, velocity from the quantised angle over a window.
void SensorModels::update_wheels(const TrueState& x, const DisturbanceQueue::SensorFaults& faults,
                                 bool new_step) noexcept {
  const auto& extra_noise = faults.extra_noise;
  const auto& bias_vec = faults.bias_vector;
  const double dt = dt_;
  const double res = 2 * kPi / cfg_.wheel_encoder.counts_per_rev;
  const int win = cfg_.wheel_encoder.velocity_window_steps;
  const std::size_t si = sensor_index(Sensor::kWheel);
  wheel_.header.stamp_ns = x.t_ns;
  wheel_.header.seq = x.seq;
  for (int s = 0; s < 2; ++s) {
    const double angle = x.wheel_angle_rad[s];
    auto& h = enc_hist_[s];
    // An encoder that stops counting keeps its last count: the velocity from it falls to 0 as
    // the window passes.
    const double quant = faults.stuck[si] && new_step ? h[0] : std::floor(angle / res) * res;
    if (!new_step) h.fill(quant);
    for (int i = win; i > 0; --i) h[i] = h[i - 1];
    h[0] = quant;
    const double vel = (h[0] - h[win]) / (win * dt);
    const double n = extra_noise[sensor_index(Sensor::kWheel)];
    wheel_.position_rad[s] = quant + rng_.normal(n) + faults.spike[si];
    wheel_.velocity_rad_s[s] =
        vel + bias_vec[sensor_index(Sensor::kWheel)][s] + rng_.normal(n) + faults.spike[si];
    wheel_.torque_nm[s] =
        x.wheel_torque_nm[s] + rng_.normal(cfg_.wheel_encoder.torque_noise_std_nm);
    if (faults.zero[si])
      wheel_.position_rad[s] = wheel_.velocity_rad_s[s] = wheel_.torque_nm[s] = 0;
    wheel_.bus_voltage_v[s] = cfg_.wheel_encoder.bus_voltage_v;
    const bool enabled = x.applied.wheel_mode != data::WheelMode::kDisabled;
    wheel_.drive_state[s] = enabled ? data::DriveState::kEnabled : data::DriveState::kDisabled;
    wheel_.statusword[s] = enabled ? 0x0037 : 0x0040;
    wheel_.error_code[s] = 0;
  }
}

// Hip actuators: quantised angle, velocity and measured torque with noise, the executed mode.
void SensorModels::update_hips(const TrueState& x,
                               const DisturbanceQueue::SensorFaults& faults) noexcept {
  const auto& extra_noise = faults.extra_noise;
  const auto& bias_vec = faults.bias_vector;
  const double res = 2 * kPi / cfg_.hip_sensor.counts_per_rev;
  const std::size_t si = sensor_index(Sensor::kHip);
  const auto held_q = hip_.position_rad, held_dq = hip_.velocity_rad_s, held_tau = hip_.torque_nm;
  hip_.header.stamp_ns = x.t_ns;
  hip_.header.seq = x.seq;
  for (int s = 0; s < 2; ++s) {
    const double n = extra_noise[sensor_index(Sensor::kHip)];
    hip_.position_rad[s] = std::round(x.hip_angle_rad[s] / res) * res +
                           bias_vec[sensor_index(Sensor::kHip)][s] + rng_.normal(n);
    hip_.velocity_rad_s[s] = x.hip_velocity_rad_s[s] +
                             rng_.normal(cfg_.hip_sensor.velocity_noise_std_rad_s) + rng_.normal(n);
    hip_.torque_nm[s] =
        x.hip_torque_nm[s] + rng_.normal(cfg_.hip_sensor.torque_noise_std_nm) + rng_.normal(n);
    hip_.position_rad[s] += faults.spike[si];
    hip_.velocity_rad_s[s] += faults.spike[si];
    hip_.torque_nm[s] += faults.spike[si];
    if (faults.stuck[si]) {
      hip_.position_rad[s] = held_q[s];
      hip_.velocity_rad_s[s] = held_dq[s];
      hip_.torque_nm[s] = held_tau[s];
    }
    if (faults.zero[si]) hip_.position_rad[s] = hip_.velocity_rad_s[s] = hip_.torque_nm[s] = 0;
    hip_.temperature_c[s] = cfg_.hip_sensor.temperature_c;
    hip_.error_code[s] = 0;
    // HipState.mode is the integer of the mode executed; an unknown commanded mode acts as
    // DISABLED (actuators.hpp).
    hip_.mode[s] = data::to_underlying(x.applied.hip_mode[s] <= data::HipMode::kDamping
                                           ? x.applied.hip_mode[s]
                                           : data::HipMode::kDisabled);
    hip_.drive_state[s] = hip_.mode[s] == data::to_underlying(data::HipMode::kDisabled)
                              ? data::DriveState::kDisabled
                              : data::DriveState::kEnabled;
  }
}

// ToF: one ray per sensor from its mounting point along its axis, valid inside the range.
void SensorModels::update_tof(const TrueState& x, const DisturbanceQueue::SensorFaults& faults,
                              const RayCaster& rays) noexcept {
  const auto& extra_noise = faults.extra_noise;
  const auto& bias_vec = faults.bias_vector;
  const Eigen::Matrix3d& R = x.body_to_world;
  const std::size_t si = sensor_index(Sensor::kTof);
  const auto held_d = tof_.distance_m;
  const auto held_mask = tof_.valid_mask;
  tof_.header.stamp_ns = x.t_ns;
  tof_.header.seq = static_cast<std::uint32_t>(x.step / tof_every_);
  tof_.num_sensors = static_cast<std::uint8_t>(cfg_.tof.sensors.size());
  tof_.valid_mask = 0;
  const Eigen::Vector3d& ref = x.ref_point_w;
  for (std::size_t i = 0; i < cfg_.tof.sensors.size(); ++i) {
    const auto& sc = cfg_.tof.sensors[i];
    const Eigen::Vector3d from = ref + R * sc.position_body_m;
    const Eigen::Vector3d to = from + R * sc.direction_body * cfg_.tof.max_range_m;
    const double hit = rays.cast(from, to);
    // Noise is drawn for every sensor every sample so the random sequence does not depend on
    // what the rays hit.
    Rng& rng = i < 2 ? rng_ : mapping_rng_;
    const double noise =
        rng.normal(cfg_.tof.noise_std_m) + rng.normal(extra_noise[sensor_index(Sensor::kTof)]);
    tof_.distance_m[i] = 0;
    if (hit >= 0) {
      const double d = hit * cfg_.tof.max_range_m + noise +
                       (i < 3 ? bias_vec[sensor_index(Sensor::kTof)][i] : 0.0) + faults.spike[si];
      if (d >= cfg_.tof.min_range_m && d <= cfg_.tof.max_range_m) {
        tof_.distance_m[i] = static_cast<float>(d);
        tof_.valid_mask |= static_cast<std::uint8_t>(1u << i);
      }
    }
  }
  if (faults.stuck[si]) {
    tof_.distance_m = held_d;
    tof_.valid_mask = held_mask;
  }
  // A reading of 0 is below the range: the driver publishes it as no return (multiflex.cpp).
  if (faults.zero[si]) {
    tof_.distance_m = {};
    tof_.valid_mask = 0;
  }
}

}  // namespace ascento::sim::detail
