#include "ascento/hardware/serial/serial_config.hpp"

#include <ascento/framework/params.hpp>

#include "ascento/hardware/serial/serial_port.hpp"

namespace ascento::hardware::serial {

namespace {
params::Check<int> standard_baud() {
  return [](const int& b) -> std::optional<std::string> {
    if (baud_constant(b) == 0) return "not a standard baud rate (got " + std::to_string(b) + ")";
    return std::nullopt;
  };
}
params::Check<std::string> device_path() {
  return [](const std::string& p) -> std::optional<std::string> {
    if (p.empty() || p[0] != '/') return "expected an absolute device path, got '" + p + "'";
    return std::nullopt;
  };
}
}  // namespace

ImuDriverConfig load_imu_config(const params::Node& n) {
  using params::in_range;
  ImuDriverConfig c;
  c.device = n.get<std::string>("device", c.device, device_path());
  c.baud = n.get<int>("baud", c.baud, standard_baud());
  auto& k = c.calibration;
  k.window_samples =
      n.get<int>("calibration_samples", k.window_samples, params::int_in_range(100, 100000));
  k.max_gyro_std_rad_s =
      n.get<double>("calibration_max_gyro_std_rad_s", k.max_gyro_std_rad_s, in_range(1e-5, 1.0));
  k.max_gravity_error_m_s2 = n.get<double>("calibration_max_gravity_error_m_s2",
                                           k.max_gravity_error_m_s2, in_range(0.01, 5.0));
  k.reference_pitch_rad =
      n.get<double>("calibration_reference_pitch_rad", k.reference_pitch_rad, in_range(-1.6, 1.6));
  k.max_tilt_rad = n.get<double>("calibration_max_tilt_rad", k.max_tilt_rad, in_range(0.0, 1.6));
  n.reject_unknown_keys();
  return c;
}

TofDriverConfig load_tof_config(const params::Node& n) {
  using params::in_range;
  TofDriverConfig c;
  c.device = n.get<std::string>("device", c.device, device_path());
  c.baud = n.get<int>("baud", c.baud, standard_baud());
  const auto ch = n.require_array<int, 2>("channels", params::int_in_range(0, 7));
  if (ch[0] == ch[1]) n.fail("channels", "the left and right sensors must be different channels");
  c.tof.channel = ch;
  c.tof.min_range_m = n.get<double>("min_range_m", c.tof.min_range_m, in_range(0.0, 60.0));
  c.tof.max_range_m = n.get<double>("max_range_m", c.tof.max_range_m, in_range(0.01, 60.0));
  if (!(c.tof.min_range_m < c.tof.max_range_m)) n.fail("max_range_m", "must exceed min_range_m");
  n.reject_unknown_keys();
  return c;
}

}  // namespace ascento::hardware::serial
