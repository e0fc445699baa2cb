#include "ascento/planner/frontier.hpp"

#include <algorithm>
#include <cstdint>
#include <limits>

#include "ascento/planner/astar.hpp"

namespace ascento::planner {
namespace {

// An int index (never negative here) as a container subscript.
constexpr std::size_t sz(int k) { return static_cast<std::size_t>(k); }

}  // namespace

std::vector<Frontier> find_frontiers(const OccupancyGrid& grid, const Costmap& costmap,
                                     const Eigen::Vector2d& robot, int min_cells) {
  std::vector<Frontier> out;
  const GridInfo& info = grid.info();
  const int w = info.width, h = info.height;
  if (costmap.info().width != w || costmap.info().height != h) return out;
  const std::vector<int> reachable = reachable_components(costmap, robot);
  if (reachable.empty()) return out;

  const auto unknown = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < w && j < h && grid.state(Cell{i, j}) == Occupancy::kUnknown;
  };
  const auto n = sz(w) * sz(h);
  // 1: a frontier cell not yet clustered; 0 otherwise.
  std::vector<std::uint8_t> frontier(n, 0);
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      if (grid.state(Cell{i, j}) == Occupancy::kFree &&
          (unknown(i + 1, j) || unknown(i - 1, j) || unknown(i, j + 1) || unknown(i, j - 1))) {
        frontier[sz(j * w + i)] = 1;
      }
    }
  }
  std::vector<int> cluster;
  for (std::size_t seed = 0; seed < n; ++seed) {
    if (!frontier[seed]) continue;
    cluster.clear();
    cluster.push_back(static_cast<int>(seed));
    frontier[seed] = 0;
    Eigen::Vector2d sum = Eigen::Vector2d::Zero();
    for (std::size_t k = 0; k < cluster.size(); ++k) {
      const int i = cluster[k] % w, j = cluster[k] / w;
      sum += grid.centre(Cell{i, j});
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          const int a = i + di, b = j + dj;
          if (a < 0 || b < 0 || a >= w || b >= h) continue;
          const auto m = sz(b * w + a);
          if (!frontier[m]) continue;
          frontier[m] = 0;
          cluster.push_back(static_cast<int>(m));
        }
      }
    }
    if (static_cast<int>(cluster.size()) < min_cells) continue;
    Frontier f;
    f.cells = static_cast<int>(cluster.size());
    f.centroid = sum / static_cast<double>(cluster.size());
    double best = std::numeric_limits<double>::infinity();
    int best_cell = -1;
    for (const int c : cluster) {  // equal distances: the lower index
      const Cell cell{c % w, c / w};
      if (!costmap.traversable(cell) ||
          !std::binary_search(reachable.begin(), reachable.end(), costmap.component(cell))) {
        continue;
      }
      const double d = (grid.centre(cell) - f.centroid).squaredNorm();
      if (d < best || (d == best && c < best_cell)) {
        best = d;
        best_cell = c;
      }
    }
    if (best_cell < 0) continue;
    f.target = grid.centre(Cell{best_cell % w, best_cell / w});
    f.distance_m = (f.target - robot).norm();
    out.push_back(f);
  }
  std::sort(out.begin(), out.end(), [](const Frontier& a, const Frontier& b) {
    if (a.distance_m != b.distance_m) return a.distance_m < b.distance_m;
    if (a.target.x() != b.target.x()) return a.target.x() < b.target.x();
    return a.target.y() < b.target.y();
  });
  return out;
}

}  // namespace ascento::planner
