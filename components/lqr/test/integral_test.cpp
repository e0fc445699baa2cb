// Integral action, anti-windup, the reference filter and its acceleration feed-forward: the
// pieces, the stage's modes, and the closed loop on the NONLINEAR pendulum under a sustained
// force (RK4, 1 kHz, saturation on, true state as the estimate).
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/lqr_stage.hpp"
#include "ascento/lqr/reference_filter.hpp"
#include "ascento/model/pendulum.hpp"
#include "lqr_test_config.hpp"

namespace ascento::lqr {
namespace {

constexpr double kDeg = M_PI / 180.0;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(VelocityIntegrator, IntegratesClampsAndDoesNotChargeWhileSaturated) {
  VelocityIntegrator p(0.5);
  for (int k = 0; k < 100; ++k) p.update(0.2, 0.001, false);
  EXPECT_NEAR(p.value(), 0.02, 1e-12);
  // Anti-windup: saturated, a step away from zero is refused, one toward zero is taken.
  p.update(0.2, 0.001, true);
  EXPECT_NEAR(p.value(), 0.02, 1e-12);
  p.update(-0.2, 0.001, true);
  EXPECT_NEAR(p.value(), 0.0198, 1e-12);
  // The clamp.
  for (int k = 0; k < 10000; ++k) p.update(1.0, 0.001, false);
  EXPECT_DOUBLE_EQ(p.value(), 0.5);
  for (int k = 0; k < 10000; ++k) p.update(-1.0, 0.001, false);
  EXPECT_DOUBLE_EQ(p.value(), -0.5);
  // Bad inputs leave it alone.
  p.update(kNaN, 0.001, false);
  p.update(1.0, kNaN, false);
  p.update(1.0, -0.001, false);
  EXPECT_DOUBLE_EQ(p.value(), -0.5);
  p.reset();
  EXPECT_EQ(p.value(), 0.0);
  EXPECT_THROW(VelocityIntegrator(0.0), std::invalid_argument);
}

TEST(ReferenceFilter, FollowsARampWithLimitedAccelerationAndNoOvershoot) {
  ReferenceConfig cfg;
  cfg.smoothing_s = 0.15;
  cfg.accel_max_m_s2 = 2.0;
  ReferenceFilter f(cfg);
  f.reset(0.0);
  // The supervisor's ramp: 1.5 m/s^2 to 2.2 m/s, then held.
  double ramp = 0, v_max = 0, a_max = 0, prev_v = 0;
  const double dt = 0.001;
  for (int k = 0; k < 4000; ++k) {
    ramp = std::min(2.2, ramp + 1.5 * dt);
    f.update(ramp, dt);
    EXPECT_NEAR((f.velocity() - prev_v) / dt, f.acceleration(), 1e-9) << "v' = a, exactly";
    prev_v = f.velocity();
    v_max = std::max(v_max, f.velocity());
    a_max = std::max(a_max, std::abs(f.acceleration()));
  }
  EXPECT_LE(v_max, 2.2 + 1e-6);  // critically damped: no overshoot
  EXPECT_NEAR(f.velocity(), 2.2, 1e-4);
  EXPECT_LE(a_max, 1.5 + 1e-9);  // a ramp's own rate is not exceeded
  // A step: the acceleration limit holds.
  f.reset(0.0);
  a_max = 0;
  for (int k = 0; k < 3000; ++k) {
    f.update(2.0, dt);
    a_max = std::max(a_max, std::abs(f.acceleration()));
  }
  EXPECT_DOUBLE_EQ(a_max, 2.0);
  EXPECT_NEAR(f.velocity(), 2.0, 1e-3);
  f.update(kNaN, dt);
  EXPECT_NEAR(f.velocity(), 2.0, 1e-3);
  EXPECT_THROW(ReferenceFilter(ReferenceConfig{0.0, 2.0}), std::invalid_argument);
}

class Integral : public ::testing::Test {
 protected:
  testing::Configs c = testing::load_configs();
  model::LegKinematics legs = model::make_leg_kinematics(c.robot);
  GainSchedule schedule = GainSchedule::design(c.robot, legs, c.lqr);

  static data::StateEstimate at_rest(std::int64_t k, double h, double theta, double v) {
    data::StateEstimate e;
    e.header.stamp_ns = k * 1'000'000;
    e.h_m = h;
    e.theta_rad = theta;
    e.v_m_s = v;
    return e;
  }
};

TEST_F(Integral, TheProjectConfigurationHasIntegralActionStableAtEveryHeight) {
  ASSERT_TRUE(schedule.has_integral());
  double worst = 0;
  for (double h = 0.31; h <= 0.66 + 1e-9; h += 0.35 / 90) {
    const auto lm = model::linearize(model::make_pendulum(c.robot, legs, h));
    const auto dm = model::discretize_zoh(lm.A, lm.B, c.lqr.period_s);
    Matrix24 K;
    Eigen::Vector2d kp, ff;
    double te;
    schedule.interpolate(h, K, kp, ff, te);
    // Ahead of the reference (p > 0) the wheels first drive forward (u = -K_p p > 0): the body
    // must lean back before the robot can roll back (non-minimum phase), as for the speed error.
    EXPECT_LT(kp(0), 0.0);
    EXPECT_DOUBLE_EQ(kp(0), kp(1));
    const double rho = closed_loop_spectral_radius(dm, K, kp);
    EXPECT_LT(rho, 1.0) << "h = " << h;
    worst = std::max(worst, rho);
  }
  for (const GainPoint& g : schedule.points()) {
    EXPECT_EQ(g.S.rows(), 5);
    EXPECT_LT(g.dare_residual_rel, 1e-9);
  }
  std::printf("integral action: worst spectral radius over 91 heights %.6f\n", worst);
}

TEST_F(Integral, AccelerationFeedforwardHoldsTheNonlinearModelAtASteadyLean) {
  // The lean and torque the schedule feeds forward give the nonlinear model that acceleration
  // with no pitch acceleration, to first order: within 1 % at 0.5 m/s^2 (a 4 deg lean).
  for (const GainPoint& g : schedule.points()) {
    const model::PendulumParams p = model::make_pendulum(c.robot, legs, g.height_m);
    const double a = 0.5;
    model::Vector6 x = model::Vector6::Zero();
    x(0) = p.theta_eq() + g.accel_feedforward(0) * a;
    const double u = g.accel_feedforward(1) * a;
    const model::Vector6 dx = model::dynamics(p, x, model::Vector2(u, u));
    EXPECT_NEAR(dx(4), a, 0.01 * a) << g.height_m;
    // Pitch acceleration: under 1 % of what the same lean error would give (g/l per rad).
    EXPECT_LT(std::abs(dx(3)), 0.01 * g.accel_feedforward(0) * a * 9.81 / p.com_distance_m)
        << g.height_m;
    EXPECT_GT(g.accel_feedforward(0), 0.0) << "accelerating forward leans forward";
  }
}

TEST_F(Integral, StageIntegratesOnlyWhileBalancingHoldsWhileJumpingAndResetsOtherwise) {
  LqrStage stage(c.robot, c.lqr, schedule);
  ASSERT_TRUE(stage.set_setpoint(testing::setpoint(0.0, 0.0, 0.45)));
  double te;
  Matrix24 K;
  schedule.interpolate(0.45, K, te);
  // Not in control (the default): a steady 1 cm/s error charges nothing.
  std::int64_t k = 0;
  for (; k < 100; ++k) EXPECT_EQ(stage.step(at_rest(k, 0.45, te, 0.01)).position_error_m, 0.0);
  // Balancing: p = integral of the error, and the torque uses it.
  stage.set_integral_mode(IntegralMode::kIntegrate);
  for (int i = 0; i < 500; ++i, ++k) stage.step(at_rest(k, 0.45, te, 0.01));
  const StageProposal charged = stage.step(at_rest(k++, 0.45, te, 0.01));
  ASSERT_FALSE(charged.saturated);
  EXPECT_NEAR(charged.position_error_m, 0.005, 1e-12);
  LqrStage fresh(c.robot, c.lqr, schedule);
  fresh.set_integral_mode(IntegralMode::kIntegrate);
  ASSERT_TRUE(fresh.set_setpoint(testing::setpoint(0.0, 0.0, 0.45)));
  const StageProposal uncharged = fresh.step(at_rest(0, 0.45, te, 0.01));
  Eigen::Vector2d kp, ff;
  schedule.interpolate(0.45, K, kp, ff, te);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(charged.wheel_torque_nm[i] - uncharged.wheel_torque_nm[i], -kp(i) * 0.005, 1e-9);
  }
  // Jumping: held (and the plain gains run, p unused).
  stage.set_integral_mode(IntegralMode::kHold);
  for (int i = 0; i < 200; ++i, ++k) {
    EXPECT_DOUBLE_EQ(stage.step(at_rest(k, 0.45, te, 0.3)).position_error_m,
                     charged.position_error_m + 0.00001);
  }
  // Safe stop, standing up, resting: cleared at once.
  stage.set_integral_mode(IntegralMode::kReset);
  EXPECT_EQ(stage.step(at_rest(k++, 0.45, te, 0.01)).position_error_m, 0.0);
  // A non-finite estimate does not reach the integral.
  stage.set_integral_mode(IntegralMode::kIntegrate);
  stage.step(at_rest(k++, 0.45, te, kNaN));
  EXPECT_EQ(stage.step(at_rest(k++, 0.45, te, 0.0)).position_error_m, 0.0);
}

TEST_F(Integral, HeldWhileTheReferenceAcceleratesAndNotChargedInSaturation) {
  LqrStage stage(c.robot, c.lqr, schedule);
  stage.set_in_charge(true);
  stage.set_integral_mode(IntegralMode::kIntegrate);
  double te;
  Matrix24 K;
  schedule.interpolate(0.45, K, te);
  ASSERT_TRUE(stage.set_setpoint(testing::setpoint(1.0, 0.0, 0.45)));
  // The reference filter starts accelerating toward 1 m/s: the robot standing still is behind,
  // but that is the manoeuvre's business, not the integral's.
  std::int64_t k = 0;
  int held_steps = 0;
  double p_held = 0;
  bool holding = false;
  for (; k < 200; ++k) {
    const StageProposal p = stage.step(at_rest(k, 0.45, te, 0.0));
    // p as the next step will use it: unchanged from this step's while held.
    if (holding) {
      EXPECT_EQ(p.position_error_m, p_held) << k;
      ++held_steps;
    }
    holding = std::abs(p.a_ref_m_s2) > c.lqr.integral.hold_above_accel_m_s2;
    p_held = p.position_error_m;
    EXPECT_GE(p.a_ref_m_s2, 0.0);
    EXPECT_LE(p.a_ref_m_s2, c.lqr.reference.accel_max_m_s2);
  }
  EXPECT_GT(held_steps, 150);
  // Saturated (a large tilt): an error that would charge p is refused.
  LqrStage sat(c.robot, c.lqr, schedule);
  sat.set_integral_mode(IntegralMode::kIntegrate);
  ASSERT_TRUE(sat.set_setpoint(testing::setpoint(0.0, 0.0, 0.45)));
  for (k = 0; k < 100; ++k) {
    const StageProposal p = sat.step(at_rest(k, 0.45, te + 0.4, 0.5));
    ASSERT_TRUE(p.saturated);
    EXPECT_EQ(p.position_error_m, 0.0);
  }
}

// The nonlinear pendulum with a horizontal world force F at a body point r (x, z from the axle,
// body frame): generalised forces F on s and F * (height of the point above the axle) on theta.
model::Vector6 pushed(const model::PendulumParams& p, const model::Vector6& x,
                      const model::Vector2& u, double F, const Eigen::Vector2d& r) {
  model::Vector6 dx = model::dynamics(p, x, u);
  const model::Vector3 q = x.head<3>();
  const model::Vector3 Q(F * (-r.x() * std::sin(q(0)) + r.y() * std::cos(q(0))), F, 0.0);
  dx.tail<3>() += model::mass_matrix(p, q).inverse() * Q;
  return dx;
}

model::Vector6 rk4_pushed(const model::PendulumParams& p, const model::Vector6& x,
                          const model::Vector2& u, double dt, double F, const Eigen::Vector2d& r) {
  const model::Vector6 k1 = pushed(p, x, u, F, r);
  const model::Vector6 k2 = pushed(p, x + 0.5 * dt * k1, u, F, r);
  const model::Vector6 k3 = pushed(p, x + 0.5 * dt * k2, u, F, r);
  const model::Vector6 k4 = pushed(p, x + dt * k3, u, F, r);
  return x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
}

struct PushResult {
  double v_end_of_push = 0, max_speed = 0, lean_end_of_push = 0, travel_end = 0, max_tilt = 0;
};

PushResult run_push(const testing::Configs& c, const GainSchedule& schedule, double force_n) {
  const auto legs = model::make_leg_kinematics(c.robot);
  const double h = 0.45;
  const model::PendulumParams p = model::make_pendulum(c.robot, legs, h);
  const model::LegPose pose = legs.pose(legs.hip_angle_for_height(h));
  // The scenarios' point: 0.11 m above the hip axis.
  const Eigen::Vector2d r(-pose.wheel_w.x(), 0.11 - pose.wheel_w.y());
  LqrStage stage(c.robot, c.lqr, schedule);
  stage.set_in_charge(true);
  stage.set_integral_mode(IntegralMode::kIntegrate);
  stage.set_setpoint(testing::setpoint(0.0, 0.0, h));
  model::Vector6 x = model::Vector6::Zero();
  x(0) = p.theta_eq();
  PushResult res;
  const double dt = c.lqr.period_s;
  for (int k = 0; k < static_cast<int>(8.0 / dt); ++k) {
    const double t = k * dt;
    data::StateEstimate e;
    e.header.stamp_ns = static_cast<std::int64_t>(k) * 1'000'000;  // 8 s of ns overflows int
    e.theta_rad = x(0);
    e.theta_dot_rad_s = x(3);
    e.v_m_s = x(4);
    e.omega_rad_s = x(5);
    e.h_m = h;
    const StageProposal& out = stage.step(e);
    const model::Vector2 u(out.wheel_torque_nm[0], out.wheel_torque_nm[1]);
    x = rk4_pushed(p, x, u, dt, t < 5.0 ? force_n : 0.0, r);
    if (!x.allFinite()) return res;
    res.max_speed = std::max(res.max_speed, std::abs(x(4)));
    res.max_tilt = std::max(res.max_tilt, std::abs(x(0) - p.theta_eq()));
    if (k + 1 == static_cast<int>(5.0 / dt)) {
      res.v_end_of_push = x(4);
      res.lean_end_of_push = x(0) - p.theta_eq();
    }
  }
  res.travel_end = x(1);
  return res;
}

TEST_F(Integral, ASustainedForceIsHeldAtTheStaticLeanInsteadOfRunningAway) {
  // 20 N forward 0.11 m above the hip axis for 5 s. Whole-robot moment balance about the wheel
  // contact: M g l sin(lean) = F z_F, which at h = 0.45 m needs about 20 deg. With integral action
  // the speed error goes to zero (|v| < 1 cm/s at the end of the push) at that lean, and the
  // robot comes back to where it stood after the release; without it (no `integral`) the same
  // force makes it run away at a steady speed.
  const PushResult with = run_push(c, schedule, 20.0);
  const auto p = model::make_pendulum(c.robot, legs, 0.45);
  const auto pose = legs.pose(legs.hip_angle_for_height(0.45));
  // The force's height above the floor: wheel radius plus the point's height above the axle.
  const double z_f =
      c.robot.wheel_radius_m + (0.11 - pose.wheel_w.y()) * std::cos(with.lean_end_of_push);
  const double static_lean = -std::asin(20.0 * z_f / (p.mass_kg * 9.81 * p.com_distance_m));
  std::printf(
      "with integral: v %.4f m/s, lean %.2f deg (moment balance %.2f deg), max |v| %.2f,"
      " max tilt %.1f deg, back to %.3f m\n",
      with.v_end_of_push, with.lean_end_of_push / kDeg, static_lean / kDeg, with.max_speed,
      with.max_tilt / kDeg, with.travel_end);
  EXPECT_LT(std::abs(with.v_end_of_push), 0.01);
  EXPECT_NEAR(with.lean_end_of_push, static_lean, 0.5 * kDeg);
  EXPECT_LT(with.max_speed, 1.2);
  EXPECT_LT(std::abs(with.travel_end), 0.05);

  testing::Configs plain = c;
  plain.lqr.integral.enabled = false;
  const GainSchedule no_integral = GainSchedule::design(c.robot, legs, plain.lqr);
  ASSERT_FALSE(no_integral.has_integral());
  const PushResult without = run_push(plain, no_integral, 20.0);
  std::printf("without: v %.3f m/s at the end of the push\n", without.v_end_of_push);
  EXPECT_GT(without.v_end_of_push, 1.0);
}

}  // namespace
}  // namespace ascento::lqr
