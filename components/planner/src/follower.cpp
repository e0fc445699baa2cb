#include "ascento/planner/follower.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::planner {

namespace {
constexpr double kPi = 3.14159265358979323846;

double toward(double from, double to, double max_step) {
  return from + std::clamp(to - from, -max_step, max_step);
}
}  // namespace

double wrap_angle(double a) noexcept {
  if (!std::isfinite(a)) return 0;
  a = std::fmod(a + kPi, 2 * kPi);
  if (a <= 0) a += 2 * kPi;
  return a - kPi;
}

double stopping_distance(const PlannerConfig& c, double v) noexcept {
  const double s = std::abs(v);
  return s * c.brake_delay_s + s * s / (2 * c.brake_decel_m_s2);
}

double speed_for_free_distance(const PlannerConfig& c, double free_m) noexcept {
  // Solve v t + v^2 / (2 a) = d for v >= 0.
  const double d = free_m - c.stop_margin_m;
  if (!(d > 0)) return 0;
  const double a = c.brake_decel_m_s2, t = c.brake_delay_s;
  return a * (-t + std::sqrt(t * t + 2 * d / a));
}

Twist VelocitySmoother::update(const Twist& wanted, double dt, bool brake) noexcept {
  if (!(dt > 0) || !std::isfinite(wanted.v) || !std::isfinite(wanted.omega)) return out_;
  // Speeding up (|v| grows with the same sign) is limited by accel, slowing down by decel.
  const bool slowing =
      std::abs(wanted.v) < std::abs(out_.v) || (wanted.v * out_.v < 0 && out_.v != 0);
  const double a = slowing ? (brake ? c_.brake_decel_m_s2 : c_.decel_m_s2) : c_.accel_m_s2;
  out_.v = toward(out_.v, wanted.v, a * dt);
  out_.omega = toward(out_.omega, wanted.omega, c_.yaw_accel_rad_s2 * dt);
  return out_;
}

PathFollower::PathFollower(const PlannerConfig& c) : c_(c) {
  pts_.reserve(kMaxPoints);
  speed_.reserve(kMaxPoints);
  s_.reserve(kMaxPoints);
}

void PathFollower::set_path(const std::vector<Eigen::Vector2d>& points,
                            const std::vector<double>& speed) {
  n_ = std::min(points.size(), kMaxPoints);
  pts_.assign(points.begin(), points.begin() + static_cast<std::ptrdiff_t>(n_));
  speed_.assign(n_, c_.max_speed_m_s);
  for (std::size_t i = 0; i < n_ && i < speed.size(); ++i) speed_[i] = speed[i];
  s_.assign(n_, 0.0);
  for (std::size_t i = 1; i < n_; ++i) s_[i] = s_[i - 1] + (pts_[i] - pts_[i - 1]).norm();
  closest_ = 0;
  fresh_ = true;
}

void PathFollower::clear() noexcept {
  n_ = 0;
  closest_ = 0;
  pts_.clear();
  speed_.clear();
  s_.clear();
}

FollowResult PathFollower::update(const Pose2& pose, double v_now, double speed_cap) noexcept {
  FollowResult r;
  if (n_ == 0) {
    r.at_end = true;
    return r;
  }
  const Eigen::Vector2d p(pose.x, pose.y);
  // The closest point, searched forward from the last one (the robot does not go back along
  // the path) within a window of 2 m of arc, so a path passing near itself is not short-cut.
  // A new path is searched whole: the robot may join it anywhere.
  const double window = fresh_ ? 1e300 : 2.0;
  fresh_ = false;
  std::size_t best = closest_;
  double best_d = (pts_[closest_] - p).squaredNorm();
  for (std::size_t i = closest_ + 1; i < n_ && s_[i] - s_[closest_] < window; ++i) {
    const double d = (pts_[i] - p).squaredNorm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  closest_ = best;
  r.closest = best;
  const Eigen::Vector2d end = pts_[n_ - 1];
  r.remaining_m = s_[n_ - 1] - s_[best] + std::sqrt(best_d);
  const double to_end = (end - p).norm();
  if (to_end <= c_.goal_tolerance_m || (best == n_ - 1 && to_end < 2 * c_.goal_tolerance_m)) {
    r.at_end = true;
    return r;
  }

  // The carrot: the first point at least the lookahead away (interpolated), else the end.
  const double lookahead =
      std::clamp(std::abs(v_now) * c_.lookahead_time_s, c_.lookahead_min_m, c_.lookahead_max_m);
  Eigen::Vector2d carrot = end;
  for (std::size_t i = best; i + 1 < n_; ++i) {
    if ((pts_[i + 1] - p).norm() >= lookahead) {
      // Along segment i -> i+1, the point at distance `lookahead` from p.
      const Eigen::Vector2d a = pts_[i] - p, d = pts_[i + 1] - pts_[i];
      const double qa = d.squaredNorm(), qb = 2 * a.dot(d),
                   qc = a.squaredNorm() - lookahead * lookahead;
      const double disc = qb * qb - 4 * qa * qc;
      double t = 1;
      if (qa > 1e-12 && disc >= 0) t = std::clamp((-qb + std::sqrt(disc)) / (2 * qa), 0.0, 1.0);
      carrot = pts_[i] + t * d;
      break;
    }
  }
  const double c = std::cos(pose.yaw), s = std::sin(pose.yaw);
  const Eigen::Vector2d rel = carrot - p;
  const double x = c * rel.x() + s * rel.y(), y = -s * rel.x() + c * rel.y();
  const double l2 = std::max(x * x + y * y, 1e-6);
  const double angle = std::atan2(y, x);
  if (std::abs(angle) > c_.rotate_to_heading_rad) {
    r.turning_in_place = true;
    r.twist.v = 0;
    r.twist.omega =
        std::clamp(c_.heading_gain * angle, -c_.max_yaw_rate_rad_s, c_.max_yaw_rate_rad_s);
    return r;
  }
  const double k = 2 * y / l2;
  r.curvature = k;
  double v = std::min({c_.max_speed_m_s, speed_[best], speed_cap});
  const double radius = std::abs(k) > 1e-9 ? 1 / std::abs(k) : 1e9;
  if (radius < c_.min_turn_radius_m) v *= radius / c_.min_turn_radius_m;
  // Arrive at rest: v^2 <= 2 a d at half the smoother's deceleration, on the distance left once
  // the robot has answered (response_time_s at the present speed), with a floor so the last
  // centimetres are driven.
  const double d_eff = r.remaining_m - std::abs(v_now) * c_.response_time_s;
  v = std::min(v, std::sqrt(c_.decel_m_s2 * std::max(0.0, d_eff)));
  v = std::max(v, std::min(c_.min_speed_m_s, speed_cap));
  double omega = v * k;
  if (v < c_.min_speed_m_s) {
    // Held back by what the sensors see: no speed to steer with, so turn toward the carrot on
    // the spot (a path bending away from the obstacle then opens the way).
    omega = std::clamp(c_.heading_gain * angle, -c_.max_yaw_rate_rad_s, c_.max_yaw_rate_rad_s);
  }
  if (std::abs(omega) > c_.max_yaw_rate_rad_s) {
    omega = std::copysign(c_.max_yaw_rate_rad_s, omega);
    v = c_.max_yaw_rate_rad_s / std::abs(k);
  }
  r.twist = {v, omega};
  return r;
}

HoldResult hold_pose(const PlannerConfig& c, const Pose2& pose, const Pose2& goal,
                     bool use_heading) noexcept {
  HoldResult r;
  const double dx = goal.x - pose.x, dy = goal.y - pose.y;
  const double along = std::cos(pose.yaw) * dx + std::sin(pose.yaw) * dy;
  const double dist = std::hypot(dx, dy);
  r.position_ok = dist <= c.goal_tolerance_m;
  if (!r.position_ok) {
    // Off by more than the tolerance: back onto the point along the heading (forwards or
    // backwards, whichever is nearer), turning toward it.
    const double bearing = std::atan2(dy, dx);
    double err = wrap_angle(bearing - pose.yaw);
    if (along < 0) err = wrap_angle(err + kPi);
    r.twist.v = std::clamp(c.hold_gain * along, -c.hold_max_speed_m_s, c.hold_max_speed_m_s);
    r.twist.omega =
        std::clamp(c.heading_gain * err, -0.5 * c.max_yaw_rate_rad_s, 0.5 * c.max_yaw_rate_rad_s);
    return r;
  }
  const double err = use_heading ? wrap_angle(goal.yaw - pose.yaw) : 0.0;
  r.heading_ok = std::abs(err) <= c.heading_tolerance_rad;
  r.twist.v = std::clamp(c.hold_gain * along, -c.hold_max_speed_m_s, c.hold_max_speed_m_s);
  r.twist.omega =
      std::clamp(c.heading_gain * err, -0.5 * c.max_yaw_rate_rad_s, 0.5 * c.max_yaw_rate_rad_s);
  return r;
}

}  // namespace ascento::planner
