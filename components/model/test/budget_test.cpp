// The jump and torque budgets: energy bookkeeping and the paper's figures they must allow.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "ascento/model/budget.hpp"
#include "test_config.hpp"

namespace ascento::model {
namespace {

TEST(JumpBudget, EnergyBalancesAndTheFlightFollowsTheTakeOff) {
  const RobotParams r = testing::load_robot();
  const LegKinematics legs = make_leg_kinematics(r);
  const JumpBudget b = jump_budget(r, legs);
  std::printf(
      "jump: hip %.1f J + spring %.1f J - friction %.1f J = potential %.1f J + kinetic "
      "%.1f J; take-off %.2f m/s, lift-off %.2f m/s, CoM apex %.3f m, wheel clearance "
      "%.3f m, peak hip speed %.1f rad/s\n",
      b.hip_work_j, b.spring_energy_j, b.damping_loss_j, b.potential_gain_j, b.takeoff_kinetic_j,
      b.takeoff_speed_m_s, b.liftoff_speed_m_s, b.com_apex_rise_m, b.wheel_clearance_m,
      b.peak_hip_speed_rad_s);
  const double in = b.hip_work_j + b.spring_energy_j - b.damping_loss_j;
  const double out = b.potential_gain_j + b.takeoff_kinetic_j;
  EXPECT_NEAR(in, out, 0.01 * out);
  // The hips cannot give more than peak torque over the whole hip stroke.
  const double stroke =
      legs.hip_angle_for_height(r.height_max_m) - legs.hip_angle_for_height(r.height_min_m);
  EXPECT_LE(b.hip_work_j, 2 * r.hip_motor.peak_torque_nm * stroke);
  EXPECT_LE(b.peak_hip_speed_rad_s, r.hip_motor.max_speed_rad_s);
  EXPECT_NEAR(b.liftoff_speed_m_s * r.total_mass_kg, b.takeoff_speed_m_s * b.moving_mass_kg, 1e-9);
  EXPECT_NEAR(b.com_apex_rise_m, std::pow(b.liftoff_speed_m_s, 2) / (2 * r.gravity_m_s2), 1e-12);
  // Paper Table II: a 0.4 m jump. Losses the budget leaves out (series elasticity, current
  // limits, leg inertia) eat part of the margin, so the ideal budget must exceed it.
  EXPECT_GT(b.wheel_clearance_m, 0.4);
}

TEST(TorqueBudget, WheelTorqueLimitsAtBothEnds) {
  const RobotParams r = testing::load_robot();
  const LegKinematics legs = make_leg_kinematics(r);
  const TorqueBudget lo = torque_budget(r, legs, r.height_min_m);
  const TorqueBudget hi = torque_budget(r, legs, r.height_max_m);
  // A taller pendulum needs more torque per radian: the static tilt limit shrinks with height.
  EXPECT_GT(lo.static_tilt_limit_rad, hi.static_tilt_limit_rad);
  // The tilt limit satisfies M g l sin(theta) = total torque.
  const double m = r.total_mass_kg - 2 * r.wheel_mass_kg;
  EXPECT_NEAR(m * r.gravity_m_s2 * hi.com_height_m * std::sin(hi.static_tilt_limit_rad),
              2 * r.wheel_motor.peak_torque_nm, 1e-6);
  // Paper Table II: 8 km/h must be inside the wheel motors' speed.
  EXPECT_GT(lo.top_speed_m_s, 8.0 / 3.6);
  // The springs carry most of the standing load at mid height (paper II-A).
  const TorqueBudget mid = torque_budget(r, legs, 0.5 * (r.height_min_m + r.height_max_m));
  EXPECT_GT(mid.spring_hip_torque_nm, 0.5 * mid.hold_torque_per_hip_nm);
  EXPECT_LT(mid.hold_torque_per_hip_nm, r.hip_motor.peak_torque_nm);
}

}  // namespace
}  // namespace ascento::model
