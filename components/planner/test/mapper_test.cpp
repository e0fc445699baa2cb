// Range rays into the grid: floor returns clear, walls hit, things above the ceiling and bad
// readings are left out and counted, and a ray allocates nothing.
#include <gtest/gtest.h>

#include <cmath>

#include "ascento/planner/mapper.hpp"
#include "ascento/testing/alloc_counter.hpp"

namespace ascento::planner {
namespace {

OccupancyGrid empty_grid() { return OccupancyGrid(GridInfo{0.05, 0, 0, 100, 100}); }

RangeRay ray(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction, double range,
             bool valid = true) {
  return {origin, direction.normalized(), range, valid};
}

int count(const OccupancyGrid& g, Occupancy o) {
  int n = 0;
  for (int j = 0; j < g.info().height; ++j) {
    for (int i = 0; i < g.info().width; ++i) n += g.state(Cell{i, j}) == o;
  }
  return n;
}

TEST(Mapper, FloorReturnClearsButDoesNotHit) {
  OccupancyGrid g = empty_grid();
  Mapper m({});
  // A sensor 0.1 m up, looking down 0.1 m over 1 m: it sees the floor at x = 1.525.
  const RangeRay r = ray({0.525, 2.525, 0.1}, {1.0, 0, -0.1}, std::hypot(1.0, 0.1));
  m.integrate(g, r);
  m.integrate(g, r);
  EXPECT_EQ(m.floor_returns(), 2U);
  EXPECT_EQ(count(g, Occupancy::kOccupied), 0);
  for (int i = 10; i <= 30; ++i) EXPECT_EQ(g.state(Cell{i, 50}), Occupancy::kFree) << i;
  EXPECT_EQ(g.state(Cell{31, 50}), Occupancy::kUnknown);
}

TEST(Mapper, WallReturnHits) {
  OccupancyGrid g = empty_grid();
  Mapper m({});
  const RangeRay r = ray({0.525, 2.525, 0.1}, {1, 0, 0}, 1.0);  // a wall at x = 1.525
  m.integrate(g, r);
  m.integrate(g, r);
  EXPECT_EQ(g.state(Cell{30, 50}), Occupancy::kOccupied);
  EXPECT_EQ(g.state(Cell{29, 50}), Occupancy::kFree);
  EXPECT_EQ(g.state(Cell{10, 50}), Occupancy::kFree);
  EXPECT_EQ(count(g, Occupancy::kOccupied), 1);
  EXPECT_EQ(m.floor_returns(), 0U);
}

TEST(Mapper, ReturnAboveTheCeilingIgnored) {
  OccupancyGrid g = empty_grid();
  Mapper m({});
  // Looking up 45 degrees: the return at 1.2 m is 0.95 m up, above the 0.8 m ceiling (a table).
  const auto changed = m.integrate(g, ray({0.525, 2.525, 0.1}, {1, 0, 1}, 1.2));
  EXPECT_EQ(changed, 0);
  EXPECT_EQ(g.revision(), 0U);
  EXPECT_EQ(m.ignored(), 1U);
  // Nearer than min_range_m: ignored too.
  m.integrate(g, ray({0.525, 2.525, 0.1}, {1, 0, 0}, 0.01));
  EXPECT_EQ(m.ignored(), 2U);
  EXPECT_EQ(g.revision(), 0U);
}

TEST(Mapper, NoReturnClearsToMaxRangeOrTheFloor) {
  OccupancyGrid g = empty_grid();
  Mapper m({});
  // Level: clears 2 m (cells 10 .. 50 of row 50), hits nothing.
  const RangeRay level = ray({0.525, 2.525, 0.1}, {1, 0, 0}, 0, false);
  m.integrate(g, level);
  m.integrate(g, level);
  EXPECT_EQ(g.state(Cell{50, 50}), Occupancy::kFree);
  EXPECT_EQ(g.state(Cell{51, 50}), Occupancy::kUnknown);
  // A valid reading beyond max_range_m is no return.
  const RangeRay far = ray({0.525, 1.525, 0.1}, {1, 0, 0}, 3.0);
  m.integrate(g, far);
  m.integrate(g, far);
  EXPECT_EQ(g.state(Cell{50, 30}), Occupancy::kFree);
  EXPECT_EQ(count(g, Occupancy::kOccupied), 0);
  // Looking down, no return (a dark floor): clears only up to where it meets the floor, 1 m.
  const RangeRay down = ray({0.525, 0.525, 0.1}, {1, 0, -0.1}, 0, false);
  m.integrate(g, down);
  m.integrate(g, down);
  EXPECT_EQ(g.state(Cell{30, 10}), Occupancy::kFree);
  EXPECT_EQ(g.state(Cell{31, 10}), Occupancy::kUnknown);
}

TEST(Mapper, NonFiniteInputsIgnoredAndCounted) {
  OccupancyGrid g = empty_grid();
  Mapper m({});
  m.integrate(g, ray({NAN, 2.5, 0.1}, {1, 0, 0}, 1.0));
  m.integrate(g, {{0.5, 2.5, 0.1}, {NAN, 0, 0}, 1.0, true});
  m.integrate(g, ray({0.5, 2.5, 0.1}, {1, 0, 0}, NAN));
  m.integrate(g, ray({0.5, 2.5, 0.1}, {1, 0, 0}, INFINITY));
  m.integrate(g, {{0.5, 2.5, 0.1}, {0, 0, 0}, 1.0, true});
  EXPECT_EQ(m.rejected(), 5U);
  EXPECT_EQ(g.revision(), 0U);
}

TEST(Mapper, RejectsBadParams) {
  MapperParams p;
  p.max_range_m = 0.01;
  EXPECT_THROW(Mapper{p}, std::invalid_argument);
  p = {};
  p.ceiling_m = NAN;
  EXPECT_THROW(Mapper{p}, std::invalid_argument);
}

TEST(Mapper, IntegrateDoesNotAllocate) {
  OccupancyGrid g(GridInfo{0.05, -10, -10, 400, 400});
  Mapper m({});
  const long before = ascento::testing::allocations();
  for (int k = 0; k < 800; ++k) {
    const double a = 0.01 * k;
    m.integrate(g, ray({0.1 * std::cos(a), 0.1 * std::sin(a), 0.1},
                       {std::cos(a), std::sin(a), -0.02 * (k % 5)}, 0.3 + 0.002 * k, k % 7 != 0));
  }
  EXPECT_EQ(ascento::testing::allocations() - before, 0);
  EXPECT_GT(g.revision(), 0U);
}

}  // namespace
}  // namespace ascento::planner
