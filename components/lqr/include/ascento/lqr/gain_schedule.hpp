// Gains of the stabilising LQR at equally spaced leg heights, designed at configure time, and
// their linear interpolation on the estimated height (paper IV-A).
#pragma once

#include <Eigen/Core>

#include <vector>

#include "ascento/lqr/lqr_config.hpp"
#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/linearize.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::lqr {

using model::Matrix24;
using model::Matrix4;
using model::Matrix42;
using model::Vector4;

// The design at one height.
struct GainPoint {
  double height_m = 0;
  double theta_eq_rad = 0;        // upright equilibrium tilt at this height
  model::LinearModel continuous;  // A, B
  model::DiscreteModel discrete;  // F, G at the control period
  Matrix4 Q = Matrix4::Zero();
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  Matrix4 S = Matrix4::Zero();               // DARE solution
  Matrix24 K = Matrix24::Zero();             // u = -K x
  Eigen::Vector4cd closed_loop_eigenvalues;  // of F - G K (discrete)
  double dare_residual_rel = 0;
  int dare_iterations = 0;
};

class GainSchedule {
 public:
  // Linearises, discretises and solves the DARE at config.heights heights over the robot's
  // height range. Throws std::runtime_error / std::invalid_argument if a design fails (bad
  // weights, DARE not converging, a closed loop with spectral radius >= 1).
  static GainSchedule design(const model::RobotParams& robot, const model::LegKinematics& legs,
                             const LqrConfig& config);

  // K(h), linear between the two neighbouring design heights, and theta_eq(h), linear in a finer
  // table (kThetaEqSamples points: the equilibrium tilt follows the wheel line's few-mm wiggle,
  // which ten points would miss by ~1.5 mrad, a steady speed error); both held constant outside
  // the range. A non-finite h is treated as the middle of the range (the caller reports
  // the bad input). noexcept, no allocation.
  void interpolate(double height_m, Matrix24& K, double& theta_eq_rad) const noexcept;

  const std::vector<GainPoint>& points() const noexcept { return points_; }
  static constexpr int kThetaEqSamples = 141;

  double height_min() const noexcept { return h_min_; }
  double height_max() const noexcept { return h_max_; }
  double period_s() const noexcept { return period_s_; }

 private:
  std::vector<GainPoint> points_;
  std::vector<double> theta_eq_table_;
  double h_min_ = 0, h_max_ = 0, step_ = 0, period_s_ = 0;
};

// Spectral radius of F - G K.
double closed_loop_spectral_radius(const model::DiscreteModel& d, const Matrix24& K);

}  // namespace ascento::lqr
