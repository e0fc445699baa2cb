// The LQR closing the loop on the NONLINEAR pendulum model (RK4, 1 kHz control, torque held over
// each period, saturation on). The estimate is the true state: this tests the controller and the
// design, not an estimator. The controller is the component's LqrStage as the node runs it while
// balancing: gain-scheduled LQR with integral action and the filtered, fed-forward reference.
#include <gtest/gtest.h>

#include <Eigen/LU>
#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/height_controller.hpp"
#include "ascento/lqr/lqr_controller.hpp"
#include "ascento/lqr/lqr_stage.hpp"
#include "ascento/model/pendulum.hpp"
#include "lqr_test_config.hpp"

namespace ascento::lqr {
namespace {

constexpr double kDeg = M_PI / 180.0;

class ClosedLoop : public ::testing::Test {
 protected:
  testing::Configs c = testing::load_configs();
  model::LegKinematics legs = model::make_leg_kinematics(c.robot);
  GainSchedule schedule = GainSchedule::design(c.robot, legs, c.lqr);
  LqrController lqr{schedule, c.lqr.torque_limit_nm};
  LqrStage stage{c.robot, c.lqr, schedule};
  std::int64_t stamp_ns_ = 0;

  // A fresh stage, balancing (integrating) from the next step.
  void restart() {
    stage = LqrStage(c.robot, c.lqr, schedule);
    stage.set_in_charge(true);
    stage.set_integral_mode(IntegralMode::kIntegrate);
    stamp_ns_ = 0;
  }
  void SetUp() override { restart(); }

  // The wheel motors cannot exceed their torque-speed envelope either, whatever is asked.
  model::Vector2 motor_envelope(const model::PendulumParams& p, const model::Vector6& x,
                                const std::array<double, 2>& u) const {
    const double r = p.wheel_radius_m, b = p.track_width_m;
    const double rel[2] = {(x(4) - 0.5 * b * x(5)) / r - x(3), (x(4) + 0.5 * b * x(5)) / r - x(3)};
    model::Vector2 out;
    for (int i = 0; i < 2; ++i) {
      const double lim = c.robot.wheel_motor.available_torque(rel[i]);
      out(i) = std::clamp(u[i], -lim, lim);
    }
    return out;
  }

  struct Step {
    StageProposal out;
    model::Vector6 x;
  };

  // One control period: controller on the current state, then two RK4 half steps.
  Step step(const model::PendulumParams& p, const model::Vector6& x, double h_est, double v_ref,
            double omega_ref) {
    data::StateEstimate e;
    e.header.stamp_ns = stamp_ns_;
    stamp_ns_ += static_cast<std::int64_t>(std::llround(c.lqr.period_s * 1e9));
    e.theta_rad = x(0);
    e.theta_dot_rad_s = x(3);
    e.v_m_s = x(4);
    e.omega_rad_s = x(5);
    e.h_m = h_est;
    stage.set_setpoint(testing::setpoint(v_ref, omega_ref, h_est));
    Step s{stage.step(e), x};
    const model::Vector2 u = motor_envelope(p, x, s.out.wheel_torque_nm);
    const double dt = c.lqr.period_s;
    s.x = model::rk4_step(p, model::rk4_step(p, x, u, dt / 2), u, dt / 2);
    return s;
  }
};

TEST_F(ClosedLoop, ReturnsUprightFrom10DegreesAtEveryHeight) {
  // Bound: back within 0.5 deg of upright in 2.5 s and at rest (|v| < 2 cm/s) by 6 s, without
  // the tilt ever growing past 20 deg. Checked at the ten design heights and between them.
  for (int i = 0; i <= 18; ++i) {
    restart();
    const double h = 0.31 + 0.35 * i / 18;
    const model::PendulumParams p = model::make_pendulum(c.robot, legs, h);
    model::Vector6 x = model::Vector6::Zero();
    x(0) = p.theta_eq() + 10 * kDeg;
    double max_tilt = 0, settle = 0, sat_time = 0, max_travel = 0;
    const int n = static_cast<int>(6.0 / c.lqr.period_s);
    for (int k = 0; k < n; ++k) {
      const Step s = step(p, x, h, 0, 0);
      x = s.x;
      ASSERT_TRUE(x.allFinite());
      const double err = std::abs(x(0) - p.theta_eq());
      max_tilt = std::max(max_tilt, err);
      if (err > 0.5 * kDeg) settle = (k + 1) * c.lqr.period_s;
      if (s.out.saturated) sat_time += c.lqr.period_s;
      max_travel = std::max(max_travel, std::abs(x(1)));
    }
    std::printf(
        "h = %.3f m: settle (0.5 deg) %.2f s, max tilt %.1f deg, saturated %.3f s, "
        "travel %.2f m\n",
        h, settle, max_tilt / kDeg, sat_time, max_travel);
    EXPECT_LT(max_tilt, 20 * kDeg) << h;
    EXPECT_LT(settle, 2.5) << h;
    EXPECT_LT(std::abs(x(4)), 0.02) << h;
    EXPECT_LT(std::abs(x(0) - p.theta_eq()), 0.1 * kDeg) << h;
  }
}

TEST_F(ClosedLoop, VelocityStepOf2MetresPerSecond) {
  // Stated bounds for a 0 -> 2 m/s setpoint step (the paper's robot reaches 8 km/h = 2.2 m/s):
  //   rise time (10 % -> 90 %) at most 2.0 s, overshoot at most 10 %, at most 0.5 s in torque
  //   saturation, tilt at most 25 deg. The reference filter turns the step into a smooth
  //   acceleration of at most reference.accel_max_m_s2. Wheel damping needs a steady torque,
  //   which without integral action costs a steady speed error (the linear design's prediction,
  //   printed); with it the final speed is the commanded one within 0.5 %.
  for (double h : {0.31, 0.485, 0.66}) {
    restart();
    const model::PendulumParams p = model::make_pendulum(c.robot, legs, h);
    model::Vector6 x = model::Vector6::Zero();
    x(0) = p.theta_eq();
    const double v_ref = 2.0;
    double t10 = -1, t90 = -1, vmax = 0, sat = 0, max_tilt = 0, vmin = 0;
    const int n = static_cast<int>(8.0 / c.lqr.period_s);
    for (int k = 0; k < n; ++k) {
      const Step s = step(p, x, h, v_ref, 0);
      x = s.x;
      ASSERT_TRUE(x.allFinite());
      const double t = (k + 1) * c.lqr.period_s;
      if (t10 < 0 && x(4) >= 0.1 * v_ref) t10 = t;
      if (t90 < 0 && x(4) >= 0.9 * v_ref) t90 = t;
      vmax = std::max(vmax, x(4));
      vmin = std::min(vmin, x(4));
      max_tilt = std::max(max_tilt, std::abs(x(0) - p.theta_eq()));
      if (s.out.saturated) sat += c.lqr.period_s;
    }
    const double rise = t90 - t10;
    const double overshoot = (vmax - v_ref) / v_ref;
    std::printf(
        "h = %.3f m: rise %.2f s, overshoot %.1f %%, saturated %.3f s, max tilt %.1f deg,"
        " initial reverse %.2f m/s, final v %.3f m/s\n",
        h, rise, 100 * overshoot, sat, max_tilt / kDeg, -vmin, x(4));
    ASSERT_GT(t10, 0);
    ASSERT_GT(t90, 0);
    EXPECT_LE(rise, 2.0);
    EXPECT_LE(overshoot, 0.10);
    EXPECT_LE(sat, 0.5);
    EXPECT_LE(max_tilt, 25 * kDeg);
    // Without the integral, x_ss = F x_ss - G K (x_ss - x_ref) (speed and yaw free at steady
    // state): (I - F + G K) x = G K x_ref; the damping makes x_ss(2) differ from v_ref.
    Matrix24 K;
    lqr.schedule().interpolate_plain(h, K);
    const auto lm = model::linearize(p);
    const auto dm = model::discretize_zoh(lm.A, lm.B, c.lqr.period_s);
    const Vector4 x_ref(0, 0, v_ref, 0);
    const Vector4 x_ss =
        (Matrix4::Identity() - dm.F + dm.G * K).fullPivLu().solve(dm.G * K * x_ref);
    std::printf("  steady speed without the integral %.4f m/s, with it %.4f m/s\n", x_ss(2), x(4));
    EXPECT_GT(std::abs(x_ss(2) - v_ref), 0.002 * v_ref) << "the damping must matter here";
    EXPECT_NEAR(x(4), v_ref, 0.005 * v_ref);
  }
}

TEST_F(ClosedLoop, TurnsAtTheCommandedYawRate) {
  // 1.1 rad/s (the paper's maximum) while driving at 1 m/s: within 5 % after 3 s, upright.
  const double h = 0.45;
  const model::PendulumParams p = model::make_pendulum(c.robot, legs, h);
  model::Vector6 x = model::Vector6::Zero();
  x(0) = p.theta_eq();
  for (int k = 0; k < static_cast<int>(3.0 / c.lqr.period_s); ++k) x = step(p, x, h, 1.0, 1.1).x;
  EXPECT_NEAR(x(5), 1.1, 0.055);
  EXPECT_NEAR(x(4), 1.0, 0.05);
  EXPECT_LT(std::abs(x(0) - p.theta_eq()), 2 * kDeg);
}

TEST_F(ClosedLoop, BalancesThroughAHeightSweepUpAndDown) {
  // The height controller drives the leg from 0.31 to 0.66 m and back at its rate limit while the
  // LQR balances with gains interpolated on the current height. The plant is the pendulum at
  // that height (quasi-static: the legs' own motion is not modelled, paper III-B). Bound: the
  // tilt stays within 1 deg of the current equilibrium and the robot within 5 cm/s of rest (a
  // quarter of the 0.2 m/s height rate: the equilibrium tilt moves with the height, and the wheels
  // must roll to follow it).
  HeightController hc(legs, c.lqr.height);
  hc.reset(0.31);
  model::PendulumParams p = model::make_pendulum(c.robot, legs, 0.31);
  model::Vector6 x = model::Vector6::Zero();
  x(0) = p.theta_eq();
  double worst_tilt = 0, worst_v = 0, worst_v_t = 0, top = 0;
  const double dt = c.lqr.period_s;
  for (int k = 0; k < static_cast<int>(5.0 / dt); ++k) {
    const double h_ref = (k * dt < 2.5) ? 0.66 : 0.31;
    const HipTargets t = hc.update(h_ref, dt);
    p = model::make_pendulum(c.robot, legs, t.height_m);
    x = step(p, x, t.height_m, 0, 0).x;
    ASSERT_TRUE(x.allFinite());
    worst_tilt = std::max(worst_tilt, std::abs(x(0) - p.theta_eq()));
    if (std::abs(x(4)) > worst_v) {
      worst_v = std::abs(x(4));
      worst_v_t = k * dt;
    }
    top = std::max(top, t.height_m);
  }
  std::printf("height sweep: worst tilt error %.3f deg, worst speed %.4f m/s at %.2f s\n",
              worst_tilt / kDeg, worst_v, worst_v_t);
  EXPECT_NEAR(top, 0.66, 1e-9);
  EXPECT_NEAR(hc.commanded_height(), 0.31, 1e-9);
  EXPECT_LT(worst_tilt, 1 * kDeg);
  EXPECT_LT(worst_v, 0.05);
}

}  // namespace
}  // namespace ascento::lqr
