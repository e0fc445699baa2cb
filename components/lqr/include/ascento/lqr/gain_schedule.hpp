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

// The design at one height. With integral action (weights.q_position > 0) the design state is
// augmented by p = integral of (v - v_ref) dt, discretised as the controller integrates it,
// p[k+1] = p[k] + T (v[k] - v_ref): F5 = [F 0; T e_v' 1], G5 = [G; 0], Q5 = diag(Q, q_position);
// u = -K x - K_position p. Without it, K_position is zero and the matrices are 4 x 4.
struct GainPoint {
  double height_m = 0;
  double theta_eq_rad = 0;        // upright equilibrium tilt at this height
  model::LinearModel continuous;  // A, B
  model::DiscreteModel discrete;  // F, G at the control period
  Matrix4 Q = Matrix4::Zero();
  double q_position = 0;  // weight on p (0: no integral action)
  Eigen::Matrix2d R = Eigen::Matrix2d::Zero();
  Eigen::MatrixXd S;                                     // DARE solution (4 x 4 or 5 x 5)
  Matrix24 K = Matrix24::Zero();                         // state part: u = -K x - K_position p
  Eigen::Vector2d K_position = Eigen::Vector2d::Zero();  // Nm/m, per wheel, on p
  // The four-state design with the same Q and R (no integral state; equal to K without integral
  // action): used while the integral is not running (jumping), where the wheels may be in the
  // air and the integral design's stiffer speed loop would spin the body with them.
  Matrix24 K_plain = Matrix24::Zero();
  Eigen::VectorXcd closed_loop_eigenvalues;  // of F - G K (discrete, 4 or 5)
  // Acceleration feed-forward of the continuous model at rest: the tilt from theta_eq (rad) and
  // the torque per wheel (Nm) that accelerate the robot at 1 m/s^2 with a steady lean
  // (theta_dot = theta_dd = 0): [dtheta; u] = accel_feedforward a.
  Eigen::Vector2d accel_feedforward = Eigen::Vector2d::Zero();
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
  // The same with the gain on the integral state and the reference feed-forward, interpolated
  // like K.
  void interpolate(double height_m, Matrix24& K, Eigen::Vector2d& K_position,
                   Eigen::Vector2d& accel_feedforward, double& theta_eq_rad) const noexcept;
  // K_plain(h), interpolated like K.
  void interpolate_plain(double height_m, Matrix24& K) const noexcept;
  // True if the design has integral action (weights.q_position > 0).
  bool has_integral() const noexcept { return integral_; }

  const std::vector<GainPoint>& points() const noexcept { return points_; }
  static constexpr int kThetaEqSamples = 141;

  double height_min() const noexcept { return h_min_; }
  double height_max() const noexcept { return h_max_; }
  double period_s() const noexcept { return period_s_; }

 private:
  // The design point i below h and the fraction a of the way to i + 1 (h clamped to the range,
  // a non-finite h taken as the range's middle).
  void bracket(double h, int& i, double& a) const noexcept;
  std::vector<GainPoint> points_;
  std::vector<double> theta_eq_table_;
  double h_min_ = 0, h_max_ = 0, step_ = 0, period_s_ = 0;
  bool integral_ = false;
};

// Spectral radius of F - G K.
double closed_loop_spectral_radius(const model::DiscreteModel& d, const Matrix24& K);

// GainPoint::accel_feedforward of a continuous model. Throws std::runtime_error if the model has
// no steady lean for an acceleration (singular).
Eigen::Vector2d accel_feedforward(const model::LinearModel& m);
// Spectral radius of the loop with integral action: F5 - G5 [K K_position], F5 and G5 built from
// d as in GainPoint (p integrated over d.dt_s).
double closed_loop_spectral_radius(const model::DiscreteModel& d, const Matrix24& K,
                                   const Eigen::Vector2d& K_position);

// The augmented discrete model [F 0; T e_v' 1], [G; 0] of GainPoint (T = d.dt_s).
void augment_with_integral(const model::DiscreteModel& d, Eigen::MatrixXd& F5, Eigen::MatrixXd& G5);

}  // namespace ascento::lqr
