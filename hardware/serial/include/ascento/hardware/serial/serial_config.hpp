// Parameters of the serial sensor drivers (sections `imu:` and `tof:` of hardware.yaml), declared
// once: the loaders and the tables in hardware/README.md both come from the describe()s below.
#pragma once

#include <ascento/framework/params.hpp>

#include <optional>
#include <string>

#include "ascento/hardware/param_items.hpp"
#include "ascento/hardware/serial/imu_calibration.hpp"
#include "ascento/hardware/serial/multiflex.hpp"

namespace ascento::hardware::serial {

// An absolute device path (a udev name such as /dev/ascento-imu).
params::Rule<std::string> device_path();
// A baud rate termios knows (serial_port.hpp).
params::Rule<int> standard_baud();

// The calibration keys sit in the `imu:` mapping itself, prefixed `calibration_`.
inline auto describe(params::Tag<ImuCalibrationConfig>) {
  using K = ImuCalibrationConfig;
  return params::fields(
      field("calibration_samples", &K::window_samples, int_in_range(100, 100000), "samples",
            "standstill window averaged at start-up"),
      field("calibration_max_gyro_std_rad_s", &K::max_gyro_std_rad_s, in_range(1e-5, 1.0), "rad/s",
            "standstill: spread of each gyro axis below this"),
      field("calibration_max_gravity_error_m_s2", &K::max_gravity_error_m_s2, in_range(0.01, 5.0),
            "m/s^2", "standstill: \\| \\|f\\| - g \\| below this"),
      field("calibration_reference_pitch_rad", &K::reference_pitch_rad, in_range(-1.6, 1.6), "rad",
            "body pitch in the calibration pose (forward positive)"),
      field("calibration_max_tilt_rad", &K::max_tilt_rad, in_range(0.0, 1.6), "rad",
            "a larger mounting tilt is refused as a mistake"));
}

struct ImuDriverConfig {
  std::string device = "/dev/ascento-imu";  // stable udev name of the bridge's serial port
  int baud = 1000000;
  ImuCalibrationConfig calibration;
};
inline auto describe(params::Tag<ImuDriverConfig>) {
  using C = ImuDriverConfig;
  return params::fields(field("device", &C::device, device_path(), "", "the bridge's serial port"),
                        field("baud", &C::baud, standard_baud(), "bit/s", "line rate"),
                        flat(&C::calibration));
}

inline auto describe(params::Tag<TofConfig>) {
  using T = TofConfig;
  return params::fields(field("channels", &T::channel, int_in_range(-1, 7), "",
                              "board channel of each mount position (config/planner.yaml "
                              "`mapping.sensors` order; [0], [1] the jump's pair), -1: none "
                              "fitted there")
                            .required(),
                        field("min_range_m", &T::min_range_m, in_range(0.0, 60.0), "m",
                              "shorter readings are not valid"),
                        field("max_range_m", &T::max_range_m, in_range(0.01, 60.0), "m",
                              "longer readings are not valid, > min_range_m"));
}

struct TofDriverConfig {
  std::string device = "/dev/ascento-tof";
  int baud = 115200;
  TofConfig tof;

  std::optional<params::Invalid> validate() const {
    for (std::size_t k = 0; k < 2; ++k) {
      if (tof.channel[k] == kTofNotFitted) {
        return params::Invalid{"channels",
                               "sensors 0 and 1 (the jump's forward pair) must be "
                               "fitted (got -1 at [" +
                                   std::to_string(k) + "])"};
      }
    }
    for (std::size_t i = 0; i < tof.channel.size(); ++i) {
      for (std::size_t j = i + 1; j < tof.channel.size(); ++j) {
        if (tof.channel[i] != kTofNotFitted && tof.channel[i] == tof.channel[j]) {
          return params::Invalid{"channels", "board channel " + std::to_string(tof.channel[i]) +
                                                 " is given to sensors " + std::to_string(i) +
                                                 " and " + std::to_string(j)};
        }
      }
    }
    if (!(tof.min_range_m < tof.max_range_m)) {
      return params::Invalid{"max_range_m", "must exceed min_range_m"};
    }
    return std::nullopt;
  }
};
inline auto describe(params::Tag<TofDriverConfig>) {
  using C = TofDriverConfig;
  return params::fields(
      field("device", &C::device, device_path(), "", "the Multiflex's serial port"),
      field("baud", &C::baud, standard_baud(), "bit/s", "line rate"), flat(&C::tof));
}

// Throw params::ConfigError ("file:line: key: reason").
ImuDriverConfig load_imu_config(const params::Node& node);
TofDriverConfig load_tof_config(const params::Node& node);

}  // namespace ascento::hardware::serial
