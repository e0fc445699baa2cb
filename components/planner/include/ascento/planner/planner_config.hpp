// The planner's parameters (`planner:` in config/planner.yaml), loaded and validated before the
// node starts: the map, the mapping sensors, the costmap, the follower and its limits, the
// safety stop, progress and recovery. Units SI; poses in the odometry frame of the estimator
// unless a map file is loaded (then in the map's frame, the robot placed at map.initial_pose).
#pragma once

#include <Eigen/Core>
#include <array>
#include <optional>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/model/tof_mount.hpp"

namespace ascento::planner {

using model::TofMount;

struct KeepOutZone {
  std::array<double, 2> min_m{0, 0};
  std::array<double, 2> max_m{0, 0};

  std::optional<params::Invalid> validate() const {
    if (!(max_m[0] > min_m[0]) || !(max_m[1] > min_m[1]))
      return params::Invalid{"max_m", "must exceed min_m in x and y"};
    return std::nullopt;
  }
};
inline auto describe(params::Tag<KeepOutZone>) {
  using T = KeepOutZone;
  return params::fields(
      params::field("min_m", &T::min_m, params::in_range(-1e4, 1e4), "m", "lower corner (x, y)")
          .required(),
      params::field("max_m", &T::max_m, params::in_range(-1e4, 1e4), "m", "upper corner (x, y)")
          .required());
}

struct PlannerConfig {
  double rate_hz = 20;  // follower updates per second of estimate stamps

  // The map.
  std::string map_file;                         // nav2 map_server YAML; empty: unknown map
  std::array<double, 3> initial_pose{0, 0, 0};  // the robot on that map at start (x, y, yaw)
  std::array<double, 2> map_size_m{16, 16};     // without a file: centred on the start
  double resolution_m = 0.05;
  double map_publish_hz = 2;
  int sweep_tiles = 4;    // tiles resent per publication, in turn
  std::string save_file;  // the map written here at shutdown ("": not)

  // Mapping from the ToF sensors.
  bool mapping = true;
  double max_range_m = 2.0;
  double min_range_m = 0.05;
  double floor_margin_m = 0.05;
  double ceiling_m = 1.0;
  double wheel_radius_m = 0.1;  // robot.yaml's (not a key here): the axle's height
  std::vector<TofMount> sensors;

  // Costmap.
  double inscribed_radius_m = 0.45;
  double inflation_radius_m = 0.8;
  double cost_scaling = 4.0;
  bool allow_unknown = true;
  std::vector<KeepOutZone> keep_out;

  // Follower (regulated pure pursuit) and the velocity smoother.
  double max_speed_m_s = 1.0;
  double max_yaw_rate_rad_s = 1.1;
  double accel_m_s2 = 0.6;
  double decel_m_s2 = 0.6;
  double yaw_accel_rad_s2 = 2.0;
  double lookahead_time_s = 1.0;
  double lookahead_min_m = 0.35;
  double lookahead_max_m = 1.0;
  double min_turn_radius_m = 0.8;  // tighter curvature: speed scaled down (nav2 RPP)
  double min_speed_m_s = 0.1;
  double unknown_speed_m_s = 0.6;      // entering space no ray has cleared (planned through blind)
  double response_time_s = 0.3;        // the balancing robot's lag behind a velocity reference
  double rotate_to_heading_rad = 0.9;  // heading error to the carrot beyond: turn on the spot
  double heading_gain = 1.5;           // 1/s, yaw rate per rad of heading error
  double cost_slowdown = 0.5;          // speed scaled by 1 - this x cost / 252 near obstacles
  double goal_tolerance_m = 0.05;
  double heading_tolerance_rad = 0.04;
  double hold_gain = 0.8;  // 1/s, velocity per m of position error when holding
  double hold_max_speed_m_s = 0.2;

  // Safety stop from the range readings.
  double brake_decel_m_s2 = 1.5;  // the balancing robot's braking once leaning back
  double brake_delay_s = 0.55;    // time to lean back before braking decelerates
  double stop_margin_m = 0.2;     // kept between the robot's footprint and an obstacle
  // Half-length (ahead of and behind the axle) and half-width of the footprint the speed cap
  // sweeps along the arc.
  std::array<double, 2> footprint_m{0.35, 0.25};

  // Progress and recovery.
  double replan_period_s = 1.0;
  double progress_timeout_s = 6.0;
  double progress_m = 0.25;
  double backup_m = 0.3;
  double backup_speed_m_s = 0.15;
  int max_recoveries = 3;
  int frontier_min_cells = 6;
  int frontier_max_cost = 128;  // frontier targets closer to obstacles are not driven to
  double cost_weight = 3.0;     // A*: edge length x (1 + this x cost / 252)

  std::optional<params::Invalid> validate() const;
};

inline auto describe(params::Tag<PlannerConfig>) {
  using C = PlannerConfig;
  using params::field;
  using params::group;
  using params::in_range;
  using params::positive;
  return params::fields(
      field("rate_hz", &C::rate_hz, in_range(1, 200), "Hz", "follower updates (estimate stamps)"),
      group("map",
            field("file", &C::map_file, "", "saved map (nav2 map_server YAML); empty: unknown"),
            field("initial_pose", &C::initial_pose, in_range(-1e4, 1e4), "m, m, rad",
                  "the robot's pose on that map at start"),
            field("size_m", &C::map_size_m, in_range(1, 200), "m",
                  "without a file: the unknown map's size, centred on the start"),
            field("resolution_m", &C::resolution_m, in_range(0.01, 0.5), "m", "cell size"),
            field("publish_hz", &C::map_publish_hz, in_range(0.1, 10), "Hz",
                  "changed tiles published"),
            field("sweep_tiles", &C::sweep_tiles, params::int_in_range(0, 64), "",
                  "tiles resent per publication in turn (late readers)"),
            field("save_file", &C::save_file, "", "map saved here at shutdown; empty: not")),
      group("mapping", field("enabled", &C::mapping, "", "ToF rays update the map"),
            field("max_range_m", &C::max_range_m, in_range(0.1, 20), "m",
                  "sensor range: no return = free up to here"),
            field("min_range_m", &C::min_range_m, in_range(0, 1), "m", "shorter: ignored"),
            field("floor_margin_m", &C::floor_margin_m, in_range(0.005, 0.3), "m",
                  "a return this close to the floor is the floor"),
            field("ceiling_m", &C::ceiling_m, in_range(0.1, 5), "m",
                  "returns higher up are ignored (passed under)"),
            params::list("sensors", &C::sensors)),
      group("costmap",
            field("inscribed_radius_m", &C::inscribed_radius_m, in_range(0.05, 2), "m",
                  "the robot's footprint radius: closer to an obstacle is a collision"),
            field("inflation_radius_m", &C::inflation_radius_m, in_range(0.05, 5), "m",
                  "cost falls to 0 here"),
            field("cost_scaling", &C::cost_scaling, in_range(0.01, 100), "1/m",
                  "exponential fall-off of the inflation"),
            field("allow_unknown", &C::allow_unknown, "", "plan through unknown cells"),
            params::list("keep_out", &C::keep_out)),
      group(
          "follower",
          field("max_speed_m_s", &C::max_speed_m_s, in_range(0.05, 2.2), "m/s",
                "never above the supervisor's"),
          field("max_yaw_rate_rad_s", &C::max_yaw_rate_rad_s, in_range(0.05, 1.1), "rad/s", ""),
          field("accel_m_s2", &C::accel_m_s2, in_range(0.05, 1.5), "m/s^2", "smoother"),
          field("decel_m_s2", &C::decel_m_s2, in_range(0.05, 1.5), "m/s^2", "smoother"),
          field("yaw_accel_rad_s2", &C::yaw_accel_rad_s2, in_range(0.05, 3), "rad/s^2", "smoother"),
          field("lookahead_time_s", &C::lookahead_time_s, in_range(0.1, 5), "s",
                "carrot distance per speed"),
          field("lookahead_min_m", &C::lookahead_min_m, in_range(0.05, 5), "m", ""),
          field("lookahead_max_m", &C::lookahead_max_m, in_range(0.05, 10), "m", ""),
          field("min_turn_radius_m", &C::min_turn_radius_m, in_range(0.01, 10), "m",
                "tighter: speed scaled down"),
          field("min_speed_m_s", &C::min_speed_m_s, in_range(0.01, 1), "m/s", "regulation floor"),
          field("unknown_speed_m_s", &C::unknown_speed_m_s, in_range(0.05, 10), "m/s",
                "entering unknown space on the route"),
          field("response_time_s", &C::response_time_s, in_range(0, 3), "s",
                "the robot's lag behind a velocity reference (arrival profile)"),
          field("rotate_to_heading_rad", &C::rotate_to_heading_rad, in_range(0.1, 3.2), "rad",
                "carrot further off: turn on the spot"),
          field("heading_gain", &C::heading_gain, in_range(0.1, 10), "1/s", ""),
          field("cost_slowdown", &C::cost_slowdown, in_range(0, 0.95), "",
                "speed x (1 - this x cost/252)"),
          field("goal_tolerance_m", &C::goal_tolerance_m, in_range(0.01, 1), "m", "arrived"),
          field("heading_tolerance_rad", &C::heading_tolerance_rad, in_range(0.005, 1), "rad",
                "final heading reached"),
          field("hold_gain", &C::hold_gain, in_range(0.05, 10), "1/s", "position hold"),
          field("hold_max_speed_m_s", &C::hold_max_speed_m_s, in_range(0.01, 1), "m/s", "")),
      group("safety",
            field("brake_decel_m_s2", &C::brake_decel_m_s2, in_range(0.1, 10), "m/s^2",
                  "braking once leaning back"),
            field("brake_delay_s", &C::brake_delay_s, in_range(0, 2), "s",
                  "the lean-back before braking"),
            field("stop_margin_m", &C::stop_margin_m, in_range(0, 2), "m",
                  "kept to an obstacle ahead"),
            field("footprint_m", &C::footprint_m, in_range(0.05, 2), "m",
                  "half-length and half-width swept along the arc")),
      group("progress",
            field("replan_period_s", &C::replan_period_s, in_range(0.05, 60), "s",
                  "replanned this often while the map changes"),
            field("timeout_s", &C::progress_timeout_s, in_range(0.5, 600), "s",
                  "no progress for this long: recovery"),
            field("distance_m", &C::progress_m, in_range(0.01, 5), "m", "what counts as progress"),
            field("backup_m", &C::backup_m, in_range(0, 2), "m", "recovery: backed off"),
            field("backup_speed_m_s", &C::backup_speed_m_s, in_range(0.01, 1), "m/s", ""),
            field("max_recoveries", &C::max_recoveries, params::int_in_range(0, 100), "",
                  "then the goal is given up"),
            field("frontier_min_cells", &C::frontier_min_cells, params::int_in_range(1, 10000), "",
                  "smaller frontiers are not explored"),
            field("frontier_max_cost", &C::frontier_max_cost, params::int_in_range(0, 252), "",
                  "frontier targets costlier (nearer obstacles) are not driven to"),
            field("cost_weight", &C::cost_weight, in_range(0, 100), "",
                  "A*: edge length x (1 + this x cost/252): paths keep off obstacles")));
}

// Reads `planner:` (the wheel radius from the robot's parameters); throws params::ConfigError
// ("file:line: key: reason").
PlannerConfig load_planner_config(const params::Node& n, const model::RobotParams& robot);

}  // namespace ascento::planner
