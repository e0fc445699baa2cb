// The DARE solver: residual, agreement with an independent solution, and input checks.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "ascento/lqr/dare.hpp"
#include "ascento/model/linearize.hpp"
#include "ascento/model/pendulum.hpp"
#include "lqr_test_config.hpp"

namespace ascento::lqr {
namespace {

using Eigen::MatrixXd;

// Independent reference: the finite-horizon Riccati recursion run until it stops changing.
// Linear convergence, so slow at 1 kHz, but it shares no code with the doubling.
MatrixXd riccati_recursion(const MatrixXd& F, const MatrixXd& G, const MatrixXd& Q,
                           const MatrixXd& R, int max_steps) {
  MatrixXd S = Q;
  for (int k = 0; k < max_steps; ++k) {
    const MatrixXd gs = G.transpose() * S;
    MatrixXd next =
        F.transpose() * S * F - F.transpose() * S * G * (R + gs * G).inverse() * gs * F + Q;
    if ((next - S).norm() < 1e-14 * next.norm()) return next;
    S = 0.5 * (next + next.transpose());
  }
  return S;
}

struct Plant {
  MatrixXd F, G, Q, R;
};

Plant robot_plant(double h) {
  const auto c = testing::load_configs();
  const auto legs = model::make_leg_kinematics(c.robot);
  const auto lm = model::linearize(model::make_pendulum(c.robot, legs, h));
  const auto dm = model::discretize_zoh(lm.A, lm.B, c.lqr.period_s);
  const auto& w = c.lqr.weights;
  Plant p{dm.F, dm.G, Eigen::Vector4d(w.q_theta, w.q_theta_dot, w.q_v, w.q_omega).asDiagonal(),
          Eigen::Vector2d(w.r_left, w.r_right).asDiagonal()};
  return p;
}

TEST(Dare, ResidualIsBelow1e9RelativeAndGainMatchesTheRiccatiRecursion) {
  for (double h : {0.31, 0.66}) {
    const Plant p = robot_plant(h);
    const DareResult r = solve_dare(p.F, p.G, p.Q, p.R);
    EXPECT_LT(r.residual_rel, 1e-9);
    EXPECT_LT(dare_residual(p.F, p.G, p.Q, p.R, r.S), 1e-9);
    EXPECT_LT(r.iterations, 40) << "doubling should converge in a few dozen steps";
    const MatrixXd S_ref = riccati_recursion(p.F, p.G, p.Q, p.R, 2000000);
    EXPECT_LT((r.S - S_ref).norm() / S_ref.norm(), 1e-7);
    const MatrixXd gs = p.G.transpose() * S_ref;
    const MatrixXd K_ref = (p.R + gs * p.G).inverse() * gs * p.F;
    EXPECT_LT((r.K - K_ref).norm() / K_ref.norm(), 1e-7);
    std::printf("h = %.2f m: %d doubling steps, residual %.2e, K = [%s]\n", h, r.iterations,
                r.residual_rel, [&] {
                  static char buf[256];
                  std::snprintf(buf, sizeof buf, "%.3f %.3f %.3f %.3f; %.3f %.3f %.3f %.3f",
                                r.K(0, 0), r.K(0, 1), r.K(0, 2), r.K(0, 3), r.K(1, 0), r.K(1, 1),
                                r.K(1, 2), r.K(1, 3));
                  return buf;
                }());
  }
}

TEST(Dare, ScalarCaseHasTheClosedFormSolution) {
  // x+ = a x + b u: S solves b^2 S^2 + (r (1 - a^2) - q b^2) S - q r = 0.
  const double a = 1.2, b = 0.5, q = 2.0, r = 0.7;
  MatrixXd F(1, 1), G(1, 1), Q(1, 1), R(1, 1);
  F << a;
  G << b;
  Q << q;
  R << r;
  const double B = r * (1 - a * a) - q * b * b;
  const double S = (-B + std::sqrt(B * B + 4 * b * b * q * r)) / (2 * b * b);
  const DareResult res = solve_dare(F, G, Q, R);
  EXPECT_NEAR(res.S(0, 0), S, 1e-12 * S);
  EXPECT_NEAR(res.K(0, 0), b * S * a / (r + b * b * S), 1e-12);
  EXPECT_LT(std::abs(a - b * res.K(0, 0)), 1.0);
}

TEST(Dare, RejectsBadWeightsAndUnstabilisablePlants) {
  const Plant p = robot_plant(0.5);
  MatrixXd R_bad = p.R;
  R_bad(1, 1) = 0;
  EXPECT_THROW(solve_dare(p.F, p.G, p.Q, R_bad), std::invalid_argument);
  R_bad(1, 1) = -1;
  EXPECT_THROW(solve_dare(p.F, p.G, p.Q, R_bad), std::invalid_argument);
  MatrixXd Q_bad = p.Q;
  Q_bad(0, 0) = -1;
  EXPECT_THROW(solve_dare(p.F, p.G, Q_bad, p.R), std::invalid_argument);
  MatrixXd F_nan = p.F;
  F_nan(0, 0) = std::nan("");
  EXPECT_THROW(solve_dare(F_nan, p.G, p.Q, p.R), std::invalid_argument);
  EXPECT_THROW(solve_dare(p.F, p.G.topRows(3), p.Q, p.R), std::invalid_argument);
  // An unstable mode the input cannot reach.
  MatrixXd F(2, 2), G(2, 1), Q = MatrixXd::Identity(2, 2), R = MatrixXd::Identity(1, 1);
  F << 1.5, 0, 0, 0.5;
  G << 0, 1;
  EXPECT_THROW(solve_dare(F, G, Q, R), std::runtime_error);
}

}  // namespace
}  // namespace ascento::lqr
