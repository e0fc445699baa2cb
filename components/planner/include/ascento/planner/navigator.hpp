// The navigator: the planner component's core. Goals in (a pose or waypoints, cancel, explore),
// the map built from the ToF rays and the estimator's pose, a global path on the inflated map
// (GridPlanner), the follower's references out as operator_command, under the supervisor's
// one-source-in-control rule; status, path and refusals out. No DDS, no threads, no clock: the
// node feeds it the samples and publishes what it returns; time is the estimates' stamps.
//
// Control: on an accepted goal the navigator asks for control (CONTROL_TAKE_OVER) until the
// supervisor's robot_mode names it (control_source == source_id), then sends CONTROL_KEEP. If
// robot_mode names another source afterwards, an operator took over: the goal is paused
// (NAV_STATE_PAUSED, result ABORTED) and nothing more is sent until a new goal. A robot that
// leaves BALANCING (a fall, a safe stop, a jump) aborts the goal the same way.
//
// Refused goals (maneuver_status MANEUVER_NAVIGATE, RESULT_REFUSED, with the reason; nothing
// driven): a value not finite, a waypoint count of 0 or above GOAL_MAX_WAYPOINTS, goal_id 0, an
// unknown command, a waypoint outside the map, inside an obstacle or within the robot's radius
// of one (or a keep-out zone), no path, or a robot that is not balancing.
#pragma once

#include <array>
#include <cstdint>
#include <optional>
#include <vector>

#include "ascento/data/control.hpp"
#include "ascento/data/estimate.hpp"
#include "ascento/data/navigation.hpp"
#include "ascento/data/operator.hpp"
#include "ascento/data/sensors.hpp"
#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/planner/astar.hpp"
#include "ascento/planner/costmap.hpp"
#include "ascento/planner/follower.hpp"
#include "ascento/planner/grid.hpp"
#include "ascento/planner/mapper.hpp"
#include "ascento/planner/planner_config.hpp"

namespace ascento::planner {

// What one input produced; valid until the next input.
struct NavOutput {
  bool has_command = false;
  data::OperatorCommand command;  // operator_command (header.stamp_ns = the estimate's)
  bool has_path = false;
  data::Path path;
  bool has_status = false;
  data::NavigationStatus status;
  int events = 0;  // maneuver_status samples (refusals, results)
  std::array<data::ManeuverStatus, 2> event;
};

class Navigator {
 public:
  // `grid`: the starting map (loaded from a file, or unknown); `source_id`: the header.source_id
  // the node's operator_command writer uses (fw::source_id_of of the node's name).
  // `robot`: the leg kinematics place the ToF sensors from the hip angles and the tilt.
  Navigator(const PlannerConfig& c, const model::RobotParams& robot, OccupancyGrid grid,
            std::uint32_t source_id);

  void on_goal(const data::Goal& g);  // acted on at the next update
  void on_mode(const data::RobotMode& m) noexcept;
  // Integrates the rays of a sample into the map at the latest estimate's pose and updates the
  // nearest obstacle ahead.
  void on_tof(const data::Tof& t) noexcept;
  // The pose and speed; runs an update when the stamp reached the next period (then returns
  // its output), else nullptr.
  const NavOutput* on_estimate(const data::StateEstimate& e);

  const OccupancyGrid& grid() const noexcept { return grid_; }
  OccupancyGrid& grid() noexcept { return grid_; }
  const Costmap& costmap() const noexcept { return costmap_; }
  Pose2 pose() const noexcept { return pose_; }
  data::NavState state() const noexcept { return state_; }
  // Cuts tile `index` (ty * tiles_x + tx) of the map into `out` (stamp and revision set).
  void cut_tile(int index, std::int64_t stamp_ns, data::MapTile& out) const noexcept;
  std::uint64_t mapper_rejected() const noexcept { return mapper_.rejected(); }

 private:
  void update(std::int64_t t_ns);
  void start_goal(const data::Goal& g, std::int64_t t_ns);
  bool plan_route(std::int64_t t_ns, const char** why);
  void drive(std::int64_t t_ns);
  void finish(std::uint8_t result, const char* detail, std::int64_t t_ns);
  void event(std::uint8_t result, const char* detail, std::int64_t t_ns);
  void set_state(data::NavState s, const char* detail);
  void send(const Twist& t, std::int64_t t_ns);
  // The smoother's next reference toward `wanted`, on an arc the robot can stop along.
  Twist guarded(const Twist& wanted, double dt, bool brake);
  void refresh_costmap();
  bool path_blocked() const noexcept;
  bool tof_fresh(std::int64_t t_ns) const noexcept;
  // How far the footprint (safety.footprint_m) travels along the arc of `curvature` (1/m),
  // `direction` +1 forwards or -1 backwards, before it touches an obstacle of the map or a
  // range reading; at most the sensors' range less the footprint's front.
  double free_along_arc(double curvature, double direction) const noexcept;
  // The speed cap along that arc: the stopping distance and the margin fit in the free travel
  // (0 when the range readings are stale), and the goal's max_speed_m_s.
  double speed_cap(std::int64_t t_ns, double curvature, double direction) const noexcept;
  // The speed cap from the route ahead of point `closest` entering unknown space.
  double unknown_ahead_cap(std::size_t closest) const noexcept;
  // An obstacle of the map or a range reading within the circle the footprint's corners sweep:
  // no turning on the spot. `nearest_local`: the nearest one in
  // the robot's frame (x ahead, y left), if not null.
  bool footprint_overlaps(Eigen::Vector2d* nearest_local) const noexcept;
  // A slow move that makes room to turn on the spot (zero if there is no room for it).
  Twist clearing_twist() const noexcept;
  // The footprint at (p, yaw) meets a lethal cell it does not overlap at the robot's pose.
  bool map_contact(const Eigen::Vector2d& p, double yaw) const noexcept;
  Eigen::Vector2d odom_to_map(double x, double y) const noexcept;
  // The route to the nearest reachable frontier; with `keep_target`, to the one being driven
  // to while it remains a frontier.
  bool explore_next(std::int64_t t_ns, bool keep_target = false);

  PlannerConfig c_;
  model::LegKinematics legs_;
  OccupancyGrid grid_;
  Costmap costmap_;
  GridPlanner planner_;
  Mapper mapper_;
  PathFollower follower_;
  VelocitySmoother smoother_;
  std::uint32_t source_id_;

  // Map <- odometry: the robot's start pose on the map (identity for an unknown map).
  double map_yaw_ = 0, map_x_ = 0, map_y_ = 0;

  // Inputs.
  bool have_estimate_ = false;
  data::StateEstimate est_;
  Pose2 pose_;
  data::RobotMode mode_;
  bool have_mode_ = false;
  std::optional<data::Goal> pending_;
  double nearest_ahead_m_ = 0;  // 0: nothing seen ahead
  std::int64_t nearest_stamp_ns_ = 0;
  std::array<Eigen::Vector2d, data::kTofMaxSensors> hits_{};  // the last sample's, map frame
  int num_hits_ = 0;

  // The goal.
  data::NavState state_ = data::NavState::kIdle;
  std::uint8_t result_ = 0;
  data::Goal goal_;
  bool exploring_ = false;
  std::vector<Eigen::Vector2d> waypoints_;  // in the map frame
  std::vector<Eigen::Vector2d> route_;
  std::vector<double> route_speed_;
  std::size_t waypoint_ = 0;
  bool control_confirmed_ = false;
  bool controlling_ = false;  // commands are sent
  Pose2 hold_;
  bool hold_heading_ = false;
  bool stopping_ = false;  // cancelled: braking to rest before the pose is held
  double cap_m_s_ = 0;     // the last speed cap (status)
  std::int64_t next_update_ns_ = -1;
  std::int64_t last_plan_ns_ = 0;
  std::uint64_t planned_revision_ = 0;
  std::int64_t progress_ns_ = 0;
  Pose2 progress_at_;
  double remaining_m_ = 0;  // along the path, at the last follower step
  std::int64_t take_over_since_ns_ = 0;
  Pose2 backup_from_;
  std::uint32_t replans_ = 0, recoveries_ = 0, refused_ = 0, goal_recoveries_ = 0;
  std::int64_t last_status_ns_ = -1;
  std::int64_t started_ns_ = -1;  // the first update's stamp: goals stamped before are stale
  std::int64_t last_path_ns_ = 0;
  char plan_why_[96] = {};
  char goal_why_[96] = {};
  bool path_changed_ = false;
  data::BoundedString<96> detail_;
  PlanResult scratch_;

  NavOutput out_;
};

}  // namespace ascento::planner
