// The global planner: 8-connected A* over the costmap, then line-of-sight smoothing and
// resampling into a path for the follower.
#pragma once

#include <Eigen/Core>
#include <array>
#include <cstdint>
#include <string_view>
#include <vector>

#include "ascento/planner/costmap.hpp"

namespace ascento::planner {

enum class PlanStatus : std::uint8_t {
  kOk,
  kStartOutsideMap,
  kGoalOutsideMap,
  kStartBlocked,  // the start cell is lethal or untraversable unknown (an inscribed start may
                  // leave: see GridPlanner)
  kGoalBlocked,   // the goal cell is not traversable (cost >= 253)
  kUnreachable,   // start and goal in different connected components
  kNonFinite,     // a non-finite start, goal or parameter (or a negative cost_weight)
};
// The status's name as a short phrase ("goal blocked"). Callers add the detail (the cost).
std::string_view to_string(PlanStatus s);

struct PlanParams {
  double cost_weight = 1.0;     // edge cost = length * (1 + cost_weight * cost / 252), cost of the
                                // cell stepped into; 0: shortest path ignoring the gradient
  bool smooth = true;           // false: the raw cell path (start, cell centres, goal), unsampled
  int max_points = 128;         // the smoothed path's most points (see plan()); < 2 counts as 2
  double max_spacing_m = 0.25;  // the smoothed path's largest gap between points, m
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNonFinite;
  std::vector<Eigen::Vector2d> points;  // start ... goal (m, world frame); empty unless kOk
  double length_m = 0;                  // of `points`
  double cost = 0;         // the search's optimum: the sum of edge costs (m) from the start cell's
                           // centre to the goal cell's centre
  int expanded = 0;        // cells taken off the open list
  bool truncated = false;  // points end short of the goal (see GridPlanner::plan)
};

// The components (Costmap::component labels, ascending) a plan from `start` can end in: the
// start cell's own, or for an inscribed start those its escape reaches (see GridPlanner::plan);
// empty for a start outside the map, lethal or untraversable unknown. For the frontiers'
// reachability check.
std::vector<int> reachable_components(const Costmap& costmap, const Eigen::Vector2d& start);

// Owns the search's buffers: sized on the first plan on a grid size and reused, so a plan
// after the first on the same size allocates only the result's points (and, if an inscribed
// start's escape ever passes more than 1024 cells, its list). Not thread-safe: one planner per
// thread.
class GridPlanner {
 public:
  // A* from the start's cell to the goal's cell, with the octile distance as the heuristic
  // (admissible: every edge costs at least its length). Moves: to the 8 neighbours that are
  // traversable, a diagonal one only when both cells beside it are traversable (no corner
  // cutting). A start cell that is inscribed (253: the robot already close to a wall) may also
  // step to inscribed neighbours that are farther from the obstacle, and from there out: the
  // way nav2 lets a robot leave a wall. Ties between equal f go to the lower h, then the lower
  // cell index: the same inputs give the same path.
  // Checks, in this order: non-finite inputs, start and goal inside the map, start not lethal
  // or untraversable unknown, goal traversable, start and goal connected (else kUnreachable
  // with expanded == 0, no search).
  // With params.smooth, the cell path is string-pulled: a vertex is dropped when the straight
  // segment that replaces it passes only cells no costlier than the most expensive raw cell it
  // replaces (so smoothing never brings the path closer to an obstacle than the search went
  // there); the cells of an inscribed start's escape are kept as they are. If that leaves more
  // than max_points corners, the segments may also pass cells up to a cost tolerance raised in
  // steps (64, 128, 192, 252) until they fit; if even then they do not (a maze), `truncated` is
  // set and the path holds the first max_points corners, ending short of the goal (replan from
  // its end). Then the segments are resampled to points at most max_spacing_m apart; if that
  // needs more than max_points, the spacing grows until it fits (corners are always kept).
  PlanResult plan(const Costmap& costmap, const Eigen::Vector2d& start, const Eigen::Vector2d& goal,
                  const PlanParams& params);

 private:
  struct Node {  // 16 bytes: the search touches 10^5 of them at random
    double g = 0;
    int parent = -1;
    std::uint32_t stamp = 0;  // 2 generation_: reached this plan (g, parent valid); + 1: closed
  };
  struct Entry {  // 16 bytes
    double f = 0;
    float h = 0;  // only breaks ties of f
    int cell = 0;
  };
  static bool before(const Entry& a, const Entry& b) {
    if (a.f != b.f) return a.f < b.f;
    if (a.h != b.h) return a.h < b.h;
    return a.cell < b.cell;
  }
  void resize(int cells);
  void heap_push(Entry e);
  Entry heap_pop();
  void sift_up(int pos);
  void sift_down(int pos);
  void smooth_and_sample(const Costmap& costmap, const Eigen::Vector2d& start,
                         const Eigen::Vector2d& goal, const PlanParams& params, PlanResult& out);

  int cells_ = 0;
  std::uint32_t generation_ = 0;
  std::vector<Node> nodes_;
  std::vector<Entry> heap_;
  std::vector<int> heap_pos_;  // per cell: its slot in heap_, -1 if not in it
  int heap_size_ = 0;
  std::vector<int> path_;  // cell indices, start first
  int path_size_ = 0;
  std::vector<int> vertices_;  // indices into path_ kept by the smoothing
  std::vector<int> escape_, escape_labels_;
  std::array<double, 256> factor_{};  // edge cost per m by the cost of the cell stepped into
};

}  // namespace ascento::planner
