#include "ascento/lqr/dare.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace ascento::lqr {

using Eigen::MatrixXd;

double dare_residual(const MatrixXd& F, const MatrixXd& G, const MatrixXd& Q, const MatrixXd& R,
                     const MatrixXd& S) {
  const MatrixXd gs = G.transpose() * S;
  const MatrixXd res =
      F.transpose() * S * F - S - F.transpose() * S * G * (R + gs * G).ldlt().solve(gs * F) + Q;
  return res.norm() / std::max(1.0, S.norm());
}

DareResult solve_dare(const MatrixXd& F, const MatrixXd& G, const MatrixXd& Q, const MatrixXd& R,
                      double max_residual_rel) {
  const auto n = F.rows(), m = G.cols();
  if (F.cols() != n || G.rows() != n || Q.rows() != n || Q.cols() != n || R.rows() != m ||
      R.cols() != m) {
    throw std::invalid_argument(
        "solve_dare: matrix sizes do not match (F n x n, G n x m, Q n x n, R m x m)");
  }
  if (!F.allFinite() || !G.allFinite() || !Q.allFinite() || !R.allFinite()) {
    throw std::invalid_argument("solve_dare: non-finite entry in F, G, Q or R");
  }
  if ((Q - Q.transpose()).norm() > 1e-12 * std::max(1.0, Q.norm()) ||
      Q.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff() <
          -1e-12 * std::max(1.0, Q.norm())) {
    throw std::invalid_argument("solve_dare: Q must be symmetric positive semi-definite");
  }
  Eigen::LLT<MatrixXd> rllt(R);
  if ((R - R.transpose()).norm() > 1e-12 * std::max(1.0, R.norm()) ||
      rllt.info() != Eigen::Success) {
    throw std::invalid_argument("solve_dare: R must be symmetric positive definite");
  }
  // SDA: A_{k+1} = A W^-1 A, G_{k+1} = G + A W^-1 G A', H_{k+1} = H + A' H W^-1 A, W = I + G H;
  // H_k converges to S. Doubling: after k steps the horizon is 2^k.
  MatrixXd a = F;
  MatrixXd g = G * rllt.solve(G.transpose());
  MatrixXd h = Q;
  const MatrixXd eye = MatrixXd::Identity(n, n);
  DareResult out;
  bool converged = false;
  for (int k = 0; k < 100; ++k) {
    const Eigen::PartialPivLU<MatrixXd> w(eye + g * h);
    const MatrixXd wa = w.solve(a);
    const MatrixXd wg = w.solve(g);
    const MatrixXd h_next = h + a.transpose() * h * wa;
    g = g + a * wg * a.transpose();
    a = a * wa;
    g = 0.5 * (g + g.transpose());
    const double change = (h_next - h).norm();
    h = 0.5 * (h_next + h_next.transpose());
    out.iterations = k + 1;
    if (!h.allFinite()) break;
    if (change <= 1e-15 * std::max(1.0, h.norm())) {
      converged = true;
      break;
    }
  }
  if (!converged) {
    throw std::runtime_error(
        "solve_dare: doubling did not converge (is (F, G) stabilisable and (F, Q) detectable?)");
  }
  out.S = h;
  const MatrixXd gs = G.transpose() * h;
  out.K = (R + gs * G).ldlt().solve(gs * F);
  out.residual_rel = dare_residual(F, G, Q, R, h);
  if (!(out.residual_rel <= max_residual_rel)) {
    std::ostringstream os;
    os << "solve_dare: relative residual " << out.residual_rel << " above " << max_residual_rel;
    throw std::runtime_error(os.str());
  }
  return out;
}

}  // namespace ascento::lqr
