// Leaning by the legs: roll from leg heights, the legs' roll limit, the quasi-static wheel lift.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "ascento/model/lean.hpp"
#include "ascento/model/pendulum.hpp"
#include "test_config.hpp"

namespace ascento::model {
namespace {

constexpr double kDeg = 57.29577951308232;

TEST(Lean, LegHeightsAndRollFollowTheEstimatorsConvention) {
  const double track = 0.4;
  // + roll = left side up = left leg longer (estimator: beta = atan2(h_left - h_right, track)).
  const LegHeights up = leg_heights_for_roll(0.45, 0.2, track);
  EXPECT_GT(up.left_m, up.right_m);
  EXPECT_NEAR(0.5 * (up.left_m + up.right_m), 0.45, 1e-15);
  EXPECT_NEAR(up.left_m - up.right_m, track * std::tan(0.2), 1e-15);
  EXPECT_NEAR(roll_for_leg_heights(up.left_m, up.right_m, track), 0.2, 1e-14);
  const LegHeights flat = leg_heights_for_roll(0.45, 0.0, track);
  EXPECT_EQ(flat.left_m, 0.45);
  EXPECT_EQ(flat.right_m, 0.45);
  // Leaning into a left turn (a_lat > 0) is left side down.
  EXPECT_LT(lean_for_lateral_accel(3.0, 9.81), 0.0);
  EXPECT_NEAR(lean_for_lateral_accel(-3.0, 9.81), std::atan(3.0 / 9.81), 1e-15);
}

TEST(Lean, RollLimitIsWhatTheLegRangeLeavesAboutTheMean) {
  const RobotParams r = testing::load_robot();
  EXPECT_EQ(max_roll_rad(r, r.height_min_m), 0.0);
  EXPECT_EQ(max_roll_rad(r, r.height_max_m), 0.0);
  EXPECT_EQ(max_roll_rad(r, 0.2), 0.0);
  EXPECT_EQ(max_roll_rad(r, 0.9), 0.0);
  EXPECT_EQ(max_roll_rad(r, std::numeric_limits<double>::quiet_NaN()), 0.0);
  // Widest in the middle of the range, where both legs have the same room.
  const double mid = 0.5 * (r.height_min_m + r.height_max_m);
  for (const double h : {0.35, 0.45, 0.55, 0.62}) {
    EXPECT_LT(max_roll_rad(r, h), max_roll_rad(r, mid)) << h;
    // At the limit one leg is exactly at its end of the range, the other inside.
    const LegHeights l = leg_heights_for_roll(h, max_roll_rad(r, h), r.track_width_m);
    const bool at_min = std::abs(l.right_m - r.height_min_m) < 1e-12;
    const bool at_max = std::abs(l.left_m - r.height_max_m) < 1e-12;
    EXPECT_TRUE(at_min || at_max) << h;
    EXPECT_GE(l.right_m, r.height_min_m - 1e-12);
    EXPECT_LE(l.left_m, r.height_max_m + 1e-12);
  }
  EXPECT_NEAR(max_roll_rad(r, 0.45), std::atan(0.14 / 0.2), 1e-12);
}

TEST(Lean, UprightLiftIsGTimesHalfTrackOverTheCoMHeight) {
  const RobotParams r = testing::load_robot();
  const LegKinematics legs = make_leg_kinematics(r);
  double previous = std::numeric_limits<double>::infinity();
  for (const double h : {0.31, 0.40, 0.45, 0.55, 0.66}) {
    const TurnStatics s = turn_statics(r, legs, h, h);
    // The same CoM from the substitute pendulum (body and legs) plus the wheels at the axle.
    const PendulumParams p = make_pendulum(r, legs, h);
    const double m = p.mass_kg + 2 * r.wheel_mass_kg;
    const double com_z =
        (p.mass_kg * (p.com_distance_m * std::cos(p.com_angle_rad) + r.wheel_radius_m) +
         2 * r.wheel_mass_kg * r.wheel_radius_m) /
        m;
    EXPECT_NEAR(s.mass_kg, m, 1e-12);
    EXPECT_NEAR(s.com_height_m, com_z, 1e-9) << h;
    EXPECT_NEAR(s.com_lateral_m, 0.0, 1e-12);
    EXPECT_EQ(s.roll_rad, 0.0);
    EXPECT_NEAR(s.contact_half_track_m, 0.5 * r.track_width_m, 1e-15);
    const double a = r.gravity_m_s2 * 0.5 * r.track_width_m / com_z;
    EXPECT_NEAR(s.lift_accel_left_turn_m_s2, a, 1e-9);
    EXPECT_NEAR(s.lift_accel_right_turn_m_s2, a, 1e-9);
    // Lower is harder to tip.
    EXPECT_LT(a, previous);
    previous = a;
  }
  // The figure: about 3.5 m/s^2 at full height; the paper's 8 km/h at 1.1 rad/s
  // (2.4 m/s^2) never lifts a wheel of the upright robot, at any height.
  const double top = turn_statics(r, legs, 0.66, 0.66).lift_accel_left_turn_m_s2;
  EXPECT_NEAR(top, 3.5, 0.15);
  EXPECT_GT(top, 2.2 * 1.1);
}

TEST(Lean, LeaningInRaisesTheInnerWheelsThresholdAndIsMirrorSymmetric) {
  const RobotParams r = testing::load_robot();
  const LegKinematics legs = make_leg_kinematics(r);
  const double h = 0.45;
  const TurnStatics up = turn_statics(r, legs, h, h);
  const TurnStatics in = turn_statics_at_roll(r, legs, h, -0.3);  // left side down
  EXPECT_NEAR(in.roll_rad, -0.3, 1e-12);
  EXPECT_GT(in.com_lateral_m, 0.0);  // the CoM moves to the left, into a left turn
  EXPECT_GT(in.lift_accel_left_turn_m_s2, up.lift_accel_left_turn_m_s2);
  EXPECT_LT(in.lift_accel_right_turn_m_s2, up.lift_accel_right_turn_m_s2);
  EXPECT_LT(in.com_height_m, up.com_height_m);
  const TurnStatics mirror = turn_statics_at_roll(r, legs, h, 0.3);
  EXPECT_NEAR(mirror.roll_rad, -in.roll_rad, 1e-12);
  EXPECT_NEAR(mirror.com_lateral_m, -in.com_lateral_m, 1e-12);
  EXPECT_NEAR(mirror.lift_accel_right_turn_m_s2, in.lift_accel_left_turn_m_s2, 1e-9);
  // Small rolls: the CoM swings about the axle line like a pendulum of the CoM's height above
  // it (plus the wheel radius, by which the contacts shift); the legs' own mass moving with
  // their lengths changes that by little.
  const double beta = 1e-3;
  const TurnStatics small = turn_statics_at_roll(r, legs, h, -beta);
  EXPECT_NEAR(small.com_lateral_m / beta, up.com_height_m, 0.05 * up.com_height_m);
  // The lean asked for by a (below the legs' limit) keeps the resultant between the wheels.
  for (const double a : {1.0, 2.4, 4.0, 6.0}) {
    const TurnStatics s = turn_statics_at_roll(r, legs, h, lean_for_lateral_accel(a, 9.81));
    EXPECT_GT(s.lift_accel_left_turn_m_s2, a) << a;
    // Nearly through the middle: the outer wheel's extra share of the weight stays small.
    const double outer_share = 0.5 + 0.5 * (a * s.com_height_m / r.gravity_m_s2 - s.com_lateral_m) /
                                         s.contact_half_track_m;
    EXPECT_LT(outer_share, 0.6) << a;
  }
}

TEST(Lean, LimitsPerHeightForTheReadme) {
  const RobotParams r = testing::load_robot();
  const LegKinematics legs = make_leg_kinematics(r);
  const double cap = 0.4;  // config/controllers.yaml lqr.lean.max_rad
  std::printf(
      "| h (m) | roll limit (legs) | lean used (cap %.2f) | CoM height upright (m) | "
      "lift upright (m/s^2) | lean it would need | lift leaning at the cap (m/s^2) | "
      "lift with auto lean (m/s^2) |\n",
      cap);
  for (const double h : {0.31, 0.40, 0.45, 0.485, 0.55, 0.66}) {
    const LeanLimits l = lean_limits(r, legs, h, cap);
    std::printf(
        "| %.3f | %.3f rad (%.1f deg) | %.3f rad (%.1f deg) | %.3f | %.2f | %.3f rad | %.2f | "
        "%.2f |\n",
        h, l.max_roll_rad, l.max_roll_rad * kDeg, l.roll_cap_rad, l.roll_cap_rad * kDeg,
        turn_statics(r, legs, h, h).com_height_m, l.lift_accel_upright_m_s2,
        l.lean_for_upright_lift_rad, l.lift_accel_at_cap_m_s2, l.lift_accel_auto_m_s2);
    EXPECT_LE(l.roll_cap_rad, cap);
    EXPECT_LE(l.roll_cap_rad, l.max_roll_rad);
    EXPECT_GE(l.lift_accel_at_cap_m_s2, l.lift_accel_upright_m_s2);
    EXPECT_GE(l.lift_accel_auto_m_s2, l.lift_accel_upright_m_s2 - 1e-9);
    // The auto threshold is the fixed point a = a_lift(lean(a)).
    const double beta =
        std::max(lean_for_lateral_accel(l.lift_accel_auto_m_s2, r.gravity_m_s2), -l.roll_cap_rad);
    EXPECT_NEAR(turn_statics_at_roll(r, legs, h, beta).lift_accel_left_turn_m_s2,
                l.lift_accel_auto_m_s2, 1e-6);
    EXPECT_NEAR(l.slide_accel_m_s2, r.wheel_friction_coefficient * r.gravity_m_s2, 1e-12);
  }
  // No room to lean at the ends of the range: the thresholds are the upright ones.
  for (const double h : {r.height_min_m, r.height_max_m}) {
    const LeanLimits l = lean_limits(r, legs, h, cap);
    EXPECT_EQ(l.roll_cap_rad, 0.0);
    EXPECT_NEAR(l.lift_accel_at_cap_m_s2, l.lift_accel_upright_m_s2, 1e-12);
  }
}

}  // namespace
}  // namespace ascento::model
