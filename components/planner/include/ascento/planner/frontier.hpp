// Frontiers for exploration: the borders between known free space and unknown cells, the places
// to drive to next to see more.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ascento/planner/costmap.hpp"
#include "ascento/planner/grid.hpp"

namespace ascento::planner {

struct Frontier {
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // mean of its cells' centres, m
  Eigen::Vector2d target = Eigen::Vector2d::Zero();    // its reachable cell nearest the centroid
  int cells = 0;                                       // frontier cells in the cluster
  double distance_m = 0;  // straight-line distance robot -> target (not a path length)
};

// The frontier cells (free cells with an unknown 4-neighbour inside the grid) clustered
// 8-connected. Kept: clusters of at least min_cells cells with a target, a cell of the cluster
// that is traversable and reachable from the robot (reachable_components in astar.hpp, so a
// robot in the inscribed band still finds frontiers). Sorted by distance_m, then by target x
// and y. `costmap` must have been updated from `grid` (same size; else the result is empty).
std::vector<Frontier> find_frontiers(const OccupancyGrid& grid, const Costmap& costmap,
                                     const Eigen::Vector2d& robot, int min_cells);

}  // namespace ascento::planner
