// Cell traversal of a segment (Amanatides & Woo 1987), shared by the grid's rays and the
// planner's line-of-sight checks. Internal to the planner core.
#pragma once

#include <cmath>
#include <cstdlib>
#include <limits>
#include <utility>

namespace ascento::planner::detail {

// Visits, in order from the first end to the second, every cell of a width x height grid that
// the segment (x0, y0)-(x1, y1) passes through. Coordinates are in cells relative to the grid's
// origin (a point's x in m minus origin_x_m, divided by the resolution); both ends must lie in
// [0, width] x [0, height] (clip first): an end on the far border counts as the last cell.
// With kCorners, a segment through a cell corner also visits the two cells that touch the
// corner on its sides (a line-of-sight check must not slip between two blocked cells).
// `visit(i, j)` returns false to stop; traverse returns false if it was stopped.
template <bool kCorners, class Visit>
bool traverse(double x0, double y0, double x1, double y1, int width, int height, Visit&& visit) {
  const auto clamp_cell = [](double v, int n) {
    const int c = static_cast<int>(std::floor(v));
    return c < 0 ? 0 : (c >= n ? n - 1 : c);
  };
  int i = clamp_cell(x0, width), j = clamp_cell(y0, height);
  const int i1 = clamp_cell(x1, width), j1 = clamp_cell(y1, height);
  const double dx = x1 - x0, dy = y1 - y0;
  const int sx = i1 > i ? 1 : -1, sy = j1 > j ? 1 : -1;
  int left_x = std::abs(i1 - i), left_y = std::abs(j1 - j);
  constexpr double kInf = std::numeric_limits<double>::infinity();
  // Ray parameter t in [0, 1] at the next x (y) cell border, and its increment per cell.
  const double delta_x = dx != 0 ? 1.0 / std::abs(dx) : kInf;
  const double delta_y = dy != 0 ? 1.0 / std::abs(dy) : kInf;
  double t_x = dx != 0 ? (sx > 0 ? (i + 1 - x0) : (x0 - i)) * delta_x : kInf;
  double t_y = dy != 0 ? (sy > 0 ? (j + 1 - y0) : (y0 - j)) * delta_y : kInf;
  if (!visit(i, j)) return false;
  // The counts, not the t values, decide when to stop: rounding can never walk past the end.
  while (left_x > 0 || left_y > 0) {
    if (left_x > 0 && left_y > 0) {
      const double gap = t_x - t_y;
      if constexpr (kCorners) {
        if (std::abs(gap) <= 1e-9 * (1.0 + std::abs(t_x))) {
          if (!visit(i + sx, j) || !visit(i, j + sy)) return false;
          i += sx;
          j += sy;
          --left_x;
          --left_y;
          t_x += delta_x;
          t_y += delta_y;
          if (!visit(i, j)) return false;
          continue;
        }
      }
      if (gap <= 0) {
        i += sx;
        --left_x;
        t_x += delta_x;
      } else {
        j += sy;
        --left_y;
        t_y += delta_y;
      }
    } else if (left_x > 0) {
      i += sx;
      --left_x;
    } else {
      j += sy;
      --left_y;
    }
    if (!visit(i, j)) return false;
  }
  return true;
}

// Clips the segment p0-p1 (in cells, as above) to [0, width] x [0, height] (Liang-Barsky).
// Returns false if nothing is left; else t0 <= t1 in [0, 1] bound the part inside.
inline bool clip(double x0, double y0, double x1, double y1, int width, int height, double& t0,
                 double& t1) {
  t0 = 0;
  t1 = 1;
  const double d[2] = {x1 - x0, y1 - y0};
  const double lo[2] = {-x0, -y0};                 // p >= 0 side: -x0 <= t d
  const double hi[2] = {width - x0, height - y0};  // t d <= width - x0
  for (int k = 0; k < 2; ++k) {
    if (d[k] == 0) {
      if (lo[k] > 0 || hi[k] < 0) return false;
      continue;
    }
    double a = lo[k] / d[k], b = hi[k] / d[k];
    if (a > b) std::swap(a, b);
    if (a > t0) t0 = a;
    if (b < t1) t1 = b;
    if (t0 > t1) return false;
  }
  return true;
}

}  // namespace ascento::planner::detail
