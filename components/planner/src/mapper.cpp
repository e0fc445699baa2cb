#include "ascento/planner/mapper.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

namespace ascento::planner {
namespace {

void require(bool ok, const char* field, const std::string& reason) {
  if (!ok) throw std::invalid_argument(std::string(field) + ": " + reason);
}

}  // namespace

Mapper::Mapper(MapperParams params) : params_(params) {
  const MapperParams& p = params;
  require(std::isfinite(p.min_range_m) && p.min_range_m >= 0, "min_range_m",
          "must be finite and >= 0");
  require(std::isfinite(p.max_range_m) && p.max_range_m > p.min_range_m, "max_range_m",
          "must be finite and > min_range_m");
  require(std::isfinite(p.floor_margin_m) && p.floor_margin_m >= 0, "floor_margin_m",
          "must be finite and >= 0");
  require(std::isfinite(p.ceiling_m) && p.ceiling_m > p.floor_margin_m, "ceiling_m",
          "must be finite and > floor_margin_m");
}

int Mapper::integrate(OccupancyGrid& grid, const RangeRay& ray) {
  const double norm = ray.direction_w.norm();
  if (!ray.origin_w.allFinite() || !std::isfinite(norm) || norm < 1e-9 ||
      (ray.valid && !std::isfinite(ray.range_m))) {
    ++rejected_;
    return 0;
  }
  const Eigen::Vector3d d = ray.direction_w / norm;
  const Eigen::Vector3d& o = ray.origin_w;
  // Where the ray meets the floor (z = 0), if it looks down.
  const double to_floor =
      d.z() < 0 ? std::max(0.0, o.z() / -d.z()) : std::numeric_limits<double>::infinity();
  const bool returned = ray.valid && ray.range_m <= params_.max_range_m;
  double clear_to = std::min(params_.max_range_m, to_floor);
  bool hit = false;
  if (returned) {
    if (ray.range_m < params_.min_range_m) {
      ++ignored_;
      return 0;
    }
    const double z = o.z() + ray.range_m * d.z();
    if (z <= params_.floor_margin_m) {
      ++floor_returns_;
      clear_to = std::min(ray.range_m, to_floor);
    } else if (z > params_.ceiling_m) {
      ++ignored_;
      return 0;
    } else {
      clear_to = ray.range_m;
      hit = true;
    }
  }
  const Eigen::Vector3d end = o + clear_to * d;
  return grid.integrate_ray(o.head<2>(), end.head<2>(), hit);
}

}  // namespace ascento::planner
