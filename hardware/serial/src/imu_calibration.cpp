#include "ascento/hardware/serial/imu_calibration.hpp"

#include <cmath>

namespace ascento::hardware::serial {

namespace {
constexpr double kG = 9.80665;
using V3 = std::array<double, 3>;
V3 rot_x(const V3& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {v[0], c * v[1] - s * v[2], s * v[1] + c * v[2]};
}
V3 rot_y(const V3& v, double a) {
  const double c = std::cos(a), s = std::sin(a);
  return {c * v[0] + s * v[2], v[1], -s * v[0] + c * v[2]};
}
}  // namespace

ImuCalibrator::ImuCalibrator(const ImuCalibrationConfig& c) : c_(c) {}

void ImuCalibrator::reset() noexcept {
  n_ = 0;
  sum_g_ = sum_g2_ = sum_a_ = {};
}

bool ImuCalibrator::add(const data::Imu& s) noexcept {
  if (s.status & (data::ImuStatus::kGyroSaturated | data::ImuStatus::kAccelSaturated |
                  data::ImuStatus::kSelfTestFailed)) {
    ++rejected_;
    reason_ = "sensor saturated or failed";
    reset();
    return false;
  }
  for (int i = 0; i < 3; ++i) {
    sum_g_[i] += s.angular_velocity_rad_s[i];
    sum_g2_[i] += s.angular_velocity_rad_s[i] * s.angular_velocity_rad_s[i];
    sum_a_[i] += s.linear_acceleration_m_s2[i];
  }
  if (++n_ < c_.window_samples) return false;
  const double n = n_;
  V3 mean_g{}, mean_a{};
  double worst_std = 0.0;
  for (int i = 0; i < 3; ++i) {
    mean_g[i] = sum_g_[i] / n;
    mean_a[i] = sum_a_[i] / n;
    const double var = std::fmax(0.0, sum_g2_[i] / n - mean_g[i] * mean_g[i]);
    worst_std = std::fmax(worst_std, std::sqrt(var));
  }
  reset();
  const double norm =
      std::sqrt(mean_a[0] * mean_a[0] + mean_a[1] * mean_a[1] + mean_a[2] * mean_a[2]);
  if (worst_std > c_.max_gyro_std_rad_s) {
    ++rejected_;
    reason_ = "moving: gyro spread too large";
    return false;
  }
  if (std::fabs(norm - kG) > c_.max_gravity_error_m_s2) {
    ++rejected_;
    reason_ = "moving: specific force is not gravity";
    return false;
  }
  // Rx(roll) zeroes the y component, then Ry(level) the x component: the sensor is level; the
  // reference pose's pitch is then put back (at rest f_body = g (-sin p, 0, cos p)).
  const double roll = std::atan2(mean_a[1], mean_a[2]);
  const V3 a1 = rot_x(mean_a, roll);
  const double level = -std::atan2(a1[0], a1[2]);
  const double pitch = level - c_.reference_pitch_rad;
  if (std::fabs(roll) > c_.max_tilt_rad || std::fabs(pitch) > c_.max_tilt_rad) {
    ++rejected_;
    reason_ = "mounting tilt beyond max_tilt_rad";
    return false;
  }
  cal_.valid = true;
  cal_.gyro_bias_rad_s = mean_g;
  cal_.roll_rad = roll;
  cal_.pitch_rad = pitch;
  return true;
}

void apply_calibration(const ImuCalibration& cal, data::Imu& s) noexcept {
  if (!cal.valid) {
    s.status |= data::ImuStatus::kNotCalibrated;
    return;
  }
  V3 g = s.angular_velocity_rad_s;
  for (int i = 0; i < 3; ++i) g[i] -= cal.gyro_bias_rad_s[i];
  s.angular_velocity_rad_s = rot_y(rot_x(g, cal.roll_rad), cal.pitch_rad);
  s.linear_acceleration_m_s2 =
      rot_y(rot_x(s.linear_acceleration_m_s2, cal.roll_rad), cal.pitch_rad);
}

}  // namespace ascento::hardware::serial
