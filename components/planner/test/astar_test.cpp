// The global planner: optimal (against an independent Dijkstra), never into inscribed or
// lethal cells (every sample of the smoothed path), around walls, the failure statuses with
// their order and without a search where the components already answer, deterministic, within
// max_points, and allocation-free after the first plan.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <queue>
#include <random>
#include <set>
#include <string>

#include "ascento/planner/astar.hpp"
#include "ascento/testing/alloc_counter.hpp"
#include "planner_test_util.hpp"

namespace ascento::planner {
namespace {

using testing::fill;

// The highest cost of any point along the path, sampled every 5 mm.
int max_cost_along(const Costmap& m, const std::vector<Eigen::Vector2d>& pts) {
  const GridInfo& in = m.info();
  int worst = 0;
  for (std::size_t k = 1; k < pts.size(); ++k) {
    const double l = (pts[k] - pts[k - 1]).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(l / 0.005)));
    for (int s = 0; s <= n; ++s) {
      const Eigen::Vector2d p = pts[k - 1] + (pts[k] - pts[k - 1]) * (static_cast<double>(s) / n);
      const Cell c{static_cast<int>(std::floor((p.x() - in.origin_x_m) / in.resolution_m)),
                   static_cast<int>(std::floor((p.y() - in.origin_y_m) / in.resolution_m))};
      if (!m.contains(c)) return 256;
      worst = std::max(worst, static_cast<int>(m.cost(c)));
    }
  }
  return worst;
}

void expect_spacing(const PlanResult& r, const PlanParams& p) {
  ASSERT_GE(r.points.size(), 2U);
  EXPECT_LE(static_cast<int>(r.points.size()), p.max_points);
  double length = 0;
  for (std::size_t k = 1; k < r.points.size(); ++k) {
    const double d = (r.points[k] - r.points[k - 1]).norm();
    EXPECT_LE(d, p.max_spacing_m + 1e-9) << k;
    length += d;
  }
  EXPECT_NEAR(length, r.length_m, 1e-9);
}

// Dijkstra over the same graph, written independently: moves between traversable cells, a
// diagonal one only when both cells beside it are traversable, edge cost = length * (1 + w *
// cost(target) / 252). Returns +inf when the goal is not reached.
double dijkstra(const Costmap& m, Cell s, Cell g, double w) {
  const int W = m.info().width, H = m.info().height;
  const double r = m.info().resolution_m;
  std::vector<double> dist(static_cast<std::size_t>(W * H),
                           std::numeric_limits<double>::infinity());
  using Item = std::pair<double, int>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[static_cast<std::size_t>(m.index(s))] = 0;
  open.emplace(0, m.index(s));
  const auto ok = [&](int i, int j) { return m.contains({i, j}) && m.traversable({i, j}); };
  while (!open.empty()) {
    const auto [d, k] = open.top();
    open.pop();
    if (d > dist[static_cast<std::size_t>(k)]) continue;
    if (k == m.index(g)) return d;
    const int i = k % W, j = k / W;
    for (int dj = -1; dj <= 1; ++dj) {
      for (int di = -1; di <= 1; ++di) {
        if ((di == 0 && dj == 0) || !ok(i + di, j + dj)) continue;
        if (di != 0 && dj != 0 && (!ok(i + di, j) || !ok(i, j + dj))) continue;
        const double len = (di != 0 && dj != 0) ? r * std::sqrt(2.0) : r;
        const double nd = d + len * (1 + w * m.cost({i + di, j + dj}) / 252.0);
        const int next = (j + dj) * W + i + di;
        const auto n = static_cast<std::size_t>(next);
        if (nd < dist[n]) {
          dist[n] = nd;
          open.emplace(nd, next);
        }
      }
    }
  }
  return std::numeric_limits<double>::infinity();
}

TEST(GridPlanner, StraightLineInFreeSpace) {
  const OccupancyGrid g = testing::walled(10, 8);
  const Costmap m = testing::costmap_of(g);
  GridPlanner planner;
  const PlanParams p;
  const Eigen::Vector2d s(1.01, 1.23), goal(8.77, 6.52);
  const PlanResult r = planner.plan(m, s, goal, p);
  ASSERT_EQ(r.status, PlanStatus::kOk);
  EXPECT_NEAR(r.length_m, (goal - s).norm(), 0.01 * (goal - s).norm());
  EXPECT_EQ(r.points.front(), s);
  EXPECT_EQ(r.points.back(), goal);
  expect_spacing(r, p);
  EXPECT_GT(r.expanded, 0);
}

TEST(GridPlanner, PathsNeverEnterInscribedOrLethalCells) {
  const OccupancyGrid g = testing::room();
  const Costmap m = testing::costmap_of(g);
  GridPlanner planner;
  const std::vector<std::pair<Eigen::Vector2d, Eigen::Vector2d>> queries = {
      {{0.6, 0.6}, {9.4, 0.6}}, {{0.6, 0.6}, {9.4, 7.4}}, {{2.0, 4.0}, {7.0, 3.3}},
      {{3.5, 1.0}, {4.7, 1.0}}, {{9.3, 5.3}, {0.7, 7.3}}, {{1.0, 2.4}, {6.5, 2.5}},
  };
  for (const bool smooth : {true, false}) {
    PlanParams p;
    p.smooth = smooth;
    for (const auto& [s, goal] : queries) {
      const PlanResult r = planner.plan(m, s, goal, p);
      ASSERT_EQ(r.status, PlanStatus::kOk) << s.transpose() << " -> " << goal.transpose();
      EXPECT_LT(max_cost_along(m, r.points), kInscribed)
          << s.transpose() << " -> " << goal.transpose() << (smooth ? " smoothed" : " raw");
      if (smooth) expect_spacing(r, p);
    }
  }
}

TEST(GridPlanner, GoesAroundAWallThroughTheDoor) {
  const OccupancyGrid g = testing::room();  // inner wall x 4.0 .. 4.2, door above y = 5.5
  const Costmap m = testing::costmap_of(g);
  GridPlanner planner;
  const Eigen::Vector2d s(3.0, 1.0), goal(5.2, 1.0);
  const PlanResult r = planner.plan(m, s, goal, {});
  ASSERT_EQ(r.status, PlanStatus::kOk);
  bool through_door = false;
  for (const Eigen::Vector2d& q : r.points) {
    if (q.x() > 3.9 && q.x() < 4.3) {
      EXPECT_GT(q.y(), 5.5 + 0.25);  // only through the door, clear of its frame
      through_door = true;
    }
  }
  EXPECT_TRUE(through_door);
  EXPECT_GT(r.length_m, 2 * (5.75 - 1.0));
  EXPECT_LT(max_cost_along(m, r.points), kInscribed);
}

TEST(GridPlanner, FailureStatuses) {
  OccupancyGrid g = testing::room();
  fill(g, 8.5, 1.0, 9.5, 2.0, Occupancy::kOccupied);  // a closed box around a free pocket
  fill(g, 8.6, 1.1, 9.4, 1.9, Occupancy::kFree);
  const Costmap m = testing::costmap_of(g);
  GridPlanner planner;
  const PlanParams p;
  const Eigen::Vector2d s(1.0, 1.0);
  EXPECT_EQ(planner.plan(m, s, {6.5, 1.5}, p).status, PlanStatus::kGoalBlocked);  // in a box
  EXPECT_EQ(planner.plan(m, s, {6.5, 0.9}, p).status, PlanStatus::kGoalBlocked);  // 0.1 m off it
  const PlanResult enclosed = planner.plan(m, s, {9.0, 1.5}, p);
  EXPECT_EQ(enclosed.status, PlanStatus::kUnreachable);
  EXPECT_EQ(enclosed.expanded, 0);
  EXPECT_TRUE(enclosed.points.empty());
  EXPECT_EQ(planner.plan(m, {-1, 1}, {2, 2}, p).status, PlanStatus::kStartOutsideMap);
  EXPECT_EQ(planner.plan(m, s, {2, 8.01}, p).status, PlanStatus::kGoalOutsideMap);
  EXPECT_EQ(planner.plan(m, {-1, 1}, {2, 9}, p).status, PlanStatus::kStartOutsideMap);
  const Eigen::Vector2d free_goal(3.0, 3.5);
  ASSERT_EQ(planner.plan(m, s, free_goal, p).status, PlanStatus::kOk);
  EXPECT_EQ(planner.plan(m, {6.5, 1.5}, free_goal, p).status, PlanStatus::kStartBlocked);
  EXPECT_EQ(planner.plan(m, {NAN, 1}, free_goal, p).status, PlanStatus::kNonFinite);
  EXPECT_EQ(planner.plan(m, s, {2, INFINITY}, p).status, PlanStatus::kNonFinite);
  PlanParams bad;
  bad.cost_weight = NAN;
  EXPECT_EQ(planner.plan(m, s, free_goal, bad).status, PlanStatus::kNonFinite);
  bad.cost_weight = -1;
  EXPECT_EQ(planner.plan(m, s, free_goal, bad).status, PlanStatus::kNonFinite);
  EXPECT_EQ(planner.plan(Costmap({}), s, free_goal, p).status, PlanStatus::kStartOutsideMap);
  std::set<std::string_view> names;
  for (auto st : {PlanStatus::kOk, PlanStatus::kStartOutsideMap, PlanStatus::kGoalOutsideMap,
                  PlanStatus::kStartBlocked, PlanStatus::kGoalBlocked, PlanStatus::kUnreachable,
                  PlanStatus::kNonFinite}) {
    names.insert(to_string(st));
  }
  EXPECT_EQ(names.size(), 7U);
}

TEST(GridPlanner, StartNearAWallLeavesIt) {
  const OccupancyGrid g = testing::room();
  const Costmap m = testing::costmap_of(g);
  GridPlanner planner;
  const Eigen::Vector2d s(3.85, 2.0);  // 0.15 m from the inner wall: inscribed
  ASSERT_EQ(m.cost(*g.cell_at(s.x(), s.y())), kInscribed);
  const PlanResult r = planner.plan(m, s, {1.0, 6.0}, {});
  ASSERT_EQ(r.status, PlanStatus::kOk);
  // Away from the wall while inscribed, then never inscribed again.
  std::size_t k = 0;
  double d = m.obstacle_distance_m(*g.cell_at(s.x(), s.y()));
  for (; k < r.points.size(); ++k) {
    const Cell c = *g.cell_at(r.points[k].x(), r.points[k].y());
    if (m.traversable(c)) break;
    EXPECT_GE(m.obstacle_distance_m(c), d);
    d = m.obstacle_distance_m(c);
  }
  ASSERT_LT(k, r.points.size());
  const std::vector<Eigen::Vector2d> rest(r.points.begin() + static_cast<long>(k), r.points.end());
  EXPECT_LT(max_cost_along(m, rest), kInscribed);
  // The escape's components answer reachability too: an enclosed goal stays unreachable.
  OccupancyGrid boxed = testing::room();
  fill(boxed, 8.5, 1.0, 9.5, 2.0, Occupancy::kOccupied);
  fill(boxed, 8.6, 1.1, 9.4, 1.9, Occupancy::kFree);
  const Costmap mb = testing::costmap_of(boxed);
  const PlanResult u = planner.plan(mb, s, {9.0, 1.5}, {});
  EXPECT_EQ(u.status, PlanStatus::kUnreachable);
  EXPECT_EQ(u.expanded, 0);
}

TEST(GridPlanner, CostEqualsAnIndependentDijkstra) {
  std::mt19937 rng(7);
  int compared = 0, unreachable = 0;
  for (int world = 0; world < 12; ++world) {
    OccupancyGrid g = testing::walled(2.5, 2.0);
    std::uniform_real_distribution<double> x(0.1, 2.4), y(0.1, 1.9), size(0.05, 0.5);
    for (int b = 0; b < 8; ++b) {
      const double x0 = x(rng), y0 = y(rng);
      fill(g, x0, y0, x0 + size(rng), y0 + size(rng), Occupancy::kOccupied);
    }
    if (world % 3 == 0) fill(g, 1.2, 0, 1.3, 2.0, Occupancy::kOccupied);  // two halves
    CostmapParams cp;
    cp.inscribed_radius_m = 0.1;
    cp.inflation_radius_m = 0.4;
    cp.cost_scaling = 5;
    const Costmap m = testing::costmap_of(g, cp);
    GridPlanner planner;
    for (int q = 0; q < 10; ++q) {
      const Eigen::Vector2d s(x(rng), y(rng)), goal(x(rng), y(rng));
      const Cell cs = *g.cell_at(s.x(), s.y()), cg = *g.cell_at(goal.x(), goal.y());
      if (!m.traversable(cs) || !m.traversable(cg)) continue;
      for (const double w : {0.0, 1.0, 3.0}) {
        PlanParams p;
        p.cost_weight = w;
        p.smooth = false;
        const PlanResult r = planner.plan(m, s, goal, p);
        const double best = dijkstra(m, cs, cg, w);
        if (std::isinf(best)) {
          EXPECT_EQ(r.status, PlanStatus::kUnreachable);
          ++unreachable;
          continue;
        }
        ASSERT_EQ(r.status, PlanStatus::kOk);
        EXPECT_NEAR(r.cost, best, 1e-9 * (1 + best)) << "world " << world << " w " << w;
        if (w == 0) {
          // The unsmoothed path between the cell centres is as long as the optimum.
          std::vector<Eigen::Vector2d> pts = r.points;
          pts.front() = g.centre(cs);
          pts.back() = g.centre(cg);
          double length = 0;
          for (std::size_t k = 1; k < pts.size(); ++k) length += (pts[k] - pts[k - 1]).norm();
          if (pts.size() > 2 || cs != cg) {
            EXPECT_NEAR(length, best, 1e-9 * (1 + best));
          }
        }
        ++compared;
      }
    }
  }
  EXPECT_GT(compared, 100);
  EXPECT_GT(unreachable, 0);
}

TEST(GridPlanner, DeterministicAndWithinMaxPoints) {
  const OccupancyGrid g = testing::room();
  const Costmap m = testing::costmap_of(g);
  PlanParams p;
  p.max_points = 20;
  GridPlanner a, b;
  const PlanResult ra = a.plan(m, {0.6, 0.6}, {9.4, 7.4}, p);
  (void)b.plan(m, {5, 5}, {1, 1}, p);  // a planner with history gives the same answer
  const PlanResult rb = b.plan(m, {0.6, 0.6}, {9.4, 7.4}, p);
  ASSERT_EQ(ra.status, PlanStatus::kOk);
  EXPECT_EQ(ra.points, rb.points);
  EXPECT_EQ(ra.expanded, rb.expanded);
  EXPECT_LE(ra.points.size(), 20U);
  double widest = 0;
  for (std::size_t k = 1; k < ra.points.size(); ++k) {
    widest = std::max(widest, (ra.points[k] - ra.points[k - 1]).norm());
  }
  EXPECT_GT(widest, 0.25);  // the spacing grew to fit
}

TEST(GridPlanner, TooManyCornersTruncate) {
  const OccupancyGrid g = testing::room();
  const Costmap m = testing::costmap_of(g);
  GridPlanner planner;
  PlanParams p;
  p.max_points = 3;  // the way through the door needs more corners than that
  const Eigen::Vector2d s(3.0, 1.0), goal(5.2, 1.0);
  const PlanResult r = planner.plan(m, s, goal, p);
  ASSERT_EQ(r.status, PlanStatus::kOk);
  EXPECT_TRUE(r.truncated);
  EXPECT_LE(r.points.size(), 3U);
  EXPECT_EQ(r.points.front(), s);
  EXPECT_NE(r.points.back(), goal);
  EXPECT_LT(max_cost_along(m, r.points), kInscribed);
  p.max_points = 128;
  EXPECT_FALSE(planner.plan(m, s, goal, p).truncated);
}

TEST(GridPlanner, NoAllocationAfterTheFirstPlanButThePoints) {
  OccupancyGrid g = testing::room();
  fill(g, 8.5, 1.0, 9.5, 2.0, Occupancy::kOccupied);
  fill(g, 8.6, 1.1, 9.4, 1.9, Occupancy::kFree);
  const Costmap m = testing::costmap_of(g);
  GridPlanner planner;
  ASSERT_EQ(planner.plan(m, {0.6, 0.6}, {3.0, 3.5}, {}).status, PlanStatus::kOk);  // sizes buffers
  long before = ascento::testing::allocations();
  const PlanResult r = planner.plan(m, {0.6, 0.6}, {9.4, 7.4}, {});
  EXPECT_EQ(r.status, PlanStatus::kOk);
  // At most the points, reserved once (0 under valgrind, whose operator new is not counted).
  EXPECT_LE(ascento::testing::allocations() - before, 1);
  before = ascento::testing::allocations();
  const PlanResult u = planner.plan(m, {0.6, 0.6}, {9.0, 1.5}, {});
  EXPECT_EQ(u.status, PlanStatus::kUnreachable);
  EXPECT_EQ(ascento::testing::allocations() - before, 0);
  before = ascento::testing::allocations();
  const PlanResult e = planner.plan(m, {3.85, 2.0}, {1.0, 6.0}, {});  // an inscribed start
  EXPECT_EQ(e.status, PlanStatus::kOk);
  EXPECT_LE(ascento::testing::allocations() - before, 1);
}

}  // namespace
}  // namespace ascento::planner
