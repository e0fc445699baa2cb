#include "ascento/planner/grid.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "traverse.hpp"

namespace ascento::planner {
namespace {

// An int index (never negative here) as a container subscript.
constexpr std::size_t sz(int k) { return static_cast<std::size_t>(k); }

void require(bool ok, const char* field, const std::string& reason) {
  if (!ok) throw std::invalid_argument(std::string(field) + ": " + reason);
}

}  // namespace

OccupancyGrid::OccupancyGrid(GridInfo info, LogOddsParams params) : info_(info), params_(params) {
  require(std::isfinite(info.resolution_m) && info.resolution_m > 0, "resolution_m",
          "must be finite and > 0 (got " + std::to_string(info.resolution_m) + ")");
  require(std::isfinite(info.origin_x_m), "origin_x_m", "must be finite");
  require(std::isfinite(info.origin_y_m), "origin_y_m", "must be finite");
  require(info.width > 0, "width", "must be > 0 (got " + std::to_string(info.width) + ")");
  require(info.height > 0, "height", "must be > 0 (got " + std::to_string(info.height) + ")");
  // Indices stay ints and the grid fits a node's memory: 2^26 cells is 6.7 km^2 at 0.05 m.
  require(static_cast<std::int64_t>(info.width) * info.height <= (std::int64_t{1} << 26), "width",
          "width * height must be <= 2^26 cells");
  const LogOddsParams& p = params;
  for (const auto& [v, name] :
       {std::pair{p.hit, "hit"}, std::pair{p.miss, "miss"}, std::pair{p.min, "min"},
        std::pair{p.max, "max"}, std::pair{p.occupied_above, "occupied_above"},
        std::pair{p.free_below, "free_below"}}) {
    require(std::isfinite(v), name, "must be finite");
  }
  require(p.hit > 0, "hit", "must be > 0");
  require(p.miss < 0, "miss", "must be < 0");
  require(p.min <= p.free_below, "free_below", "must be >= min");
  require(p.free_below < 0 && p.occupied_above > 0, "occupied_above",
          "free_below < 0 < occupied_above (0, a cell never seen, must be unknown)");
  require(p.occupied_above <= p.max, "occupied_above", "must be <= max");
  log_odds_.assign(sz(info.width) * sz(info.height), 0.0f);
  tiles_x_ = (info.width + kTileCells - 1) / kTileCells;
  tiles_y_ = (info.height + kTileCells - 1) / kTileCells;
  dirty_.assign(sz(tiles_x_) * sz(tiles_y_), 0);
}

std::optional<Cell> OccupancyGrid::cell_at(double x, double y) const {
  const double gx = (x - info_.origin_x_m) / info_.resolution_m;
  const double gy = (y - info_.origin_y_m) / info_.resolution_m;
  // Also false for NaN.
  if (!(gx >= 0 && gy >= 0 && gx < info_.width && gy < info_.height)) return std::nullopt;
  const Cell c{static_cast<int>(gx), static_cast<int>(gy)};
  if (!contains(c)) return std::nullopt;  // gx just below width rounding up
  return c;
}

Eigen::Vector2d OccupancyGrid::centre(Cell c) const {
  return {info_.origin_x_m + (c.i + 0.5) * info_.resolution_m,
          info_.origin_y_m + (c.j + 0.5) * info_.resolution_m};
}

bool OccupancyGrid::assign(int i, int j, float value) {
  float& l = log_odds_[sz(j * info_.width + i)];
  const Occupancy before = classify(l);
  l = value;
  if (classify(l) == before) return false;
  ++revision_;
  dirty_[sz((j / kTileCells) * tiles_x_ + i / kTileCells)] = 1;
  return true;
}

bool OccupancyGrid::apply(int i, int j, float delta) {
  const float l = log_odds_[sz(j * info_.width + i)];
  return assign(i, j, std::clamp(l + delta, params_.min, params_.max));
}

void OccupancyGrid::set(Cell c, Occupancy o) {
  if (!contains(c)) return;
  assign(c.i, c.j,
         o == Occupancy::kOccupied ? params_.max
         : o == Occupancy::kFree   ? params_.min
                                   : 0.0f);
}

int OccupancyGrid::integrate_ray(const Eigen::Vector2d& from, const Eigen::Vector2d& to, bool hit) {
  if (!from.allFinite() || !to.allFinite()) return 0;
  const double r = info_.resolution_m;
  const double x0 = (from.x() - info_.origin_x_m) / r, y0 = (from.y() - info_.origin_y_m) / r;
  const double x1 = (to.x() - info_.origin_x_m) / r, y1 = (to.y() - info_.origin_y_m) / r;
  double t0 = 0, t1 = 1;
  if (!detail::clip(x0, y0, x1, y1, info_.width, info_.height, t0, t1)) return 0;
  const std::optional<Cell> end = cell_at(to.x(), to.y());
  const bool end_inside = end.has_value() && t1 == 1.0;
  const double dx = x1 - x0, dy = y1 - y0;
  int changed = 0;
  detail::traverse<false>(x0 + t0 * dx, y0 + t0 * dy, x0 + t1 * dx, y0 + t1 * dy, info_.width,
                          info_.height, [&](int i, int j) {
                            if (!(end_inside && i == end->i && j == end->j)) {
                              changed += apply(i, j, params_.miss) ? 1 : 0;
                            }
                            return true;
                          });
  if (end_inside) changed += apply(end->i, end->j, hit ? params_.hit : params_.miss) ? 1 : 0;
  return changed;
}

void OccupancyGrid::take_dirty_tiles(std::vector<int>& out) {
  for (std::size_t k = 0; k < dirty_.size(); ++k) {
    if (dirty_[k]) {
      out.push_back(static_cast<int>(k));
      dirty_[k] = 0;
    }
  }
}

void OccupancyGrid::mark_all_dirty() { std::fill(dirty_.begin(), dirty_.end(), 1); }

}  // namespace ascento::planner
