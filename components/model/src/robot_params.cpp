#include "ascento/model/robot_params.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ascento::model {

using ascento::params::Check;
using ascento::params::Node;
using ascento::params::non_negative;
using ascento::params::positive;

double MotorLimits::available_torque(double speed) const noexcept {
  const double w = std::abs(speed);
  if (!(w == w)) return 0.0;
  if (w <= corner_speed_rad_s) return peak_torque_nm;
  if (w >= max_speed_rad_s) return 0.0;
  return peak_torque_nm * (max_speed_rad_s - w) / (max_speed_rad_s - corner_speed_rad_s);
}

namespace {

MotorLimits load_motor(const Node& n) {
  MotorLimits m;
  m.peak_torque_nm = n.require<double>("peak_torque_nm", positive());
  m.corner_speed_rad_s = n.require<double>("corner_speed_rad_s", positive());
  m.max_speed_rad_s = n.require<double>("max_speed_rad_s", positive());
  m.viscous_damping_nm_s_rad = n.get<double>("viscous_damping_nm_s_rad", 0.0, non_negative());
  if (m.corner_speed_rad_s > m.max_speed_rad_s) {
    n.fail("corner_speed_rad_s",
           "must be <= max_speed_rad_s (" + std::to_string(m.max_speed_rad_s) + ")");
  }
  n.reject_unknown_keys();
  return m;
}

Eigen::Vector3d vec3(const Node& n, const char* key, const Check<double>& check) {
  const auto a = n.require_array<double, 3>(key, check);
  return Eigen::Vector3d(a[0], a[1], a[2]);
}

}  // namespace

RobotParams load_robot_params(const Node& r) {
  RobotParams p;
  p.gravity_m_s2 = r.get<double>("gravity_m_s2", 9.81, ascento::params::in_range(9.7, 9.9));
  p.total_mass_kg = r.require<double>("total_mass_kg", positive());

  const Node body = r.require_child("body");
  p.body_mass_kg = body.require<double>("mass_kg", positive());
  p.body_com_m = vec3(body, "com_m", ascento::params::in_range(-0.5, 0.5));
  p.body_inertia_kg_m2 = vec3(body, "inertia_kg_m2", positive());
  body.reject_unknown_keys();

  const Node leg = r.require_child("leg");
  p.thigh_mass_kg = leg.require<double>("thigh_mass_kg", positive());
  p.shank_mass_kg = leg.require<double>("shank_mass_kg", positive());
  p.coupler_mass_kg = leg.require<double>("coupler_mass_kg", positive());
  const Node lk = leg.require_child("linkage");
  p.linkage.thigh_length_m = lk.require<double>("thigh_length_m", positive());
  p.linkage.shank_length_m = lk.require<double>("shank_length_m", positive());
  p.linkage.shank_extension_m = lk.require<double>("shank_extension_m", positive());
  p.linkage.coupler_length_m = lk.require<double>("coupler_length_m", positive());
  p.linkage.coupler_pivot_x_m = lk.require<double>("coupler_pivot_x_m");
  p.linkage.coupler_pivot_z_m = lk.require<double>("coupler_pivot_z_m");
  p.linkage.branch = lk.require<int>("branch", [](const int& b) -> std::optional<std::string> {
    if (b == 1 || b == -1) return std::nullopt;
    return "must be +1 or -1 (got " + std::to_string(b) + ")";
  });
  lk.reject_unknown_keys();
  p.hip_angle_min_rad =
      leg.require<double>("hip_angle_min_rad", ascento::params::in_range(-3.2, 3.2));
  p.hip_angle_max_rad =
      leg.require<double>("hip_angle_max_rad", ascento::params::in_range(-3.2, 3.2));
  if (!(p.hip_angle_max_rad > p.hip_angle_min_rad)) {
    leg.fail("hip_angle_max_rad", "must be > hip_angle_min_rad");
  }
  p.height_min_m = leg.require<double>("height_min_m", positive());
  p.height_max_m = leg.require<double>("height_max_m", positive());
  if (!(p.height_max_m > p.height_min_m)) leg.fail("height_max_m", "must be > height_min_m");
  const Node spring = leg.require_child("knee_spring");
  p.knee_spring.stiffness_nm_rad = spring.require<double>("stiffness_nm_rad", non_negative());
  p.knee_spring.preload_nm = spring.require<double>("preload_nm", non_negative());
  spring.reject_unknown_keys();
  leg.reject_unknown_keys();

  const Node wheel = r.require_child("wheel");
  p.wheel_mass_kg = wheel.require<double>("mass_kg", positive());
  p.wheel_radius_m = wheel.require<double>("radius_m", ascento::params::in_range(0.02, 0.3));
  p.wheel_spin_inertia_kg_m2 = wheel.require<double>("spin_inertia_kg_m2", positive());
  p.wheel_tilt_inertia_kg_m2 = wheel.require<double>("tilt_inertia_kg_m2", positive());
  // A wheel cannot have more spin inertia than all its mass on the rim.
  const double ring = p.wheel_mass_kg * p.wheel_radius_m * p.wheel_radius_m;
  if (p.wheel_spin_inertia_kg_m2 > ring) {
    wheel.fail("spin_inertia_kg_m2", "exceeds mass * radius^2 = " + std::to_string(ring) +
                                         " kg m^2 (all mass on the rim)");
  }
  p.wheel_friction_coefficient =
      wheel.require<double>("friction_coefficient", ascento::params::in_range(0.05, 2.0));
  p.wheel_rolling_resistance_m =
      wheel.get<double>("rolling_resistance_m", 0.0, ascento::params::in_range(0.0, 0.02));
  wheel.reject_unknown_keys();
  p.track_width_m = r.require<double>("track_width_m", ascento::params::in_range(0.05, 2.0));

  p.wheel_motor = load_motor(r.require_child("wheel_motor"));
  p.hip_motor = load_motor(r.require_child("hip_motor"));

  // Cross-field checks.
  const double sum = p.sum_of_masses_kg();
  if (std::abs(sum - p.total_mass_kg) > 0.01 * p.total_mass_kg) {
    std::ostringstream os;
    os << "parts add up to " << sum << " kg (body + 2 x (thigh + shank + coupler + wheel)), "
       << "more than 1 % from total_mass_kg " << p.total_mass_kg;
    r.fail("total_mass_kg", os.str());
  }
  const auto& I = p.body_inertia_kg_m2;
  if (I.x() + I.y() < I.z() || I.y() + I.z() < I.x() || I.z() + I.x() < I.y()) {
    body.fail("inertia_kg_m2", "violates the triangle inequality of principal inertias");
  }
  try {
    (void)make_leg_kinematics(p);
  } catch (const std::invalid_argument& e) {
    const std::string why = e.what();
    leg.fail(why.rfind("height range", 0) == 0 ? "height_max_m" : "linkage", why);
  }
  r.reject_unknown_keys();
  return p;
}

LegKinematics make_leg_kinematics(const RobotParams& p) {
  return LegKinematics(p.linkage, p.wheel_radius_m, p.hip_angle_min_rad, p.hip_angle_max_rad,
                       p.height_min_m, p.height_max_m, p.knee_spring);
}

}  // namespace ascento::model
