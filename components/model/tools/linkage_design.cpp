// ascento_linkage_design: optimises the six geometric parameters of the leg linkage (and the hip
// angle range that spans the height range) for the least mean squared horizontal deviation of the
// wheel axle from a vertical line through the centre of mass, as in paper II-A. Prints the result
// as a YAML fragment for config/robot.yaml (section robot.linkage) and the achieved figures.
//
// Usage: ascento_linkage_design [--h-min M] [--h-max M] [--wheel-radius M] [--line-x M]
//                               [--pivot-box-x M] [--pivot-box-z M] [--restarts N]
//                               [--branch +1|-1] [--min-ratio M/RAD] [--max-ratio M/RAD]
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <random>
#include <string>

#include "ascento/model/leg_kinematics.hpp"

namespace {

using ascento::model::LinkageParams;
constexpr int kDim = 8;  // six linkage parameters + hip angle min, max
using Vec = std::array<double, kDim>;

struct Spec {
  double h_min = 0.31, h_max = 0.66, wheel_radius = 0.1, line_x = 0.0;
  double box_x = 0.15, box_z = 0.12;  // the coupler pivot must sit on the body
  // dh/dq window, m/rad. The floor keeps the chain away from singular (locked) poses; the ceiling
  // keeps the hip's leverage: at 40 Nm and 0.35 m/rad a leg still pushes 114 N, more than the
  // robot's weight on it, while 12 rad/s still gives over 2 m/s of extension speed for the jump.
  double min_ratio = 0.12, max_ratio = 0.35;
  int branch = 1;
};

LinkageParams to_linkage(const Vec& v, int branch) {
  LinkageParams l;
  l.thigh_length_m = v[0];
  l.shank_length_m = v[1];
  l.shank_extension_m = v[2];
  l.coupler_length_m = v[3];
  l.coupler_pivot_x_m = v[4];
  l.coupler_pivot_z_m = v[5];
  l.branch = branch;
  return l;
}

struct Figures {
  double cost, rms_dev, max_dev, h_lo, h_hi, min_ratio, max_ratio;
};

Figures evaluate(const Vec& v, const Spec& s) {
  const LinkageParams l = to_linkage(v, s.branch);
  double pen = 0;
  for (int i = 0; i < 4; ++i) {
    if (v[i] < 0.03) pen += 1e3 * (0.03 - v[i]) * (0.03 - v[i]) + 1;
    if (v[i] > 0.45) pen += 1e3 * (v[i] - 0.45) * (v[i] - 0.45) + 1;
  }
  if (std::abs(v[4]) > s.box_x) pen += 1e3 * std::pow(std::abs(v[4]) - s.box_x, 2) + 1;
  if (std::abs(v[5]) > s.box_z) pen += 1e3 * std::pow(std::abs(v[5]) - s.box_z, 2) + 1;
  const double q0 = v[6], q1 = v[7];
  if (!(q1 > q0 + 0.2)) return {1e6 + pen, 0, 0, 0, 0, 0, 0};
  if (q1 - q0 > 2.6) pen += 10 * (q1 - q0 - 2.6);
  constexpr int kN = 80;
  double sum = 0, maxd = 0, rmin = 1e9, rmax = -1e9;
  double prev_h = -1e9;
  for (int i = 0; i <= kN; ++i) {
    const double q = q0 + (q1 - q0) * i / kN;
    const auto p = ascento::model::linkage_pose(l, s.wheel_radius, q);
    if (!p.valid) {
      pen += 10;
      continue;
    }
    const double dev = p.wheel_w.x() - s.line_x;
    sum += dev * dev;
    maxd = std::max(maxd, std::abs(dev));
    if (i > 0) {
      const double ratio = (p.height_m - prev_h) / ((q1 - q0) / kN);
      rmin = std::min(rmin, ratio);
      rmax = std::max(rmax, ratio);
      if (ratio < s.min_ratio) pen += 1e2 * (s.min_ratio - ratio) * (s.min_ratio - ratio) + 1e-3;
      if (ratio > s.max_ratio) pen += 1e2 * (ratio - s.max_ratio) * (ratio - s.max_ratio) + 1e-3;
    }
    prev_h = p.height_m;
    // Transmission at C: the coupler should not line up with the shank (lock-up).
    const Eigen::Vector2d dc = (p.coupler_c - p.pivot_d).normalized();
    const Eigen::Vector2d bc = (p.coupler_c - p.knee_b).normalized();
    const double sin_mu = std::abs(dc.x() * bc.y() - dc.y() * bc.x());
    if (sin_mu < 0.35) pen += 1e-1 * (0.35 - sin_mu);
  }
  const double hl = ascento::model::linkage_pose(l, s.wheel_radius, q0).height_m;
  const double hh = ascento::model::linkage_pose(l, s.wheel_radius, q1).height_m;
  double end = 0;
  if (std::isfinite(hl) && std::isfinite(hh)) {
    end = (hl - s.h_min) * (hl - s.h_min) + (hh - s.h_max) * (hh - s.h_max);
  } else {
    pen += 10;
  }
  const double mse = sum / (kN + 1);
  return {mse + 1e2 * end + pen, std::sqrt(mse), maxd, hl, hh, rmin, rmax};
}

// Nelder-Mead on the cost; restarted from the best point to escape a collapsed simplex.
Vec nelder_mead(Vec x0, const Spec& s, double scale, int iters) {
  std::array<Vec, kDim + 1> p;
  std::array<double, kDim + 1> f;
  auto cost = [&](const Vec& v) { return evaluate(v, s).cost; };
  for (int r = 0; r < 6; ++r) {
    p[0] = x0;
    for (int i = 0; i < kDim; ++i) {
      p[i + 1] = x0;
      p[i + 1][i] += (i >= 6 ? 3 : 1) * scale;
    }
    for (int i = 0; i <= kDim; ++i) f[i] = cost(p[i]);
    for (int it = 0; it < iters; ++it) {
      // Sort by cost.
      for (int i = 0; i <= kDim; ++i)
        for (int j = i + 1; j <= kDim; ++j)
          if (f[j] < f[i]) {
            std::swap(f[i], f[j]);
            std::swap(p[i], p[j]);
          }
      Vec c{};
      for (int i = 0; i < kDim; ++i)
        for (int k = 0; k < kDim; ++k) c[k] += p[i][k] / kDim;
      auto along = [&](double t) {
        Vec v;
        for (int k = 0; k < kDim; ++k) v[k] = c[k] + t * (p[kDim][k] - c[k]);
        return v;
      };
      const Vec xr = along(-1);
      const double fr = cost(xr);
      if (fr < f[0]) {
        const Vec xe = along(-2);
        const double fe = cost(xe);
        if (fe < fr) {
          p[kDim] = xe;
          f[kDim] = fe;
        } else {
          p[kDim] = xr;
          f[kDim] = fr;
        }
      } else if (fr < f[kDim - 1]) {
        p[kDim] = xr;
        f[kDim] = fr;
      } else {
        const Vec xc = along(fr < f[kDim] ? -0.5 : 0.5);
        const double fc = cost(xc);
        if (fc < std::min(fr, f[kDim])) {
          p[kDim] = xc;
          f[kDim] = fc;
        } else {
          for (int i = 1; i <= kDim; ++i) {
            for (int k = 0; k < kDim; ++k) p[i][k] = p[0][k] + 0.5 * (p[i][k] - p[0][k]);
            f[i] = cost(p[i]);
          }
        }
      }
    }
    int best = 0;
    for (int i = 1; i <= kDim; ++i)
      if (f[i] < f[best]) best = i;
    x0 = p[best];
    scale *= 0.5;
  }
  return x0;
}

}  // namespace

int main(int argc, char** argv) {
  Spec s;
  int restarts = 40;
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    const double v = std::atof(argv[i + 1]);
    if (k == "--h-min")
      s.h_min = v;
    else if (k == "--h-max")
      s.h_max = v;
    else if (k == "--wheel-radius")
      s.wheel_radius = v;
    else if (k == "--line-x")
      s.line_x = v;
    else if (k == "--pivot-box-x")
      s.box_x = v;
    else if (k == "--pivot-box-z")
      s.box_z = v;
    else if (k == "--restarts")
      restarts = static_cast<int>(v);
    else if (k == "--branch")
      s.branch = static_cast<int>(v);
    else if (k == "--min-ratio")
      s.min_ratio = v;
    else if (k == "--max-ratio")
      s.max_ratio = v;
    else {
      std::fprintf(stderr, "ascento_linkage_design: unknown option '%s'\n", k.c_str());
      return 2;
    }
  }
  // Multi-start: a fixed seed keeps the tool's output reproducible.
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> len(0.08, 0.35), pos(-1, 1), ang(-1.5, 1.5);
  Vec best{};
  double best_cost = 1e300;
  for (int r = 0; r < restarts; ++r) {
    Vec x{len(rng), len(rng), len(rng), len(rng), s.box_x * pos(rng), s.box_z * pos(rng), 0, 0};
    x[6] = ang(rng);
    x[7] = x[6] + 1.2;
    x = nelder_mead(x, s, 0.03, 1500);
    const double c = evaluate(x, s).cost;
    if (c < best_cost) {
      best_cost = c;
      best = x;
    }
  }
  const Figures fig = evaluate(best, s);
  std::printf(
      "# ascento_linkage_design: rms deviation %.4f m, max %.4f m, h %.4f..%.4f m, "
      "dh/dq %.3f..%.3f m/rad, cost %.3g\n",
      fig.rms_dev, fig.max_dev, fig.h_lo, fig.h_hi, fig.min_ratio, fig.max_ratio, fig.cost);
  std::printf(
      "linkage:\n  thigh_length_m: %.4f\n  shank_length_m: %.4f\n  shank_extension_m: %.4f\n"
      "  coupler_length_m: %.4f\n  coupler_pivot_x_m: %.4f\n  coupler_pivot_z_m: %.4f\n"
      "  branch: %d\nhip_angle_min_rad: %.4f\nhip_angle_max_rad: %.4f\n",
      best[0], best[1], best[2], best[3], best[4], best[5], s.branch, best[6], best[7]);
  return 0;
}
