// Discrete-time algebraic Riccati equation (paper IV-A):
//   S = F' S F - F' S G (R + G' S G)^-1 G' S F + Q,   K = (R + G' S G)^-1 G' S F,
// solved by the structure-preserving doubling algorithm (SDA; Chu, Fan, Lin 2005), which
// converges quadratically and needs no eigenvalue ordering. Configure-time only (allocates).
#pragma once

#include <Eigen/Core>

#include <string>

namespace ascento::lqr {

struct DareResult {
  Eigen::MatrixXd S;        // stabilising solution, symmetric positive semi-definite
  Eigen::MatrixXd K;        // optimal gain, u = -K x
  double residual_rel = 0;  // ||F'SF - S - F'SG(R+G'SG)^-1 G'SF + Q||_F / max(1, ||S||_F)
  int iterations = 0;
};

// Throws std::invalid_argument for mismatched sizes, non-finite entries, a Q that is not
// symmetric positive semi-definite or an R that is not symmetric positive definite, and
// std::runtime_error if the doubling does not converge (e.g. (F, G) not stabilisable) or the
// result's residual exceeds `max_residual_rel`.
DareResult solve_dare(const Eigen::MatrixXd& F, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q,
                      const Eigen::MatrixXd& R, double max_residual_rel = 1e-9);

// The relative residual of a candidate S (as in DareResult::residual_rel).
double dare_residual(const Eigen::MatrixXd& F, const Eigen::MatrixXd& G, const Eigen::MatrixXd& Q,
                     const Eigen::MatrixXd& R, const Eigen::MatrixXd& S);

}  // namespace ascento::lqr
