#include "ascento/planner/navigator.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ascento/planner/frontier.hpp"

namespace ascento::planner {

namespace {

constexpr std::int64_t kNs = 1'000'000'000;
constexpr std::int64_t kStatusPeriodNs = 200'000'000;  // navigation_status at 5 Hz
constexpr std::int64_t kPathPeriodNs = 1'000'000'000;  // path at 1 Hz besides on change
constexpr std::int64_t kTofMaxAgeNs = 300'000'000;     // older range readings: nothing seen
constexpr std::int64_t kTakeOverTimeoutNs = 2'000'000'000;
constexpr double kFrontierKeepM = 0.5;  // a replanned frontier target this close is the same

CostmapParams costmap_params(const PlannerConfig& c) {
  CostmapParams p;
  p.inscribed_radius_m = c.inscribed_radius_m;
  p.inflation_radius_m = c.inflation_radius_m;
  p.cost_scaling = c.cost_scaling;
  p.allow_unknown = c.allow_unknown;
  return p;
}

MapperParams mapper_params(const PlannerConfig& c) {
  MapperParams p;
  p.max_range_m = c.max_range_m;
  p.min_range_m = c.min_range_m;
  p.floor_margin_m = c.floor_margin_m;
  p.ceiling_m = c.ceiling_m;
  return p;
}

bool finite_goal(const data::Goal& g) {
  if (!std::isfinite(g.gamma_rad) || !std::isfinite(g.max_speed_m_s)) return false;
  const int n = std::min<int>(g.num_waypoints, data::kGoalMaxWaypoints);
  for (int i = 0; i < n; ++i)
    if (!std::isfinite(g.x_m[static_cast<std::size_t>(i)]) ||
        !std::isfinite(g.y_m[static_cast<std::size_t>(i)]))
      return false;
  return true;
}

}  // namespace

Navigator::Navigator(const PlannerConfig& c, const model::RobotParams& robot, OccupancyGrid grid,
                     std::uint32_t source_id)
    : c_(c),
      legs_(model::make_leg_kinematics(robot)),
      grid_(std::move(grid)),
      costmap_(costmap_params(c)),
      mapper_(mapper_params(c)),
      follower_(c),
      smoother_(c),
      source_id_(source_id) {
  std::vector<KeepOut> zones;
  for (const KeepOutZone& z : c.keep_out)
    zones.push_back({z.min_m[0], z.min_m[1], z.max_m[0], z.max_m[1]});
  costmap_.set_keep_out(std::move(zones));
  map_x_ = c.initial_pose[0];
  map_y_ = c.initial_pose[1];
  map_yaw_ = c.initial_pose[2];
  costmap_.update(grid_);
  route_.reserve(PathFollower::kMaxPoints);
  route_speed_.reserve(PathFollower::kMaxPoints);
  waypoints_.reserve(data::kGoalMaxWaypoints);
}

Eigen::Vector2d Navigator::odom_to_map(double x, double y) const noexcept {
  const double c = std::cos(map_yaw_), s = std::sin(map_yaw_);
  return {map_x_ + c * x - s * y, map_y_ + s * x + c * y};
}

void Navigator::on_goal(const data::Goal& g) { pending_ = g; }

void Navigator::on_mode(const data::RobotMode& m) noexcept {
  mode_ = m;
  have_mode_ = true;
}

void Navigator::on_tof(const data::Tof& t) noexcept {
  if (!have_estimate_) return;
  const data::StateEstimate& e = est_;
  if (!std::isfinite(e.theta_rad) || !std::isfinite(e.roll_rad)) return;
  // The body's attitude in the map frame: heading, then forward tilt about the axle, then roll.
  const Eigen::Matrix3d R = (Eigen::AngleAxisd(pose_.yaw, Eigen::Vector3d::UnitZ()) *
                             Eigen::AngleAxisd(e.theta_rad, Eigen::Vector3d::UnitY()) *
                             Eigen::AngleAxisd(e.roll_rad, Eigen::Vector3d::UnitX()))
                                .toRotationMatrix();
  // The body frame's origin (the hip axis) from the wheel axle: the axle at the wheel radius
  // above the floor, where the legs put it in the body frame (the mean of the two legs' axles
  // from the hip angles, as the jump's trigger places its rays).
  Eigen::Vector2d axle_b = Eigen::Vector2d::Zero();
  for (int s = 0; s < 2; ++s) {
    const double q = e.hip_position_rad[static_cast<std::size_t>(s)];
    if (!std::isfinite(q)) return;
    axle_b += 0.5 * legs_.pose(std::clamp(q, legs_.hip_angle_min(), legs_.hip_angle_max())).wheel_w;
  }
  const Eigen::Vector3d axle(pose_.x, pose_.y, c_.wheel_radius_m);
  const Eigen::Vector3d hip = axle - R * Eigen::Vector3d(axle_b.x(), 0, axle_b.y());
  const Eigen::Vector2d fwd(std::cos(pose_.yaw), std::sin(pose_.yaw));
  double nearest = 0;
  num_hits_ = 0;
  const int n = std::min<int>(
      {t.num_sensors, static_cast<int>(c_.sensors.size()), static_cast<int>(data::kTofMaxSensors)});
  for (int i = 0; i < n; ++i) {
    const TofMount& m = c_.sensors[static_cast<std::size_t>(i)];
    RangeRay ray;
    ray.origin_w = hip + R * m.position_body_m;
    ray.direction_w = R * m.direction_body;
    const float d = t.distance_m[static_cast<std::size_t>(i)];
    ray.valid = ((t.valid_mask >> i) & 1) != 0 && std::isfinite(d);
    ray.range_m = ray.valid ? d : 0.0;
    if (c_.mapping) mapper_.integrate(grid_, ray);
    if (!ray.valid || ray.range_m < c_.min_range_m || ray.range_m > c_.max_range_m) continue;
    const Eigen::Vector3d hit = ray.origin_w + ray.range_m * ray.direction_w;
    if (hit.z() <= c_.floor_margin_m || hit.z() > c_.ceiling_m) continue;
    hits_[static_cast<std::size_t>(num_hits_++)] = hit.head<2>();
    // The nearest ahead for the status: in the corridor the robot sweeps driving straight on.
    const Eigen::Vector2d rel(hit.x() - pose_.x, hit.y() - pose_.y);
    const double along = rel.dot(fwd);
    const double lateral = std::abs(fwd.x() * rel.y() - fwd.y() * rel.x());
    if (along <= 0 || lateral > c_.inscribed_radius_m) continue;
    if (nearest == 0 || along < nearest) nearest = along;
  }
  nearest_ahead_m_ = nearest;
  nearest_stamp_ns_ = t.header.stamp_ns;
}

const NavOutput* Navigator::on_estimate(const data::StateEstimate& e) {
  if (!std::isfinite(e.x_m) || !std::isfinite(e.y_m) || !std::isfinite(e.gamma_rad) ||
      !std::isfinite(e.v_m_s))
    return nullptr;
  est_ = e;
  have_estimate_ = true;
  const Eigen::Vector2d p = odom_to_map(e.x_m, e.y_m);
  pose_ = {p.x(), p.y(), wrap_angle(e.gamma_rad + map_yaw_)};
  const std::int64_t t = e.header.stamp_ns;
  const std::int64_t period = static_cast<std::int64_t>(1e9 / c_.rate_hz);
  if (next_update_ns_ >= 0 && t < next_update_ns_) return nullptr;
  next_update_ns_ = (next_update_ns_ < 0 ? t : next_update_ns_) + period;
  if (next_update_ns_ <= t) next_update_ns_ = t + period;  // a gap in the stamps
  out_ = NavOutput{};
  update(t);
  return &out_;
}

void Navigator::refresh_costmap() {
  if (costmap_.grid_revision() != grid_.revision()) costmap_.update(grid_);
}

void Navigator::set_state(data::NavState s, const char* detail) {
  if (s == state_ && (detail == nullptr || detail_ == detail)) return;
  state_ = s;
  if (detail) detail_ = detail;
  last_status_ns_ = -1;  // publish now
}

void Navigator::event(std::uint8_t result, const char* detail, std::int64_t t_ns) {
  if (out_.events >= static_cast<int>(out_.event.size())) return;
  data::ManeuverStatus& m = out_.event[static_cast<std::size_t>(out_.events++)];
  m = data::ManeuverStatus{};
  m.header.stamp_ns = t_ns;
  m.maneuver = data::Maneuver::kNavigate;
  m.phase = data::to_underlying(state_);
  m.result = static_cast<data::ManeuverResult>(result);
  m.value = static_cast<double>(goal_.goal_id);
  m.detail = detail;
  last_status_ns_ = -1;  // the status follows every event
}

void Navigator::finish(std::uint8_t result, const char* detail, std::int64_t t_ns) {
  result_ = result;
  event(result, detail, t_ns);
}

void Navigator::send(const Twist& tw, std::int64_t t_ns) {
  if (!controlling_) return;
  data::OperatorCommand& c = out_.command;
  c = data::OperatorCommand{};
  c.header.stamp_ns = t_ns;
  c.v_m_s = tw.v;
  c.omega_rad_s = tw.omega;
  c.h_m = 0;  // no height request: the operator's height stays
  c.beta_rad = 0;
  c.enable = true;
  c.request = data::Request::kNone;
  c.control = control_confirmed_ ? data::Control::kKeep : data::Control::kTakeOver;
  out_.has_command = true;
}

bool Navigator::path_blocked() const noexcept {
  const auto& pts = follower_.points();
  if (pts.empty()) return false;
  for (const Eigen::Vector2d& q : pts) {
    const auto cell = grid_.cell_at(q.x(), q.y());
    if (cell && !costmap_.traversable(*cell)) return true;
  }
  return false;
}

// Plans from the robot through the remaining waypoints; on success the follower has the route.
bool Navigator::plan_route(std::int64_t t_ns, const char** why) {
  refresh_costmap();
  route_.clear();
  route_speed_.clear();
  Eigen::Vector2d from(pose_.x, pose_.y);
  PlanParams pp;
  pp.max_points = 1024;
  pp.cost_weight = c_.cost_weight;
  for (std::size_t w = waypoint_; w < waypoints_.size(); ++w) {
    scratch_ = planner_.plan(costmap_, from, waypoints_[w], pp);
    if (scratch_.status != PlanStatus::kOk) {
      std::snprintf(plan_why_, sizeof plan_why_, "waypoint %zu: %s", w + 1,
                    std::string(to_string(scratch_.status)).c_str());
      *why = plan_why_;
      return false;
    }
    for (std::size_t k = route_.empty() ? 0 : 1; k < scratch_.points.size(); ++k) {
      if (route_.size() >= PathFollower::kMaxPoints) break;
      const Eigen::Vector2d& q = scratch_.points[k];
      route_.push_back(q);
      const auto cell = grid_.cell_at(q.x(), q.y());
      const double cost = cell ? std::min<double>(costmap_.cost(*cell), kMaxNonObstacle) : 0.0;
      route_speed_.push_back(c_.max_speed_m_s * (1 - c_.cost_slowdown * cost / kMaxNonObstacle));
    }
    from = waypoints_[w];
  }
  follower_.set_path(route_, route_speed_);
  planned_revision_ = grid_.revision();
  last_plan_ns_ = t_ns;
  path_changed_ = true;
  return true;
}

bool Navigator::explore_next(std::int64_t t_ns, bool keep_target) {
  refresh_costmap();
  const std::vector<Frontier> fs =
      find_frontiers(grid_, costmap_, {pose_.x, pose_.y}, c_.frontier_min_cells);
  if (keep_target && waypoints_.size() == 1) {
    // A replan on the way: the frontier being driven to, if it is still one (its target moves
    // as the rays clear its cells). Taking the nearest frontier afresh at every replan makes a
    // robot turning on the spot swing between two frontiers behind one another.
    const Eigen::Vector2d target = waypoints_[0];
    for (const Frontier& f : fs) {
      const auto cell = grid_.cell_at(f.target.x(), f.target.y());
      if ((f.target - target).norm() > kFrontierKeepM || !cell ||
          costmap_.cost(*cell) > c_.frontier_max_cost)
        continue;
      waypoints_.assign(1, f.target);
      waypoint_ = 0;
      const char* why = nullptr;
      if (plan_route(t_ns, &why)) return true;
    }
  }
  waypoints_.clear();
  waypoint_ = 0;
  for (const Frontier& f : fs) {
    const auto cell = grid_.cell_at(f.target.x(), f.target.y());
    if (!cell || costmap_.cost(*cell) > c_.frontier_max_cost) continue;
    waypoints_.assign(1, f.target);
    const char* why = nullptr;
    if (plan_route(t_ns, &why)) return true;
  }
  waypoints_.clear();
  follower_.clear();
  return false;
}

void Navigator::start_goal(const data::Goal& g, std::int64_t t_ns) {
  const char* bad = nullptr;
  const int n = g.num_waypoints;
  const bool balancing = have_mode_ && mode_.mode == data::Mode::kBalancing;
  if (g.command == data::GoalCommand::kCancel) {
    if (state_ == data::NavState::kIdle || (g.goal_id != 0 && g.goal_id != goal_.goal_id)) {
      ++refused_;
      const data::Goal keep = goal_;
      goal_.goal_id = g.goal_id;
      event(data::to_underlying(data::ManeuverResult::kRefused), "cancel: no such goal", t_ns);
      goal_ = keep;
      return;
    }
    // Stop as the safety stop does (the reference ramps down at brake_decel_m_s2), then hold
    // the pose where the robot came to rest (still in control).
    follower_.clear();
    exploring_ = false;
    stopping_ = true;
    hold_ = pose_;
    hold_heading_ = true;
    set_state(controlling_ ? data::NavState::kHolding : data::NavState::kIdle, "cancelled");
    finish(data::to_underlying(data::ManeuverResult::kAborted), "cancelled", t_ns);
    path_changed_ = true;
    return;
  }
  if (g.goal_id == 0) {
    bad = "goal_id 0";
  } else if (!data::is_known(g.command)) {
    bad = "unknown command";
  } else if (!finite_goal(g)) {
    bad = "a value is not finite";
  } else if (g.max_speed_m_s < 0 || g.max_speed_m_s > 10) {
    bad = "max_speed_m_s out of range (0..10, 0: the planner's)";
  } else if (g.command == data::GoalCommand::kGo &&
             (n < 1 || n > static_cast<int>(data::kGoalMaxWaypoints))) {
    bad = "num_waypoints must be 1..16";
  } else if (!balancing) {
    bad = "the robot is not balancing";
  } else if (g.header.stamp_ns < started_ns_) {
    // `goal` keeps its last sample for late readers (transient local): a planner that restarts
    // would otherwise drive off to the goal its predecessor had.
    bad = "stamped before this planner started: a goal from before a restart is not driven";
  }
  data::Goal previous = goal_;
  goal_ = g;
  if (bad) {
    ++refused_;
    event(data::to_underlying(data::ManeuverResult::kRefused), bad, t_ns);
    goal_ = previous;
    return;
  }
  refresh_costmap();
  waypoints_.clear();
  waypoint_ = 0;
  if (g.command == data::GoalCommand::kGo) {
    for (int i = 0; i < n && !bad; ++i) {
      const Eigen::Vector2d w(g.x_m[static_cast<std::size_t>(i)],
                              g.y_m[static_cast<std::size_t>(i)]);
      const auto cell = grid_.cell_at(w.x(), w.y());
      if (!cell) {
        std::snprintf(goal_why_, sizeof goal_why_, "waypoint %d (%.2f, %.2f) is outside the map",
                      i + 1, w.x(), w.y());
        bad = goal_why_;
      } else if (costmap_.cost(*cell) == kNoInformation) {
        std::snprintf(goal_why_, sizeof goal_why_,
                      "waypoint %d (%.2f, %.2f) is in unknown space (the map is taken as complete)",
                      i + 1, w.x(), w.y());
        bad = goal_why_;
      } else if (!costmap_.traversable(*cell)) {
        std::snprintf(goal_why_, sizeof goal_why_,
                      "waypoint %d (%.2f, %.2f): obstacle, keep-out zone or within the robot "
                      "radius (cost %d)",
                      i + 1, w.x(), w.y(), static_cast<int>(costmap_.cost(*cell)));
        bad = goal_why_;
      }
      waypoints_.push_back(w);
    }
    const char* why = nullptr;
    if (!bad && !plan_route(t_ns, &why)) {
      std::snprintf(goal_why_, sizeof goal_why_, "no path: %s", why);
      bad = goal_why_;
    }
    exploring_ = false;
  } else {
    exploring_ = true;
    if (!explore_next(t_ns)) bad = "nothing to explore: no reachable frontier";
  }
  if (bad) {
    ++refused_;
    event(data::to_underlying(data::ManeuverResult::kRefused), bad, t_ns);
    goal_ = previous;
    waypoints_.clear();
    if (state_ != data::NavState::kDriving && state_ != data::NavState::kExploring)
      follower_.clear();
    return;
  }
  if (!controlling_) {
    controlling_ = true;
    control_confirmed_ = false;
    take_over_since_ns_ = t_ns;
    smoother_.reset({est_.v_m_s, est_.omega_rad_s});
  }
  result_ = data::to_underlying(data::ManeuverResult::kInProgress);
  stopping_ = false;
  goal_recoveries_ = 0;
  progress_ns_ = t_ns;
  progress_at_ = pose_;
  hold_ = {waypoints_.back().x(), waypoints_.back().y(), g.gamma_rad};
  hold_heading_ = g.use_final_heading && !exploring_;
  set_state(exploring_ ? data::NavState::kExploring : data::NavState::kDriving, "goal accepted");
  event(result_, "accepted", t_ns);
}

void Navigator::update(std::int64_t t_ns) {
  if (started_ns_ < 0) started_ns_ = t_ns;
  if (pending_) {
    const data::Goal g = *pending_;
    pending_.reset();
    start_goal(g, t_ns);
  }
  // Control: confirmed once robot_mode names this source; lost when it names another.
  if (controlling_ && have_mode_) {
    if (mode_.control_source == source_id_) {
      control_confirmed_ = true;
    } else if (control_confirmed_ || t_ns - take_over_since_ns_ > kTakeOverTimeoutNs) {
      controlling_ = false;
      follower_.clear();
      set_state(data::NavState::kPaused, "another source took control");
      if (result_ == data::to_underlying(data::ManeuverResult::kInProgress))
        finish(data::to_underlying(data::ManeuverResult::kAborted),
               "another source took control of the robot", t_ns);
    }
    if (controlling_ && mode_.mode != data::Mode::kBalancing) {
      controlling_ = false;
      follower_.clear();
      set_state(data::NavState::kIdle, "the robot left balancing");
      if (result_ == data::to_underlying(data::ManeuverResult::kInProgress))
        finish(data::to_underlying(data::ManeuverResult::kAborted), "the robot left balancing",
               t_ns);
    }
  }
  if (controlling_) drive(t_ns);

  // Status and path.
  if (last_status_ns_ < 0 || t_ns - last_status_ns_ >= kStatusPeriodNs) {
    last_status_ns_ = t_ns;
    data::NavigationStatus& s = out_.status;
    s = data::NavigationStatus{};
    s.header.stamp_ns = t_ns;
    s.goal_id = goal_.goal_id;
    s.state = state_;
    s.result = result_;
    s.waypoint = static_cast<std::uint16_t>(waypoint_);
    // The distance left as this update's follower step found it; holding, to the held pose.
    s.distance_remaining_m = state_ == data::NavState::kHolding
                                 ? std::hypot(hold_.x - pose_.x, hold_.y - pose_.y)
                             : follower_.has_path() ? remaining_m_
                                                    : 0;
    s.time_remaining_s = s.distance_remaining_m / std::max(0.1, c_.max_speed_m_s);
    s.speed_limit_m_s = controlling_ ? cap_m_s_ : speed_cap(t_ns, 0, 1);
    s.nearest_obstacle_m = nearest_ahead_m_;
    s.x_m = pose_.x;
    s.y_m = pose_.y;
    s.gamma_rad = pose_.yaw;
    s.replans = replans_;
    s.recoveries = recoveries_;
    s.refused_goals = refused_;
    s.map_revision = static_cast<std::uint32_t>(grid_.revision());
    s.map_frame = !c_.map_file.empty();
    s.detail = detail_.view();
    out_.has_status = true;
  }
  if (path_changed_ || (follower_.has_path() && t_ns - last_path_ns_ >= kPathPeriodNs)) {
    path_changed_ = false;
    last_path_ns_ = t_ns;
    data::Path& p = out_.path;
    p = data::Path{};
    p.header.stamp_ns = t_ns;
    p.goal_id = goal_.goal_id;
    const auto& pts = follower_.points();
    const std::size_t n = pts.size();
    const std::size_t m = std::min<std::size_t>(n, data::kPathMaxPoints);
    for (std::size_t k = 0; k < m; ++k) {
      // Every point if they fit, else evenly picked ones with the last kept.
      const std::size_t src = m < 2 ? k : k * (n - 1) / (m - 1);
      p.x_m[k] = pts[src].x();
      p.y_m[k] = pts[src].y();
      p.speed_m_s[k] = src < route_speed_.size() ? route_speed_[src] : c_.max_speed_m_s;
    }
    p.num_points = static_cast<std::uint16_t>(m);
    out_.has_path = true;
  }
}

bool Navigator::tof_fresh(std::int64_t t_ns) const noexcept {
  return c_.sensors.empty() ||
         (t_ns - nearest_stamp_ns_ >= 0 && t_ns - nearest_stamp_ns_ <= kTofMaxAgeNs);
}

namespace {

// A point in the footprint rectangle (half-extents hl along the heading, hw across) of a robot
// at p heading (cos, sin) = (c, s).
bool in_rect(const Eigen::Vector2d& q, const Eigen::Vector2d& p, double c, double s, double hl,
             double hw) noexcept {
  const Eigen::Vector2d d = q - p;
  return std::abs(c * d.x() + s * d.y()) <= hl && std::abs(-s * d.x() + c * d.y()) <= hw;
}

}  // namespace

bool Navigator::map_contact(const Eigen::Vector2d& p, double yaw) const noexcept {
  const double hl = c_.footprint_m[0], hw = c_.footprint_m[1];
  const double reach = std::hypot(hl, hw);
  const auto cell = grid_.cell_at(p.x(), p.y());
  if (!cell || !costmap_.contains(*cell)) return true;  // the map's edge is a wall
  if (costmap_.obstacle_distance_m(*cell) > reach + grid_.info().resolution_m) return false;
  // Near an obstacle: the lethal cells within reach, each tested against the rectangle here
  // and against the rectangle where the robot stands now (overlapping there already, as when
  // the map gained a box beside the robot, only a cell it newly meets counts).
  const double c = std::cos(yaw), s = std::sin(yaw);
  const double c0 = std::cos(pose_.yaw), s0 = std::sin(pose_.yaw);
  const Eigen::Vector2d p0(pose_.x, pose_.y);
  const int n = static_cast<int>(std::ceil(reach / grid_.info().resolution_m));
  for (int dj = -n; dj <= n; ++dj) {
    for (int di = -n; di <= n; ++di) {
      const Cell q{cell->i + di, cell->j + dj};
      if (!costmap_.contains(q) || costmap_.cost(q) != kLethal) continue;
      const Eigen::Vector2d qc = grid_.centre(q);
      if (in_rect(qc, p, c, s, hl, hw) && !in_rect(qc, p0, c0, s0, hl, hw)) return true;
    }
  }
  return false;
}

double Navigator::free_along_arc(double curvature, double direction) const noexcept {
  // The robot's footprint (footprint_m: the bumpers and the wheels, with what the body sways
  // ahead of or behind the axle) swept along the arc: the travel to the first pose where it
  // meets an obstacle of the map or a range reading of the last sample. One that it overlaps
  // where it stands (a reading off the floor, a box mapped beside it) is not counted.
  const double hl = c_.footprint_m[0], hw = c_.footprint_m[1];
  const double step = grid_.info().resolution_m;
  const Eigen::Vector2d p0(pose_.x, pose_.y);
  const double cy = std::cos(pose_.yaw), sy = std::sin(pose_.yaw);
  std::array<bool, data::kTofMaxSensors> counted{};
  for (int i = 0; i < num_hits_; ++i)
    counted[static_cast<std::size_t>(i)] =
        !in_rect(hits_[static_cast<std::size_t>(i)], p0, cy, sy, hl, hw);
  // Beyond the sensors' range less the footprint's front nothing is known: a contact found
  // further would give more room than seeing nothing.
  const double horizon = c_.max_range_m - hl;
  for (double s = step; s <= horizon; s += step) {
    // The pose after s of travel at constant curvature; forwards or backwards, the lateral
    // offset has the same sign (the heading turns with v k).
    const double ks = curvature * s;
    const double ax = std::abs(ks) < 1e-6 ? s : std::sin(ks) / curvature;
    const double ay =
        std::abs(ks) < 1e-6 ? 0.5 * curvature * s * s : (1 - std::cos(ks)) / curvature;
    const double lx = direction * ax;
    const Eigen::Vector2d p(p0.x() + cy * lx - sy * ay, p0.y() + sy * lx + cy * ay);
    const double yaw = pose_.yaw + direction * ks;
    const double c = std::cos(yaw), sn = std::sin(yaw);
    if (map_contact(p, yaw)) return s - step;
    for (int i = 0; i < num_hits_; ++i)
      if (counted[static_cast<std::size_t>(i)] &&
          in_rect(hits_[static_cast<std::size_t>(i)], p, c, sn, hl, hw))
        return s - step;
  }
  return horizon;
}

bool Navigator::footprint_overlaps(Eigen::Vector2d* nearest_local) const noexcept {
  // Turning on the spot sweeps the circle through the footprint's corners: blocked by an
  // obstacle of the map or a range reading inside it. The costmap's inscribed radius is that
  // circle, so the planner's paths leave room to turn everywhere; the robot comes closer only
  // where it strays from them (braking into a dead end, a box pushed in beside it).
  const double hl = c_.footprint_m[0], hw = c_.footprint_m[1];
  const double reach = std::hypot(hl, hw);
  const Eigen::Vector2d p0(pose_.x, pose_.y);
  double best = reach;
  Eigen::Vector2d best_d = Eigen::Vector2d::Zero();
  const auto consider = [&](const Eigen::Vector2d& q) {
    const Eigen::Vector2d d = q - p0;
    const double n = d.norm();
    if (n < best) {
      best = n;
      best_d = d;
    }
  };
  for (int i = 0; i < num_hits_; ++i) consider(hits_[static_cast<std::size_t>(i)]);
  const auto cell = grid_.cell_at(p0.x(), p0.y());
  if (!cell || !costmap_.contains(*cell)) return true;
  if (costmap_.obstacle_distance_m(*cell) < reach) {
    const int n = static_cast<int>(std::ceil(reach / grid_.info().resolution_m));
    for (int dj = -n; dj <= n; ++dj)
      for (int di = -n; di <= n; ++di) {
        const Cell q{cell->i + di, cell->j + dj};
        if (costmap_.contains(q) && costmap_.cost(q) == kLethal) consider(grid_.centre(q));
      }
  }
  if (best >= reach) return false;
  if (nearest_local) {
    const double c = std::cos(pose_.yaw), s = std::sin(pose_.yaw);
    *nearest_local = {c * best_d.x() + s * best_d.y(), -s * best_d.x() + c * best_d.y()};
  }
  return true;
}

Twist Navigator::clearing_twist() const noexcept {
  // Room to turn on the spot, made by moving away from the nearest obstacle: straight back
  // from one ahead, straight on from one behind, and from one beside backwards on an arc that
  // takes the centre away from it (the heading turning toward its side meanwhile). Nothing if
  // that way has no room either.
  Eigen::Vector2d q = Eigen::Vector2d::Zero();
  if (!footprint_overlaps(&q)) return {};
  const double v = c_.backup_speed_m_s;
  const double need = stopping_distance(c_, v) + c_.stop_margin_m;
  const double hw = c_.footprint_m[1];
  Twist t;
  if (std::abs(q.y()) <= hw) {
    t.v = q.x() > 0 ? -v : v;
  } else {
    constexpr double kRadiusM = 0.6;
    const double k =
        (q.y() > 0 ? -1.0 : 1.0) / kRadiusM;  // backwards: the centre moves to -k's side
    t = {-v, -v * k};
  }
  const double k = std::abs(t.v) > 0 ? t.omega / t.v : 0.0;
  return free_along_arc(k, t.v > 0 ? 1 : -1) >= need ? t : Twist{};
}

double Navigator::unknown_ahead_cap(std::size_t closest) const noexcept {
  // Along the route from the robot: the first point in space no ray has cleared. The route
  // through it was planned blind (unknown space is planned through), so the robot enters it
  // no faster than follower.unknown_speed_m_s, slowing down beforehand as braking allows.
  const auto& pts = follower_.points();
  double s = 0;
  for (std::size_t i = closest; i < pts.size() && s < c_.max_range_m; ++i) {
    if (i > closest) s += (pts[i] - pts[i - 1]).norm();
    const auto cell = grid_.cell_at(pts[i].x(), pts[i].y());
    if (cell && grid_.state(*cell) == Occupancy::kUnknown)
      return std::max(c_.unknown_speed_m_s, speed_for_free_distance(c_, s));
  }
  return c_.max_speed_m_s;
}

double Navigator::speed_cap(std::int64_t t_ns, double curvature, double direction) const noexcept {
  double cap =
      tof_fresh(t_ns) ? speed_for_free_distance(c_, free_along_arc(curvature, direction)) : 0.0;
  if (goal_.max_speed_m_s > 0) cap = std::min(cap, goal_.max_speed_m_s);
  return cap;
}

Twist Navigator::guarded(const Twist& wanted, double dt, bool brake) {
  // The smoother's step, then the arc that step drives checked as the speed cap checks the
  // follower's: the robot must be able to stop along it. The smoother lags the follower (a
  // turn on the spot asked at speed, or a replanned path behind the robot, sweeps a wide arc
  // while the speed comes down), so this check is on what is actually sent. If the arc does
  // not leave room to stop, a gentler turn the same way round that does is taken; if none
  // does, the robot brakes along the one with the most room.
  const Twist before = smoother_.last();
  const Twist out = smoother_.update(wanted, dt, brake);
  if (std::abs(out.v) < 0.5 * c_.min_speed_m_s) {
    // Turning on the spot sweeps the circle through the footprint's corners: not with an
    // obstacle inside it (stopped close to a wall, the corners of a body that tilts and sways
    // as it stops would meet it); move clear of it first, if there is room, else stand.
    if (std::abs(out.omega) < 1e-3 || !footprint_overlaps(nullptr)) return out;
    const Twist clear = clearing_twist();
    smoother_.reset(before);
    return smoother_.update(clear, dt, clear.v == 0);
  }
  const double dir = out.v > 0 ? 1.0 : -1.0;
  // The robot answers the reference with a lag (it leans before it speeds up or brakes): the
  // stop is from the faster of the two speeds, and the arc it drives meanwhile, at its own
  // curvature, must leave the room too.
  const double v_robot = est_.v_m_s * dir > 0 ? std::abs(est_.v_m_s) : 0.0;
  const double need = stopping_distance(c_, std::max(std::abs(out.v), v_robot)) + c_.stop_margin_m;
  const double k = out.omega / out.v;
  const double robot_free =
      v_robot > c_.min_speed_m_s ? free_along_arc(est_.omega_rad_s / est_.v_m_s, dir) : 1e9;
  double best_k = k, best_free = -1;
  constexpr int kSteps = 4;
  for (int i = 0; i <= kSteps; ++i) {
    const double ki = k * (1.0 - static_cast<double>(i) / kSteps);
    const double free = std::min(free_along_arc(ki, dir), robot_free);
    if (free >= need) {
      if (i == 0) return out;
      const Twist gentler{out.v, ki * out.v};
      smoother_.reset(gentler);
      return gentler;
    }
    if (free > best_free) {
      best_free = free;
      best_k = ki;
    }
  }
  smoother_.reset(before);
  Twist stop = smoother_.update({0, 0}, dt, true);
  stop.omega = best_k * stop.v;
  smoother_.reset(stop);
  return stop;
}

void Navigator::drive(std::int64_t t_ns) {
  const double dt = 1.0 / c_.rate_hz;
  const bool tof_fresh = this->tof_fresh(t_ns);
  refresh_costmap();
  const bool moving_goal = state_ == data::NavState::kDriving ||
                           state_ == data::NavState::kExploring ||
                           state_ == data::NavState::kBlocked;

  if (state_ == data::NavState::kRecovering) {
    // Backing off straight, capped by what is behind (the rear sensor and the map).
    cap_m_s_ = speed_cap(t_ns, 0, -1);
    const double moved = std::hypot(pose_.x - backup_from_.x, pose_.y - backup_from_.y);
    const bool no_room = cap_m_s_ < c_.min_speed_m_s;
    if (moved >= c_.backup_m || no_room || t_ns - progress_ns_ > 3 * kNs) {
      const char* why = nullptr;
      progress_ns_ = t_ns;
      progress_at_ = pose_;
      if (exploring_ ? explore_next(t_ns) : plan_route(t_ns, &why)) {
        ++replans_;
        set_state(exploring_ ? data::NavState::kExploring : data::NavState::kDriving,
                  "recovered: replanned");
      } else {
        set_state(data::NavState::kBlocked, "no path after recovery");
      }
    }
    const double back = state_ == data::NavState::kRecovering && !no_room
                            ? std::min(c_.backup_speed_m_s, cap_m_s_)
                            : 0.0;
    send(guarded({-back, 0}, dt, no_room), t_ns);
    return;
  }

  if (moving_goal) {
    const bool map_changed = grid_.revision() != planned_revision_;
    const bool blocked = map_changed && path_blocked();
    if (blocked || (map_changed &&
                    t_ns - last_plan_ns_ >= static_cast<std::int64_t>(c_.replan_period_s * 1e9))) {
      const char* why = nullptr;
      const bool ok = exploring_ ? explore_next(t_ns, true) : plan_route(t_ns, &why);
      ++replans_;
      if (!ok) {
        if (exploring_) {
          follower_.clear();
          hold_ = pose_;
          hold_heading_ = false;
          set_state(data::NavState::kHolding, "exploration done: no reachable frontier left");
          finish(data::to_underlying(data::ManeuverResult::kSucceeded),
                 "exploration done: no reachable frontier left", t_ns);
        } else {
          set_state(data::NavState::kBlocked, "no path on the current map");
          planned_revision_ = grid_.revision();
        }
      } else if (state_ == data::NavState::kBlocked) {
        set_state(exploring_ ? data::NavState::kExploring : data::NavState::kDriving, "replanned");
      }
    }
  }

  if (state_ == data::NavState::kHolding || state_ == data::NavState::kPaused ||
      state_ == data::NavState::kIdle) {
    if (stopping_) {
      // A cancel: the reference ramps to rest at the braking rate; the pose is held where the
      // robot stands once it is down to the follower's slowest speed.
      cap_m_s_ = 0;
      const Twist tw = guarded({0, 0}, dt, true);
      if (tw.v == 0 && tw.omega == 0 && std::abs(est_.v_m_s) < 0.5 * c_.min_speed_m_s) {
        stopping_ = false;
        hold_ = pose_;
      }
      send(tw, t_ns);
      return;
    }
    const HoldResult h = hold_pose(c_, pose_, hold_, hold_heading_);
    Twist tw = h.twist;
    const double k = std::abs(tw.v) > 1e-3 ? tw.omega / tw.v : 0.0;
    cap_m_s_ = speed_cap(t_ns, k, tw.v >= 0 ? 1 : -1);
    tw.v = std::clamp(tw.v, -cap_m_s_, cap_m_s_);
    send(guarded(tw, dt, false), t_ns);
    return;
  }

  if (!follower_.has_path()) {
    cap_m_s_ = 0;
    send(guarded({0, 0}, dt, true), t_ns);
    return;
  }
  // The follower's arc, then the speed its footprint may take along that arc (nav2's
  // regulated pure pursuit checks the same projected arc against its costmap).
  const double goal_cap = goal_.max_speed_m_s > 0 ? goal_.max_speed_m_s : c_.max_speed_m_s;
  FollowResult f = follower_.update(pose_, est_.v_m_s, tof_fresh ? goal_cap : 0.0);
  const double cap = std::min(speed_cap(t_ns, f.curvature, 1), unknown_ahead_cap(f.closest));
  cap_m_s_ = cap;
  if (f.twist.v > cap) f = follower_.update(pose_, est_.v_m_s, cap);
  remaining_m_ = f.remaining_m;
  // Progress as nav2's progress checker sees it: the robot moved progress.distance_m from
  // where it was within progress.timeout_s (a replanned route may be longer than the last).
  if (std::hypot(pose_.x - progress_at_.x, pose_.y - progress_at_.y) >= c_.progress_m) {
    progress_at_ = pose_;
    progress_ns_ = t_ns;
  } else if (t_ns - progress_ns_ > static_cast<std::int64_t>(c_.progress_timeout_s * 1e9)) {
    if (goal_recoveries_ >= static_cast<std::uint32_t>(c_.max_recoveries)) {
      follower_.clear();
      hold_ = pose_;
      hold_heading_ = false;
      set_state(data::NavState::kHolding, "given up: no progress");
      finish(data::to_underlying(data::ManeuverResult::kAborted),
             "given up: no progress after the recoveries", t_ns);
      return;
    }
    ++goal_recoveries_;
    ++recoveries_;
    backup_from_ = pose_;
    progress_ns_ = t_ns;
    set_state(data::NavState::kRecovering, "no progress: backing off");
    send(guarded({0, 0}, dt, false), t_ns);
    return;
  }
  if (f.at_end) {
    if (exploring_) {
      if (!explore_next(t_ns)) {
        hold_ = pose_;
        hold_heading_ = false;
        set_state(data::NavState::kHolding, "exploration done: no reachable frontier left");
        finish(data::to_underlying(data::ManeuverResult::kSucceeded),
               "exploration done: no reachable frontier left", t_ns);
      }
      send(guarded({0, 0}, dt, false), t_ns);
      return;
    }
    waypoint_ = waypoints_.size();
    set_state(data::NavState::kHolding, "arrived");
    finish(data::to_underlying(data::ManeuverResult::kSucceeded), "arrived", t_ns);
    send(guarded(hold_pose(c_, pose_, hold_, hold_heading_).twist, dt, false), t_ns);
    return;
  }
  // The waypoint being driven to: the first not yet passed within the tolerance band.
  while (waypoint_ + 1 < waypoints_.size() &&
         (waypoints_[waypoint_] - Eigen::Vector2d(pose_.x, pose_.y)).norm() < 0.3)
    ++waypoint_;
  const bool braking = f.twist.v < smoother_.last().v - 1e-9 && cap < smoother_.last().v;
  if (tof_fresh && cap < c_.min_speed_m_s && !f.turning_in_place) {
    set_state(data::NavState::kBlocked, "obstacle ahead within the stopping distance");
  } else if (state_ == data::NavState::kBlocked) {
    set_state(exploring_ ? data::NavState::kExploring : data::NavState::kDriving, "path clear");
  }
  if (!tof_fresh) set_state(data::NavState::kBlocked, "no range readings: stopped");
  send(guarded(f.twist, dt, braking), t_ns);
}

void Navigator::cut_tile(int index, std::int64_t stamp_ns, data::MapTile& out) const noexcept {
  const GridInfo& g = grid_.info();
  const int tx = index % grid_.tiles_x(), ty = index / grid_.tiles_x();
  out.header.stamp_ns = stamp_ns;
  out.revision = static_cast<std::uint32_t>(grid_.revision());
  out.resolution_m = g.resolution_m;
  out.origin_x_m = g.origin_x_m;
  out.origin_y_m = g.origin_y_m;
  out.width_cells = static_cast<std::uint16_t>(g.width);
  out.height_cells = static_cast<std::uint16_t>(g.height);
  out.tile_x = static_cast<std::uint16_t>(tx);
  out.tile_y = static_cast<std::uint16_t>(ty);
  constexpr int kN = data::kMapTileCells;
  for (int j = 0; j < kN; ++j) {
    for (int i = 0; i < kN; ++i) {
      const Cell c{tx * kN + i, ty * kN + j};
      std::int8_t v = -1;
      if (grid_.contains(c)) {
        const Occupancy o = grid_.state(c);
        v = o == Occupancy::kFree ? 0 : o == Occupancy::kOccupied ? 100 : -1;
      }
      out.cells[static_cast<std::size_t>(j) * kN + static_cast<std::size_t>(i)] = v;
    }
  }
}

}  // namespace ascento::planner
