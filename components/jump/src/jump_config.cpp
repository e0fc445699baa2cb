#include "ascento/jump/jump_config.hpp"

#include <cmath>
#include <string>

namespace ascento::jump {

std::optional<params::Invalid> JumpConfig::validate() const {
  const auto& d = tof_direction_body;
  const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  if (std::abs(norm - 1.0) > 0.01) {
    return params::Invalid{"trigger.tof_direction_body",
                           "must be a unit vector (length " + std::to_string(norm) + ")"};
  }
  if (!(d[0] > 0.1))
    return params::Invalid{"trigger.tof_direction_body", "must look forward (x > 0.1)"};
  if (takeoff_height_m <= retract_height_m + 0.05) {
    return params::Invalid{"extract.takeoff_height_m",
                           "must exceed retract.height_m by more than 0.05 m"};
  }
  if (flight_timeout_s <= contact_min_flight_s) {
    return params::Invalid{"flight.timeout_s", "must exceed contact_min_flight_s"};
  }
  return std::nullopt;
}

JumpConfig load_jump_config(const params::Node& n, const model::RobotParams& robot) {
  JumpConfig c = params::load<JumpConfig>(n, robot);
  // Checked within 1 % of unit length above; the geometry wants it exact.
  const auto& d = c.tof_direction_body;
  const double norm = std::sqrt(d[0] * d[0] + d[1] * d[1] + d[2] * d[2]);
  for (double& x : c.tof_direction_body) x /= norm;
  return c;
}

}  // namespace ascento::jump
