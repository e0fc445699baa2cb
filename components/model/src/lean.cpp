#include "ascento/model/lean.hpp"

#include <Eigen/Core>

#include <algorithm>
#include <cmath>
#include <limits>

namespace ascento::model {

LegHeights leg_heights_for_roll(double mean_height_m, double roll_rad, double track_m) noexcept {
  const double d = 0.5 * track_m * std::tan(roll_rad);
  return {mean_height_m + d, mean_height_m - d};
}

double roll_for_leg_heights(double left_m, double right_m, double track_m) noexcept {
  return std::atan2(left_m - right_m, track_m);
}

double max_roll_rad(double h, double height_min_m, double height_max_m, double track_m) noexcept {
  if (!std::isfinite(h) || !(track_m > 0)) return 0.0;
  const double room = std::min(h - height_min_m, height_max_m - h);
  if (!(room > 0)) return 0.0;
  return std::atan(room / (0.5 * track_m));
}

double max_roll_rad(const RobotParams& robot, double mean_height_m) noexcept {
  return max_roll_rad(mean_height_m, robot.height_min_m, robot.height_max_m, robot.track_width_m);
}

double lean_for_lateral_accel(double lateral_accel_m_s2, double gravity_m_s2) noexcept {
  return -std::atan(lateral_accel_m_s2 / gravity_m_s2);
}

TurnStatics turn_statics(const RobotParams& r, const LegKinematics& legs, double left_m,
                         double right_m) noexcept {
  TurnStatics s;
  // The parts in the body's lateral plane (y left, z up, origin at the hip axis centre); each leg
  // at its own hip angle, in its wheel's plane y = +-track/2. The x coordinates do not enter the
  // roll moment.
  double m = r.body_mass_kg;
  Eigen::Vector2d mc = r.body_mass_kg * Eigen::Vector2d(r.body_com_m.y(), r.body_com_m.z());
  double wheel_z[2] = {0, 0};
  const double heights[2] = {left_m, right_m};
  for (int side = 0; side < 2; ++side) {
    const double y = side == 0 ? 0.5 * r.track_width_m : -0.5 * r.track_width_m;
    const double h = std::clamp(heights[side], legs.reach_min(), legs.reach_max());
    const LegPose p = legs.pose(legs.hip_angle_for_height(h));
    const double za = 0, zb = p.knee_b.y(), zc = p.coupler_c.y(), zd = p.pivot_d.y(),
                 zw = p.wheel_w.y();
    // Slender rods: their centres; the wheel assembly at the axle.
    const double parts[4][2] = {{r.thigh_mass_kg, 0.5 * (za + zb)},
                                {r.shank_mass_kg, 0.5 * (zc + zw)},
                                {r.coupler_mass_kg, 0.5 * (zd + zc)},
                                {r.wheel_mass_kg, zw}};
    for (const auto& part : parts) {
      m += part[0];
      mc += part[0] * Eigen::Vector2d(y, part[1]);
    }
    wheel_z[side] = zw;
  }
  const Eigen::Vector2d com = mc / m;
  // Both wheels on the ground: the axles at one height, which rolls the body by
  // tan(beta) = (z_right - z_left) / track = (h_left - h_right) / track (z_w = r - h).
  const double beta = std::atan2(wheel_z[1] - wheel_z[0], r.track_width_m);
  const double cb = std::cos(beta), sb = std::sin(beta);
  // The CoM relative to the axles' midpoint, rotated into the world's lateral plane (roll about
  // the forward axis: y' = y cos - z sin, z' = y sin + z cos).
  const double y_rel = com.x(), z_rel = com.y() - 0.5 * (wheel_z[0] + wheel_z[1]);
  const double y_world = y_rel * cb - z_rel * sb;
  const double z_world = y_rel * sb + z_rel * cb;
  // A thin disc rolled by beta touches the ground r below its centre along the body's -z: its
  // centre is r cos(beta) above the ground and the contact r sin(beta) to the side.
  const double radius = r.wheel_radius_m;
  s.roll_rad = beta;
  s.mass_kg = m;
  s.com_height_m = z_world + radius * cb;
  s.com_lateral_m = y_world - radius * sb;
  s.contact_half_track_m = 0.5 * r.track_width_m / cb;
  const double g = r.gravity_m_s2;
  s.lift_accel_left_turn_m_s2 = g * (s.contact_half_track_m + s.com_lateral_m) / s.com_height_m;
  s.lift_accel_right_turn_m_s2 = g * (s.contact_half_track_m - s.com_lateral_m) / s.com_height_m;
  return s;
}

TurnStatics turn_statics_at_roll(const RobotParams& robot, const LegKinematics& legs,
                                 double mean_height_m, double roll_rad) noexcept {
  const LegHeights h = leg_heights_for_roll(mean_height_m, roll_rad, robot.track_width_m);
  return turn_statics(robot, legs, h.left_m, h.right_m);
}

LeanLimits lean_limits(const RobotParams& robot, const LegKinematics& legs, double mean_height_m,
                       double roll_cap_rad) noexcept {
  LeanLimits l;
  const double h = std::clamp(mean_height_m, robot.height_min_m, robot.height_max_m);
  const double g = robot.gravity_m_s2;
  l.height_m = h;
  l.max_roll_rad = max_roll_rad(robot, h);
  l.roll_cap_rad = std::min(l.max_roll_rad, std::max(0.0, roll_cap_rad));
  // A left turn (the robot is symmetric): leaning in is beta < 0.
  l.lift_accel_upright_m_s2 = turn_statics(robot, legs, h, h).lift_accel_left_turn_m_s2;
  l.lift_accel_at_cap_m_s2 =
      turn_statics_at_roll(robot, legs, h, -l.roll_cap_rad).lift_accel_left_turn_m_s2;
  l.lean_for_upright_lift_rad = std::abs(lean_for_lateral_accel(l.lift_accel_upright_m_s2, g));
  l.slide_accel_m_s2 = robot.wheel_friction_coefficient * g;
  // The smallest a with a >= a_lift(lean(a)): a scan in 1 cm/s^2 steps up to 5 g, then bisection.
  auto margin = [&](double a) {
    const double beta = std::max(lean_for_lateral_accel(a, g), -l.roll_cap_rad);
    return turn_statics_at_roll(robot, legs, h, beta).lift_accel_left_turn_m_s2 - a;
  };
  l.lift_accel_auto_m_s2 = std::numeric_limits<double>::infinity();
  const int steps = static_cast<int>(5 * g / 0.01);
  for (int k = 1; k <= steps; ++k) {
    if (margin(0.01 * k) <= 0) {
      double lo = 0.01 * (k - 1), hi = 0.01 * k;
      for (int i = 0; i < 40; ++i) {
        const double mid = 0.5 * (lo + hi);
        (margin(mid) > 0 ? lo : hi) = mid;
      }
      l.lift_accel_auto_m_s2 = hi;
      break;
    }
  }
  return l;
}

}  // namespace ascento::model
