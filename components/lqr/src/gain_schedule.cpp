#include "ascento/lqr/gain_schedule.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include "ascento/lqr/dare.hpp"
#include "ascento/model/pendulum.hpp"

namespace ascento::lqr {

double closed_loop_spectral_radius(const model::DiscreteModel& d, const Matrix24& K) {
  const Matrix4 cl = d.F - d.G * K;
  return cl.eigenvalues().cwiseAbs().maxCoeff();
}

Eigen::Vector2d accel_feedforward(const model::LinearModel& m) {
  // Both wheels the same torque u, at rest (the damping terms in v are the integral's job);
  // theta_dot = theta_dd = 0 (a steady lean) and v_dot = a = 1:
  //   A(1,0) dtheta + (B(1,0) + B(1,1)) u = 0
  //   A(2,0) dtheta + (B(2,0) + B(2,1)) u = 1
  Eigen::Matrix2d lhs;
  lhs << m.A(1, 0), m.B(1, 0) + m.B(1, 1), m.A(2, 0), m.B(2, 0) + m.B(2, 1);
  const Eigen::FullPivLU<Eigen::Matrix2d> lu(lhs);
  if (!lu.isInvertible()) {
    throw std::runtime_error("accel_feedforward: the model has no steady lean for an acceleration");
  }
  return lu.solve(Eigen::Vector2d(0.0, 1.0));
}

void augment_with_integral(const model::DiscreteModel& d, Eigen::MatrixXd& F5,
                           Eigen::MatrixXd& G5) {
  F5 = Eigen::MatrixXd::Zero(5, 5);
  F5.topLeftCorner<4, 4>() = d.F;
  // p[k+1] = p[k] + T (v[k] - v_ref): the controller's own rectangle rule, so the design is
  // exact for the integrator it runs (v is the third state).
  F5(4, 2) = d.dt_s;
  F5(4, 4) = 1.0;
  G5 = Eigen::MatrixXd::Zero(5, 2);
  G5.topRows<4>() = d.G;
}

double closed_loop_spectral_radius(const model::DiscreteModel& d, const Matrix24& K,
                                   const Eigen::Vector2d& K_position) {
  Eigen::MatrixXd F5, G5;
  augment_with_integral(d, F5, G5);
  Eigen::MatrixXd K5(2, 5);
  K5 << K, K_position;
  const Eigen::MatrixXd cl = F5 - G5 * K5;
  return cl.eigenvalues().cwiseAbs().maxCoeff();
}

GainSchedule GainSchedule::design(const model::RobotParams& robot, const model::LegKinematics& legs,
                                  const LqrConfig& config) {
  GainSchedule s;
  s.h_min_ = robot.height_min_m;
  s.h_max_ = robot.height_max_m;
  s.period_s_ = config.period_s;
  const auto heights = model::schedule_heights(s.h_min_, s.h_max_, config.heights);
  s.step_ = heights[1] - heights[0];
  // The paper's four-state design (K_plain), and with integral action its own augmented design
  // (K, K_position) from the integral section's weights.
  const auto diag_q = [](const LqrWeights& w) {
    return Matrix4(Vector4(w.q_theta, w.q_theta_dot, w.q_v, w.q_omega).asDiagonal());
  };
  const auto diag_r = [](const LqrWeights& w) {
    return Eigen::Matrix2d(Eigen::Vector2d(w.r_left, w.r_right).asDiagonal());
  };
  const Matrix4 Q_plain = diag_q(config.weights);
  const Eigen::Matrix2d R_plain = diag_r(config.weights);
  s.integral_ = config.integral.enabled;
  const LqrWeights& wi = config.integral.weights;
  for (double h : heights) {
    GainPoint g;
    g.height_m = h;
    const model::PendulumParams p = model::make_pendulum(robot, legs, h);
    g.theta_eq_rad = p.theta_eq();
    g.continuous = model::linearize(p);
    g.discrete = model::discretize_zoh(g.continuous.A, g.continuous.B, config.period_s);
    const DareResult plain = solve_dare(g.discrete.F, g.discrete.G, Q_plain, R_plain);
    g.K_plain = plain.K;
    Eigen::MatrixXd F = g.discrete.F, G = g.discrete.G;
    g.Q = Q_plain;
    g.R = R_plain;
    DareResult r = plain;
    if (s.integral_) {
      augment_with_integral(g.discrete, F, G);
      g.Q = diag_q(wi);
      g.q_position = wi.q_position;
      g.R = diag_r(wi);
      Eigen::MatrixXd Q5 = Eigen::MatrixXd::Zero(5, 5);
      Q5.topLeftCorner<4, 4>() = g.Q;
      Q5(4, 4) = wi.q_position;
      r = solve_dare(F, G, Q5, g.R);
      if (!(closed_loop_spectral_radius(g.discrete, g.K_plain) < 1.0)) {
        std::ostringstream os;
        os << "LQR design (without the integral) at h = " << h << " m is not stabilising";
        throw std::runtime_error(os.str());
      }
    }
    g.S = r.S;
    g.K = r.K.leftCols<4>();
    if (s.integral_) g.K_position = r.K.col(4);
    g.dare_residual_rel = r.residual_rel;
    g.dare_iterations = r.iterations;
    const Eigen::MatrixXd cl = F - G * r.K;
    g.closed_loop_eigenvalues = cl.eigenvalues();
    g.accel_feedforward = accel_feedforward(g.continuous);
    const double rho = g.closed_loop_eigenvalues.cwiseAbs().maxCoeff();
    if (!(rho < 1.0)) {
      std::ostringstream os;
      os << "LQR design at h = " << h << " m is not stabilising (spectral radius " << rho << ")";
      throw std::runtime_error(os.str());
    }
    s.points_.push_back(g);
  }
  s.theta_eq_table_.resize(kThetaEqSamples);
  for (int i = 0; i < kThetaEqSamples; ++i) {
    const double h = s.h_min_ + (s.h_max_ - s.h_min_) * i / (kThetaEqSamples - 1);
    s.theta_eq_table_[i] = model::make_pendulum(robot, legs, h).theta_eq();
  }
  return s;
}

void GainSchedule::interpolate(double h, Matrix24& K, double& theta_eq) const noexcept {
  Eigen::Vector2d k_position;
  Eigen::Vector2d feedforward;
  interpolate(h, K, k_position, feedforward, theta_eq);
}

void GainSchedule::bracket(double h, int& i, double& a) const noexcept {
  if (!std::isfinite(h)) h = 0.5 * (h_min_ + h_max_);
  const int n = static_cast<int>(points_.size());
  const double t = std::clamp((h - h_min_) / step_, 0.0, static_cast<double>(n - 1));
  i = std::min(static_cast<int>(t), n - 2);
  a = t - i;
}

void GainSchedule::interpolate_plain(double h, Matrix24& K) const noexcept {
  int i = 0;
  double a = 0;
  bracket(h, i, a);
  K = (1 - a) * points_[i].K_plain + a * points_[i + 1].K_plain;
}

void GainSchedule::interpolate(double h, Matrix24& K, Eigen::Vector2d& K_position,
                               Eigen::Vector2d& feedforward, double& theta_eq) const noexcept {
  if (!std::isfinite(h)) h = 0.5 * (h_min_ + h_max_);
  int i = 0;
  double a = 0;
  bracket(h, i, a);
  K = (1 - a) * points_[i].K + a * points_[i + 1].K;
  K_position = (1 - a) * points_[i].K_position + a * points_[i + 1].K_position;
  feedforward = (1 - a) * points_[i].accel_feedforward + a * points_[i + 1].accel_feedforward;
  const int m = static_cast<int>(theta_eq_table_.size());
  const double tt =
      std::clamp((h - h_min_) / (h_max_ - h_min_) * (m - 1), 0.0, static_cast<double>(m - 1));
  const int j = std::min(static_cast<int>(tt), m - 2);
  const double b = tt - j;
  theta_eq = (1 - b) * theta_eq_table_[j] + b * theta_eq_table_[j + 1];
}

}  // namespace ascento::lqr
