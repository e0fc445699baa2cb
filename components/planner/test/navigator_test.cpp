// The navigator core: goals refused with their reasons and nothing driven, the control rule
// (take over, keep, paused by an operator), a goal reached around a wall by a robot that
// follows the references with the balancing robot's lag, the stop for an obstacle the range
// sensors see, cancel, and no allocation per update while driving.
#include "ascento/planner/navigator.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ascento/testing/alloc_counter.hpp"
#include "planner_test_util.hpp"

namespace ascento::planner {
namespace {

constexpr std::uint32_t kMe = 0xAB12;
constexpr std::int64_t kMs = 1'000'000;

model::RobotParams robot_params() {
  static const model::RobotParams r = model::load_robot_params(
      params::Tree::load({std::string(ASCENTO_TEST_CONFIG_DIR) + "/robot.yaml"}).section("robot"));
  return r;
}

PlannerConfig config() {
  PlannerConfig c;
  c.wheel_radius_m = 0.1;
  // One level sensor looking ahead (the stop), like the simulator's sensor 2.
  c.sensors.push_back({Eigen::Vector3d(0.11, 0, 0.05), Eigen::Vector3d::UnitX()});
  return c;
}

OccupancyGrid room(bool wall) {
  GridInfo g;
  g.resolution_m = 0.05;
  g.width = 160;
  g.height = 120;
  g.origin_x_m = -2;
  g.origin_y_m = -3;
  OccupancyGrid grid(g);
  // Known free everywhere, a wall across x = 2 m from y = -3 to 1 m (a gap above).
  for (int j = 0; j < g.height; ++j)
    for (int i = 0; i < g.width; ++i) grid.set({i, j}, Occupancy::kFree);
  if (wall) {
    for (int j = 0; j < 80; ++j)
      for (int i = 80; i < 82; ++i) grid.set({i, j}, Occupancy::kOccupied);
  }
  return grid;
}

data::RobotMode mode(std::uint32_t holder, data::Mode m = data::Mode::kBalancing) {
  data::RobotMode r;
  r.mode = m;
  r.control_source = holder;
  return r;
}

data::Goal go(std::uint32_t id, double x, double y, double heading = NAN) {
  data::Goal g;
  g.goal_id = id;
  g.command = data::GoalCommand::kGo;
  g.num_waypoints = 1;
  g.x_m[0] = x;
  g.y_m[0] = y;
  g.use_final_heading = std::isfinite(heading);
  g.gamma_rad = std::isfinite(heading) ? heading : 0;
  return g;
}

using planner::testing::Unicycle;

data::Tof tof(std::int64_t t, float ahead_m) {
  data::Tof s;
  s.header.stamp_ns = t;
  s.num_sensors = 1;
  s.distance_m[0] = ahead_m;
  s.valid_mask = ahead_m > 0 ? 1 : 0;
  return s;
}

struct Drive {
  Navigator nav;
  Unicycle robot;
  std::int64_t t = 0;
  data::OperatorCommand last;
  int commands = 0;
  std::vector<data::ManeuverStatus> events;
  data::NavigationStatus status;
  std::uint32_t holder = 0;

  explicit Drive(OccupancyGrid g, const PlannerConfig& c = config())
      : nav(c, robot_params(), std::move(g), kMe) {
    nav.on_mode(mode(0));
  }
  // One millisecond of stamps; the navigator updates every 50.
  void tick(float ahead_m = 0) {
    t += kMs;
    if (t % (10 * kMs) == 0) nav.on_tof(tof(t, ahead_m));
    const NavOutput* out = nav.on_estimate(robot.estimate(t));
    if (out) {
      if (out->has_command) {
        last = out->command;
        ++commands;
        // The supervisor: a take-over gives control, and robot_mode names the holder.
        if (last.control == data::Control::kTakeOver) holder = kMe;
        nav.on_mode(mode(holder));
      }
      for (int i = 0; i < out->events; ++i)
        events.push_back(out->event[static_cast<std::size_t>(i)]);
      if (out->has_status) status = out->status;
    }
    if (holder == kMe) robot.step(last, 1e-3);
  }
  // A goal as the operator sends it, stamped now.
  void send(data::Goal g) {
    g.header.stamp_ns = t;
    nav.on_goal(g);
  }
  void run_s(double s, float ahead_m = 0) {
    for (int i = 0; i < static_cast<int>(s * 1000); ++i) tick(ahead_m);
  }
  const data::ManeuverStatus* last_event() const {
    return events.empty() ? nullptr : &events.back();
  }
};

void expect_refused(Drive& r, const data::Goal& g, const std::string& reason_part) {
  const std::size_t before = r.events.size();
  r.send(g);
  r.run_s(0.1);
  ASSERT_EQ(r.events.size(), before + 1) << reason_part;
  const data::ManeuverStatus& e = r.events.back();
  EXPECT_EQ(e.maneuver, data::Maneuver::kNavigate);
  EXPECT_EQ(e.result, data::ManeuverResult::kRefused);
  EXPECT_NE(std::string(e.detail.view()).find(reason_part), std::string::npos)
      << "detail: " << e.detail.view();
  EXPECT_EQ(r.commands, 0) << "nothing is driven for a refused goal";
}

TEST(Navigator, BadGoalsAreRefusedWithTheirReasonAndNothingIsDriven) {
  Drive r(room(true));
  r.run_s(0.1);
  expect_refused(r, go(1, NAN, 0), "not finite");
  expect_refused(r, go(2, 1, std::numeric_limits<double>::infinity()), "not finite");
  expect_refused(r, go(0, 1, 0), "goal_id 0");
  data::Goal none = go(3, 1, 0);
  none.num_waypoints = 0;
  expect_refused(r, none, "num_waypoints");
  data::Goal many = go(4, 1, 0);
  many.num_waypoints = 17;
  expect_refused(r, many, "num_waypoints");
  expect_refused(r, go(5, 40, 0), "outside the map");
  expect_refused(r, go(6, 2.02, -1.0), "obstacle, keep-out zone");
  expect_refused(r, go(7, 2.3, -1.0),
                 "obstacle, keep-out zone");  // within the robot's radius of the wall
  data::Goal odd = go(8, 1, 0);
  odd.command = static_cast<data::GoalCommand>(9);
  expect_refused(r, odd, "unknown command");
  EXPECT_EQ(r.status.refused_goals, 9U);
}

// `goal` is transient local: a planner that starts (or restarts) gets the last goal sent before
// it, which it must not drive to.
TEST(Navigator, AGoalStampedBeforeThePlannerStartedIsRefused) {
  Drive r(room(true));
  r.t = 5000 * kMs;  // the planner starts 5 s into the run
  data::Goal old = go(1, 3.0, 0.0);
  old.header.stamp_ns = 4000 * kMs;  // sent a second before it started
  r.nav.on_goal(old);
  r.run_s(0.1);
  ASSERT_EQ(r.events.size(), 1U);
  EXPECT_EQ(r.events.back().result, data::ManeuverResult::kRefused);
  EXPECT_NE(std::string(r.events.back().detail.view()).find("before this planner started"),
            std::string::npos)
      << r.events.back().detail.view();
  EXPECT_EQ(r.commands, 0);
  // The same goal sent again now is driven.
  r.send(go(2, 3.0, 0.0));
  r.run_s(0.5);
  EXPECT_EQ(r.events.back().result, data::ManeuverResult::kInProgress);
  EXPECT_GT(r.commands, 0);
}

TEST(Navigator, AnEnclosedGoalIsUnreachable) {
  OccupancyGrid g = room(false);
  // A closed box of wall around (3, 1.5).
  for (int i = 90; i <= 110; ++i) {
    g.set({i, 80}, Occupancy::kOccupied);
    g.set({i, 100}, Occupancy::kOccupied);
  }
  for (int j = 80; j <= 100; ++j) {
    g.set({90, j}, Occupancy::kOccupied);
    g.set({110, j}, Occupancy::kOccupied);
  }
  Drive r(std::move(g));
  r.run_s(0.1);
  expect_refused(r, go(1, 3.0, 1.5), "no path");
}

TEST(Navigator, NotBalancingIsRefused) {
  Drive r(room(false));
  r.nav.on_mode(mode(0, data::Mode::kResting));
  r.run_s(0.1);
  r.send(go(1, 1, 0));
  r.run_s(0.1);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.back().result, data::ManeuverResult::kRefused);
  EXPECT_EQ(r.commands, 0);
}

TEST(Navigator, ReachesAGoalAroundAWallAndHoldsIt) {
  Drive r(room(true));
  r.run_s(0.1);
  r.send(go(1, 4.0, -2.0, -1.5));
  r.tick();
  r.run_s(0.1);
  ASSERT_GE(r.commands, 1);
  EXPECT_EQ(r.events.front().result, data::ManeuverResult::kInProgress);
  double closest_to_wall = 1e9;
  double max_v = 0;
  for (int i = 0; i < 40000 && r.nav.state() != data::NavState::kHolding; ++i) {
    r.tick();
    // The wall is x in [2.0, 2.1], y < 1.0: the robot's centre keeps out of its radius.
    const double dx = std::max({2.0 - r.robot.x, 0.0, r.robot.x - 2.1});
    const double dy = std::max(0.0, r.robot.y - 1.0);
    closest_to_wall = std::min(closest_to_wall, std::hypot(dx, dy));
    max_v = std::max(max_v, r.last.v_m_s);
  }
  ASSERT_EQ(r.nav.state(), data::NavState::kHolding) << r.status.detail.view();
  r.run_s(3);  // the final heading
  EXPECT_LT(std::hypot(r.robot.x - 4.0, r.robot.y + 2.0), 0.10);
  // Holding, the distance left is to the held pose (the goal), as the pose the planner uses
  // says: not the last figure the follower left.
  EXPECT_NEAR(r.status.distance_remaining_m, std::hypot(4.0 - r.status.x_m, -2.0 - r.status.y_m),
              1e-9);
  EXPECT_LT(std::abs(wrap_angle(r.robot.yaw + 1.5)), 0.1);
  EXPECT_GT(closest_to_wall, config().inscribed_radius_m);
  EXPECT_LE(max_v, config().max_speed_m_s + 1e-9);
  EXPECT_EQ(r.last.control, data::Control::kKeep);
  bool arrived = false;
  for (const auto& e : r.events) arrived = arrived || e.result == data::ManeuverResult::kSucceeded;
  EXPECT_TRUE(arrived);
}

TEST(Navigator, TakesControlThenKeepsItAndPausesWhenAnOperatorTakesOver) {
  Drive r(room(false));
  r.run_s(0.1);
  r.send(go(1, 5.0, 0.0));
  r.run_s(0.06);
  ASSERT_GE(r.commands, 1);
  r.run_s(0.2);
  EXPECT_EQ(r.last.control, data::Control::kKeep);
  // An operator takes over: robot_mode names it.
  r.holder = 0x5555;
  r.nav.on_mode(mode(r.holder));
  const int sent = r.commands;
  r.run_s(0.2);
  EXPECT_EQ(r.nav.state(), data::NavState::kPaused);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.back().result, data::ManeuverResult::kAborted);
  // Paused: nothing more is sent (the test's supervisor relays mode on commands only).
  r.nav.on_mode(mode(r.holder));
  r.run_s(1.0);
  EXPECT_EQ(r.commands, sent);
}

TEST(Navigator, StopsForAnObstacleTheSensorsSeeAhead) {
  // The stop alone: the reading is not mapped, so no replan steers round it.
  PlannerConfig c = config();
  c.mapping = false;
  Drive r(room(false), c);
  r.run_s(0.1);
  r.send(go(1, 5.5, 0.0));
  r.run_s(3);  // up to speed along y = 0
  ASSERT_GT(r.robot.v, 0.5);
  // A box appears 1.6 m ahead of the level sensor (at x + 0.11 m): more than the 1.05 m that
  // stopping from 1 m/s, the robot's front and the margin take.
  const double box_x = r.robot.x + 0.11 + 1.6;
  double closest = 1e9;
  for (int i = 0; i < 4000; ++i) {
    r.tick(static_cast<float>(std::max(0.0, box_x - (r.robot.x + 0.11))));
    closest = std::min(closest, box_x - (r.robot.x + 0.30));  // the bumpers
  }
  EXPECT_LT(std::abs(r.robot.v), 0.05);
  EXPECT_GT(closest, 0.0) << "the robot's front reached the box";
  EXPECT_EQ(r.nav.state(), data::NavState::kBlocked);
  EXPECT_GT(r.status.nearest_obstacle_m, 0);
}

TEST(Navigator, CancelHoldsThePose) {
  Drive r(room(false));
  r.run_s(0.1);
  r.send(go(7, 5.0, 0.0));
  r.run_s(2);
  data::Goal cancel;
  cancel.goal_id = 7;
  cancel.command = data::GoalCommand::kCancel;
  r.send(cancel);
  r.run_s(0.1);
  EXPECT_EQ(r.nav.state(), data::NavState::kHolding);
  ASSERT_FALSE(r.events.empty());
  EXPECT_EQ(r.events.back().result, data::ManeuverResult::kAborted);
  r.run_s(4);
  EXPECT_LT(std::abs(r.robot.v), 0.05);
  EXPECT_LT(r.robot.x, 4.0);
}

// The robot's body (bumpers +-0.30 m, wheels +-0.20 m) at the unicycle's pose overlaps the box
// [x0, x1] x [y0, y1] (tested on points 2 cm apart over the body).
bool body_meets(const Unicycle& u, double x0, double y0, double x1, double y1) {
  const double c = std::cos(u.yaw), s = std::sin(u.yaw);
  for (double a = -0.30; a <= 0.30 + 1e-9; a += 0.02) {
    for (double b = -0.20; b <= 0.20 + 1e-9; b += 0.02) {
      const double x = u.x + c * a - s * b, y = u.y + s * a + c * b;
      if (x >= x0 && x <= x1 && y >= y0 && y <= y1) return true;
    }
  }
  return false;
}
// The lowest x any corner of the body reaches.
double body_min_x(const Unicycle& u) {
  return u.x - 0.30 * std::abs(std::cos(u.yaw)) - 0.20 * std::abs(std::sin(u.yaw));
}

void occupy(OccupancyGrid& g, double x0, double y0, double x1, double y1) {
  for (double y = y0; y < y1; y += 0.025)
    for (double x = x0; x < x1; x += 0.025)
      if (const auto c = g.cell_at(x, y)) g.set(*c, Occupancy::kOccupied);
}

TEST(Navigator, TurnsBackAtSpeedWithoutSweepingIntoTheWallBeside) {
  // Driving east at 1 m/s along a wall 0.55 m to the north, the robot is sent to a goal behind
  // it on the wall's side. The follower turns on the spot toward it, but the robot is still
  // fast: the turn would sweep an arc of about the speed over the yaw rate into the wall. The
  // arc is checked, so it brakes or turns gentler first; stopped beside the wall, it backs out
  // on an arc away from it before it turns on the spot.
  OccupancyGrid g = room(false);
  occupy(g, 0.5, 0.55, 4.5, 0.65);
  PlannerConfig c = config();
  c.cost_slowdown = 0;  // straight and at full speed beside the wall
  c.cost_weight = 0;
  Drive r(std::move(g), c);
  r.run_s(0.1);
  r.send(go(1, 5.5, 0.0));
  double top = 0;
  for (int i = 0; i < 6000 && r.robot.x < 2.0; ++i) {
    r.tick();
    top = std::max(top, r.robot.v);
  }
  ASSERT_GT(top, 0.9) << "up to speed before the turn";
  r.send(go(2, -1.0, 0.6));
  bool met = false;
  for (int i = 0; i < 14000; ++i) {
    r.tick();
    met = met || body_meets(r.robot, 0.5, 0.55, 4.5, 0.65);
  }
  EXPECT_FALSE(met) << "the body met the wall";
  EXPECT_LT(r.robot.x, 1.0) << "on its way back";
}

TEST(Navigator, CancelBrakesAndHoldsWhereItStopped) {
  Drive r(room(false));
  r.run_s(0.1);
  r.send(go(7, 5.0, 0.0));
  r.run_s(2.5);
  const double v0 = r.robot.v, x0 = r.robot.x;
  ASSERT_GT(v0, 0.8);
  data::Goal cancel;
  cancel.goal_id = 7;
  cancel.command = data::GoalCommand::kCancel;
  r.send(cancel);
  r.run_s(2.5);
  const double x_rest = r.robot.x;
  EXPECT_LT(std::abs(r.robot.v), 0.05);
  // It brakes as the safety stop does: within the planner's stopping distance, and it does not
  // creep on to a point ahead afterwards.
  EXPECT_LT(x_rest - x0, stopping_distance(config(), v0));
  r.run_s(3);
  EXPECT_NEAR(r.robot.x, x_rest, 0.03);
  EXPECT_EQ(r.nav.state(), data::NavState::kHolding);
}

TEST(Navigator, BacksOffOnlyAsFarAsTheRearAllows) {
  // Blocked ahead by a reading 0.35 m away that is not mapped, with a wall 0.45 m behind: no
  // progress makes it recover, and the back-off finds no room behind (the rear bumper is at
  // 0.30 m) instead of backing 0.3 m into the wall.
  PlannerConfig c = config();
  c.mapping = false;
  OccupancyGrid g = room(false);
  occupy(g, -0.55, -1.0, -0.45, 1.0);
  Drive r(std::move(g), c);
  r.run_s(0.1);
  r.send(go(1, 4.0, 0.0));
  double lowest = 1e9;
  std::uint32_t recoveries = 0;
  for (int i = 0; i < 9000; ++i) {
    r.tick(0.35f);
    lowest = std::min(lowest, body_min_x(r.robot));
    recoveries = std::max(recoveries, r.status.recoveries);
  }
  EXPECT_GE(recoveries, 1u) << "no progress: a recovery ran";
  EXPECT_GT(lowest, -0.45) << "backed into the wall";
}

TEST(Navigator, EntersUnknownSpaceNoFasterThanTheUnknownSpeed) {
  PlannerConfig c = config();
  c.mapping = false;  // the space ahead stays unknown
  OccupancyGrid g = room(false);
  for (int j = 0; j < g.info().height; ++j)
    for (int i = 80; i < g.info().width; ++i) g.set({i, j}, Occupancy::kUnknown);  // x >= 2 m
  Drive r(std::move(g), c);
  r.run_s(0.1);
  r.send(go(1, 5.0, 0.0));
  double top = 0;
  while (r.robot.x < 2.0 && r.t < 20'000 * kMs) {
    r.tick();
    top = std::max(top, r.robot.v);
  }
  EXPECT_GT(top, c.unknown_speed_m_s + 0.1) << "faster in known space";
  EXPECT_LT(r.robot.v, c.unknown_speed_m_s + 0.05) << "at the border of unknown space";
}

TEST(Navigator, NoAllocationPerUpdateWhileDriving) {
  Drive r(room(false));
  r.run_s(0.1);
  r.send(go(1, 5.5, 0.5));
  r.run_s(1);
  const long before = ascento::testing::allocations();
  r.run_s(2);
  EXPECT_EQ(ascento::testing::allocations() - before, 0);
  EXPECT_EQ(r.nav.state(), data::NavState::kDriving);
}

}  // namespace
}  // namespace ascento::planner
