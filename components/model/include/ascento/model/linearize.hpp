// Linearisation of the wheeled inverted pendulum about upright rest, and exact zero-order-hold
// discretisation (paper III-C, IV-A).
//
// LQR state x = [theta - theta_eq, theta_dot, v, omega] (rad, rad/s, m/s, rad/s), input
// u = [left, right] wheel torque (Nm). Continuous model x' = A x + B u at rest (theta = theta_eq,
// velocities zero, u = 0); discrete model x[k+1] = F x[k] + G u[k] with u held over dt.
#pragma once

#include <Eigen/Core>

#include <vector>

#include "ascento/model/pendulum.hpp"

namespace ascento::model {

using Matrix4 = Eigen::Matrix4d;
using Matrix42 = Eigen::Matrix<double, 4, 2>;
using Matrix24 = Eigen::Matrix<double, 2, 4>;
using Vector4 = Eigen::Vector4d;

struct LinearModel {
  double height_m = 0;
  double theta_eq_rad = 0;  // the tilt the state's first entry is measured from
  Matrix4 A = Matrix4::Zero();
  Matrix42 B = Matrix42::Zero();
};

struct DiscreteModel {
  double dt_s = 0;
  Matrix4 F = Matrix4::Zero();
  Matrix42 G = Matrix42::Zero();
};

// Analytic Jacobians of dynamics() at rest, for x = [theta - theta_eq, theta_dot, v, omega].
LinearModel linearize(const PendulumParams& p);

// Exact ZOH: [F G; 0 I] = expm([A B; 0 0] dt). Throws std::invalid_argument if dt <= 0.
DiscreteModel discretize_zoh(const Matrix4& A, const Matrix42& B, double dt_s);

// n equally spaced heights from h_min to h_max inclusive (n >= 2; throws otherwise).
std::vector<double> schedule_heights(double h_min_m, double h_max_m, int n);

// LQR state from the full pendulum state X = [theta, s, gamma, theta_dot, v, omega].
inline Vector4 lqr_state(const Vector6& x, double theta_eq_rad) noexcept {
  return Vector4(x(0) - theta_eq_rad, x(3), x(4), x(5));
}

}  // namespace ascento::model
