// bench_planner: the planner core's costs on the machine. Plan time (median and max of N runs)
// in the 10 m x 8 m test room at 0.05 m, corner to corner on a 400 x 400 field of boxes and
// walls with gaps (a winding path), and for an unreachable goal there; the costmap rebuild of
// the 400 x 400 grid; integrate_ray per ray; heap allocations per plan after the first, per
// ray and per rebuild (ascento_alloc_counter); the follower's update; the navigator's whole
// 20 Hz update (follower, the footprint swept along the arcs against the map, the check of what
// is sent) while it drives the room corner to corner beside its walls, with its allocations
// after start-up. Prints one JSON object on stdout; exits 1 if a plan fails, the drive does not
// arrive, or a ray, a follower update or a navigator update allocates.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <random>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"
#include "ascento/planner/astar.hpp"
#include "ascento/planner/follower.hpp"
#include "ascento/planner/navigator.hpp"
#include "ascento/testing/alloc_counter.hpp"
#include "planner_test_util.hpp"

namespace {

namespace pl = ascento::planner;
using pl::Occupancy;
using pl::testing::fill;

// 20 m x 20 m: a seeded field of boxes, and three long walls with 1.2 m gaps at alternating
// ends, so the path from (0.5, 0.5) to (19.5, 19.5) winds. A closed box at (10, 17.5) holds the
// unreachable goal.
pl::OccupancyGrid field() {
  pl::OccupancyGrid g = pl::testing::walled(20, 20);
  std::mt19937 rng(42);
  std::uniform_real_distribution<double> pos(0.5, 19.5), size(0.2, 0.8);
  for (int b = 0; b < 120; ++b) {
    const double x = pos(rng), y = pos(rng), w = size(rng), h = size(rng);
    if (std::hypot(x - 0.5, y - 0.5) < 1.5 || std::hypot(x - 19.5, y - 19.5) < 1.5) continue;
    fill(g, x, y, x + w, y + h, Occupancy::kOccupied);
  }
  for (int k = 0; k < 3; ++k) {
    const double y = 5.0 * (k + 1);
    fill(g, 0, y, 20, y + 0.15, Occupancy::kOccupied);
    const double gap_x = k % 2 == 0 ? 18.2 : 0.6;
    fill(g, gap_x - 0.5, y - 1.0, gap_x + 1.7, y + 1.2, Occupancy::kFree);  // the gap, cleared
    fill(g, gap_x - 0.5, y, gap_x - 0.35, y + 0.15, Occupancy::kOccupied);
  }
  fill(g, 9.0, 17.0, 11.0, 18.0, Occupancy::kOccupied);
  fill(g, 9.1, 17.1, 10.9, 17.9, Occupancy::kFree);
  return g;
}

struct Stats {
  double median = 0, max = 0;
  double allocations = 0;  // heap allocations per run
};
template <class F>
Stats time_ms(int runs, F&& f) {
  std::vector<double> t;
  t.reserve(static_cast<std::size_t>(runs));
  const long before = ascento::testing::allocations();
  for (int r = 0; r < runs; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    f();
    t.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count());
  }
  const long allocations = ascento::testing::allocations() - before;
  std::sort(t.begin(), t.end());
  return {t[t.size() / 2], t.back(), static_cast<double>(allocations) / runs};
}

}  // namespace

int main() {
  const int runs = 31;
  bool ok = true;
  pl::GridPlanner planner;
  const pl::PlanParams params;

  const pl::OccupancyGrid room = pl::testing::room();
  const pl::Costmap room_map = pl::testing::costmap_of(room);
  pl::PlanResult room_plan = planner.plan(room_map, {0.6, 0.6}, {9.4, 7.4}, params);
  ok &= room_plan.status == pl::PlanStatus::kOk;
  const Stats room_t = time_ms(runs, [&] {
    room_plan = planner.plan(room_map, {0.6, 0.6}, {9.4, 7.4}, params);
  });

  const pl::OccupancyGrid grid = field();
  pl::Costmap costmap({});
  costmap.update(grid);
  const Stats update_t = time_ms(runs, [&] { costmap.update(grid); });

  const Eigen::Vector2d start(0.5, 0.5), goal(19.5, 19.5), boxed(10.0, 17.5);
  pl::PlanResult plan = planner.plan(costmap, start, goal, params);  // sizes the buffers
  ok &= plan.status == pl::PlanStatus::kOk;
  const Stats field_t = time_ms(runs, [&] { plan = planner.plan(costmap, start, goal, params); });
  pl::PlanParams raw = params;
  raw.smooth = false;
  pl::PlanResult raw_plan;
  const Stats raw_t = time_ms(runs, [&] { raw_plan = planner.plan(costmap, start, goal, raw); });

  pl::PlanResult unreachable;
  const Stats unreachable_t =
      time_ms(runs, [&] { unreachable = planner.plan(costmap, start, boxed, params); });
  ok &= unreachable.status == pl::PlanStatus::kUnreachable;

  // Rays as the ToF sensors give them: from around the robot, 0.1 .. 2 m, a third without hit.
  pl::OccupancyGrid map(pl::GridInfo{0.05, -10, -10, 400, 400});
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> angle(-M_PI, M_PI), length(0.1, 2.0), xy(-8, 8);
  constexpr int kRays = 200000;
  std::vector<Eigen::Vector2d> from(kRays), to(kRays);
  for (int k = 0; k < kRays; ++k) {
    const double a = angle(rng), l = length(rng);
    from[k] = {xy(rng), xy(rng)};
    to[k] = from[k] + l * Eigen::Vector2d(std::cos(a), std::sin(a));
  }
  long changed = 0;
  const long before = ascento::testing::allocations();
  const auto t0 = std::chrono::steady_clock::now();
  for (int k = 0; k < kRays; ++k) changed += map.integrate_ray(from[k], to[k], k % 3 != 0);
  const double ray_ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - t0).count() /
      kRays;
  const long ray_allocs = ascento::testing::allocations() - before;
  ok &= ray_allocs == 0;

  // The follower's update on the room's path, from poses along it (what the navigator calls at
  // its 20 Hz), with the allocations it makes.
  const pl::PlannerConfig follow_config;
  pl::PathFollower follower(follow_config);
  follower.set_path(room_plan.points, {});
  constexpr int kFollows = 200000;
  double sink = 0;
  const long follow_before = ascento::testing::allocations();
  const auto f0 = std::chrono::steady_clock::now();
  for (int k = 0; k < kFollows; ++k) {
    const auto& q = room_plan.points[static_cast<std::size_t>(k) % room_plan.points.size()];
    if (k % static_cast<int>(room_plan.points.size()) == 0) follower.set_path(room_plan.points, {});
    const pl::FollowResult f = follower.update({q.x() + 0.05, q.y() - 0.03, 0.2}, 0.8, 2.0);
    sink += f.twist.v + f.twist.omega;
  }
  const double follow_ns =
      std::chrono::duration<double, std::nano>(std::chrono::steady_clock::now() - f0).count() /
      kFollows;
  const long follow_allocs = ascento::testing::allocations() - follow_before;
  ok &= follow_allocs == 0 && std::isfinite(sink);

  // The navigator driving the room from (0.6, 0.6) to (9.4, 7.4): a robot that follows the
  // references with the LQR's lag of about 0.3 s, estimates at 1 kHz, ToF samples (no return)
  // at 100 Hz, the map known. Each update that ran is timed.
  const ascento::model::RobotParams robot = ascento::model::load_robot_params(
      ascento::params::Tree::load({std::string(ASCENTO_BENCH_CONFIG_DIR) + "/robot.yaml"})
          .section("robot"));
  pl::PlannerConfig nav_config;
  nav_config.wheel_radius_m = robot.wheel_radius_m;
  nav_config.mapping = false;
  nav_config.sensors.push_back({Eigen::Vector3d(0.11, 0, 0.05), Eigen::Vector3d::UnitX()});
  pl::Navigator nav(nav_config, robot, pl::testing::room(), 1);
  ascento::data::RobotMode mode;
  mode.mode = ascento::data::Mode::kBalancing;
  mode.control_source = 1;
  nav.on_mode(mode);
  pl::testing::Unicycle robot_pose;
  robot_pose.x = 0.6;
  robot_pose.y = 0.6;
  double v_ref = 0, omega_ref = 0;
  std::vector<double> nav_us;
  nav_us.reserve(4096);
  long nav_allocs = 0, nav_updates_counted = 0;
  bool arrived = false;
  constexpr std::int64_t kMs = 1'000'000;
  for (std::int64_t t = kMs; t <= 60'000 * kMs && !arrived; t += kMs) {
    if (t == 100 * kMs) {
      ascento::data::Goal g;
      g.header.stamp_ns = t;
      g.goal_id = 1;
      g.command = ascento::data::GoalCommand::kGo;
      g.num_waypoints = 1;
      g.x_m[0] = 9.4;
      g.y_m[0] = 7.4;
      nav.on_goal(g);
    }
    if (t % (10 * kMs) == 0) {
      ascento::data::Tof tof;
      tof.header.stamp_ns = t;
      tof.num_sensors = 1;
      nav.on_tof(tof);
    }
    const ascento::data::StateEstimate e = robot_pose.estimate(t);
    const long a0 = ascento::testing::allocations();
    const auto n0 = std::chrono::steady_clock::now();
    const pl::NavOutput* out = nav.on_estimate(e);
    const double us =
        std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - n0).count();
    if (out) {
      if (t > 2'000 * kMs) {  // after start-up (the goal's plan sizes the buffers)
        nav_us.push_back(us);
        nav_allocs += ascento::testing::allocations() - a0;
        ++nav_updates_counted;
      }
      if (out->has_command) {
        v_ref = out->command.v_m_s;
        omega_ref = out->command.omega_rad_s;
      }
      arrived = nav.state() == ascento::data::NavState::kHolding;
    }
    robot_pose.step(v_ref, omega_ref, 1e-3);
  }
  ok &= arrived && nav_allocs == 0 && !nav_us.empty();
  std::sort(nav_us.begin(), nav_us.end());
  const double nav_median = nav_us.empty() ? 0 : nav_us[nav_us.size() / 2];
  const double nav_p99 = nav_us.empty() ? 0 : nav_us[nav_us.size() * 99 / 100];
  const double nav_max = nav_us.empty() ? 0 : nav_us.back();

  std::printf(
      "{\"benchmark\": \"planner\", \"runs\": %d, "
      "\"navigator_update_us_median\": %.1f, \"navigator_update_us_p99\": %.1f, "
      "\"navigator_update_us_max\": %.1f, \"navigator_updates\": %ld, "
      "\"navigator_arrived\": %s, \"allocations_per_navigator_update\": %.6f, "
      "\"follower_update_ns\": %.1f, "
      "\"allocations_per_follower_update\": %.6f, "
      "\"room_plan_ms_median\": %.3f, \"room_plan_ms_max\": %.3f, \"room_expanded\": %d, "
      "\"room_length_m\": %.2f, "
      "\"field_plan_ms_median\": %.3f, \"field_plan_ms_max\": %.3f, \"field_expanded\": %d, "
      "\"field_length_m\": %.2f, \"field_points\": %zu, "
      "\"field_plan_unsmoothed_ms_median\": %.3f, \"field_unsmoothed_length_m\": %.2f, "
      "\"unreachable_plan_ms_median\": %.4f, \"unreachable_plan_ms_max\": %.4f, "
      "\"unreachable_expanded\": %d, "
      "\"costmap_update_400x400_ms_median\": %.3f, \"costmap_update_400x400_ms_max\": %.3f, "
      "\"integrate_ray_ns\": %.1f, \"cells_changed\": %ld, "
      "\"allocations_per_plan\": %.3f, \"allocations_per_unreachable_plan\": %.3f, "
      "\"allocations_per_ray\": %.6f, \"allocations_per_costmap_update\": %.3f, \"ok\": %s}\n",
      runs, nav_median, nav_p99, nav_max, nav_updates_counted, arrived ? "true" : "false",
      nav_updates_counted > 0 ? static_cast<double>(nav_allocs) / nav_updates_counted : 0.0,
      follow_ns, static_cast<double>(follow_allocs) / kFollows, room_t.median, room_t.max,
      room_plan.expanded, room_plan.length_m, field_t.median, field_t.max, plan.expanded,
      plan.length_m, plan.points.size(), raw_t.median, raw_plan.length_m, unreachable_t.median,
      unreachable_t.max, unreachable.expanded, update_t.median, update_t.max, ray_ns, changed,
      field_t.allocations, unreachable_t.allocations, static_cast<double>(ray_allocs) / kRays,
      update_t.allocations, ok ? "true" : "false");
  return ok ? 0 : 1;
}
