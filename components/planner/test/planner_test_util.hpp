// Grids drawn for the planner's tests, and a robot that follows the navigator's references.
#pragma once

#include <cmath>

#include "ascento/data/estimate.hpp"
#include "ascento/data/operator.hpp"
#include "ascento/planner/costmap.hpp"
#include "ascento/planner/grid.hpp"

namespace ascento::planner::testing {

// Sets every cell whose centre lies in [x0, x1] x [y0, y1] (m).
inline void fill(OccupancyGrid& g, double x0, double y0, double x1, double y1, Occupancy o) {
  const GridInfo& in = g.info();
  for (int j = 0; j < in.height; ++j) {
    for (int i = 0; i < in.width; ++i) {
      const Eigen::Vector2d c = g.centre(Cell{i, j});
      if (c.x() >= x0 && c.x() <= x1 && c.y() >= y0 && c.y() <= y1) g.set(Cell{i, j}, o);
    }
  }
}

// A known, free w x h m area at `res` with an occupied border one cell thick.
inline OccupancyGrid walled(double w_m, double h_m, double res = 0.05) {
  OccupancyGrid g(GridInfo{res, 0, 0, static_cast<int>(std::lround(w_m / res)),
                           static_cast<int>(std::lround(h_m / res))});
  fill(g, 0, 0, w_m, h_m, Occupancy::kFree);
  fill(g, 0, 0, w_m, res, Occupancy::kOccupied);
  fill(g, 0, h_m - res, w_m, h_m, Occupancy::kOccupied);
  fill(g, 0, 0, res, h_m, Occupancy::kOccupied);
  fill(g, w_m - res, 0, w_m, h_m, Occupancy::kOccupied);
  return g;
}

// The 10 m x 8 m room of the tests and the benchmark: walls, an inner wall with a door, boxes.
inline OccupancyGrid room() {
  OccupancyGrid g = walled(10, 8);
  fill(g, 4.0, 0, 4.2, 5.5, Occupancy::kOccupied);    // inner wall, door above y = 5.5
  fill(g, 1.5, 2.0, 2.3, 2.8, Occupancy::kOccupied);  // boxes
  fill(g, 6.0, 1.0, 7.0, 2.0, Occupancy::kOccupied);
  fill(g, 6.5, 4.5, 7.5, 5.2, Occupancy::kOccupied);
  fill(g, 8.0, 6.0, 8.6, 7.99, Occupancy::kOccupied);
  return g;
}

inline Costmap costmap_of(const OccupancyGrid& g, CostmapParams p = {}) {
  Costmap m(p);
  m.update(g);
  return m;
}

// A robot that follows v and omega with a first-order lag (the LQR's, about 0.3 s), on the
// navigator's own pose: enough to close the loop of the follower (tests and the benchmark).
struct Unicycle {
  double x = 0, y = 0, yaw = 0, v = 0, omega = 0;
  void step(double v_ref, double omega_ref, double dt) {
    const double a = dt / 0.3;
    v += a * (v_ref - v);
    omega += a * (omega_ref - omega);
    x += v * std::cos(yaw) * dt;
    y += v * std::sin(yaw) * dt;
    yaw += omega * dt;
  }
  void step(const data::OperatorCommand& c, double dt) { step(c.v_m_s, c.omega_rad_s, dt); }
  data::StateEstimate estimate(std::int64_t t) const {
    data::StateEstimate e;
    e.header.stamp_ns = t;
    e.x_m = x;
    e.y_m = y;
    e.gamma_rad = yaw;
    e.v_m_s = v;
    e.omega_rad_s = omega;
    e.h_m = 0.45;
    e.hip_position_rad = {0.6, 0.6};
    return e;
  }
};

}  // namespace ascento::planner::testing
