#include "ascento/model/linearize.hpp"

#include <unsupported/Eigen/MatrixFunctions>

#include <stdexcept>

namespace ascento::model {

LinearModel linearize(const PendulumParams& p) {
  const double M = p.mass_kg, l = p.com_distance_m, r = p.wheel_radius_m, g = p.gravity_m_s2;
  const double b = p.track_width_m, d = p.wheel_damping_nm_s_rad;
  const Matrix3 m = mass_matrix(p, Vector3(p.theta_eq(), 0, 0));
  // Linear parts of the forcing at rest (tilt from vertical zero, so cos = 1, sin = delta).
  // Columns: [dtheta, theta_dot, v, omega | u_l, u_r].
  Eigen::Matrix<double, 3, 6> df = Eigen::Matrix<double, 3, 6>::Zero();
  // Damping torques on each wheel: -d (v/r -+ b w/(2r) - theta_dot); their sum -d (2v/r - 2td).
  df(0, 0) = M * g * l;
  df(0, 1) = -2 * d;  // -(tl + tr) with tl + tr = ... + 2 d td
  df(0, 2) = 2 * d / r;
  df(1, 1) = 2 * d / r;
  df(1, 2) = -2 * d / (r * r);
  df(2, 3) = -0.5 * b / r * d * b / r;
  df(0, 4) = df(0, 5) = -1;
  df(1, 4) = df(1, 5) = 1 / r;
  df(2, 4) = -0.5 * b / r;
  df(2, 5) = 0.5 * b / r;
  const Eigen::Matrix<double, 3, 6> acc = m.inverse() * df;  // [theta_dd; v_dot; omega_dot]
  LinearModel lm;
  lm.height_m = p.height_m;
  lm.theta_eq_rad = p.theta_eq();
  lm.A(0, 1) = 1;
  lm.A.row(1) = acc.row(0).head<4>();
  lm.A.row(2) = acc.row(1).head<4>();
  lm.A.row(3) = acc.row(2).head<4>();
  lm.B.row(1) = acc.row(0).tail<2>();
  lm.B.row(2) = acc.row(1).tail<2>();
  lm.B.row(3) = acc.row(2).tail<2>();
  return lm;
}

DiscreteModel discretize_zoh(const Matrix4& A, const Matrix42& B, double dt) {
  if (!(dt > 0)) throw std::invalid_argument("discretize_zoh: dt must be > 0");
  Eigen::Matrix<double, 6, 6> aug = Eigen::Matrix<double, 6, 6>::Zero();
  aug.topLeftCorner<4, 4>() = A * dt;
  aug.topRightCorner<4, 2>() = B * dt;
  // Pade approximation with scaling and squaring (Eigen's matrix exponential).
  const Eigen::Matrix<double, 6, 6> e = aug.exp();
  DiscreteModel dm;
  dm.dt_s = dt;
  dm.F = e.topLeftCorner<4, 4>();
  dm.G = e.topRightCorner<4, 2>();
  return dm;
}

std::vector<double> schedule_heights(double h_min, double h_max, int n) {
  if (n < 2) throw std::invalid_argument("schedule_heights: need at least 2 heights");
  if (!(h_max > h_min)) throw std::invalid_argument("schedule_heights: h_max must be > h_min");
  std::vector<double> h(n);
  for (int i = 0; i < n; ++i) h[i] = h_min + (h_max - h_min) * i / (n - 1);
  h.back() = h_max;
  return h;
}

}  // namespace ascento::model
