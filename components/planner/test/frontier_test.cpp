// Frontiers: a half-explored room has them on the border of the known half, a closed, fully
// known room has none, and unreachable or small clusters are left out.
#include <gtest/gtest.h>

#include "ascento/planner/frontier.hpp"
#include "planner_test_util.hpp"

namespace ascento::planner {
namespace {

using testing::fill;

// A 6 x 4 m room (walls known all round) of which only x < 3 m has been seen.
OccupancyGrid half_known_room() {
  OccupancyGrid g(GridInfo{0.05, 0, 0, 120, 80});
  fill(g, 0, 0, 3.0, 4, Occupancy::kFree);
  fill(g, 0, 0, 6, 0.05, Occupancy::kOccupied);
  fill(g, 0, 3.95, 6, 4, Occupancy::kOccupied);
  fill(g, 0, 0, 0.05, 4, Occupancy::kOccupied);
  fill(g, 5.95, 0, 6, 4, Occupancy::kOccupied);
  return g;
}

TEST(Frontier, HalfKnownRoomHasFrontiersAtTheBoundary) {
  const OccupancyGrid g = half_known_room();
  const Costmap m = testing::costmap_of(g);
  const Eigen::Vector2d robot(1.0, 2.0);
  const std::vector<Frontier> f = find_frontiers(g, m, robot, 5);
  ASSERT_EQ(f.size(), 1U);
  // The last known column (centres at x = 2.975) along the room's inner height.
  EXPECT_NEAR(f[0].centroid.x(), 2.975, 1e-9);
  EXPECT_NEAR(f[0].centroid.y(), 2.0, 0.03);
  EXPECT_EQ(f[0].cells, 78);
  EXPECT_NEAR(f[0].target.x(), 2.975, 1e-9);
  EXPECT_NEAR(f[0].target.y(), 2.0, 0.03);
  const Cell t = *g.cell_at(f[0].target.x(), f[0].target.y());
  EXPECT_TRUE(m.traversable(t));
  EXPECT_TRUE(m.connected(*g.cell_at(robot.x(), robot.y()), t));
  EXPECT_NEAR(f[0].distance_m, (f[0].target - robot).norm(), 1e-12);
}

TEST(Frontier, SortedByDistanceAndFiltered) {
  OccupancyGrid g = half_known_room();
  // A small seen pocket (2 x 2 cells) in the unknown half: below min_cells = 5.
  fill(g, 5.0, 1.9, 5.1, 2.0, Occupancy::kFree);
  // A walled-in area, half seen: its frontier cannot be reached from the robot.
  fill(g, 4.0, 2.5, 5.5, 3.5, Occupancy::kOccupied);
  fill(g, 4.1, 2.6, 5.4, 3.4, Occupancy::kUnknown);
  fill(g, 4.1, 2.6, 4.6, 3.4, Occupancy::kFree);
  const Costmap m = testing::costmap_of(g);
  const auto in_pocket = [](const Frontier& f) {
    return (f.centroid - Eigen::Vector2d(5.05, 1.95)).norm() < 0.1;
  };
  const auto walled_in = [](const Frontier& f) {
    return f.centroid.x() > 4.0 && f.centroid.x() < 5.5 && f.centroid.y() > 2.5 &&
           f.centroid.y() < 3.5;
  };
  const std::vector<Frontier> big = find_frontiers(g, m, {1.0, 2.0}, 5);
  ASSERT_EQ(big.size(), 1U);
  EXPECT_NEAR(big[0].centroid.x(), 2.975, 1e-9);
  const std::vector<Frontier> all = find_frontiers(g, m, {1.0, 2.0}, 1);
  ASSERT_EQ(all.size(), 2U);
  EXPECT_LE(all[0].distance_m, all[1].distance_m);
  EXPECT_NEAR(all[0].centroid.x(), 2.975, 1e-9);  // the nearer one first
  EXPECT_TRUE(in_pocket(all[1]));
  EXPECT_EQ(all[1].cells, 4);
  for (const Frontier& f : all) EXPECT_FALSE(walled_in(f));
}

TEST(Frontier, ClosedFullyKnownRoomHasNone) {
  const OccupancyGrid g = testing::walled(5, 4);
  const Costmap m = testing::costmap_of(g);
  EXPECT_TRUE(find_frontiers(g, m, {2.5, 2.0}, 1).empty());
}

TEST(Frontier, RobotOutsideTheMapOrInAWallFindsNone) {
  const OccupancyGrid g = half_known_room();
  const Costmap m = testing::costmap_of(g);
  EXPECT_TRUE(find_frontiers(g, m, {-1.0, 2.0}, 1).empty());
  EXPECT_TRUE(find_frontiers(g, m, {0.02, 2.0}, 1).empty());  // in the wall
  // Near the wall (inscribed): the escape reaches the room, so the frontier is found.
  EXPECT_EQ(find_frontiers(g, m, {0.15, 2.0}, 1).size(), 1U);
}

}  // namespace
}  // namespace ascento::planner
