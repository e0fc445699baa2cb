// Parameters of the serial sensor drivers (hardware/README.md lists them with units).
#pragma once

#include <string>

#include "ascento/hardware/serial/imu_calibration.hpp"
#include "ascento/hardware/serial/multiflex.hpp"

namespace ascento::params {
class Node;
}

namespace ascento::hardware::serial {

struct ImuDriverConfig {
  std::string device = "/dev/ascento-imu";  // stable udev name of the bridge's serial port
  int baud = 1000000;
  ImuCalibrationConfig calibration;
};

struct TofDriverConfig {
  std::string device = "/dev/ascento-tof";
  int baud = 115200;
  TofConfig tof;
};

// Throw params::ConfigError ("file:line: key: reason").
ImuDriverConfig load_imu_config(const params::Node& node);
TofDriverConfig load_tof_config(const params::Node& node);

}  // namespace ascento::hardware::serial
