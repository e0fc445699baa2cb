#include "ascento/hardware/serial/serial_config.hpp"

#include "ascento/hardware/serial/serial_port.hpp"

namespace ascento::hardware::serial {

params::Rule<int> standard_baud() {
  return {[](const int& b) -> std::optional<std::string> {
            if (baud_constant(b) == 0)
              return "not a standard baud rate (got " + std::to_string(b) + ")";
            return std::nullopt;
          },
          "a termios rate"};
}

params::Rule<std::string> device_path() {
  return {[](const std::string& p) -> std::optional<std::string> {
            if (p.empty() || p[0] != '/')
              return "expected an absolute device path, got '" + p + "'";
            return std::nullopt;
          },
          "absolute path"};
}

ImuDriverConfig load_imu_config(const params::Node& n) { return params::load<ImuDriverConfig>(n); }

TofDriverConfig load_tof_config(const params::Node& n) { return params::load<TofDriverConfig>(n); }

}  // namespace ascento::hardware::serial
