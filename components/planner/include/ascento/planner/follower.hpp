// The path follower: regulated pure pursuit (nav2's RegulatedPurePursuitController, in the
// form a balancing robot needs), the velocity smoother, the position controller that holds the
// goal, and the stopping distance that caps the speed. No allocation after construction.
//
// Pure pursuit steers toward a carrot on the path a lookahead ahead (speed x lookahead_time_s,
// within [lookahead_min_m, lookahead_max_m]): curvature k = 2 y / L^2 of the carrot (x, y) in
// the robot's frame, omega = v k. The speed is regulated as nav2's is: scaled down where the
// turn radius 1/|k| is under min_turn_radius_m and near obstacles (the path's cost), capped by
// the distance left (v^2 <= 2 decel d, so it arrives at rest) and by what the range sensors
// see (stopping_distance(v) must fit); a carrot more than rotate_to_heading_rad off the heading
// is turned to on the spot first. Unlike nav2 there is no reversing along the path: a
// two-wheeled balancing robot turns on the spot at no cost.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ascento/planner/planner_config.hpp"

namespace ascento::planner {

struct Pose2 {
  double x = 0, y = 0, yaw = 0;
};

struct Twist {
  double v = 0;      // m/s, forward
  double omega = 0;  // rad/s, yaw rate
};

// Distance the balancing robot needs to stop from speed v: the lean-back delay at v, then
// braking at brake_decel (m).
double stopping_distance(const PlannerConfig& c, double v) noexcept;
// The highest speed whose stopping distance plus stop_margin_m fits in `free_m`, the travel
// left before the robot's footprint touches an obstacle (0 if none).
double speed_for_free_distance(const PlannerConfig& c, double free_m) noexcept;

// Acceleration limits between successive references (the supervisor ramps again at its own,
// higher limits).
class VelocitySmoother {
 public:
  explicit VelocitySmoother(const PlannerConfig& c) : c_(c) {}
  // `brake`: the safety stop, decelerating at brake_decel_m_s2 instead of decel_m_s2.
  Twist update(const Twist& wanted, double dt, bool brake = false) noexcept;
  void reset(const Twist& now = {}) noexcept { out_ = now; }
  const Twist& last() const noexcept { return out_; }

 private:
  PlannerConfig c_;
  Twist out_;
};

struct FollowResult {
  Twist twist;
  bool at_end = false;      // within goal_tolerance_m of the path's last point
  double remaining_m = 0;   // along the path from the closest point
  std::size_t closest = 0;  // index of the path point closest to the robot
  double curvature = 0;
  bool turning_in_place = false;
};

class PathFollower {
 public:
  explicit PathFollower(const PlannerConfig& c);
  // A new path (points at most ~0.25 m apart) with its speed limits per point; resets the
  // progress along it. Reserves once for kMaxPoints.
  void set_path(const std::vector<Eigen::Vector2d>& points, const std::vector<double>& speed);
  void clear() noexcept;
  bool has_path() const noexcept { return n_ > 0; }
  // The reference for the robot at `pose` going at `v_now`; `speed_cap` from the sensors.
  FollowResult update(const Pose2& pose, double v_now, double speed_cap) noexcept;
  const std::vector<Eigen::Vector2d>& points() const noexcept { return pts_; }

  static constexpr std::size_t kMaxPoints = 4096;

 private:
  PlannerConfig c_;
  std::vector<Eigen::Vector2d> pts_;
  std::vector<double> speed_;
  std::vector<double> s_;  // arc length at each point
  std::size_t n_ = 0;
  std::size_t closest_ = 0;
  bool fresh_ = false;
};

// The position controller at the goal: drives back onto the goal point along the heading (a
// two-wheeled robot cannot move sideways: it turns toward a point further than
// goal_tolerance_m first), then turns to the final heading.
struct HoldResult {
  Twist twist;
  bool position_ok = false;
  bool heading_ok = false;
};
HoldResult hold_pose(const PlannerConfig& c, const Pose2& pose, const Pose2& goal,
                     bool use_heading) noexcept;

// Angle wrapped to (-pi, pi].
double wrap_angle(double a) noexcept;

}  // namespace ascento::planner
