// The estimator with the gyro clipped at its full scale (ADIS16460: +-100 deg/s): a hit makes the
// body pitch faster than the gyro can measure. Integrating the clipped rate loses the angle
// beyond full scale; the estimator takes the pitch rate from the wheels meanwhile.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "ascento/estimator/estimator.hpp"
#include "synthetic.hpp"

// In the test helpers' namespace: Scenario, SensorNoise, Step, kDeg as they are.
namespace ascento::estimator::testing {
namespace {
constexpr double kRange = 1.745;  // config/sim.yaml imu.gyro_range_rad_s

struct HitRun {
  double clipped_angle = 0;  // integral of |theta_dot| beyond full scale (rad): what a clip loses
  double saturated_s = 0;    // time with the pitch axis clipped (s)
  double theta_err_max = 0;  // from the kick to the end (rad)
  double theta_dot_err_max_sat = 0;  // while clipped (rad/s)
  double theta_err_end = 0;          // at the end (rad)
  bool error_within_3_sigma = true;  // |theta error| <= 3 sigma + 0.2 deg throughout
};

class SaturationTest : public ::testing::Test {
 protected:
  testing::Config c = testing::load_config();

  // A push at the top of the body: the pitch rate grows by 4.5 rad/s over 20 ms, beyond full
  // scale for about 0.1 s while the truth's LQR catches it.
  static Scenario push() {
    return {.duration_s = 4,
            .disturbance_nm = 0.1,
            .kick_at_s = 1.5,
            .kick_rad_s = 4.5,
            .kick_duration_s = 0.02};
  }
  // The ADIS16460's ranges: +-100 deg/s, +-5 g (the push's tangential acceleration clips too).
  static SensorNoise clipping_imu(double accel_range_m_s2 = 49.0) {
    SensorNoise n;
    n.gyro_bias_rad_s = {0.002, -0.003, 0.002};
    n.gyro_range_rad_s = kRange;
    n.accel_range_m_s2 = accel_range_m_s2;
    n.seed = 3;
    return n;
  }

  // Feeds the steps; `tamper` may change step i's input (dropouts).
  template <class Tamper>
  HitRun run(Estimator& est, const std::vector<Step>& steps, double kick_s, Tamper tamper) {
    HitRun r;
    const double dt = c.estimator.period_s;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      FusedInput in = steps[i].in;
      tamper(i, in);
      const Estimate& e = est.update(in);
      EXPECT_TRUE(e.valid);
      const double t = static_cast<double>(i) * dt;
      if (t < kick_s) continue;
      const auto& truth = steps[i].truth;
      const double err = std::abs(testing::wrap(e.theta_rad - truth.theta));
      r.theta_err_max = std::max(r.theta_err_max, err);
      r.theta_err_end = err;
      const double sigma = std::sqrt(e.covariance_diag[data::EstimateCov::kTheta]);
      if (err > 3 * sigma + 0.2 * kDeg) r.error_within_3_sigma = false;
      const double excess = std::abs(truth.theta_dot) - kRange;
      if (excess > 0) {
        r.clipped_angle += excess * dt;
        r.saturated_s += dt;
        r.theta_dot_err_max_sat =
            std::max(r.theta_dot_err_max_sat, std::abs(e.theta_dot_rad_s - truth.theta_dot));
      }
    }
    return r;
  }
  HitRun run(Estimator& est, const std::vector<Step>& steps, double kick_s) {
    return run(est, steps, kick_s, [](std::size_t, FusedInput&) {});
  }
};

void print(const char* what, const HitRun& r) {
  std::printf(
      "%s: %.0f ms clipped, %.2f deg beyond full scale; theta error max %.3f deg, end %.3f deg; "
      "theta_dot error while clipped %.3f rad/s\n",
      what, r.saturated_s * 1e3, r.clipped_angle / kDeg, r.theta_err_max / kDeg,
      r.theta_err_end / kDeg, r.theta_dot_err_max_sat);
}

TEST_F(SaturationTest, PitchRateFromTheWheelsWhileTheGyroClips) {
  // An accelerometer that does not clip in this push (+-18 g, configured as such): every clipped
  // gyro sample gets the wheels' pitch rate.
  const Scenario sc = push();
  const auto steps = testing::simulate(c, sc, clipping_imu(180.0));
  auto params = c.estimator;
  params.saturation.accel_range_m_s2 = 180.0;
  Estimator est(c.robot, params);
  const HitRun r = run(est, steps, sc.kick_at_s);
  print("wheels", r);
  // The push really clips the gyro, for long enough to matter: integrating the clipped rate
  // falls behind by the angle beyond full scale.
  ASSERT_GT(r.saturated_s, 0.05);
  ASSERT_GT(r.clipped_angle, 2 * kDeg);
  // The wheels' rate is w (off by millimetres per second) over a lever of about 0.6 m: the
  // tilt stays within a tenth of what the clip takes away, and the rate the LQR gets within
  // 0.1 rad/s where the clipped one is off by up to the excess (here above 1 rad/s).
  EXPECT_LT(r.theta_err_max, 0.1 * r.clipped_angle);
  EXPECT_LT(r.theta_dot_err_max_sat, 0.1);
  EXPECT_LT(r.theta_err_end, 0.1 * kDeg);
  EXPECT_TRUE(r.error_within_3_sigma);
}

TEST_F(SaturationTest, BothClipping) {
  // The ADIS16460: while the push lasts the accelerometer clips as well, no velocity for the
  // substitute then, the clipped rate is held and the covariance grows; the rebound after it
  // has the wheels' rate. The error stays under the angle the clip takes away and inside the
  // filter's own 3 sigma (integrating the clipped rate with the covariance of an exact gyro is
  // not: its error is many sigma for a while), and is gone once the accelerometer is back.
  const Scenario sc = push();
  const auto steps = testing::simulate(c, sc, clipping_imu());
  Estimator est(c.robot, c.estimator);
  const HitRun r = run(est, steps, sc.kick_at_s);
  print("both", r);
  ASSERT_GT(r.clipped_angle, 2 * kDeg);
  EXPECT_LT(r.theta_err_max, r.clipped_angle);
  EXPECT_TRUE(r.error_within_3_sigma);
  EXPECT_LT(r.theta_err_end, 0.1 * kDeg);
}

TEST_F(SaturationTest, WithoutWheelsTheClipIsHeldAndTheFilterReconverges) {
  // The wheel samples are lost for 0.6 s from the push on: no substitute, the clipped value is
  // held, and no compensation for the accelerometer either (the LQR brakes hard meanwhile: with
  // the grown covariance that deceleration would be taken for tilt). The tilt stays on the gyro
  // until the wheels are back, then the accelerometer pulls it in.
  const Scenario sc = push();
  const auto steps = testing::simulate(c, sc, clipping_imu());
  const auto kick = static_cast<std::size_t>(sc.kick_at_s / c.estimator.period_s);
  Estimator est(c.robot, c.estimator);
  const HitRun r = run(est, steps, sc.kick_at_s, [&](std::size_t i, FusedInput& in) {
    if (i >= kick && i < kick + 600) in.has_wheel = in.wheel_new = false;
  });
  print("held", r);
  ASSERT_GT(r.clipped_angle, 2 * kDeg);
  EXPECT_LT(r.theta_err_max, 1.0 * r.clipped_angle);
  EXPECT_TRUE(r.error_within_3_sigma);
  EXPECT_LT(r.theta_err_end, 0.1 * kDeg);
}

TEST_F(SaturationTest, StatusBitAloneMarksTheLargestAxisClipped) {
  // A sample flagged saturated whose values are all below the configured full scale (a range set
  // too high for this sensor) is not integrated as if exact: its largest axis counts as clipped
  // and, without the wheels for a substitute, the tilt uncertainty about it grows by the held
  // walk. The same sample unflagged does not.
  const auto variance_growth = [&](std::uint16_t status) {
    Estimator est(c.robot, c.estimator);
    SensorNoise n;
    std::mt19937_64 rng(5);
    std::int64_t stamp = 1'000'000'000;
    for (int i = 0; i < 500; ++i, stamp += 1'000'000) {
      est.update(testing::static_pose(c, 0, 0, stamp, n, rng));
    }
    FusedInput in = testing::static_pose(c, 0, 0, stamp, n, rng);
    in.imu.angular_velocity_rad_s = {0.01, 0.5, -0.01};
    in.imu.status = status;
    in.has_wheel = in.wheel_new = false;
    const double before = est.last().covariance_diag[data::EstimateCov::kTheta];
    return est.update(in).covariance_diag[data::EstimateCov::kTheta] - before;
  };
  const double walk = c.estimator.saturation.held_tilt_walk_rad_sqrt_s;
  const double expected = walk * walk * c.estimator.period_s;
  EXPECT_NEAR(variance_growth(data::ImuStatus::kGyroSaturated), expected, 0.1 * expected);
  EXPECT_LT(variance_growth(0), 0.01 * expected);
}

}  // namespace
}  // namespace ascento::estimator::testing
