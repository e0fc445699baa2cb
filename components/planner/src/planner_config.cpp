#include "ascento/planner/planner_config.hpp"

namespace ascento::planner {

std::optional<params::Invalid> PlannerConfig::validate() const {
  if (inflation_radius_m < inscribed_radius_m)
    return params::Invalid{"costmap.inflation_radius_m", "must be at least inscribed_radius_m"};
  if (lookahead_max_m < lookahead_min_m)
    return params::Invalid{"follower.lookahead_max_m", "must be at least lookahead_min_m"};
  if (max_range_m <= min_range_m)
    return params::Invalid{"mapping.max_range_m", "must exceed min_range_m"};
  if (sensors.size() > 8) return params::Invalid{"mapping.sensors", "at most 8 (the Tof message)"};
  if (hold_max_speed_m_s > max_speed_m_s)
    return params::Invalid{"follower.hold_max_speed_m_s", "must not exceed max_speed_m_s"};
  return std::nullopt;
}

PlannerConfig load_planner_config(const params::Node& n, const model::RobotParams& robot) {
  PlannerConfig c = params::load<PlannerConfig>(n);
  c.wheel_radius_m = robot.wheel_radius_m;
  for (TofMount& s : c.sensors) s.direction_body.normalize();
  return c;
}

}  // namespace ascento::planner
