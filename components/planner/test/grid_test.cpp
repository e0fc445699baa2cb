// The occupancy grid: geometry, rays (every cell the segment passes, and only those), log odds,
// dirty tiles and the revision, and no allocation per ray.
#include <gtest/gtest.h>

#include <cmath>
#include <set>
#include <stdexcept>
#include <string>
#include <utility>

#include "ascento/planner/grid.hpp"
#include "ascento/testing/alloc_counter.hpp"

namespace ascento::planner {
namespace {

void expect_invalid(const GridInfo& info, const std::string& field) {
  try {
    OccupancyGrid g(info);
    ADD_FAILURE() << "no error for " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
  }
}

TEST(Grid, RejectsBadGeometryNamingTheField) {
  expect_invalid({0.0, 0, 0, 10, 10}, "resolution_m");
  expect_invalid({NAN, 0, 0, 10, 10}, "resolution_m");
  expect_invalid({-0.05, 0, 0, 10, 10}, "resolution_m");
  expect_invalid({0.05, INFINITY, 0, 10, 10}, "origin_x_m");
  expect_invalid({0.05, 0, NAN, 10, 10}, "origin_y_m");
  expect_invalid({0.05, 0, 0, 0, 10}, "width");
  expect_invalid({0.05, 0, 0, 10, -1}, "height");
  LogOddsParams p;
  p.hit = -1;
  EXPECT_THROW(OccupancyGrid(GridInfo{0.05, 0, 0, 4, 4}, p), std::invalid_argument);
}

TEST(Grid, CellGeometry) {
  const OccupancyGrid g(GridInfo{0.1, -1.0, 2.0, 30, 20});
  EXPECT_EQ(g.cell_at(-1.0, 2.0), (Cell{0, 0}));
  EXPECT_EQ(g.cell_at(-0.95, 2.19), (Cell{0, 1}));
  EXPECT_EQ(g.cell_at(1.99, 3.99), (Cell{29, 19}));
  EXPECT_FALSE(g.cell_at(2.0, 3.0).has_value());
  EXPECT_FALSE(g.cell_at(-1.01, 3.0).has_value());
  EXPECT_FALSE(g.cell_at(NAN, 3.0).has_value());
  EXPECT_TRUE(g.centre(Cell{3, 4}).isApprox(Eigen::Vector2d(-0.65, 2.45)));
  EXPECT_EQ(g.index(Cell{3, 4}), 4 * 30 + 3);
  EXPECT_EQ(g.state(Cell{3, 4}), Occupancy::kUnknown);
  EXPECT_EQ(g.tiles_x(), 1);
  EXPECT_EQ(g.tiles_y(), 1);
}

TEST(Grid, RayMarksFreeAndHit) {
  OccupancyGrid g(GridInfo{0.05, 0, 0, 100, 100});
  const Eigen::Vector2d from(0.525, 0.525), to(2.025, 0.525);  // cells (10, 10) .. (40, 10)
  // One miss (-0.4) does not make a cell free (< -0.6); one hit (0.85) makes it occupied.
  EXPECT_EQ(g.integrate_ray(from, to, true), 1);
  EXPECT_EQ(g.state(Cell{40, 10}), Occupancy::kOccupied);
  EXPECT_EQ(g.state(Cell{20, 10}), Occupancy::kUnknown);
  EXPECT_EQ(g.integrate_ray(from, to, true), 30);
  for (int i = 10; i < 40; ++i) EXPECT_EQ(g.state(Cell{i, 10}), Occupancy::kFree) << i;
  EXPECT_EQ(g.state(Cell{40, 10}), Occupancy::kOccupied);
  EXPECT_EQ(g.state(Cell{41, 10}), Occupancy::kUnknown);
  EXPECT_EQ(g.state(Cell{9, 10}), Occupancy::kUnknown);
  EXPECT_EQ(g.state(Cell{20, 11}), Occupancy::kUnknown);
  // Log odds clamp: many hits, then it takes (3.5 - 0.6) / 0.4 -> 8 misses to leave occupied.
  for (int k = 0; k < 20; ++k) g.integrate_ray(from, to, true);
  EXPECT_FLOAT_EQ(g.log_odds(Cell{40, 10}), 3.5f);
  int misses = 0;
  while (g.state(Cell{40, 10}) == Occupancy::kOccupied) {
    g.integrate_ray(from, to, false);
    ++misses;
  }
  EXPECT_EQ(misses, 8);
}

TEST(Grid, RayVisitsExactlyTheCellsTheSegmentCrosses) {
  const Eigen::Vector2d from(0.512, 0.733), to(3.391, 2.047);
  OccupancyGrid g(GridInfo{0.05, 0, 0, 100, 100});
  g.integrate_ray(from, to, false);
  g.integrate_ray(from, to, false);
  std::set<std::pair<int, int>> crossed;
  for (int k = 0; k <= 200000; ++k) {
    const Eigen::Vector2d p = from + (to - from) * (k / 200000.0);
    const auto c = g.cell_at(p.x(), p.y());
    ASSERT_TRUE(c.has_value());
    crossed.insert({c->i, c->j});
  }
  int free = 0;
  for (int j = 0; j < 100; ++j) {
    for (int i = 0; i < 100; ++i) {
      const bool is_free = g.state(Cell{i, j}) == Occupancy::kFree;
      free += is_free;
      EXPECT_EQ(is_free, crossed.count({i, j}) == 1) << i << ", " << j;
    }
  }
  EXPECT_EQ(free, static_cast<int>(crossed.size()));
}

TEST(Grid, RayClippedToTheGrid) {
  OccupancyGrid g(GridInfo{0.1, 0, 0, 10, 10});
  // From outside to inside: the end is hit, the inside part cleared.
  g.integrate_ray({-2.0, 0.55}, {0.55, 0.55}, true);
  g.integrate_ray({-2.0, 0.55}, {0.55, 0.55}, true);
  EXPECT_EQ(g.state(Cell{5, 5}), Occupancy::kOccupied);
  for (int i = 0; i < 5; ++i) EXPECT_EQ(g.state(Cell{i, 5}), Occupancy::kFree);
  // From inside to outside: no hit anywhere, cleared to the border.
  g.integrate_ray({0.05, 0.25}, {5.0, 0.25}, true);
  g.integrate_ray({0.05, 0.25}, {5.0, 0.25}, true);
  for (int i = 0; i < 10; ++i) EXPECT_EQ(g.state(Cell{i, 2}), Occupancy::kFree) << i;
  // Entirely outside, or non-finite: nothing.
  const auto before = g.revision();
  EXPECT_EQ(g.integrate_ray({-1, -1}, {-2, 3}, true), 0);
  EXPECT_EQ(g.integrate_ray({NAN, 0.5}, {0.5, 0.5}, true), 0);
  EXPECT_EQ(g.revision(), before);
}

TEST(Grid, DirtyTilesAndRevision) {
  OccupancyGrid g(GridInfo{0.05, 0, 0, 100, 70});  // 4 x 3 tiles, the last ones partial
  EXPECT_EQ(g.tiles_x(), 4);
  EXPECT_EQ(g.tiles_y(), 3);
  std::vector<int> tiles;
  g.take_dirty_tiles(tiles);
  EXPECT_TRUE(tiles.empty());
  g.integrate_ray({0.1, 0.1}, {1.0, 0.1}, true);  // cells (2..20, 2): tile 0
  g.set(Cell{99, 69}, Occupancy::kOccupied);      // tile (3, 2)
  EXPECT_EQ(g.revision(), 2U);                    // the hit cell and the set cell changed
  g.take_dirty_tiles(tiles);
  EXPECT_EQ(tiles, (std::vector<int>{0, 2 * 4 + 3}));
  tiles.clear();
  g.take_dirty_tiles(tiles);
  EXPECT_TRUE(tiles.empty());
  // The same state set again changes nothing: no revision, no dirty tile.
  g.set(Cell{99, 69}, Occupancy::kOccupied);
  EXPECT_EQ(g.revision(), 2U);
  // A ray over a tile border dirties both tiles.
  g.integrate_ray({1.525, 2.025}, {1.725, 2.025},
                  true);  // cells 30..34 of row 40: tiles (0, 1), (1, 1)
  g.take_dirty_tiles(tiles);
  EXPECT_EQ(tiles, (std::vector<int>{5}));  // only the hit cell (34, 40) changed Occupancy
  tiles.clear();
  g.integrate_ray({1.525, 2.025}, {1.725, 2.025}, true);  // the misses now free cells 30..33
  g.take_dirty_tiles(tiles);
  EXPECT_EQ(tiles, (std::vector<int>{4, 5}));
  tiles.clear();
  g.mark_all_dirty();
  g.take_dirty_tiles(tiles);
  EXPECT_EQ(tiles.size(), 12U);
}

TEST(Grid, RaysDoNotAllocate) {
  OccupancyGrid g(GridInfo{0.05, -10, -10, 400, 400});
  const long before = ascento::testing::allocations();
  int changed = 0;
  for (int k = 0; k < 1000; ++k) {
    const double a = 0.00628 * k;
    changed +=
        g.integrate_ray({0.3, -0.2}, {0.3 + 2 * std::cos(a), -0.2 + 2 * std::sin(a)}, k % 3 == 0);
  }
  EXPECT_EQ(ascento::testing::allocations() - before, 0);
  EXPECT_GT(changed, 0);
}

}  // namespace
}  // namespace ascento::planner
