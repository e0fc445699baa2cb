// The follower's pieces: the stopping distance and the speed it allows, the smoother's limits,
// pure pursuit on a straight line and on a circle, the turn on the spot, the pose hold.
#include "ascento/planner/follower.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace ascento::planner {
namespace {

TEST(Stopping, BrakingFromTopSpeedTakesMoreThanOnePointFiveMetres) {
  const PlannerConfig c;
  EXPECT_GT(stopping_distance(c, 2.2), 1.5);  // the figure, lean-back included
  EXPECT_DOUBLE_EQ(stopping_distance(c, 0), 0);
  EXPECT_DOUBLE_EQ(stopping_distance(c, -1.0), stopping_distance(c, 1.0));
  // speed_for_free_distance inverts it, after the margin.
  for (double free : {0.3, 1.0, 2.0, 5.0}) {
    const double v = speed_for_free_distance(c, free);
    EXPECT_NEAR(stopping_distance(c, v) + c.stop_margin_m, free, 1e-9);
  }
  EXPECT_EQ(speed_for_free_distance(c, 0.15), 0.0);  // inside the margin: stand still
  // With the 2 m sensors and nothing seen, the cap stays under 8 km/h.
  EXPECT_LT(speed_for_free_distance(c, c.max_range_m), 2.2);
}

TEST(Smoother, LimitsAccelerationDecelerationAndYawAcceleration) {
  PlannerConfig c;
  c.accel_m_s2 = 0.5;
  c.decel_m_s2 = 1.0;
  c.yaw_accel_rad_s2 = 2.0;
  VelocitySmoother s(c);
  Twist t = s.update({1.0, 1.0}, 0.1);
  EXPECT_NEAR(t.v, 0.05, 1e-12);
  EXPECT_NEAR(t.omega, 0.2, 1e-12);
  s.reset({1.0, 0});
  EXPECT_NEAR(s.update({0, 0}, 0.1).v, 0.9, 1e-12);
  s.reset({1.0, 0});
  const double braked = 1.0 - 0.1 * c.brake_decel_m_s2;
  EXPECT_NEAR(s.update({0, 0}, 0.1, true).v, braked, 1e-12);
  // Non-finite references are ignored: the last output stays.
  EXPECT_NEAR(s.update({NAN, 0}, 0.1).v, braked, 1e-12);
}

std::vector<Eigen::Vector2d> line(double x0, double x1, double y) {
  std::vector<Eigen::Vector2d> p;
  for (double x = x0; x <= x1 + 1e-9; x += 0.1) p.emplace_back(x, y);
  return p;
}

TEST(PurePursuit, SteersBackOntoAStraightPath) {
  const PlannerConfig c;
  PathFollower f(c);
  f.set_path(line(0, 5, 0), {});
  // Left of the path, heading along it: turns right (negative omega), full speed allowed.
  const FollowResult r = f.update({1.0, 0.3, 0.0}, 0.8, 10);
  EXPECT_LT(r.twist.omega, 0);
  EXPECT_GT(r.twist.v, 0.5);
  EXPECT_NEAR(r.remaining_m, 4.0 + 0.3, 0.05);
  // On it: straight.
  const FollowResult s = f.update({2.0, 0.0, 0.0}, 0.8, 10);
  EXPECT_NEAR(s.twist.omega, 0, 1e-9);
  EXPECT_NEAR(s.twist.v, c.max_speed_m_s, 1e-9);
}

TEST(PurePursuit, TurnsOnTheSpotTowardACarrotBehind) {
  const PlannerConfig c;
  PathFollower f(c);
  f.set_path(line(0, 5, 0), {});
  const FollowResult r = f.update({0.0, 0.0, 3.0}, 0, 10);
  EXPECT_TRUE(r.turning_in_place);
  EXPECT_EQ(r.twist.v, 0);
  EXPECT_NE(r.twist.omega, 0);
}

TEST(PurePursuit, RegulatesSpeedOnATightCircleAndRespectsTheCaps) {
  PlannerConfig c;
  c.max_speed_m_s = 1.0;
  c.min_turn_radius_m = 1.0;
  PathFollower f(c);
  std::vector<Eigen::Vector2d> circle;
  const double radius = 0.5;
  for (int k = 0; k <= 60; ++k) {
    const double a = -M_PI / 2 + k * 0.05;
    circle.emplace_back(radius * std::cos(a), radius + radius * std::sin(a));
  }
  f.set_path(circle, {});
  const FollowResult r = f.update({0.0, 0.0, 0.0}, 0.4, 10);
  EXPECT_GT(r.curvature, 0.5);
  EXPECT_LT(r.twist.v, c.max_speed_m_s);  // regulated below the limit on the tight turn
  EXPECT_LE(std::abs(r.twist.omega), c.max_yaw_rate_rad_s + 1e-9);
  // The sensors' cap binds.
  f.set_path(line(0, 5, 0), {});
  EXPECT_NEAR(f.update({0.0, 0.0, 0.0}, 0.4, 0.3).twist.v, 0.3, 1e-9);
}

TEST(PurePursuit, ArrivesAtRest) {
  const PlannerConfig c;
  PathFollower f(c);
  f.set_path(line(0, 5, 0), {});
  // 0.3 m from the end at 0.3 m/s: v <= sqrt(decel (d - v response_time)).
  const FollowResult r = f.update({4.7, 0.0, 0.0}, 0.3, 10);
  EXPECT_LE(r.twist.v, std::sqrt(c.decel_m_s2 * (0.3 - 0.3 * c.response_time_s)) + 1e-9);
  EXPECT_GE(r.twist.v, c.min_speed_m_s);
  EXPECT_TRUE(f.update({4.98, 0.0, 0.0}, 0.0, 10).at_end);
}

TEST(HoldPose, BacksOntoThePointThenTurnsToTheHeading) {
  const PlannerConfig c;
  // 0.1 m past the goal, facing along: backs up.
  HoldResult h = hold_pose(c, {1.1, 0, 0}, {1.0, 0, 0}, true);
  EXPECT_FALSE(h.position_ok);
  EXPECT_LT(h.twist.v, 0);
  // On the point, 0.5 rad off: turns toward the heading, does not drive.
  h = hold_pose(c, {1.0, 0, 0}, {1.0, 0, 0.5}, true);
  EXPECT_TRUE(h.position_ok);
  EXPECT_FALSE(h.heading_ok);
  EXPECT_GT(h.twist.omega, 0);
  EXPECT_TRUE(hold_pose(c, {1.0, 0, 0.5}, {1.0, 0, 0.5}, true).heading_ok);
}

TEST(WrapAngle, IntoMinusPiPi) {
  EXPECT_NEAR(wrap_angle(3 * M_PI / 2), -M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(-3 * M_PI / 2), M_PI / 2, 1e-12);
  EXPECT_NEAR(wrap_angle(M_PI), M_PI, 1e-12);
  EXPECT_EQ(wrap_angle(NAN), 0);
}

}  // namespace
}  // namespace ascento::planner
