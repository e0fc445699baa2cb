#include "ascento/lqr/gain_schedule.hpp"

#include <Eigen/Eigenvalues>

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

GainSchedule GainSchedule::design(const model::RobotParams& robot, const model::LegKinematics& legs,
                                  const LqrConfig& config) {
  GainSchedule s;
  s.h_min_ = robot.height_min_m;
  s.h_max_ = robot.height_max_m;
  s.period_s_ = config.period_s;
  const auto heights = model::schedule_heights(s.h_min_, s.h_max_, config.heights);
  s.step_ = heights[1] - heights[0];
  const auto& w = config.weights;
  Matrix4 Q = Vector4(w.q_theta, w.q_theta_dot, w.q_v, w.q_omega).asDiagonal();
  Eigen::Matrix2d R = Eigen::Vector2d(w.r_left, w.r_right).asDiagonal();
  for (double h : heights) {
    GainPoint g;
    g.height_m = h;
    const model::PendulumParams p = model::make_pendulum(robot, legs, h);
    g.theta_eq_rad = p.theta_eq();
    g.continuous = model::linearize(p);
    g.discrete = model::discretize_zoh(g.continuous.A, g.continuous.B, config.period_s);
    g.Q = Q;
    g.R = R;
    const DareResult r = solve_dare(g.discrete.F, g.discrete.G, Q, R);
    g.S = r.S;
    g.K = r.K;
    g.dare_residual_rel = r.residual_rel;
    g.dare_iterations = r.iterations;
    const Matrix4 cl = g.discrete.F - g.discrete.G * g.K;
    g.closed_loop_eigenvalues = cl.eigenvalues();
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
  if (!std::isfinite(h)) h = 0.5 * (h_min_ + h_max_);
  const int n = static_cast<int>(points_.size());
  const double t = std::clamp((h - h_min_) / step_, 0.0, static_cast<double>(n - 1));
  const int i = std::min(static_cast<int>(t), n - 2);
  const double a = t - i;
  K = (1 - a) * points_[i].K + a * points_[i + 1].K;
  const int m = static_cast<int>(theta_eq_table_.size());
  const double tt =
      std::clamp((h - h_min_) / (h_max_ - h_min_) * (m - 1), 0.0, static_cast<double>(m - 1));
  const int j = std::min(static_cast<int>(tt), m - 2);
  const double b = tt - j;
  theta_eq = (1 - b) * theta_eq_table_[j] + b * theta_eq_table_[j + 1];
}

}  // namespace ascento::lqr
