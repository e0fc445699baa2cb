// Gain schedule, controller update and height controller.
#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>
#include <cmath>

#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/height_controller.hpp"
#include "ascento/lqr/lqr_controller.hpp"
#include "ascento/model/pendulum.hpp"
#include "lqr_test_config.hpp"

namespace ascento::lqr {
namespace {

class Schedule : public ::testing::Test {
 protected:
  testing::Configs c = testing::load_configs();
  model::LegKinematics legs = model::make_leg_kinematics(c.robot);
  GainSchedule schedule = GainSchedule::design(c.robot, legs, c.lqr);
};

TEST_F(Schedule, TenHeightsEquallySpacedEachStableWithSmallResidual) {
  ASSERT_EQ(schedule.points().size(), 10u);
  const double step = (0.66 - 0.31) / 9;
  for (std::size_t i = 0; i < 10; ++i) {
    const GainPoint& g = schedule.points()[i];
    EXPECT_NEAR(g.height_m, 0.31 + step * i, 1e-12);
    EXPECT_LT(g.dare_residual_rel, 1e-9);
    EXPECT_LT(g.closed_loop_eigenvalues.cwiseAbs().maxCoeff(), 1.0);
  }
}

TEST_F(Schedule, InterpolatedGainsStabiliseThePlantAtInBetweenHeights) {
  double worst = 0;
  for (double h = 0.31; h <= 0.66 + 1e-9; h += 0.35 / 90) {
    // The plant linearised at h itself, not at a design height.
    const auto lm = model::linearize(model::make_pendulum(c.robot, legs, h));
    const auto dm = model::discretize_zoh(lm.A, lm.B, c.lqr.period_s);
    Matrix24 K;
    double theta_eq;
    schedule.interpolate(h, K, theta_eq);
    // Within 0.25 mrad of the exact equilibrium: an order below a tilt estimate's accuracy.
    EXPECT_NEAR(theta_eq, lm.theta_eq_rad, 2.5e-4);
    // The four-state loop is the plain gains' (with integral action K alone is only half of a
    // design; lqr_integral_test checks that one with K_position).
    schedule.interpolate_plain(h, K);
    const double rho = closed_loop_spectral_radius(dm, K);
    EXPECT_LT(rho, 1.0) << "h = " << h;
    worst = std::max(worst, rho);
  }
  std::printf("worst closed-loop spectral radius over 91 heights: %.6f\n", worst);
}

TEST_F(Schedule, InterpolationIsContinuousAndExactAtTheDesignHeights) {
  for (const GainPoint& g : schedule.points()) {
    Matrix24 K;
    double te;
    schedule.interpolate(g.height_m, K, te);
    EXPECT_LT((K - g.K).norm(), 1e-9 * g.K.norm());
  }
  // Largest slope between neighbours bounds every small step: no jumps at the nodes.
  const auto& pts = schedule.points();
  double slope = 0;
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    slope =
        std::max(slope, (pts[i + 1].K - pts[i].K).norm() / (pts[i + 1].height_m - pts[i].height_m));
  }
  const double dh = 1e-5;
  Matrix24 prev;
  double te;
  schedule.interpolate(0.30, prev, te);
  for (double h = 0.30 + dh; h < 0.67; h += dh) {
    Matrix24 K;
    schedule.interpolate(h, K, te);
    ASSERT_LE((K - prev).norm(), slope * dh * (1 + 1e-6) + 1e-12) << h;
    prev = K;
  }
  // Held constant outside the range.
  Matrix24 lo, hi;
  schedule.interpolate(0.1, lo, te);
  schedule.interpolate(1.0, hi, te);
  EXPECT_EQ(lo, pts.front().K);
  EXPECT_EQ(hi, pts.back().K);
}

class Controller : public Schedule {
 protected:
  LqrController lqr{schedule, c.lqr.torque_limit_nm};
};

TEST_F(Controller, ReferencesAreAddedToTheState) {
  LqrInput in;
  in.h_m = 0.45;
  Matrix24 K;
  double theta_eq;
  schedule.interpolate(in.h_m, K, theta_eq);
  in.theta_rad = theta_eq;
  // At upright rest with no reference: no torque.
  LqrOutput out = lqr.update(in);
  EXPECT_EQ(out.status, LqrStatus::kOk);
  EXPECT_NEAR(out.wheel_torque_nm[0], 0.0, 1e-12);
  EXPECT_NEAR(out.wheel_torque_nm[1], 0.0, 1e-12);
  // Driving at the commanded speed is also rest.
  in.v_m_s = in.v_ref_m_s = 1.3;
  out = lqr.update(in);
  EXPECT_NEAR(out.wheel_torque_nm[0], 0.0, 1e-12);
  // A small speed reference: u = -K (x - x_ref), both wheels alike.
  in.v_m_s = 0;
  in.v_ref_m_s = 0.1;
  out = lqr.update(in);
  const Eigen::Vector2d expect = -K * Vector4(0, 0, -0.1, 0);
  EXPECT_NEAR(out.wheel_torque_nm[0], expect(0), 1e-12);
  EXPECT_NEAR(out.wheel_torque_nm[1], expect(1), 1e-12);
  // A left turn (omega > 0) asks the right wheel forward relative to the left.
  in.v_ref_m_s = 0;
  in.omega_ref_rad_s = 0.2;
  out = lqr.update(in);
  EXPECT_GT(out.wheel_torque_nm[1], out.wheel_torque_nm[0]);
  EXPECT_NEAR(out.wheel_torque_nm[0], -out.wheel_torque_nm[1], 1e-12);
  // Leaning forward: both wheels drive forward to get under the body.
  in.omega_ref_rad_s = 0;
  in.theta_rad = theta_eq + 0.02;
  out = lqr.update(in);
  EXPECT_GT(out.wheel_torque_nm[0], 0.0);
  EXPECT_GT(out.wheel_torque_nm[1], 0.0);
}

TEST_F(Controller, SaturatesAtTheLimitKeepingBalanceFirst) {
  LqrInput in;
  in.h_m = 0.45;
  in.theta_rad = 0.3;  // needs far more than 3.5 Nm forward
  in.omega_ref_rad_s = 1.0;
  const LqrOutput out = lqr.update(in);
  EXPECT_EQ(out.status, LqrStatus::kSaturated);
  for (double u : out.wheel_torque_nm) EXPECT_LE(std::abs(u), 3.5 + 1e-12);
  // Balance (common mode) takes the full torque; the yaw request gets what is left (nothing).
  EXPECT_NEAR(out.wheel_torque_nm[0], 3.5, 1e-12);
  EXPECT_NEAR(out.wheel_torque_nm[1], 3.5, 1e-12);
  // A large yaw error alone saturates the difference only.
  LqrInput yaw;
  yaw.h_m = 0.45;
  Matrix24 K;
  schedule.interpolate(yaw.h_m, K, yaw.theta_rad);
  yaw.omega_ref_rad_s = 50;
  const LqrOutput o2 = lqr.update(yaw);
  EXPECT_EQ(o2.status, LqrStatus::kSaturated);
  EXPECT_NEAR(o2.wheel_torque_nm[1], 3.5, 1e-12);
  EXPECT_NEAR(o2.wheel_torque_nm[0], -3.5, 1e-12);
}

TEST_F(Controller, NonFiniteInputGivesZeroTorqueAndAStatus) {
  const double bad[] = {std::nan(""), INFINITY, -INFINITY};
  for (double b : bad) {
    for (int field = 0; field < 9; ++field) {
      LqrInput in;
      in.h_m = 0.45;
      in.theta_rad = 0.1;
      double* f[] = {&in.theta_rad, &in.theta_dot_rad_s, &in.v_m_s,           &in.omega_rad_s,
                     &in.h_m,       &in.v_ref_m_s,       &in.omega_ref_rad_s, &in.position_error_m,
                     &in.a_ref_m_s2};
      *f[field] = b;
      const LqrOutput out = lqr.update(in);
      EXPECT_EQ(out.status, LqrStatus::kNonFiniteInput) << field;
      EXPECT_EQ(out.wheel_torque_nm[0], 0.0);
      EXPECT_EQ(out.wheel_torque_nm[1], 0.0);
    }
  }
}

TEST_F(Schedule, BadControllerParametersGiveClearErrors) {
  auto expect_error = [&](const std::string& yaml, const std::string& key, const std::string& why) {
    const auto tree = ascento::params::Tree::from_string(yaml, "controllers.yaml");
    try {
      load_lqr_config(tree.section("lqr"), c.robot);
      ADD_FAILURE() << "accepted: " << yaml;
    } catch (const ascento::params::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find(key), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(why), std::string::npos) << e.what();
    }
  };
  const std::string w = "  weights: {q_theta: 100, q_theta_dot: 1, q_v: 4, q_omega: 4, ";
  expect_error("lqr:\n" + w + "r_left: 0, r_right: 0.3}\n", "lqr.weights.r_left",
               "positive definite");
  expect_error("lqr:\n" + w + "r_left: 0.3, r_right: -1}\n", "lqr.weights.r_right",
               "positive definite");
  expect_error(
      "lqr:\n  weights: {q_theta: -1, q_theta_dot: 1, q_v: 4, q_omega: 4, r_left: 1, "
      "r_right: 1}\n",
      "lqr.weights.q_theta", ">= 0");
  expect_error("lqr:\n" + w + "r_left: 0.3, r_right: 0.3}\n  torque_limit_nm: 5\n",
               "lqr.torque_limit_nm", "peak_torque_nm");
  expect_error("lqr:\n" + w + "r_left: 0.3, r_right: 0.3}\n  height: {hip_rate_rad_s: 20}\n",
               "lqr.height.hip_rate_rad_s", "max_speed");
  expect_error("lqr:\n" + w + "r_left: 0.3, r_right: 0.3}\n  heigths: 10\n", "heigths", "");
  // Integral action: its own complete set of weights, q_position weighted, a sane clamp.
  const std::string base = "lqr:\n" + w + "r_left: 0.3, r_right: 0.3}\n";
  const std::string wi =
      "  integral:\n    weights: {q_theta: 100, q_theta_dot: 1, q_v: 4, q_omega: 4, r_left: 0.3, "
      "r_right: 0.3, ";
  expect_error(base + wi + "q_position: 0}\n", "lqr.integral.weights.q_position", "must be > 0");
  expect_error(base + wi + "q_position: -1}\n", "lqr.integral.weights.q_position", "");
  expect_error(base + wi + "q_position: 10}\n    limit_m: 0\n", "lqr.integral.limit_m", "");
  expect_error(base + wi + "q_position: 10}\n    limit: 1\n", "limit", "");
  expect_error(base + "  integral:\n    limit_m: 1\n", "lqr.integral.weights", "");
  expect_error(base +
                   "  integral:\n    weights: {q_theta: 100, q_theta_dot: 1, q_v: 4, "
                   "q_omega: 4, r_left: 0.3, q_position: 10}\n",
               "lqr.integral.weights.r_right", "");
  // The plain weights have no integral state.
  expect_error("lqr:\n" + w + "r_left: 0.3, r_right: 0.3, q_position: 10}\n", "q_position", "");
  expect_error(base + "  reference: {smoothing_s: 0.01}\n", "lqr.reference.smoothing_s", "");
  expect_error(base + "  reference: {accel_max_m_s2: 0}\n", "lqr.reference.accel_max_m_s2", "");
  // And a complete section loads.
  const auto tree = ascento::params::Tree::from_string(
      base + wi + "q_position: 10}\n    limit_m: 1.5\n", "controllers.yaml");
  const LqrConfig ok = load_lqr_config(tree.section("lqr"), c.robot);
  EXPECT_TRUE(ok.integral.enabled);
  EXPECT_DOUBLE_EQ(ok.integral.weights.q_position, 10.0);
  EXPECT_DOUBLE_EQ(ok.integral.limit_m, 1.5);
  const auto plain_tree = ascento::params::Tree::from_string(base, "controllers.yaml");
  EXPECT_FALSE(load_lqr_config(plain_tree.section("lqr"), c.robot).integral.enabled);
}

TEST_F(Schedule, HeightControllerRateLimitsThroughTheInverseKinematics) {
  const double load = 0.5 * (c.robot.total_mass_kg - 2 * c.robot.wheel_mass_kg) * 9.81;
  HeightController hc(legs, c.lqr.height, load);
  hc.reset(0.31);
  const double dt = 1e-3;
  double prev_h = 0.31, prev_q = legs.hip_angle_for_height(0.31);
  int steps = 0;
  HipTargets t;
  do {
    t = hc.update(0.66, dt);
    ++steps;
    EXPECT_LE(t.height_m - prev_h, c.lqr.height.height_rate_m_s * dt + 1e-12);
    EXPECT_LE(std::abs(t.position_rad[0] - prev_q), c.lqr.height.hip_rate_rad_s * dt + 1e-12);
    EXPECT_EQ(t.position_rad[0], t.position_rad[1]);
    EXPECT_NEAR(legs.height(t.position_rad[0]), t.height_m, 1e-9);
    EXPECT_NEAR(t.velocity_rad_s[0], (t.position_rad[0] - prev_q) / dt, 1e-9);
    // Feed-forward plus spring hold the load through the linkage (virtual work).
    const double q = t.position_rad[0];
    EXPECT_NEAR((t.torque_ff_nm[0] + legs.spring_hip_torque(q)) / legs.jacobian(q).dh_dq, load,
                1e-6 * load);
    prev_h = t.height_m;
    prev_q = t.position_rad[0];
  } while (t.height_m < 0.66 - 1e-12 && steps < 10000);
  // 0.35 m at 0.2 m/s: 1.75 s (the hip rate limit binds only where dh/dq is large).
  EXPECT_NEAR(steps * dt, 0.35 / c.lqr.height.height_rate_m_s, 0.05);
  EXPECT_NEAR(t.position_rad[0], legs.hip_angle_for_height(0.66), 1e-9);
  // Out-of-range references are clamped; NaN holds the target.
  for (int i = 0; i < 5000; ++i) t = hc.update(2.0, dt);
  EXPECT_NEAR(t.height_m, 0.66, 1e-12);
  const HipTargets held = hc.update(std::nan(""), dt);
  EXPECT_FALSE(held.reference_valid);
  EXPECT_EQ(held.position_rad[0], t.position_rad[0]);
  EXPECT_EQ(held.velocity_rad_s[0], 0.0);
}

}  // namespace
}  // namespace ascento::lqr
