// The costmap the planner searches: the grid's obstacles and the keep-out zones, inflated by
// the robot's radius, with a distance-based cost gradient around them (nav2 costmap_2d's
// values), and the connected components of the cells the robot's centre may occupy.
#pragma once

#include <cstdint>
#include <vector>

#include "ascento/planner/grid.hpp"

namespace ascento::planner {

// Cell costs, as nav2's costmap_2d.
inline constexpr std::uint8_t kFreeSpace = 0;
inline constexpr std::uint8_t kMaxNonObstacle = 252;  // the top of the gradient
inline constexpr std::uint8_t kInscribed = 253;       // the robot's centre here touches an obstacle
inline constexpr std::uint8_t kLethal = 254;          // an occupied or keep-out cell
inline constexpr std::uint8_t kNoInformation = 255;   // unknown, when allow_unknown is false

struct CostmapParams {
  double inscribed_radius_m = 0.25;  // the robot's radius: closer to an obstacle is kInscribed
  double inflation_radius_m = 0.6;   // the gradient ends here (cost 0 beyond)
  double cost_scaling = 6.0;         // 1/m: cost = 252 exp(-cost_scaling (d - inscribed))
  bool allow_unknown = true;         // unknown cells traversable (at unknown_cost, or more
                                     // near obstacles); else kNoInformation
  std::uint8_t unknown_cost = 0;     // 0..252
};

// An axis-aligned rectangle (m, world frame) the robot's centre must stay out of: every cell
// that overlaps its interior is lethal (and inflated like an obstacle).
struct KeepOut {
  double min_x_m = 0, min_y_m = 0, max_x_m = 0, max_y_m = 0;
};

class Costmap {
 public:
  // Throws std::invalid_argument naming the field for a non-finite value, inscribed_radius_m
  // <= 0, inflation_radius_m < inscribed_radius_m, cost_scaling <= 0, or unknown_cost > 252
  // with allow_unknown.
  explicit Costmap(CostmapParams params);

  // Replaces the keep-out zones (used from the next update). Throws std::invalid_argument for a
  // non-finite bound or min > max.
  void set_keep_out(std::vector<KeepOut> zones);
  const std::vector<KeepOut>& keep_out() const { return keep_out_; }

  // Rebuilds from the grid: the exact Euclidean distance (Felzenszwalb-Huttenlocher) from each
  // cell's centre to the nearest lethal cell's centre, the costs, then the connected components
  // of the traversable cells under the planner's motion rule (8-connected; a diagonal step only
  // where both cells beside it are traversable). Allocates only when the grid's size changes;
  // about 3.5 ms for 400 x 400 cells (bench_planner).
  void update(const OccupancyGrid& grid);

  // The grid info of the last update (width = height = 0 before the first).
  const GridInfo& info() const { return info_; }
  const CostmapParams& params() const { return params_; }
  bool contains(Cell c) const {
    return c.i >= 0 && c.j >= 0 && c.i < info_.width && c.j < info_.height;
  }
  int index(Cell c) const { return c.j * info_.width + c.i; }

  // For cells inside the map (contains(c)); no check.
  std::uint8_t cost(Cell c) const { return cost_[static_cast<std::size_t>(index(c))]; }
  // cost < kInscribed: the robot's centre may be here.
  bool traversable(Cell c) const { return cost(c) < kInscribed; }
  // All costs, row-major (index j * width + i).
  const std::vector<std::uint8_t>& costs() const { return cost_; }
  // Distance (m) from the cell's centre to the nearest lethal cell's centre; +inf if none.
  double obstacle_distance_m(Cell c) const;
  // The component of a traversable cell (0, 1, ...), -1 for one that is not traversable.
  int component(Cell c) const { return label_[static_cast<std::size_t>(index(c))]; }
  // Both cells inside, traversable and in the same component: a path exists. O(1).
  bool connected(Cell a, Cell b) const;
  int components() const { return components_; }
  // The grid revision of the last update.
  std::uint64_t grid_revision() const { return grid_revision_; }

 private:
  void resize(const GridInfo& info);
  void distance_transform();
  void label_components();

  CostmapParams params_;
  std::vector<KeepOut> keep_out_;
  GridInfo info_{0.05, 0, 0, 0, 0};
  std::vector<std::uint8_t> cost_;
  std::vector<float> dist2_;  // squared distance in cells^2
  std::vector<int> label_;
  std::vector<std::uint8_t> cost_of_d2_;  // cost by squared distance (cells^2) inside inflation
  // Scratch of the distance transform and the labelling.
  std::vector<double> column_, f_, z_;
  std::vector<int> v_, queue_;
  int components_ = 0;
  std::uint64_t grid_revision_ = 0;
};

}  // namespace ascento::planner
