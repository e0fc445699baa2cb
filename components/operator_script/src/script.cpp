#include "ascento/operator_script/script.hpp"

namespace ascento::operator_script {

data::Goal load_goal(const params::Node& g) {
  data::Goal goal;
  goal.goal_id = static_cast<std::uint32_t>(g.require<int>("id", params::int_in_range(1, 1 << 30)));
  goal.command = require_name(g, "command", "goal command", std::optional(data::GoalCommand::kGo));
  if (goal.command == data::GoalCommand::kGo) {
    const auto w = g.require_children("waypoints");
    if (w.empty() || w.size() > data::kGoalMaxWaypoints)
      g.fail("waypoints", "a list of 1 to 16 points {x, y} (m) is needed for go");
    for (std::size_t k = 0; k < w.size(); ++k) {
      goal.x_m[k] = w[k].require<double>("x", params::in_range(-1e4, 1e4));
      goal.y_m[k] = w[k].require<double>("y", params::in_range(-1e4, 1e4));
      w[k].reject_unknown_keys();
    }
    goal.num_waypoints = static_cast<std::uint16_t>(w.size());
  }
  goal.use_final_heading = g.has("heading");
  goal.gamma_rad = g.get<double>("heading", 0.0, params::in_range(-7, 7));
  goal.max_speed_m_s = g.get<double>("max_speed", 0.0, params::in_range(0, 2.2));
  g.reject_unknown_keys();
  return goal;
}

Script load_script(const params::Node& n) {
  Script p;
  p.rate_hz = n.get<double>("rate_hz", p.rate_hz, params::in_range(1, 1000));
  p.end_s = n.get<double>("end_s", 0, params::non_negative());
  p.initial_h_m = n.get<double>("initial_h_m", p.initial_h_m, params::positive());
  p.control = require_name(n, "control", "control", std::optional(data::Control::kTakeOver));
  double last = -1;
  for (const auto& e : n.require_children("timeline")) {
    Entry x;
    x.t_s = e.require<double>("t", params::non_negative());
    if (x.t_s < last) e.fail("t", "the timeline must be sorted by t");
    last = x.t_s;
    if (e.has("enable")) x.enable = e.require<bool>("enable");
    if (e.has("v")) x.v = e.require<double>("v", params::in_range(-5, 5));
    if (e.has("omega")) x.omega = e.require<double>("omega", params::in_range(-5, 5));
    if (e.has("h")) x.h = e.require<double>("h", params::in_range(0.1, 1.0));
    if (e.has("beta")) x.beta = e.require<double>("beta", params::in_range(-1, 1));
    x.request = require_name(e, "request", "request", std::optional(data::Request::kNone));
    if (e.has("on_mode")) x.on_mode = require_name<data::Mode>(e, "on_mode", "robot mode");
    if (e.has("control")) x.control = require_name<data::Control>(e, "control", "control");
    if (e.has("goal")) x.goal = load_goal(e.require_child("goal"));
    e.reject_unknown_keys();
    p.timeline.push_back(x);
  }
  n.reject_unknown_keys();
  return p;
}

}  // namespace ascento::operator_script
