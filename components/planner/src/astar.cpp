#include "ascento/planner/astar.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>

#include "traverse.hpp"

namespace ascento::planner {
namespace {

// An int index (never negative here) as a container subscript.
constexpr std::size_t sz(int k) { return static_cast<std::size_t>(k); }

constexpr double kSqrt2 = 1.4142135623730951;
constexpr int kDi[8] = {1, -1, 0, 0, 1, 1, -1, -1};
constexpr int kDj[8] = {0, 0, 1, -1, 1, -1, 1, -1};

std::optional<Cell> cell_of(const GridInfo& info, const Eigen::Vector2d& p) {
  const double gx = (p.x() - info.origin_x_m) / info.resolution_m;
  const double gy = (p.y() - info.origin_y_m) / info.resolution_m;
  if (!(gx >= 0 && gy >= 0 && gx < info.width && gy < info.height)) return std::nullopt;
  const Cell c{static_cast<int>(gx), static_cast<int>(gy)};
  if (c.i >= info.width || c.j >= info.height) return std::nullopt;
  return c;
}

Eigen::Vector2d centre_of(const GridInfo& info, int index) {
  const int i = index % info.width, j = index / info.width;
  return {info.origin_x_m + (i + 0.5) * info.resolution_m,
          info.origin_y_m + (j + 0.5) * info.resolution_m};
}

// The motion rule. From a traversable cell: to a traversable neighbour, diagonally only when
// both cells beside the step are traversable. From an inscribed cell (only an inscribed start
// and its escape reach one): also to an inscribed neighbour farther from the obstacle, and a
// diagonal may pass inscribed cells but not lethal or unknown ones. So the escape only ever
// leads away from the wall and cannot slide along it.
bool step_allowed(const Costmap& m, int i, int j, int di, int dj) {
  const Cell b{i + di, j + dj};
  if (!m.contains(b)) return false;
  const std::uint8_t ca = m.cost(Cell{i, j}), cb = m.cost(b);
  const std::uint8_t beside_limit = ca < kInscribed ? kInscribed : kLethal;
  if (di != 0 && dj != 0 &&
      (m.cost(Cell{i + di, j}) >= beside_limit || m.cost(Cell{i, j + dj}) >= beside_limit)) {
    return false;
  }
  if (cb < kInscribed) return true;
  return ca == kInscribed && cb == kInscribed &&
         m.obstacle_distance_m(b) > m.obstacle_distance_m(Cell{i, j});
}

double octile(int di, int dj) {
  const int a = std::abs(di), b = std::abs(dj);
  return (a + b) + (kSqrt2 - 2.0) * std::min(a, b);
}

// The cells an inscribed start's escape passes (start first) and the components it leads into
// (sorted). Small, since the obstacle distance rises at every step of an escape, so it stays in
// the inscribed band around the start: lists with a linear membership test do.
void escape(const Costmap& m, int start, std::vector<int>& cells, std::vector<int>& labels) {
  const int w = m.info().width;
  cells.clear();
  labels.clear();
  cells.push_back(start);
  for (std::size_t k = 0; k < cells.size(); ++k) {
    const int i = cells[k] % w, j = cells[k] / w;
    for (int n = 0; n < 8; ++n) {
      if (!step_allowed(m, i, j, kDi[n], kDj[n])) continue;
      const Cell b{i + kDi[n], j + kDj[n]};
      const int label = m.component(b);
      if (label >= 0) {
        if (std::find(labels.begin(), labels.end(), label) == labels.end()) labels.push_back(label);
      } else if (std::find(cells.begin(), cells.end(), m.index(b)) == cells.end()) {
        cells.push_back(m.index(b));
      }
    }
  }
  std::sort(labels.begin(), labels.end());
}

}  // namespace

std::vector<int> reachable_components(const Costmap& costmap, const Eigen::Vector2d& start) {
  std::vector<int> labels;
  if (!start.allFinite()) return labels;
  const std::optional<Cell> s = cell_of(costmap.info(), start);
  if (!s || costmap.cost(*s) > kInscribed) return labels;
  if (costmap.traversable(*s)) {
    labels.push_back(costmap.component(*s));
  } else {
    std::vector<int> cells;
    escape(costmap, costmap.index(*s), cells, labels);
  }
  return labels;
}

std::string_view to_string(PlanStatus s) {
  switch (s) {
    case PlanStatus::kOk:
      return "ok";
    case PlanStatus::kStartOutsideMap:
      return "start outside the map";
    case PlanStatus::kGoalOutsideMap:
      return "goal outside the map";
    case PlanStatus::kStartBlocked:
      return "start blocked";
    case PlanStatus::kGoalBlocked:
      return "goal blocked";
    case PlanStatus::kUnreachable:
      return "goal unreachable";
    case PlanStatus::kNonFinite:
      return "non-finite input";
  }
  return "unknown status";
}

void GridPlanner::resize(int cells) {
  cells_ = cells;
  nodes_.assign(sz(cells), Node{});
  heap_.assign(sz(cells), Entry{});
  heap_pos_.assign(sz(cells), -1);
  path_.assign(sz(cells), 0);
  vertices_.assign(sz(cells) + 2, 0);
  escape_.clear();
  escape_.reserve(1024);
  escape_labels_.clear();
  escape_labels_.reserve(64);
  generation_ = 0;
}

// An indexed 4-ary heap (decrease-key through heap_pos_): at most one entry per cell, so its
// buffer never grows past the cell count; 4 children per node halve the depth of a binary heap,
// and a sift moves fewer entries (each move also writes a heap_pos_ far away in memory).
void GridPlanner::sift_up(int pos) {
  const Entry e = heap_[sz(pos)];
  while (pos > 0) {
    const int parent = (pos - 1) / 4;
    const Entry& p = heap_[sz(parent)];
    if (!before(e, p)) break;
    heap_[sz(pos)] = p;
    heap_pos_[sz(p.cell)] = pos;
    pos = parent;
  }
  heap_[sz(pos)] = e;
  heap_pos_[sz(e.cell)] = pos;
}

void GridPlanner::sift_down(int pos) {
  const Entry e = heap_[sz(pos)];
  for (;;) {
    const int first = 4 * pos + 1;
    if (first >= heap_size_) break;
    const int end = std::min(first + 4, heap_size_);
    int child = first;
    for (int c = first + 1; c < end; ++c) {
      if (before(heap_[sz(c)], heap_[sz(child)])) {
        child = c;
      }
    }
    const Entry& c = heap_[sz(child)];
    if (!before(c, e)) break;
    heap_[sz(pos)] = c;
    heap_pos_[sz(c.cell)] = pos;
    pos = child;
  }
  heap_[sz(pos)] = e;
  heap_pos_[sz(e.cell)] = pos;
}

void GridPlanner::heap_push(Entry e) {
  heap_[sz(heap_size_)] = e;
  sift_up(heap_size_++);
}

GridPlanner::Entry GridPlanner::heap_pop() {
  const Entry top = heap_[0];
  heap_pos_[sz(top.cell)] = -1;
  if (--heap_size_ > 0) {
    heap_[0] = heap_[sz(heap_size_)];
    sift_down(0);
  }
  return top;
}

PlanResult GridPlanner::plan(const Costmap& costmap, const Eigen::Vector2d& start,
                             const Eigen::Vector2d& goal, const PlanParams& params) {
  PlanResult out;
  if (!start.allFinite() || !goal.allFinite() || !std::isfinite(params.cost_weight) ||
      params.cost_weight < 0 || !std::isfinite(params.max_spacing_m) || params.max_spacing_m <= 0) {
    out.status = PlanStatus::kNonFinite;
    return out;
  }
  const GridInfo& info = costmap.info();
  const std::optional<Cell> s = cell_of(info, start);
  if (!s) {
    out.status = PlanStatus::kStartOutsideMap;
    return out;
  }
  const std::optional<Cell> g = cell_of(info, goal);
  if (!g) {
    out.status = PlanStatus::kGoalOutsideMap;
    return out;
  }
  if (costmap.cost(*s) > kInscribed) {
    out.status = PlanStatus::kStartBlocked;
    return out;
  }
  if (!costmap.traversable(*g)) {
    out.status = PlanStatus::kGoalBlocked;
    return out;
  }
  const int n = info.width * info.height;
  if (n != cells_) resize(n);
  const int start_index = costmap.index(*s), goal_index = costmap.index(*g);
  if (costmap.traversable(*s)) {
    if (!costmap.connected(*s, *g)) {
      out.status = PlanStatus::kUnreachable;
      return out;
    }
  } else {
    escape(costmap, start_index, escape_, escape_labels_);
    if (!std::binary_search(escape_labels_.begin(), escape_labels_.end(), costmap.component(*g))) {
      out.status = PlanStatus::kUnreachable;
      return out;
    }
  }

  if (++generation_ >= (1U << 31)) {  // wrapped: stale stamps could match again
    for (Node& node : nodes_) node.stamp = 0;
    generation_ = 1;
  }
  const std::uint32_t reached = 2 * generation_, closed = reached + 1;
  const int w = info.width;
  const double res = info.resolution_m;
  const int h = info.height;
  const double diagonal = res * kSqrt2;
  const std::vector<std::uint8_t>& cost = costmap.costs();
  for (int c = 0; c < 256; ++c) {
    factor_[sz(c)] = 1.0 + params.cost_weight * c / kMaxNonObstacle;
  }
  const auto h_of = [&](int i, int j) { return res * octile(i - g->i, j - g->j); };
  heap_size_ = 0;
  {
    Node& ns = nodes_[sz(start_index)];
    ns.g = 0;
    ns.parent = -1;
    ns.stamp = reached;
    const double hs = h_of(s->i, s->j);
    heap_push({hs, static_cast<float>(hs), start_index});
  }
  bool found = false;
  while (heap_size_ > 0) {
    const Entry e = heap_pop();
    Node& a = nodes_[sz(e.cell)];
    a.stamp = closed;
    ++out.expanded;
    if (e.cell == goal_index) {
      found = true;
      break;
    }
    const int i = e.cell % w, j = e.cell / w;
    // The common case inline (a traversable cell, inside the border): the motion rule on the
    // raw costs, without the bounds and escape checks of step_allowed.
    const bool fast = cost[sz(e.cell)] < kInscribed && i > 0 && j > 0 && i + 1 < w && j + 1 < h;
    for (int k = 0; k < 8; ++k) {
      const int b = e.cell + kDj[k] * w + kDi[k];
      if (fast) {
        if (cost[sz(b)] >= kInscribed) continue;
        if (k >= 4 && (cost[sz(e.cell + kDi[k])] >= kInscribed ||
                       cost[sz(e.cell + kDj[k] * w)] >= kInscribed)) {
          continue;
        }
      } else if (!step_allowed(costmap, i, j, kDi[k], kDj[k])) {
        continue;
      }
      Node& nb = nodes_[sz(b)];
      if (nb.stamp == closed) continue;
      const std::uint8_t cb = cost[sz(b)];
      const double ng = a.g + (k < 4 ? res : diagonal) * factor_[cb];
      if (nb.stamp != reached) {
        nb.stamp = reached;
        nb.g = ng;
        nb.parent = e.cell;
        const double hb = h_of(i + kDi[k], j + kDj[k]);
        heap_push({ng + hb, static_cast<float>(hb), b});
      } else if (ng < nb.g) {
        nb.g = ng;
        nb.parent = e.cell;
        const int pos = heap_pos_[sz(b)];
        heap_[sz(pos)].f = ng + h_of(i + kDi[k], j + kDj[k]);
        sift_up(pos);
      }
    }
  }
  if (!found) {  // cannot happen when the components agree; kept for a corrupted costmap
    out.status = PlanStatus::kUnreachable;
    return out;
  }
  out.cost = nodes_[sz(goal_index)].g;

  int length = 0;
  for (int c = goal_index; c >= 0; c = nodes_[sz(c)].parent) {
    path_[sz(length++)] = c;
  }
  std::reverse(path_.begin(), path_.begin() + length);
  out.status = PlanStatus::kOk;
  if (!params.smooth) {
    out.points.reserve(sz(std::max(length, 2)));
    out.points.push_back(start);
    for (int k = 1; k + 1 < length; ++k) {
      out.points.push_back(centre_of(info, path_[sz(k)]));
    }
    out.points.push_back(goal);
    for (std::size_t k = 1; k < out.points.size(); ++k) {
      out.length_m += (out.points[k] - out.points[k - 1]).norm();
    }
    return out;
  }
  path_size_ = length;
  smooth_and_sample(costmap, start, goal, params, out);
  return out;
}

void GridPlanner::smooth_and_sample(const Costmap& m, const Eigen::Vector2d& start,
                                    const Eigen::Vector2d& goal, const PlanParams& params,
                                    PlanResult& out) {
  const GridInfo& info = m.info();
  const int last = path_size_ - 1;
  const auto point = [&](int k) -> Eigen::Vector2d {
    if (k == 0) return start;
    if (k == last) return goal;
    return centre_of(info, path_[sz(k)]);
  };
  const auto cost_at = [&](int k) {
    return m.cost(Cell{path_[sz(k)] % info.width, path_[sz(k)] / info.width});
  };
  // Every cell the segment passes is inside and no costlier than `limit`.
  const auto clear = [&](const Eigen::Vector2d& p, const Eigen::Vector2d& q, std::uint8_t limit) {
    const double r = info.resolution_m;
    return detail::traverse<true>((p.x() - info.origin_x_m) / r, (p.y() - info.origin_y_m) / r,
                                  (q.x() - info.origin_x_m) / r, (q.y() - info.origin_y_m) / r,
                                  info.width, info.height, [&](int i, int j) {
                                    const Cell c{i, j};
                                    return m.contains(c) && m.cost(c) <= limit;
                                  });
  };

  // String pulling from vertex `a` on: the farthest raw point k reachable in a straight line
  // through cells no costlier than max(tolerance, the costliest raw cell from a to k).
  const auto pull = [&](int a, int count, std::uint8_t tolerance) {
    while (a < last) {
      int best = a + 1;
      std::uint8_t limit = std::max({tolerance, cost_at(a), cost_at(a + 1)});
      const Eigen::Vector2d pa = point(a);
      for (int k = a + 2; k <= last; ++k) {
        limit = std::max(limit, cost_at(k));
        if (!clear(pa, point(k), limit)) break;
        best = k;
      }
      vertices_[sz(count++)] = best;
      a = best;
    }
    return count;
  };
  const int max_points = std::max(params.max_points, 2);
  // An inscribed start's escape (its leading inscribed cells) stays as searched.
  int count = 0, first = 0;
  while (first < last && cost_at(first) >= kInscribed) {
    vertices_[sz(count++)] = first++;
  }
  vertices_[sz(count++)] = first;
  const int kept = count;
  // Around an inflated obstacle the search follows the gradient's edge as a staircase of
  // cells, and every chord across that curve enters costlier cells: a path can keep many
  // corners. If they exceed max_points, the chords may enter cells up to a growing cost (64 is
  // still 0.23 m of clearance beyond the robot's radius with the default gradient).
  static constexpr std::uint8_t kTolerances[] = {0, 64, 128, 192, 252};
  for (const std::uint8_t tolerance : kTolerances) {
    count = pull(first, kept, tolerance);
    if (count <= max_points) break;
  }
  if (last == 0) vertices_[sz(count++)] = 0;  // start and goal in one cell
  if (count > max_points) {  // a maze: the first max_points corners, short of the goal
    count = max_points;
    out.truncated = true;
  }

  // Resampling: n_s = ceil(L_s / spacing) pieces per segment, the spacing grown from
  // max_spacing_m until the point count fits max_points.
  const auto vertex = [&](int v) {
    if (last == 0) return v == 0 ? start : goal;
    return point(vertices_[sz(v)]);
  };
  const auto points_for = [&](double spacing) {
    long total = 1;
    for (int v = 1; v < count; ++v) {
      const double l = (vertex(v) - vertex(v - 1)).norm();
      if (l > 0) total += std::max(1L, static_cast<long>(std::ceil(l / spacing - 1e-9)));
    }
    return total;
  };
  double spacing = params.max_spacing_m;
  if (points_for(spacing) > max_points) {
    double lo = spacing, hi = 0;
    for (int v = 1; v < count; ++v) hi += (vertex(v) - vertex(v - 1)).norm();
    hi = std::max(hi, lo) * 2;
    if (points_for(hi) > max_points) {
      spacing = std::numeric_limits<double>::infinity();  // more corners than max_points
    } else {
      for (int it = 0; it < 60; ++it) {
        const double mid = 0.5 * (lo + hi);
        (points_for(mid) > max_points ? lo : hi) = mid;
      }
      spacing = hi;
    }
  }
  out.points.reserve(static_cast<std::size_t>(points_for(spacing)));
  out.points.push_back(vertex(0));
  for (int v = 1; v < count; ++v) {
    const Eigen::Vector2d p = vertex(v - 1), q = vertex(v);
    const double l = (q - p).norm();
    if (l <= 0) continue;
    const long pieces = std::max(1L, static_cast<long>(std::ceil(l / spacing - 1e-9)));
    for (long t = 1; t <= pieces; ++t) {
      out.points.push_back(
          t == pieces ? q : Eigen::Vector2d(p + (q - p) * (static_cast<double>(t) / pieces)));
    }
    out.length_m += l;
  }
  if (out.points.size() == 1) out.points.push_back(vertex(count - 1));  // start == goal
}

}  // namespace ascento::planner
