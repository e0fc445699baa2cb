// The wheeled inverted pendulum: energy, linearisation, open-loop poles and discretisation.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <cstdio>

#include "ascento/model/linearize.hpp"
#include "ascento/model/pendulum.hpp"
#include "test_config.hpp"

namespace ascento::model {
namespace {

class Pendulum : public ::testing::Test {
 protected:
  RobotParams robot = testing::load_robot();
  LegKinematics legs = make_leg_kinematics(robot);
};

TEST_F(Pendulum, SubstituteBodyComesFromTheLegConfiguration) {
  double prev_l = 0;
  for (double h : schedule_heights(0.31, 0.66, 10)) {
    const PendulumParams p = make_pendulum(robot, legs, h);
    EXPECT_NEAR(p.height_m, h, 1e-9);
    EXPECT_NEAR(p.mass_kg, robot.total_mass_kg - 2 * robot.wheel_mass_kg, 0.11);
    // The linkage keeps the CoM over the axle: equilibrium tilt within 1.5 degrees.
    EXPECT_LT(std::abs(p.theta_eq()), 1.5 * M_PI / 180) << h;
    // Raising the legs raises the CoM above the axle by about the same amount.
    EXPECT_GT(p.com_distance_m, prev_l);
    if (prev_l > 0) {
      EXPECT_NEAR(p.com_distance_m - prev_l, 0.35 / 9, 0.01);
    }
    prev_l = p.com_distance_m;
    EXPECT_GT(p.inertia_kg_m2(1, 1), robot.body_inertia_kg_m2.y());
  }
}

TEST_F(Pendulum, EnergyIsConservedWithoutTorqueAndDamping) {
  for (double h : {0.31, 0.48, 0.66}) {
    PendulumParams p = make_pendulum(robot, legs, h);
    p.wheel_damping_nm_s_rad = 0;
    Vector6 x;
    x << 0.3, 0.0, 0.0, -0.5, 0.4, 0.9;  // tilted, pitching back, rolling and turning
    const double e0 = energy(p, x);
    double worst = 0;
    const double dt = 2e-4;
    for (int k = 0; k < 5000; ++k) {  // 1 s: the body falls through large angles
      x = rk4_step(p, x, Vector2::Zero(), dt);
      worst = std::max(worst, std::abs(energy(p, x) - e0));
    }
    EXPECT_GT(std::abs(x(0)), 1.0) << "the unactuated pendulum should have fallen";
    EXPECT_LT(worst, 1e-7 * std::abs(e0)) << "h = " << h;
    // With damping on, energy can only go down.
    PendulumParams pd = p;
    pd.wheel_damping_nm_s_rad = 0.05;
    Vector6 y;
    y << 0.3, 0.0, 0.0, -0.5, 0.4, 0.9;
    double prev = energy(pd, y);
    for (int k = 0; k < 2000; ++k) {
      y = rk4_step(pd, y, Vector2::Zero(), dt);
      const double e = energy(pd, y);
      EXPECT_LE(e, prev + 1e-9);
      prev = e;
    }
  }
}

TEST_F(Pendulum, TorqueDoesTheWorkItShould) {
  // Power balance: dE/dt = sum over wheels of u_i * (relative wheel speed).
  PendulumParams p = make_pendulum(robot, legs, 0.5);
  p.wheel_damping_nm_s_rad = 0;
  Vector6 x;
  x << 0.1, 0.0, 0.0, 0.2, -0.3, 0.5;
  const Vector2 u(1.2, -0.7);
  const double dt = 1e-6;
  const Vector6 x1 = rk4_step(p, x, u, dt);
  const double de = (energy(p, x1) - energy(p, x)) / dt;
  const double r = p.wheel_radius_m, b = p.track_width_m;
  const double rel_l = (x(4) - 0.5 * b * x(5)) / r - x(3);
  const double rel_r = (x(4) + 0.5 * b * x(5)) / r - x(3);
  EXPECT_NEAR(de, u(0) * rel_l + u(1) * rel_r, 1e-4);
}

TEST_F(Pendulum, LinearisationMatchesFiniteDifferencesOfTheNonlinearModel) {
  for (double h : {0.31, 0.40, 0.52, 0.66}) {
    const PendulumParams p = make_pendulum(robot, legs, h);
    const LinearModel lm = linearize(p);
    Vector6 rest = Vector6::Zero();
    rest(0) = p.theta_eq();
    ASSERT_LT(dynamics(p, rest, Vector2::Zero()).norm(), 1e-12) << "rest must be an equilibrium";
    // Map of the LQR state entries into X = [theta, s, gamma, theta_dot, v, omega].
    const int idx[4] = {0, 3, 4, 5};
    const double e = 1e-6;
    for (int j = 0; j < 4; ++j) {
      Vector6 a = rest, b = rest;
      a(idx[j]) -= e;
      b(idx[j]) += e;
      const Vector6 d =
          (dynamics(p, b, Vector2::Zero()) - dynamics(p, a, Vector2::Zero())) / (2 * e);
      for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(lm.A(i, j), d(idx[i]), 1e-6 * (1 + std::abs(lm.A(i, j)))) << i << "," << j;
      }
    }
    for (int j = 0; j < 2; ++j) {
      Vector2 ua = Vector2::Zero(), ub = Vector2::Zero();
      ua(j) = -e;
      ub(j) = e;
      const Vector6 d = (dynamics(p, rest, ub) - dynamics(p, rest, ua)) / (2 * e);
      for (int i = 0; i < 4; ++i) {
        EXPECT_NEAR(lm.B(i, j), d(idx[i]), 1e-6 * (1 + std::abs(lm.B(i, j)))) << i << "," << j;
      }
    }
  }
}

TEST_F(Pendulum, OpenLoopHasOneUnstablePoleThatSlowsWithHeight) {
  double prev = 1e9;
  for (double h : {0.31, 0.485, 0.66}) {
    PendulumParams p = make_pendulum(robot, legs, h);
    const LinearModel lm = linearize(p);
    const Eigen::Vector4cd ev = lm.A.eigenvalues();
    int unstable = 0;
    double pole = 0;
    for (int i = 0; i < 4; ++i) {
      if (ev(i).real() > 1e-6) {
        ++unstable;
        pole = ev(i).real();
      }
    }
    EXPECT_EQ(unstable, 1) << "h = " << h;
    // Without damping the pole is sqrt(M g l m_ss / det) (2x2 pitch/forward block), closed form.
    p.wheel_damping_nm_s_rad = 0;
    const Matrix3 m = mass_matrix(p, Vector3(p.theta_eq(), 0, 0));
    const double det = m(0, 0) * m(1, 1) - m(0, 1) * m(0, 1);
    const double expected =
        std::sqrt(p.mass_kg * p.gravity_m_s2 * p.com_distance_m * m(1, 1) / det);
    const Eigen::Vector4cd ev0 = linearize(p).A.eigenvalues();
    double pole0 = 0;
    for (int i = 0; i < 4; ++i) pole0 = std::max(pole0, ev0(i).real());
    EXPECT_NEAR(pole0, expected, 1e-9 * expected);
    std::printf("open-loop unstable pole at h = %.3f m: %.3f 1/s (undamped %.3f, l = %.3f m)\n", h,
                pole, pole0, p.com_distance_m);
    EXPECT_LT(pole, prev);
    prev = pole;
  }
}

TEST_F(Pendulum, ZeroOrderHoldIsExact) {
  const LinearModel lm = linearize(make_pendulum(robot, legs, 0.45));
  const DiscreteModel dm = discretize_zoh(lm.A, lm.B, 1e-3);
  Vector4 x0(0.05, -0.2, 0.3, 0.1);
  const Eigen::Vector2d u(0.8, -0.3);
  // Reference: the continuous system integrated with many RK4 substeps under the held input.
  Vector4 x = x0;
  const int n = 200;
  const double h = 1e-3 / n;
  auto f = [&](const Vector4& s) -> Vector4 { return lm.A * s + lm.B * u; };
  for (int k = 0; k < n; ++k) {
    const Vector4 k1 = f(x), k2 = f(x + 0.5 * h * k1), k3 = f(x + 0.5 * h * k2), k4 = f(x + h * k3);
    x += h / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
  }
  EXPECT_LT((dm.F * x0 + dm.G * u - x).norm(), 1e-13);
  EXPECT_THROW(discretize_zoh(lm.A, lm.B, 0.0), std::invalid_argument);
}

}  // namespace
}  // namespace ascento::model
