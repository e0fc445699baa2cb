// Standstill calibration of the IMU: gyro bias and the tilt of the sensor's mounting.
//
// While the robot rests in its calibration pose (sitting on its stand, body pitch
// `reference_pitch_rad`, no motion), samples are averaged over a window. A window in which the
// robot moved (gyro spread or specific-force magnitude off) is thrown away and a new one starts.
// Result: gyro bias (subtracted), and the roll/pitch rotation that maps the measured gravity
// direction onto the one the reference pose implies. Yaw of the mounting is not observable from
// gravity and is left to the mechanical design.
#pragma once

#include <array>
#include <cstdint>

#include "ascento/hardware/serial/imu_bridge.hpp"

namespace ascento::hardware::serial {

struct ImuCalibrationConfig {
  int window_samples = 2000;            // 2 s at 1 kHz
  double max_gyro_std_rad_s = 0.01;     // standstill: spread of each gyro axis below this
  double max_gravity_error_m_s2 = 0.5;  // | |f| - g | below this
  double reference_pitch_rad = 0.0;     // body pitch in the calibration pose (forward positive)
  double max_tilt_rad = 0.35;           // a larger mounting tilt is a mistake, not a calibration
};

struct ImuCalibration {
  bool valid = false;
  std::array<double, 3> gyro_bias_rad_s{};
  double roll_rad = 0.0;   // correction applied first, about x
  double pitch_rad = 0.0;  // then about y
};

class ImuCalibrator {
 public:
  explicit ImuCalibrator(const ImuCalibrationConfig& c = {});
  // Adds a sample; returns true when a window completed and calibration() is valid.
  bool add(const data::Imu& s) noexcept;
  const ImuCalibration& calibration() const noexcept { return cal_; }
  int windows_rejected() const noexcept { return rejected_; }
  const char* rejection_reason() const noexcept { return reason_; }
  void reset() noexcept;

 private:
  ImuCalibrationConfig c_;
  ImuCalibration cal_;
  int n_ = 0;
  std::array<double, 3> sum_g_{}, sum_g2_{}, sum_a_{};
  int rejected_ = 0;
  const char* reason_ = "";
};

// Applies a calibration in place: bias removed, rotated into the body frame, IMU_STATUS_NOT_
// CALIBRATED set when `cal` is not valid.
void apply_calibration(const ImuCalibration& cal, data::Imu& s) noexcept;

}  // namespace ascento::hardware::serial
