#include "ascento/scenario/evaluate.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>

#include "ascento/mcap/reader.hpp"
#include "ascento/msg/actuator.h"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"
#include "ascento/msg/navigation.h"
#include "ascento/msg/sensors.h"
#include "ascento/msg/sim.h"
#include "ascento/record/replay.hpp"
#include "ascento/topics.hpp"

namespace ascento::scenario {
namespace {

constexpr double kDeg = 180.0 / M_PI;

std::string fmt(double v, const std::string& unit) {
  char b[64];
  if (std::isinf(v))
    std::snprintf(b, sizeof b, "%s", v > 0 ? "never" : "-inf");
  else if (std::abs(v) >= 100)
    std::snprintf(b, sizeof b, "%.1f", v);
  else
    std::snprintf(b, sizeof b, "%.3g", v);
  return unit.empty() || std::isinf(v) ? std::string(b) : std::string(b) + " " + unit;
}

const char* compare_text(Compare c) {
  switch (c) {
    case Compare::kBelow:
      return "<";
    case Compare::kAbove:
      return ">";
    case Compare::kAtMost:
      return "<=";
    case Compare::kAtLeast:
      return ">=";
  }
  return "?";
}

std::string default_unit(const std::string& signal, Reduce r) {
  if (r == Reduce::kSettleTime || r == Reduce::kFirstAbove || r == Reduce::kTimeAbove) return "s";
  if (signal.find("_deg") != std::string::npos) return "deg";
  if (signal == "theta_dot" || signal == "omega") return "rad/s";
  if (signal == "v" || signal == "estimate_v") return "m/s";
  if (signal.find("torque") != std::string::npos) return "Nm";
  if (signal.find("hip_angle") != std::string::npos) return "rad";
  if (signal == "gamma") return "rad";
  if (signal.size() > 4 && signal.compare(signal.size() - 4, 4, "_pct") == 0) return "%";
  if (signal == "h" || signal == "x" || signal == "y" || signal == "z" || signal == "distance" ||
      signal == "goal_distance" || signal == "excursion" || signal == "lowest_z" ||
      signal == "highest_z")
    return "m";
  return "";
}

// `name` = a - b at the stamps both have (the estimate and the ground truth of one step share
// its stamp); nothing where either has no sample.
void add_difference(RunData& run, const std::string& a, const std::string& b,
                    const std::string& name) {
  const auto sa = run.signals.find(a), sb = run.signals.find(b);
  if (sa == run.signals.end() || sb == run.signals.end()) return;
  const Series& x = sa->second;
  const Series& y = sb->second;
  Series d;
  std::size_t j = 0;
  for (std::size_t i = 0; i < x.t.size(); ++i) {
    while (j < y.t.size() && y.t[j] < x.t[i] - 5e-7) ++j;
    if (j < y.t.size() && std::abs(y.t[j] - x.t[i]) <= 5e-7) {
      d.t.push_back(x.t[i]);
      d.x.push_back(x.x[i] - y.x[j]);
    }
  }
  run.signals[name] = std::move(d);
}

}  // namespace

const std::vector<std::string>& signal_names() {
  static const std::vector<std::string> n = {"theta_deg",
                                             "theta_dot",
                                             "v",
                                             "omega",
                                             "h",
                                             "x",
                                             "y",
                                             "z",
                                             "roll_deg",
                                             "lowest_z",
                                             "highest_z",
                                             "body_contact",
                                             "obstacle_contact",
                                             "gamma",
                                             "goal_distance",
                                             "goal_heading_error_deg",
                                             "nav_state",
                                             "nav_result",
                                             "nav_goal_id",
                                             "nav_replans",
                                             "nav_refused",
                                             "nav_recoveries",
                                             "map_coverage_pct",
                                             "map_wrong_pct",
                                             "map_wrong_cells",
                                             "map_known_cells",
                                             "wheels_on_ground",
                                             "distance",
                                             "excursion",
                                             "wheel_torque_left",
                                             "wheel_torque_right",
                                             "hip_angle_left",
                                             "hip_angle_right",
                                             "hip_torque_left",
                                             "hip_torque_right",
                                             "command_wheel_torque_left",
                                             "command_wheel_torque_right",
                                             "command_safe",
                                             "drives_safe",
                                             "estimate_theta_deg",
                                             "estimate_v",
                                             "estimate_error_theta_deg",
                                             "estimate_error_v",
                                             "estimate_x",
                                             "estimate_y",
                                             "mode"};
  return n;
}

RunData read_recording(const std::string& file, std::vector<std::string>* problems) {
  auto reader = mcap::Reader::open(file);
  RunData run;
  auto& s = run.signals;
  auto add = [&](const char* name, double t, double x) {
    auto& q = s[name];
    q.t.push_back(t);
    q.x.push_back(x);
  };
  double dist = 0, px = 0, py = 0, x0 = 0, y0 = 0, reach = 0;
  bool first = true, first_t = true;
  const auto n_truth = record::for_each<msg::GroundTruth>(
      reader, std::string(topics::kGroundTruth.dds_name),
      [&](const msg::GroundTruth& g, const mcap::MessageView&) {
        const double t = g.header().stamp_ns() / 1e9;
        add("theta_deg", t, g.theta_rad() * kDeg);
        add("theta_dot", t, g.theta_dot_rad_s());
        add("v", t, g.v_m_s());
        add("omega", t, g.omega_rad_s());
        add("h", t, g.h_m());
        add("x", t, g.axle_midpoint_m()[0]);
        add("y", t, g.axle_midpoint_m()[1]);
        add("z", t, g.position_m()[2]);
        add("roll_deg", t, g.roll_rad() * kDeg);
        add("lowest_z", t, g.lowest_point_z_m());
        add("highest_z", t, g.highest_point_z_m());
        add("body_contact", t, g.body_contact() ? 1 : 0);
        add("obstacle_contact", t, g.obstacle_contact() ? 1 : 0);
        add("gamma", t, g.gamma_rad());
        add("wheels_on_ground", t, (g.wheel_contact()[0] ? 1 : 0) + (g.wheel_contact()[1] ? 1 : 0));
        const double x = g.axle_midpoint_m()[0], y = g.axle_midpoint_m()[1];
        if (!first) dist += std::hypot(x - px, y - py);
        if (first) {
          x0 = x;
          y0 = y;
        }
        reach = std::max(reach, std::hypot(x - x0, y - y0));
        first = false;
        px = x;
        py = y;
        add("distance", t, dist);
        add("excursion", t, reach);
        if (first_t) run.start_s = t;
        first_t = false;
        run.end_s = std::max(run.end_s, t);
      });
  if (n_truth == 0) throw std::runtime_error(file + ": no ground_truth samples recorded");
  record::for_each<msg::WheelState>(reader, std::string(topics::kWheelState.dds_name),
                                    [&](const msg::WheelState& w, const mcap::MessageView&) {
                                      const double t = w.header().stamp_ns() / 1e9;
                                      add("wheel_torque_left", t, w.torque_nm()[0]);
                                      add("wheel_torque_right", t, w.torque_nm()[1]);
                                    });
  record::for_each<msg::HipState>(reader, std::string(topics::kHipState.dds_name),
                                  [&](const msg::HipState& h, const mcap::MessageView&) {
                                    const double t = h.header().stamp_ns() / 1e9;
                                    add("hip_angle_left", t, h.position_rad()[0]);
                                    add("hip_angle_right", t, h.position_rad()[1]);
                                    add("hip_torque_left", t, h.torque_nm()[0]);
                                    add("hip_torque_right", t, h.torque_nm()[1]);
                                  });
  record::for_each<msg::ActuatorCommand>(
      reader, std::string(topics::kActuatorCommand.dds_name),
      [&](const msg::ActuatorCommand& c, const mcap::MessageView&) {
        const double t = c.header().stamp_ns() / 1e9;
        const auto& a = c.targets();
        add("command_wheel_torque_left", t, a.wheel_torque_nm()[0]);
        add("command_wheel_torque_right", t, a.wheel_torque_nm()[1]);
        // 1 when the command drives nothing: the wheels damped, disabled or at zero torque, both
        // hips damped or disabled (the safe actuator state of a fault).
        const bool wheels_safe = a.wheel_mode() != msg::WHEEL_MODE_TORQUE ||
                                 (a.wheel_torque_nm()[0] == 0 && a.wheel_torque_nm()[1] == 0);
        bool hips_safe = true;
        for (int i = 0; i < 2; ++i)
          hips_safe = hips_safe && (a.hip_mode()[i] == msg::HIP_MODE_DAMPING ||
                                    a.hip_mode()[i] == msg::HIP_MODE_DISABLED);
        add("command_safe", t, wheels_safe && hips_safe ? 1 : 0);
      });
  record::for_each<msg::StateEstimate>(reader, std::string(topics::kStateEstimate.dds_name),
                                       [&](const msg::StateEstimate& e, const mcap::MessageView&) {
                                         const double t = e.header().stamp_ns() / 1e9;
                                         add("estimate_theta_deg", t, e.theta_rad() * kDeg);
                                         add("estimate_v", t, e.v_m_s());
                                         add("estimate_x", t, e.x_m());
                                         add("estimate_y", t, e.y_m());
                                       });
  record::for_each<msg::MapTile>(
      reader, std::string(topics::kMap.dds_name),
      [&](const msg::MapTile& m, const mcap::MessageView&) {
        MapSnapshot& map = run.map;
        if (map.width != m.width_cells() || map.height != m.height_cells()) {
          map.width = m.width_cells();
          map.height = m.height_cells();
          map.cells.assign(static_cast<std::size_t>(map.width) * map.height, -1);
        }
        map.resolution_m = m.resolution_m();
        map.origin_x_m = m.origin_x_m();
        map.origin_y_m = m.origin_y_m();
        constexpr int kN = msg::MAP_TILE_CELLS;
        for (int j = 0; j < kN; ++j) {
          for (int i = 0; i < kN; ++i) {
            const int x = m.tile_x() * kN + i, y = m.tile_y() * kN + j;
            if (x < map.width && y < map.height)
              map.cells[static_cast<std::size_t>(y) * map.width + x] = m.cells()[j * kN + i];
          }
        }
      });
  record::for_each<msg::Path>(reader, std::string(topics::kPath.dds_name),
                              [&](const msg::Path& p, const mcap::MessageView&) {
                                if (p.num_points() == 0) return;
                                run.path.clear();
                                for (int k = 0;
                                     k < std::min<int>(p.num_points(), msg::PATH_MAX_POINTS); ++k)
                                  run.path.push_back({p.x_m()[k], p.y_m()[k]});
                              });
  record::for_each<msg::NavigationStatus>(
      reader, std::string(topics::kNavigationStatus.dds_name),
      [&](const msg::NavigationStatus& n, const mcap::MessageView&) {
        const double t = n.header().stamp_ns() / 1e9;
        add("nav_state", t, n.state());
        add("nav_result", t, n.result());
        add("nav_goal_id", t, n.goal_id());
        add("nav_replans", t, n.replans());
        add("nav_refused", t, n.refused_goals());
        add("nav_recoveries", t, n.recoveries());
      });
  record::for_each<msg::RobotMode>(
      reader, std::string(topics::kRobotMode.dds_name),
      [&](const msg::RobotMode& m, const mcap::MessageView&) {
        const double t = m.header().stamp_ns() / 1e9;
        run.modes.push_back({t, m.mode(), std::string(m.detail().c_str())});
        add("mode", t, m.mode());
      });
  for (const auto& m : reader.metadata()) {
    if (m.name == "ascento.recorder_summary") {
      for (const auto& [k, v] : m.metadata) run.recorder_summary[k] = v;
    }
  }
  if (problems) {
    for (const auto& p : reader.problems()) problems->push_back(mcap::to_string(p));
  }
  add_difference(run, "estimate_theta_deg", "theta_deg", "estimate_error_theta_deg");
  add_difference(run, "estimate_v", "v", "estimate_error_v");
  return run;
}

Result evaluate(const Criterion& c, const RunData& run) {
  Result r;
  r.name = c.name;
  r.why = c.why;
  r.location = c.location;
  r.precision = c.precision;
  r.value = std::numeric_limits<double>::quiet_NaN();
  const double from = c.from_s, to = std::min(c.to_s, run.end_s + 1e-9);
  if (!c.mode.empty()) {
    const int want = *mode_number(c.mode);
    static const char* whens[] = {"at the end", "at some time", "never", "throughout"};
    r.expected = c.mode + " " + whens[static_cast<int>(c.when)];
    // The mode in force at `from` is the last sample at or before it.
    std::vector<int> seen;
    int last_before = -1;
    for (const auto& m : run.modes) {
      if (m.t_s <= from)
        last_before = m.mode;
      else if (m.t_s <= to)
        seen.push_back(m.mode);
    }
    if (last_before >= 0) seen.insert(seen.begin(), last_before);
    if (seen.empty()) {
      r.measured = "no robot_mode sample";
      r.pass = false;
      return r;
    }
    bool any = false, all = true;
    std::string path;
    for (std::size_t i = 0; i < seen.size(); ++i) {
      any = any || seen[i] == want;
      all = all && seen[i] == want;
      if (i == 0 || seen[i] != seen[i - 1])
        path += (path.empty() ? "" : " > ") + mode_name(seen[i]);
    }
    switch (c.when) {
      case ModeWhen::kFinal:
        r.pass = seen.back() == want;
        break;
      case ModeWhen::kEver:
        r.pass = any;
        break;
      case ModeWhen::kNever:
        r.pass = !any;
        break;
      case ModeWhen::kThroughout:
        r.pass = all;
        break;
    }
    r.measured = c.when == ModeWhen::kFinal ? mode_name(seen.back()) + " (" + path + ")" : path;
    if (r.measured.size() > 160) r.measured = r.measured.substr(0, 157) + "...";
    return r;
  }
  const std::string unit = c.unit.empty() ? default_unit(c.signal, c.reduce) : c.unit;
  r.expected = std::string(compare_text(c.compare)) + " " + fmt(c.bound, unit);
  const auto it = run.signals.find(c.signal);
  std::size_t n = 0;
  double mx = -INFINITY, mn = INFINITY, mabs = 0, sum = 0, first = 0, last = 0;
  double last_above_t = -1, first_above_t = -1, time_above = 0, prev_t = -1;
  bool prev_above = false;
  if (it != run.signals.end()) {
    const auto& q = it->second;
    for (std::size_t i = 0; i < q.t.size(); ++i) {
      const double t = q.t[i], x = q.x[i];
      if (t < from || t > to) continue;
      if (n == 0) first = x;
      ++n;
      last = x;
      mx = std::max(mx, x);
      mn = std::min(mn, x);
      mabs = std::max(mabs, std::abs(x));
      sum += x;
      if (prev_t >= 0 && prev_above) time_above += t - prev_t;
      if (std::abs(x) >= c.threshold) last_above_t = t;
      const bool above = x > c.threshold;
      if (above && first_above_t < 0) first_above_t = t;
      prev_above = above;
      prev_t = t;
    }
  }
  if (n == 0) {
    r.measured = "no samples of " + c.signal + " in [" + fmt(from, "s") + ", " + fmt(to, "s") + "]";
    r.pass = false;
    return r;
  }
  double v = 0;
  switch (c.reduce) {
    case Reduce::kMax:
      v = mx;
      break;
    case Reduce::kMin:
      v = mn;
      break;
    case Reduce::kMaxAbs:
      v = mabs;
      break;
    case Reduce::kFinal:
      v = last;
      break;
    case Reduce::kMean:
      v = sum / n;
      break;
    case Reduce::kDelta:
      v = last - first;
      break;
    case Reduce::kSettleTime:
      // Settled from the sample after the last one at or above the threshold; still above at
      // the window's end means it never settled.
      if (last_above_t < 0)
        v = 0;
      else if (last_above_t >= prev_t)
        v = INFINITY;
      else
        v = last_above_t - from;
      break;
    case Reduce::kFirstAbove:
      v = first_above_t < 0 ? INFINITY : first_above_t - from;
      break;
    case Reduce::kTimeAbove:
      v = time_above;
      break;
  }
  r.value = v;
  r.measured = fmt(v, unit);
  switch (c.compare) {
    case Compare::kBelow:
      r.pass = v < c.bound;
      break;
    case Compare::kAbove:
      r.pass = v > c.bound;
      break;
    case Compare::kAtMost:
      r.pass = v <= c.bound;
      break;
    case Compare::kAtLeast:
      r.pass = v >= c.bound;
      break;
  }
  // The margin to the bound: a criterion far inside it on every run tests little.
  r.margin =
      c.compare == Compare::kBelow || c.compare == Compare::kAtMost ? c.bound - v : v - c.bound;
  r.margin_text = fmt(std::abs(r.margin), unit) + (r.margin >= 0 ? " inside" : " beyond");
  if (std::isfinite(r.margin) && c.bound != 0) {
    char pct[48];
    std::snprintf(pct, sizeof pct, " (%.0f %% of the bound)", 100 * std::abs(r.margin / c.bound));
    r.margin_text += pct;
  }
  return r;
}

// The ground truth against the goals the operator script sent: the distance of the axle
// midpoint to the last waypoint of the goal in force, and the heading error to its final
// heading (when it has one). A cancelled goal is no goal; before the first there is none.
void add_goal_signals(const Scenario& s, RunData& run) {
  const auto xs = run.signals.find("x"), ys = run.signals.find("y"), gs = run.signals.find("gamma");
  if (xs == run.signals.end() || ys == run.signals.end() || gs == run.signals.end()) return;
  const auto& goals = s.goals;
  if (goals.empty()) return;
  Series& dist = run.signals["goal_distance"];
  Series& head = run.signals["goal_heading_error_deg"];
  std::size_t k = 0;
  const data::Goal* active = nullptr;
  for (std::size_t i = 0; i < xs->second.t.size(); ++i) {
    const double t = xs->second.t[i];
    while (k < goals.size() && goals[k].t_s <= t) {
      const data::Goal& g = goals[k].goal;
      if (g.command == data::GoalCommand::kGo) active = &g;
      if (g.command != data::GoalCommand::kGo) active = nullptr;
      ++k;
    }
    if (active == nullptr) continue;
    const data::Goal& g = *active;
    const std::size_t last = g.num_waypoints - 1U;
    dist.t.push_back(t);
    dist.x.push_back(std::hypot(xs->second.x[i] - g.x_m[last], ys->second.x[i] - g.y_m[last]));
    if (g.use_final_heading) {
      head.t.push_back(t);
      head.x.push_back(std::abs(std::remainder(gs->second.x[i] - g.gamma_rad, 2 * M_PI)) * kDeg);
    }
  }
}

// The planner's last map against the world, at the end of the run (one sample each):
//   map_coverage_pct  known-free share of the free space the robot can reach: cells whose centre
//                     is farther than kRobotRadiusM from every obstacle, 8-connected to the start
//   map_wrong_pct     share of the map's known cells that contradict the world: free where an
//                     obstacle stands, or occupied where there is none, a cell's width of the
//                     boundaries not counted (a boundary cell is both)
//   map_wrong_cells   their number
// Obstacles are the world's boxes, walls, steps and slopes as their footprints on the floor.
void add_map_signals(const Scenario& s, RunData& run) {
  const MapSnapshot& m = run.map;
  const auto xs = run.signals.find("x"), ys = run.signals.find("y");
  if (m.cells.empty() || xs == run.signals.end() || xs->second.x.empty()) return;
  constexpr double kRobotRadiusM = 0.45;  // config/planner.yaml costmap.inscribed_radius_m
  // Distance from a point to an obstacle's footprint (0 inside, negative depth inside).
  auto signed_distance = [](const sim::Obstacle& o, double px, double py) {
    const double c = std::cos(o.yaw_rad), sn = std::sin(o.yaw_rad);
    const double dx = px - o.center_m.x(), dy = py - o.center_m.y();
    const double lx = c * dx + sn * dy, ly = -sn * dx + c * dy;
    const double hx = 0.5 * o.size_m.x() * std::abs(std::cos(o.pitch_rad)), hy = 0.5 * o.size_m.y();
    const double qx = std::abs(lx) - hx, qy = std::abs(ly) - hy;
    const double outside = std::hypot(std::max(qx, 0.0), std::max(qy, 0.0));
    return outside > 0 ? outside : std::max(qx, qy);
  };
  const int w = m.width, h = m.height;
  std::vector<double> dist(static_cast<std::size_t>(w) * h, 1e9);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const double px = m.origin_x_m + (i + 0.5) * m.resolution_m;
      const double py = m.origin_y_m + (j + 0.5) * m.resolution_m;
      double d = 1e9;
      for (const auto& o : s.world.obstacles) d = std::min(d, signed_distance(o, px, py));
      dist[static_cast<std::size_t>(j) * w + i] = d;
    }
  }
  const double band = m.resolution_m;
  std::size_t known = 0, wrong = 0;
  for (std::size_t k = 0; k < dist.size(); ++k) {
    const std::int8_t v = m.cells[k];
    if (v < 0) continue;
    ++known;
    if ((v == 0 && dist[k] < -band) || (v > 0 && dist[k] > band)) ++wrong;
  }
  // Reachable free space: flood fill from the start over cells the robot's centre may be on.
  const int si =
      static_cast<int>(std::floor((xs->second.x.front() - m.origin_x_m) / m.resolution_m));
  const int sj =
      static_cast<int>(std::floor((ys->second.x.front() - m.origin_y_m) / m.resolution_m));
  std::vector<char> seen(dist.size(), 0);
  std::vector<int> queue;
  std::size_t reachable = 0, covered = 0;
  if (si >= 0 && sj >= 0 && si < w && sj < h) {
    queue.push_back(sj * w + si);
    seen[static_cast<std::size_t>(sj) * w + static_cast<std::size_t>(si)] = 1;
  }
  while (!queue.empty()) {
    const int k = queue.back();
    queue.pop_back();
    ++reachable;
    if (m.cells[static_cast<std::size_t>(k)] == 0) ++covered;
    const int i = k % w, j = k / w;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        const int ni = i + di, nj = j + dj;
        if ((di == 0 && dj == 0) || ni < 0 || nj < 0 || ni >= w || nj >= h) continue;
        const std::size_t n = static_cast<std::size_t>(nj) * w + static_cast<std::size_t>(ni);
        if (seen[n] || dist[n] <= kRobotRadiusM) continue;
        seen[n] = 1;
        queue.push_back(static_cast<int>(n));
      }
    }
  }
  const double t = run.end_s;
  auto one = [&](const char* name, double v) {
    run.signals[name].t.push_back(t);
    run.signals[name].x.push_back(v);
  };
  one("map_coverage_pct", reachable ? 100.0 * static_cast<double>(covered) / reachable : 0.0);
  one("map_wrong_pct", known ? 100.0 * static_cast<double>(wrong) / known : 0.0);
  one("map_wrong_cells", static_cast<double>(wrong));
  one("map_known_cells", static_cast<double>(known));
}

std::vector<Result> evaluate(const Scenario& s, const RunData& run) {
  RunData with_goals = run;
  add_goal_signals(s, with_goals);
  add_map_signals(s, with_goals);
  std::vector<Result> out;
  for (const auto& c : s.criteria) out.push_back(evaluate(c, with_goals));
  return out;
}

void add_drives_safe(RunData& run, double watchdog_safe_at_s) {
  const auto truth = run.signals.find("theta_deg");
  if (truth == run.signals.end()) return;
  const Series* commands = nullptr;
  if (const auto c = run.signals.find("command_safe"); c != run.signals.end())
    commands = &c->second;
  Series out;
  std::size_t k = 0;
  double held = 0;  // the drives are disabled until the first command
  for (const double t : truth->second.t) {
    // The command of the step stamped t, if one came; else the drives hold the last one. The
    // simulator takes a command only for a step's stamp: one stamped between steps (the
    // supervisor's shutdown command, 1 ns after its last answer) drives nothing here.
    while (commands && k < commands->t.size() && commands->t[k] < t - 1e-10) ++k;
    if (commands && k < commands->t.size() && std::abs(commands->t[k] - t) <= 1e-10)
      held = commands->x[k++];
    out.t.push_back(t);
    out.x.push_back(std::isfinite(watchdog_safe_at_s) && t >= watchdog_safe_at_s - 1e-7 ? 1 : held);
  }
  run.signals["drives_safe"] = std::move(out);
}

}  // namespace ascento::scenario
