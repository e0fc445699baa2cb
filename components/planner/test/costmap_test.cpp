// The costmap: the distance transform against brute force, the cost bands (lethal, inscribed,
// gradient, free), unknown cells, keep-out zones and connectivity through gaps.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>

#include "ascento/planner/costmap.hpp"
#include "ascento/testing/alloc_counter.hpp"
#include "planner_test_util.hpp"

namespace ascento::planner {
namespace {

using testing::fill;

void expect_invalid(const CostmapParams& p, const std::string& field) {
  try {
    Costmap m(p);
    ADD_FAILURE() << "no error for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(field, 0), 0U) << e.what();
  }
}

TEST(Costmap, RejectsBadParamsNamingTheField) {
  CostmapParams p;
  p.inscribed_radius_m = 0;
  expect_invalid(p, "inscribed_radius_m");
  p = {};
  p.inscribed_radius_m = NAN;
  expect_invalid(p, "inscribed_radius_m");
  p = {};
  p.inflation_radius_m = 0.2;  // below the inscribed radius
  expect_invalid(p, "inflation_radius_m");
  p = {};
  p.cost_scaling = 0;
  expect_invalid(p, "cost_scaling");
  p = {};
  p.unknown_cost = 253;
  expect_invalid(p, "unknown_cost");
}

TEST(Costmap, DistanceTransformEqualsBruteForce) {
  std::mt19937 rng(20240611);
  for (const auto& [w, h, density] :
       {std::tuple{61, 47, 0.03}, std::tuple{1, 30, 0.1}, std::tuple{40, 1, 0.1},
        std::tuple{33, 29, 0.001}, std::tuple{50, 50, 0.4}}) {
    OccupancyGrid g(GridInfo{0.05, -0.3, 0.7, w, h});
    std::bernoulli_distribution occupied(density);
    std::vector<Cell> obstacles;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        g.set(Cell{i, j}, Occupancy::kFree);
        if (occupied(rng)) {
          g.set(Cell{i, j}, Occupancy::kOccupied);
          obstacles.push_back({i, j});
        }
      }
    }
    const Costmap m = testing::costmap_of(g);
    int wrong = 0;
    for (int j = 0; j < h; ++j) {
      for (int i = 0; i < w; ++i) {
        double best = std::numeric_limits<double>::infinity();
        for (const Cell& o : obstacles)
          best = std::min(best, (g.centre(o) - g.centre({i, j})).norm());
        const double got = m.obstacle_distance_m(Cell{i, j});
        if (std::isinf(best) ? !std::isinf(got) : std::abs(got - best) > 1e-9) ++wrong;
      }
    }
    EXPECT_EQ(wrong, 0) << w << " x " << h << ", " << obstacles.size() << " obstacles";
  }
}

TEST(Costmap, CostBandsAroundAnObstacle) {
  OccupancyGrid g(GridInfo{0.05, 0, 0, 41, 41});
  fill(g, 0, 0, 2.05, 2.05, Occupancy::kFree);
  g.set(Cell{20, 20}, Occupancy::kOccupied);
  const CostmapParams p;  // inscribed 0.25, inflation 0.6, scaling 6
  const Costmap m = testing::costmap_of(g, p);
  EXPECT_EQ(m.cost({20, 20}), kLethal);
  EXPECT_EQ(m.cost({25, 20}), kInscribed);  // d = 0.25: the robot's edge touches
  EXPECT_EQ(m.cost({23, 24}), kInscribed);  // d = 0.25 on a diagonal (3-4-5)
  EXPECT_FALSE(m.traversable({25, 20}));
  EXPECT_EQ(m.cost({26, 20}), static_cast<int>(252 * std::exp(-6 * (0.30 - 0.25))));  // 186
  EXPECT_TRUE(m.traversable({26, 20}));
  EXPECT_EQ(m.cost({32, 20}), static_cast<int>(252 * std::exp(-6 * (0.60 - 0.25))));  // 30
  EXPECT_EQ(m.cost({33, 20}), kFreeSpace);  // d = 0.65: beyond inflation
  // Every cell, by its distance.
  int wrong = 0;
  for (int j = 0; j < 41; ++j) {
    for (int i = 0; i < 41; ++i) {
      const double d = 0.05 * std::hypot(i - 20, j - 20);
      const int expect = d == 0             ? 254
                         : d <= 0.25 + 1e-9 ? 253
                         : d <= 0.6 + 1e-9  ? static_cast<int>(252 * std::exp(-6 * (d - 0.25)))
                                            : 0;
      wrong += m.cost({i, j}) != expect;
    }
  }
  EXPECT_EQ(wrong, 0);
}

TEST(Costmap, UnknownCells) {
  OccupancyGrid g(GridInfo{0.05, 0, 0, 40, 40});  // all unknown
  g.set(Cell{5, 5}, Occupancy::kOccupied);
  CostmapParams p;
  p.unknown_cost = 50;
  Costmap m = testing::costmap_of(g, p);
  EXPECT_EQ(m.cost({30, 30}), 50);  // far: unknown_cost
  // 0.35 m from the obstacle: the gradient (138) is above unknown_cost and wins.
  EXPECT_EQ(m.cost({5, 12}), static_cast<int>(252 * std::exp(-6 * (0.35 - 0.25))));
  EXPECT_TRUE(m.traversable({30, 30}));
  p.allow_unknown = false;
  m = testing::costmap_of(g, p);
  EXPECT_EQ(m.cost({30, 30}), kNoInformation);
  EXPECT_FALSE(m.traversable({30, 30}));
  EXPECT_EQ(m.cost({5, 5}), kLethal);
}

TEST(Costmap, KeepOutIsLethal) {
  OccupancyGrid g = testing::walled(4, 4);
  Costmap m({});
  m.set_keep_out({{1.0, 1.0, 1.5, 1.2}});
  m.update(g);
  // Cells overlapping the rectangle's interior: i 20..29, j 20..23.
  for (int j = 20; j <= 23; ++j) {
    for (int i = 20; i <= 29; ++i) EXPECT_EQ(m.cost({i, j}), kLethal) << i << ", " << j;
  }
  EXPECT_EQ(m.cost({19, 21}), kInscribed);  // the cell ending at x = 1.0 is next to it, not in it
  EXPECT_EQ(m.cost({25, 24}), kInscribed);
  EXPECT_EQ(m.cost({25, 40}), 0);  // 0.85 m away
  EXPECT_GT(m.cost({25, 29}), 0);  // in the gradient
  EXPECT_THROW(m.set_keep_out({{0, 0, NAN, 1}}), std::invalid_argument);
  EXPECT_THROW(m.set_keep_out({{1, 0, 0, 1}}), std::invalid_argument);
}

TEST(Costmap, ConnectivityAcrossAWall) {
  // Two halves of a 6 x 4 m room split at x = 3 by a wall, with a gap of `gap` m.
  const auto split = [](double gap) {
    OccupancyGrid g = testing::walled(6, 4);
    fill(g, 2.9, 0, 3.1, 4, Occupancy::kOccupied);
    if (gap > 0) fill(g, 2.9, 2.0 - gap / 2, 3.1, 2.0 + gap / 2, Occupancy::kFree);
    return testing::costmap_of(g);
  };
  const Cell left{20, 40}, right{100, 40};
  const Costmap open = split(0.8);  // the gap's middle is 0.4 m from both sides: passable
  EXPECT_TRUE(open.connected(left, right));
  EXPECT_EQ(open.components(), 1);
  const Costmap narrow = split(0.4);  // 0.2 m from the sides: inscribed, the robot does not fit
  EXPECT_FALSE(narrow.connected(left, right));
  const Costmap closed = split(0);
  EXPECT_FALSE(closed.connected(left, right));
  EXPECT_EQ(closed.components(), 2);
  EXPECT_NE(closed.component(left), closed.component(right));
  EXPECT_FALSE(closed.connected(left, Cell{1, 1}));  // a lethal cell is in no component
  EXPECT_FALSE(closed.connected(left, Cell{-1, 1}));
}

TEST(Costmap, DiagonalSqueezeIsNotAConnection) {
  // Obstacles on the lines i - j = 2 and j - i = 2, robot radius one cell: the cells (k, k)
  // between them are traversable but touch only at corners, with inscribed cells on both sides.
  // The planner does not cut those corners, so the components must not join them either.
  OccupancyGrid g(GridInfo{0.05, 0, 0, 40, 40});
  fill(g, 0, 0, 2, 2, Occupancy::kFree);
  for (int k = 0; k + 2 < 40; ++k) {
    g.set(Cell{k + 2, k}, Occupancy::kOccupied);
    g.set(Cell{k, k + 2}, Occupancy::kOccupied);
  }
  CostmapParams p;
  p.inscribed_radius_m = 0.05;
  p.inflation_radius_m = 0.05;
  const Costmap m = testing::costmap_of(g, p);
  EXPECT_TRUE(m.traversable({5, 5}));
  EXPECT_TRUE(m.traversable({6, 6}));
  EXPECT_FALSE(m.traversable({6, 5}));
  EXPECT_FALSE(m.traversable({5, 6}));
  EXPECT_FALSE(m.connected({5, 5}, {6, 6}));
  EXPECT_TRUE(m.connected({5, 5}, {5, 5}));
}

TEST(Costmap, UpdateDoesNotAllocateOnTheSameSize) {
  OccupancyGrid g = testing::room();
  Costmap m({});
  m.set_keep_out({{2, 6, 3, 7}});
  m.update(g);
  const long before = ascento::testing::allocations();
  m.update(g);
  EXPECT_EQ(ascento::testing::allocations() - before, 0);
}

}  // namespace
}  // namespace ascento::planner
