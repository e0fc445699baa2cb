#include "ascento/planner/costmap.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ascento::planner {
namespace {

// An int index (never negative here) as a container subscript.
constexpr std::size_t sz(int k) { return static_cast<std::size_t>(k); }

constexpr double kInf = std::numeric_limits<double>::infinity();

void require(bool ok, const char* field, const std::string& reason) {
  if (!ok) throw std::invalid_argument(std::string(field) + ": " + reason);
}

// The squared distance transform of one line (Felzenszwalb & Huttenlocher 2012): d[q] =
// min_p (q - p)^2 + f[p]. Only finite samples make parabolas, so a line without any obstacle
// stays +inf without inf - inf arithmetic. v (n) and z (n + 1) are scratch.
void transform_line(const double* f, int n, std::ptrdiff_t stride, double* d,
                    std::ptrdiff_t d_stride, int* v, double* z) {
  int k = -1;
  for (int q = 0; q < n; ++q) {
    const double fq = f[q * stride];
    if (fq == kInf) continue;
    if (k < 0) {
      k = 0;
      v[0] = q;
      z[0] = -kInf;
      z[1] = kInf;
      continue;
    }
    double s = 0;
    for (;;) {
      const int p = v[k];
      s = ((fq + static_cast<double>(q) * q) - (f[p * stride] + static_cast<double>(p) * p)) /
          (2.0 * (q - p));
      if (s > z[k]) break;
      --k;  // z[0] is -inf: k never drops below 0
    }
    ++k;
    v[k] = q;
    z[k] = s;
    z[k + 1] = kInf;
  }
  if (k < 0) {
    for (int q = 0; q < n; ++q) d[q * d_stride] = kInf;
    return;
  }
  k = 0;
  for (int q = 0; q < n; ++q) {
    while (z[k + 1] < q) ++k;
    const double dq = q - v[k];
    d[q * d_stride] = dq * dq + f[v[k] * stride];
  }
}

}  // namespace

Costmap::Costmap(CostmapParams params) : params_(params) {
  const CostmapParams& p = params;
  require(std::isfinite(p.inscribed_radius_m) && p.inscribed_radius_m > 0, "inscribed_radius_m",
          "must be finite and > 0");
  require(std::isfinite(p.inflation_radius_m) && p.inflation_radius_m >= p.inscribed_radius_m,
          "inflation_radius_m", "must be finite and >= inscribed_radius_m");
  require(std::isfinite(p.cost_scaling) && p.cost_scaling > 0, "cost_scaling",
          "must be finite and > 0");
  require(
      !p.allow_unknown || p.unknown_cost <= kMaxNonObstacle, "unknown_cost",
      "must be <= 252 with allow_unknown (set allow_unknown false to keep out of unknown cells)");
}

void Costmap::set_keep_out(std::vector<KeepOut> zones) {
  for (const KeepOut& z : zones) {
    require(std::isfinite(z.min_x_m) && std::isfinite(z.min_y_m) && std::isfinite(z.max_x_m) &&
                std::isfinite(z.max_y_m),
            "keep_out", "bounds must be finite");
    require(z.min_x_m <= z.max_x_m && z.min_y_m <= z.max_y_m, "keep_out", "min must be <= max");
  }
  keep_out_ = std::move(zones);
}

double Costmap::obstacle_distance_m(Cell c) const {
  return std::sqrt(static_cast<double>(dist2_[sz(index(c))])) * info_.resolution_m;
}

bool Costmap::connected(Cell a, Cell b) const {
  if (!contains(a) || !contains(b)) return false;
  const int la = component(a);
  return la >= 0 && la == component(b);
}

void Costmap::resize(const GridInfo& info) {
  const bool same_size = info.width == info_.width && info.height == info_.height;
  const bool same_resolution = info.resolution_m == info_.resolution_m && !cost_of_d2_.empty();
  info_ = info;
  if (!same_size) {
    const auto n = sz(info.width) * sz(info.height);
    const auto line = sz(std::max(info.width, info.height));
    cost_.assign(n, 0);
    dist2_.assign(n, 0);
    label_.assign(n, -1);
    column_.assign(n, 0);
    queue_.assign(n, 0);
    f_.assign(line, 0);
    v_.assign(line, 0);
    z_.assign(line + 1, 0);
  }
  if (!same_resolution) {
    // The cost of each squared distance (in cells^2, an integer: the transform is exact) up to
    // the inflation radius: a table instead of an exp() per cell.
    const double r = info.resolution_m;
    const double inscribed2 = std::pow(params_.inscribed_radius_m / r, 2);
    const double inflation2 = std::pow(params_.inflation_radius_m / r, 2);
    const auto top = static_cast<std::size_t>(std::floor(inflation2 * (1 + 1e-12) + 1e-9));
    cost_of_d2_.assign(top + 1, 0);
    for (std::size_t d2 = 0; d2 <= top; ++d2) {
      const double x = static_cast<double>(d2);
      if (d2 == 0) {
        cost_of_d2_[d2] = kLethal;
      } else if (x <= inscribed2 * (1 + 1e-12) + 1e-9) {
        cost_of_d2_[d2] = kInscribed;
      } else {
        const double d = std::sqrt(x) * r;
        cost_of_d2_[d2] = static_cast<std::uint8_t>(
            kMaxNonObstacle * std::exp(-params_.cost_scaling * (d - params_.inscribed_radius_m)));
      }
    }
  }
}

void Costmap::update(const OccupancyGrid& grid) {
  resize(grid.info());
  grid_revision_ = grid.revision();
  const int w = info_.width, h = info_.height;
  const double r = info_.resolution_m;

  // Lethal cells: occupied, or overlapping a keep-out zone's interior (column_ holds f = 0 there,
  // +inf elsewhere, the transform's input).
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      column_[sz(j * w + i)] = grid.state(Cell{i, j}) == Occupancy::kOccupied ? 0 : kInf;
    }
  }
  for (const KeepOut& z : keep_out_) {
    // Cell i spans [i, i + 1) in grid units: it overlaps (a, b) if i + 1 > a and i < b.
    const double ax = (z.min_x_m - info_.origin_x_m) / r, bx = (z.max_x_m - info_.origin_x_m) / r;
    const double ay = (z.min_y_m - info_.origin_y_m) / r, by = (z.max_y_m - info_.origin_y_m) / r;
    // The 1e-9 keeps a bound on a cell border (1.2 m / 0.05 m = 23.999999999999996) from
    // taking in the next cell.
    const auto lo = [](double a, int n) {
      return static_cast<int>(std::clamp(std::floor(a + 1e-9), 0.0, static_cast<double>(n)));
    };
    const auto hi = [](double b, int n) {
      return static_cast<int>(
          std::clamp(std::ceil(b - 1e-9) - 1, -1.0, static_cast<double>(n - 1)));
    };
    const int i0 = lo(ax, w), i1 = hi(bx, w), j0 = lo(ay, h), j1 = hi(by, h);
    for (int j = j0; j <= j1; ++j) {
      for (int i = i0; i <= i1; ++i) column_[sz(j * w + i)] = 0;
    }
  }
  distance_transform();

  const std::size_t top = cost_of_d2_.size() - 1;
  const std::uint8_t unknown = params_.allow_unknown ? params_.unknown_cost : kNoInformation;
  for (int j = 0; j < h; ++j) {
    for (int i = 0; i < w; ++i) {
      const auto k = sz(j * w + i);
      const float d2 = dist2_[k];
      std::uint8_t c =
          d2 <= static_cast<float>(top) ? cost_of_d2_[static_cast<std::size_t>(d2)] : kFreeSpace;
      if (c < kLethal && grid.state(Cell{i, j}) == Occupancy::kUnknown) {
        c = params_.allow_unknown ? std::max(c, unknown) : kNoInformation;
      }
      cost_[k] = c;
    }
  }
  label_components();
}

void Costmap::distance_transform() {
  const int w = info_.width, h = info_.height;
  // Columns (along j) of column_ into f_-lines, written back in place through f_.
  for (int i = 0; i < w; ++i) {
    for (int j = 0; j < h; ++j) f_[sz(j)] = column_[sz(j * w + i)];
    transform_line(f_.data(), h, 1, column_.data() + i, w, v_.data(), z_.data());
  }
  // Rows (along i).
  std::vector<double>& row = f_;
  for (int j = 0; j < h; ++j) {
    const double* in = column_.data() + static_cast<std::ptrdiff_t>(j) * w;
    transform_line(in, w, 1, row.data(), 1, v_.data(), z_.data());
    for (int i = 0; i < w; ++i) {
      dist2_[sz(j * w + i)] = static_cast<float>(row[sz(i)]);
    }
  }
}

void Costmap::label_components() {
  const int w = info_.width, h = info_.height;
  std::fill(label_.begin(), label_.end(), -1);
  components_ = 0;
  const auto free = [&](int i, int j) {
    return i >= 0 && j >= 0 && i < w && j < h && cost_[sz(j * w + i)] < kInscribed;
  };
  for (int start = 0; start < w * h; ++start) {
    if (label_[sz(start)] >= 0 || cost_[sz(start)] >= kInscribed) {
      continue;
    }
    const int label = components_++;
    int head = 0, tail = 0;
    queue_[sz(tail++)] = start;
    label_[sz(start)] = label;
    while (head < tail) {
      const int k = queue_[sz(head++)];
      const int i = k % w, j = k / w;
      for (int dj = -1; dj <= 1; ++dj) {
        for (int di = -1; di <= 1; ++di) {
          if ((di == 0 && dj == 0) || !free(i + di, j + dj)) continue;
          // The planner's rule: no diagonal step past a cell that is not traversable.
          if (di != 0 && dj != 0 && (!free(i + di, j) || !free(i, j + dj))) continue;
          const auto n = sz((j + dj) * w + i + di);
          if (label_[n] >= 0) continue;
          label_[n] = label;
          queue_[sz(tail++)] = static_cast<int>(n);
        }
      }
    }
  }
}

}  // namespace ascento::planner
