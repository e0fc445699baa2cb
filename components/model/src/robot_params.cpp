#include "ascento/model/robot_params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ascento::model {

double MotorLimits::available_torque(double speed) const noexcept {
  const double w = std::abs(speed);
  if (!(w == w)) return 0.0;
  if (w <= corner_speed_rad_s) return peak_torque_nm;
  if (w >= max_speed_rad_s) return 0.0;
  return peak_torque_nm * (max_speed_rad_s - w) / (max_speed_rad_s - corner_speed_rad_s);
}

std::optional<params::Invalid> MotorLimits::validate() const {
  if (corner_speed_rad_s > max_speed_rad_s) {
    return params::Invalid{"corner_speed_rad_s",
                           "must be <= max_speed_rad_s (" + std::to_string(max_speed_rad_s) + ")"};
  }
  return std::nullopt;
}

std::optional<params::Invalid> RobotParams::validate() const {
  if (!(hip_angle_max_rad > hip_angle_min_rad)) {
    return params::Invalid{"leg.hip_angle_max_rad", "must be > hip_angle_min_rad"};
  }
  if (!(height_max_m > height_min_m)) {
    return params::Invalid{"leg.height_max_m", "must be > height_min_m"};
  }
  // A wheel cannot have more spin inertia than all its mass on the rim.
  const double ring = wheel_mass_kg * wheel_radius_m * wheel_radius_m;
  if (wheel_spin_inertia_kg_m2 > ring) {
    return params::Invalid{
        "wheel.spin_inertia_kg_m2",
        "exceeds mass * radius^2 = " + std::to_string(ring) + " kg m^2 (all mass on the rim)"};
  }
  const double sum = sum_of_masses_kg();
  if (std::abs(sum - total_mass_kg) > 0.01 * total_mass_kg) {
    std::ostringstream os;
    os << "parts add up to " << sum << " kg (body + 2 x (thigh + shank + coupler + wheel)), "
       << "more than 1 % from total_mass_kg " << total_mass_kg;
    return params::Invalid{"total_mass_kg", os.str()};
  }
  const auto& I = body_inertia_kg_m2;
  if (I.x() + I.y() < I.z() || I.y() + I.z() < I.x() || I.z() + I.x() < I.y()) {
    return params::Invalid{"body.inertia_kg_m2",
                           "violates the triangle inequality of principal inertias"};
  }
  try {
    (void)make_leg_kinematics(*this);
  } catch (const std::invalid_argument& e) {
    const std::string why = e.what();
    return params::Invalid{why.rfind("height range", 0) == 0 ? "leg.height_max_m" : "leg.linkage",
                           why};
  }
  return std::nullopt;
}

RobotParams load_robot_params(const params::Node& r) { return params::load<RobotParams>(r); }

LegKinematics make_leg_kinematics(const RobotParams& p) {
  return LegKinematics(p.linkage, p.wheel_radius_m, p.hip_angle_min_rad, p.hip_angle_max_rad,
                       p.height_min_m, p.height_max_m, p.knee_spring);
}

}  // namespace ascento::model
