// The planner's occupancy grid: a 2-D grid of log odds in the floor plane (the world frame's x-y
// plane, z up), fed by range rays and read by the costmap, the frontiers and the map publisher.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <optional>
#include <vector>

namespace ascento::planner {

// The grid's geometry. Cell (i, j): i along x (column), j along y (row); cell (0, 0) has its
// lower-left corner at the origin; the centre of (i, j) is origin + (i + 0.5, j + 0.5) *
// resolution; the cell's index in row-major storage is j * width + i.
struct GridInfo {
  double resolution_m = 0.05;  // cell side, m
  double origin_x_m = 0, origin_y_m = 0;
  int width = 0, height = 0;  // cells along x and along y
};

struct Cell {
  int i = 0, j = 0;
  bool operator==(const Cell&) const = default;
};

enum class Occupancy : std::uint8_t { kUnknown, kFree, kOccupied };

// Log odds (natural log of p / (1 - p)) of a cell being occupied. A cell starts at 0 (unknown);
// a hit adds `hit`, a miss adds `miss`, clamped to [min, max]; the cell is occupied above
// `occupied_above`, free below `free_below`, unknown between. The defaults need two misses to
// call a cell free and one hit to call it occupied (an obstacle wins over a few missed
// returns), and 4 to 9 opposite readings to flip a settled cell.
struct LogOddsParams {
  float hit = 0.85f, miss = -0.4f, min = -2.0f, max = 3.5f, occupied_above = 0.6f,
        free_below = -0.6f;
};

class OccupancyGrid {
 public:
  // Throws std::invalid_argument naming the field (resolution_m, origin_x_m, origin_y_m, width,
  // height, or a LogOddsParams field) for a non-positive or non-finite size, a non-finite
  // origin, more than 2^26 cells, or log odds params that are not finite or not ordered as
  // min <= free_below < occupied_above <= max, miss < 0 < hit.
  explicit OccupancyGrid(GridInfo info, LogOddsParams params = {});

  const GridInfo& info() const { return info_; }
  const LogOddsParams& params() const { return params_; }

  bool contains(Cell c) const {
    return c.i >= 0 && c.j >= 0 && c.i < info_.width && c.j < info_.height;
  }
  // Row-major index of a cell inside the grid (j * width + i).
  int index(Cell c) const { return c.j * info_.width + c.i; }
  // The cell holding the point (x, y) in m; nullopt outside the grid or for a non-finite point.
  std::optional<Cell> cell_at(double x, double y) const;
  Eigen::Vector2d centre(Cell c) const;

  // For a cell inside the grid (contains(c)); no check.
  float log_odds(Cell c) const { return log_odds_[static_cast<std::size_t>(index(c))]; }
  Occupancy state(Cell c) const { return classify(log_odds(c)); }
  // Sets the log odds to max (occupied), min (free) or 0 (unknown). Cells outside: ignored.
  void set(Cell c, Occupancy o);

  // A range ray in the grid's plane (m, world frame): every cell the segment from `from` to `to`
  // passes through (Amanatides-Woo traversal) gets a miss, except the end cell (the one holding
  // `to`), which gets a hit when `hit` and a miss otherwise. The part of the segment outside the
  // grid is clipped off (an end outside the grid gets no hit). Non-finite points: no effect.
  // Returns the number of cells whose Occupancy changed. Does not allocate.
  int integrate_ray(const Eigen::Vector2d& from, const Eigen::Vector2d& to, bool hit);

  // Tiles for publication: the grid cut into kTileCells x kTileCells cells (the last row and
  // column of tiles may be partial). A tile is dirty when the Occupancy of any of its cells
  // changed since the last take_dirty_tiles.
  static constexpr int kTileCells = 32;
  int tiles_x() const { return tiles_x_; }
  int tiles_y() const { return tiles_y_; }
  // Appends the indices (ty * tiles_x + tx) of the dirty tiles, ascending, and clears the flags.
  void take_dirty_tiles(std::vector<int>& out);
  void mark_all_dirty();

  // The number of Occupancy changes so far (a costmap rebuilds when it moved).
  std::uint64_t revision() const { return revision_; }

 private:
  Occupancy classify(float l) const {
    return l > params_.occupied_above ? Occupancy::kOccupied
           : l < params_.free_below   ? Occupancy::kFree
                                      : Occupancy::kUnknown;
  }
  // Adds `delta` to the cell's log odds (clamped); true if its Occupancy changed.
  bool apply(int i, int j, float delta);
  // Sets the cell's log odds; true if its Occupancy changed.
  bool assign(int i, int j, float value);

  GridInfo info_;
  LogOddsParams params_;
  std::vector<float> log_odds_;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<std::uint8_t> dirty_;
  std::uint64_t revision_ = 0;
};

}  // namespace ascento::planner
