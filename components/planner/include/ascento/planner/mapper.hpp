// Range rays (the ToF sensors' zones, in the world frame through the estimator's pose) into the
// occupancy grid. The floor is the plane z = 0 of the world frame; the grid is its map.
#pragma once

#include <Eigen/Core>
#include <cstdint>

#include "ascento/planner/grid.hpp"

namespace ascento::planner {

struct RangeRay {
  Eigen::Vector3d origin_w = Eigen::Vector3d::Zero();      // the sensor, m, world frame
  Eigen::Vector3d direction_w = Eigen::Vector3d::UnitX();  // unit (normalised if not)
  double range_m = 0;                                      // along direction_w
  bool valid = false;  // false: no return within the sensor's range
};

struct MapperParams {
  double max_range_m = 2.0;      // a valid return farther than this counts as no return
  double floor_margin_m = 0.04;  // an end point at z <= this is a floor return
  double ceiling_m = 0.8;        // a return above this height is ignored (the robot passes under)
  double min_range_m = 0.05;     // a valid return nearer than this is ignored (sensor noise)
};

class Mapper {
 public:
  // Throws std::invalid_argument naming the field for a non-finite value, min_range_m < 0,
  // max_range_m <= min_range_m, floor_margin_m < 0 or ceiling_m <= floor_margin_m.
  explicit Mapper(MapperParams params);

  // Integrates one ray; returns the number of cells whose Occupancy changed. Does not allocate.
  // - No return (invalid, or farther than max_range_m), or a floor return: the cells along the
  //   ray's horizontal projection are cleared up to where the ray meets the floor, the end point
  //   or max_range_m, whichever comes first (a ray looking down clears only up to the floor).
  // - A return above floor_margin_m and up to ceiling_m: clears up to the end point and hits
  //   its cell.
  // - A return above ceiling_m or nearer than min_range_m: no effect (counted in ignored()).
  // - A non-finite origin, direction or (valid) range, or a zero direction: no effect (counted
  //   in rejected()).
  int integrate(OccupancyGrid& grid, const RangeRay& ray);

  const MapperParams& params() const { return params_; }
  std::uint64_t rejected() const { return rejected_; }
  std::uint64_t floor_returns() const { return floor_returns_; }
  std::uint64_t ignored() const { return ignored_; }

 private:
  MapperParams params_;
  std::uint64_t rejected_ = 0, floor_returns_ = 0, ignored_ = 0;
};

}  // namespace ascento::planner
