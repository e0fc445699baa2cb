// The estimator core against a synthetic truth (test/synthetic.hpp): accuracy balancing and
// driving, gyro bias, dropouts, flight, slip, resting positions, malformed input.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "ascento/estimator/estimator.hpp"
#include "synthetic.hpp"

// In the test helpers' namespace: Scenario, SensorNoise, Step, kDeg as they are.
namespace ascento::estimator::testing {
namespace {

struct Errors {
  double theta_rms = 0, v_rms = 0, theta_dot_rms = 0, omega_rms = 0, h_max = 0;
  int n = 0;
};

// Driving scenario shared by the tests below.
Scenario driving(double duration_s) {
  Scenario sc;
  sc.duration_s = duration_s;
  sc.v_ref = [](double t) { return t < 1 ? 0.0 : 1.0; };
  sc.omega_ref = [](double t) { return t > 4 ? 0.3 : 0.0; };
  return sc;
}

class EstimatorTest : public ::testing::Test {
 protected:
  testing::Config c = testing::load_config();

  // The sensor steps of driving(duration_s) with the default noise.
  std::vector<Step> drive(double duration_s) const {
    return simulate(c, driving(duration_s), SensorNoise{});
  }

  // Runs the steps through a fresh estimator; errors over steps at or after `from_s`.
  Errors run(Estimator& est, const std::vector<Step>& steps, double from_s) {
    Errors e;
    for (std::size_t i = 0; i < steps.size(); ++i) {
      const Estimate& out = est.update(steps[i].in);
      EXPECT_TRUE(out.valid);
      if (static_cast<double>(i) * c.estimator.period_s < from_s) continue;
      const auto& t = steps[i].truth;
      e.theta_rms += std::pow(testing::wrap(out.theta_rad - t.theta), 2);
      e.v_rms += std::pow(out.v_m_s - t.v, 2);
      e.theta_dot_rms += std::pow(out.theta_dot_rad_s - t.theta_dot, 2);
      e.omega_rms += std::pow(out.omega_rad_s - t.omega, 2);
      e.h_max = std::max(e.h_max, std::abs(out.h_m - t.h));
      ++e.n;
    }
    e.theta_rms = std::sqrt(e.theta_rms / e.n);
    e.v_rms = std::sqrt(e.v_rms / e.n);
    e.theta_dot_rms = std::sqrt(e.theta_dot_rms / e.n);
    e.omega_rms = std::sqrt(e.omega_rms / e.n);
    return e;
  }
};

TEST_F(EstimatorTest, BalancingThetaErrorBelowHalfADegreeRms) {
  Scenario sc;
  sc.duration_s = 20;
  sc.disturbance_nm = 0.4;
  SensorNoise n;
  n.gyro_bias_rad_s = {0.004, -0.006, 0.005};
  const auto steps = testing::simulate(c, sc, n);
  Estimator est(c.robot, c.estimator);
  const Errors e = run(est, steps, 1.0);
  std::printf("balancing: theta %.3f deg rms, theta_dot %.4f rad/s, v %.4f m/s, omega %.4f rad/s\n",
              e.theta_rms / kDeg, e.theta_dot_rms, e.v_rms, e.omega_rms);
  EXPECT_LT(e.theta_rms, 0.5 * kDeg);
  EXPECT_LT(e.v_rms, 0.05);
  EXPECT_LT(e.h_max, 0.005);
  EXPECT_EQ(est.last().status & data::EstimateStatus::kDegraded, 0);
}

TEST_F(EstimatorTest, DrivingThetaAndVelocityErrors) {
  Scenario sc;
  sc.duration_s = 20;
  // Accelerate to 1.5 m/s, turn, brake, reverse: the accelerometer sees driving accelerations.
  sc.v_ref = [](double t) {
    if (t < 2) return 0.0;
    if (t < 8) return 1.5;
    if (t < 12) return 0.5;
    if (t < 16) return -1.0;
    return 0.0;
  };
  sc.omega_ref = [](double t) { return (t > 5 && t < 10) ? 0.8 : 0.0; };
  SensorNoise n;
  n.gyro_bias_rad_s = {-0.003, 0.005, -0.004};
  n.seed = 7;
  const auto steps = testing::simulate(c, sc, n);
  double v_max = 0;
  for (const auto& s : steps) v_max = std::max(v_max, std::abs(s.truth.v));
  ASSERT_GT(v_max, 1.2) << "the scenario does not drive";
  Estimator est(c.robot, c.estimator);
  const Errors e = run(est, steps, 1.0);
  std::printf("driving: theta %.3f deg rms, theta_dot %.4f rad/s, v %.4f m/s, omega %.4f rad/s\n",
              e.theta_rms / kDeg, e.theta_dot_rms, e.v_rms, e.omega_rms);
  EXPECT_LT(e.theta_rms, 0.5 * kDeg);
  EXPECT_LT(e.v_rms, 0.05);
  EXPECT_LT(e.omega_rms, 0.02);
  // Odometry follows the truth path (no slip here): a few cm over the run.
  const auto& last = steps.back();
  EXPECT_NEAR(est.last().x_m, last.truth.x, 0.1);
  EXPECT_NEAR(est.last().y_m, last.truth.y, 0.1);
  EXPECT_NEAR(est.last().s_m, last.truth.s, 0.1);
  EXPECT_NEAR(testing::wrap(est.last().gamma_rad - last.truth.gamma), 0, 0.05);
}

bool finite(const Estimate& e) {
  bool ok = std::isfinite(e.theta_rad) && std::isfinite(e.theta_dot_rad_s) &&
            std::isfinite(e.v_m_s) && std::isfinite(e.omega_rad_s) && std::isfinite(e.h_m) &&
            std::isfinite(e.beta_rad) && std::isfinite(e.roll_rad) && std::isfinite(e.x_m) &&
            std::isfinite(e.y_m) && std::isfinite(e.gamma_rad) && std::isfinite(e.s_m) &&
            std::isfinite(e.contact_probability);
  for (double x : e.covariance_diag) ok = ok && std::isfinite(x) && x >= 0;
  return ok;
}

TEST_F(EstimatorTest, ImuAwayFromTheHipAxisIsCompensated) {
  // The IMU 8 cm above and 5 cm ahead of the hip axis: pitching and turning move it, and the
  // accelerometer sees those accelerations; the lever arm terms must take them out.
  c.estimator.imu_position_m = {0.05, 0.0, 0.08};
  Scenario sc = driving(12);
  sc.disturbance_nm = 0.6;
  SensorNoise n;
  n.accel_m_s2 = 0.2;
  n.seed = 3;
  const auto steps = testing::simulate(c, sc, n);
  Estimator est(c.robot, c.estimator);
  const Errors e = run(est, steps, 1.0);
  std::printf("imu offset: theta %.3f deg rms, v %.4f m/s rms\n", e.theta_rms / kDeg, e.v_rms);
  EXPECT_LT(e.theta_rms, 0.5 * kDeg);
  EXPECT_LT(e.v_rms, 0.05);
}

TEST_F(EstimatorTest, GyroBiasConverges) {
  Scenario sc = driving(30);
  SensorNoise n;
  n.gyro_bias_rad_s = {0.012, -0.015, 0.009};
  n.seed = 11;
  const auto steps = testing::simulate(c, sc, n);
  Estimator est(c.robot, c.estimator);
  double initial_err = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const auto& out = est.update(steps[i].in);
    if (i == 0) {
      for (int a = 0; a < 3; ++a)
        initial_err =
            std::max(initial_err, std::abs(out.gyro_bias_rad_s[a] - n.gyro_bias_rad_s(a)));
    }
  }
  const auto& b = est.last().gyro_bias_rad_s;
  std::printf("bias: true %.4f %.4f %.4f, estimated %.4f %.4f %.4f\n", n.gyro_bias_rad_s(0),
              n.gyro_bias_rad_s(1), n.gyro_bias_rad_s(2), b[0], b[1], b[2]);
  EXPECT_GT(initial_err, 0.008);
  for (int a = 0; a < 3; ++a) EXPECT_NEAR(b[a], n.gyro_bias_rad_s(a), 0.0015) << "axis " << a;
  // And the heading does not drift with the bias: the yaw bias was learnt from the wheels.
  EXPECT_NEAR(testing::wrap(est.last().gamma_rad - steps.back().truth.gamma), 0, 0.03);
}

// A hung IMU keeps sending its last reading: the second repeat and every later one are refused
// (IMU_DROPOUT, counted), the first is taken; after limits.imu_predict_steps predicted steps no
// estimate is published (dead reckoning); once the values move again the IMU is used again.
TEST_F(EstimatorTest, AFrozenImuIsRefusedFromItsSecondRepeat) {
  const auto steps = drive(3);
  Estimator est(c.robot, c.estimator);
  const std::size_t from = 1000, to = 1100;  // frozen over [1.0, 1.1) s
  const auto frozen = steps[from - 1].in.imu;
  std::uint32_t rejected_before = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    FusedInput in = steps[i].in;
    if (i >= from && i < to) {
      in.imu.angular_velocity_rad_s = frozen.angular_velocity_rad_s;
      in.imu.linear_acceleration_m_s2 = frozen.linear_acceleration_m_s2;
    }
    const auto& out = est.update(in);
    const std::size_t refused = i > from && i < to ? i - from : 0;  // 1 for the second repeat
    EXPECT_EQ(out.valid, refused <= static_cast<std::size_t>(c.estimator.limits.imu_predict_steps))
        << i;
    const bool no_imu = (out.status & data::EstimateStatus::kImuDropout) != 0;
    if (i == from - 1) rejected_before = out.rejected_inputs;
    if (i < from || i == from) {
      EXPECT_FALSE(no_imu) << i;  // a first repeat is taken
    } else if (i < to) {
      EXPECT_TRUE(no_imu) << i;
    } else if (i > to + 1) {
      EXPECT_FALSE(no_imu) << i;
    }
    if (i == to - 1) EXPECT_EQ(out.rejected_inputs, rejected_before + (to - from - 1));
  }
  // A repeated stamp is the same sample again, not a frozen one.
  Estimator again(c.robot, c.estimator);
  for (std::size_t i = 0; i < 200; ++i) {
    again.update(steps[i].in);
    const auto& out = again.update(steps[i].in);
    EXPECT_EQ(out.status & data::EstimateStatus::kImuDropout, 0) << i;
  }
}

TEST_F(EstimatorTest, DropoutsAreFlaggedDegradeGracefullyAndRecover) {
  const auto steps = drive(8);
  Estimator est(c.robot, c.estimator);
  const auto in_window = [](double t, double a, double b) { return t >= a && t < b; };
  double v_err_wheel_gap = 0, theta_err_imu_gap = 0, v_err_after = 0;
  int wheel_flagged = 0, wheel_steps = 0, hip_flagged = 0, hip_steps = 0, degraded_in_gap = 0;
  bool imu_gap_flagged = false;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const double t = static_cast<double>(i) * 1e-3;
    if (in_window(t, 6.0, 6.03)) continue;  // 30 IMU samples lost (and everything else with them)
    FusedInput in = steps[i].in;
    const bool wheel_gap = in_window(t, 3.0, 3.3), hip_gap = in_window(t, 5.0, 5.2);
    if (wheel_gap) in.has_wheel = false;
    if (hip_gap) in.has_hip = false;
    const auto& out = est.update(in);
    ASSERT_TRUE(out.valid && finite(out));
    const auto& tr = steps[i].truth;
    if (wheel_gap) {
      ++wheel_steps;
      wheel_flagged += (out.status & data::EstimateStatus::kWheelDropout) != 0;
      if (t > 3.03) degraded_in_gap += (out.status & data::EstimateStatus::kDegraded) != 0;
      v_err_wheel_gap = std::max(v_err_wheel_gap, std::abs(out.v_m_s - tr.v));
    }
    if (hip_gap) {
      ++hip_steps;
      hip_flagged += (out.status & data::EstimateStatus::kHipDropout) != 0;
      EXPECT_NEAR(out.h_m, tr.h, 0.005);
    }
    if (in_window(t, 6.03, 6.031)) {
      imu_gap_flagged = (out.status & data::EstimateStatus::kImuDropout) &&
                        (out.status & data::EstimateStatus::kDegraded);
    }
    if (in_window(t, 6.0, 6.5)) {
      theta_err_imu_gap =
          std::max(theta_err_imu_gap, std::abs(testing::wrap(out.theta_rad - tr.theta)));
    }
    if (in_window(t, 3.35, 4.0) || in_window(t, 5.25, 6.0) || t > 6.1) {
      EXPECT_EQ(
          out.status & (data::EstimateStatus::kWheelDropout | data::EstimateStatus::kHipDropout |
                        data::EstimateStatus::kImuDropout | data::EstimateStatus::kDegraded),
          0)
          << "at t = " << t;
      v_err_after = std::max(v_err_after, std::abs(out.v_m_s - tr.v));
    }
  }
  EXPECT_EQ(wheel_flagged, wheel_steps);
  EXPECT_EQ(hip_flagged, hip_steps);
  EXPECT_EQ(degraded_in_gap, 270);
  EXPECT_TRUE(imu_gap_flagged);
  std::printf(
      "dropouts: v error in a 0.3 s wheel gap %.4f m/s, theta error after a 30 ms IMU gap %.3f "
      "deg\n",
      v_err_wheel_gap, theta_err_imu_gap / kDeg);
  EXPECT_LT(v_err_wheel_gap, 0.1);  // the accelerometer carries v through the gap
  EXPECT_LT(theta_err_imu_gap, 1 * kDeg);
  EXPECT_LT(v_err_after, 0.03);
}

TEST_F(EstimatorTest, StepsWithoutTheirImuSampleArePredictedFlaggedAndNotCountedAsRejected) {
  // Lockstep IMU dropout: 20 steps whose wheel and hip samples came without their IMU sample.
  // The predictor's accuracy over them, with the publishing limit (limits.imu_predict_steps, 4:
  // later steps are not published) lifted; the limit itself:
  // AFrozenImuIsRefusedFromItsSecondRepeat.
  const auto steps = drive(4);
  EstimatorParams p = c.estimator;
  p.limits.imu_predict_steps = 1000;
  Estimator est(c.robot, p);
  double theta_err = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const double t = static_cast<double>(i) * 1e-3;
    FusedInput in = steps[i].in;
    const bool gap = t >= 2.0 && t < 2.02;
    if (gap) {
      const std::int64_t stamp = in.imu.header.stamp_ns;
      in.imu = data::Imu{};
      in.imu.header.stamp_ns = stamp;
      in.imu_missing = true;
    }
    const auto& out = est.update(in);
    ASSERT_TRUE(out.valid && finite(out)) << "at t = " << t;
    if (gap) {
      EXPECT_EQ(out.header.stamp_ns, in.imu.header.stamp_ns);
      EXPECT_NE(out.status & data::EstimateStatus::kImuDropout, 0) << "at t = " << t;
    }
    if (t >= 2.0 && t < 2.5) {
      theta_err =
          std::max(theta_err, std::abs(testing::wrap(out.theta_rad - steps[i].truth.theta)));
    }
    if (t > 2.1) {
      EXPECT_EQ(out.status & data::EstimateStatus::kImuDropout, 0) << "at t = " << t;
    }
  }
  EXPECT_EQ(est.last().rejected_inputs, 0u) << "a missing sample is not a malformed one";
  EXPECT_LT(theta_err, 0.5 * kDeg);
}

TEST_F(EstimatorTest, FlightPhaseStopsOdometryAndIsDetected) {
  // Drive at 1 m/s, then 0.3 s of ballistic flight: the accelerometer reads free fall, the legs
  // carry nothing, and the unloaded wheels spin up to 30 rad/s (which would read as 3 m/s).
  const auto ground = drive(6);
  const std::size_t k0 = 3000, n_flight = 300;
  std::mt19937_64 rng(5);
  std::normal_distribution<double> gauss(0.0, 1.0);
  const auto legs = model::make_leg_kinematics(c.robot);
  Estimator est(c.robot, c.estimator);
  const double v0 = ground[k0].truth.v, theta0 = ground[k0].truth.theta;
  const double thd0 = ground[k0].truth.theta_dot;
  std::int64_t shift = 0;
  int detected_after = -1, landed_after = -1;
  double v_err_flight = 0, theta_err_flight = 0, v_err_landed = 0;
  for (std::size_t i = 0; i < ground.size(); ++i) {
    if (i == k0) {
      for (std::size_t j = 0; j < n_flight; ++j) {
        FusedInput f = ground[k0].in;
        f.imu.header.stamp_ns += static_cast<std::int64_t>(j) * 1'000'000;
        f.wheel.header.stamp_ns = f.hip.header.stamp_ns = f.imu.header.stamp_ns;
        // Ballistic: no torque on the body, so it keeps the pitch rate it took off with.
        for (int a = 0; a < 3; ++a) {
          f.imu.angular_velocity_rad_s[a] = (a == 1 ? thd0 : 0.0) + 0.003 * gauss(rng);
          f.imu.linear_acceleration_m_s2[a] = 0.05 * gauss(rng);
        }
        for (int w = 0; w < 2; ++w) {
          f.wheel.velocity_rad_s[w] = std::min(30.0, 10.0 + 0.2 * static_cast<double>(j));
          f.hip.torque_nm[w] = -legs.spring_hip_torque(f.hip.position_rad[w]) + 0.2 * gauss(rng);
        }
        const auto& out = est.update(f);
        ASSERT_TRUE(out.valid && finite(out));
        if (detected_after < 0 && !out.ground_contact &&
            (out.status & data::EstimateStatus::kNoContact)) {
          detected_after = static_cast<int>(j);
        }
        if (j > 20) {
          EXPECT_FALSE(out.ground_contact) << j;
          EXPECT_LT(out.contact_probability, 0.4);
        }
        v_err_flight = std::max(v_err_flight, std::abs(out.v_m_s - v0));
        const double theta_true = theta0 + thd0 * 1e-3 * static_cast<double>(j);
        theta_err_flight = std::max(theta_err_flight, std::abs(out.theta_rad - theta_true));
      }
      shift = static_cast<std::int64_t>(n_flight) * 1'000'000;
    }
    FusedInput f = ground[i].in;
    f.imu.header.stamp_ns += shift;
    f.wheel.header.stamp_ns = f.hip.header.stamp_ns = f.imu.header.stamp_ns;
    const auto& out = est.update(f);
    ASSERT_TRUE(out.valid && finite(out));
    if (i >= k0) {
      const std::size_t j = i - k0;
      if (landed_after < 0 && out.ground_contact) landed_after = static_cast<int>(j);
      if (j > 100) v_err_landed = std::max(v_err_landed, std::abs(out.v_m_s - ground[i].truth.v));
    }
  }
  std::printf(
      "flight: detected after %d ms, contact again %d ms after landing, v error in flight "
      "%.4f m/s, after landing %.4f m/s\n",
      detected_after, landed_after, v_err_flight, v_err_landed);
  ASSERT_GE(detected_after, 0);
  EXPECT_LE(detected_after, 15);
  ASSERT_GE(landed_after, 0);
  EXPECT_LE(landed_after, 15);
  EXPECT_LT(v_err_flight, 0.03);  // the spinning wheels never got into v
  EXPECT_LT(theta_err_flight, 0.5 * kDeg);
  EXPECT_LT(v_err_landed, 0.03);
}

TEST_F(EstimatorTest, WheelSlipIsDetectedAndKeptOutOfTheVelocity) {
  const auto steps = drive(7);
  Estimator est(c.robot, c.estimator);
  int slip_both = 0, slip_one = 0;
  double v_err = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    const double t = static_cast<double>(i) * 1e-3;
    FusedInput in = steps[i].in;
    const bool both = t >= 3.0 && t < 3.15, one = t >= 5.0 && t < 5.1;
    if (both) {  // both wheels spin 20 rad/s faster than rolling (2 m/s)
      for (auto& w : in.wheel.velocity_rad_s) w += 20.0;
    }
    if (one) in.wheel.velocity_rad_s[0] += 15.0;  // the left wheel spins alone
    const auto& out = est.update(in);
    ASSERT_TRUE(out.valid && finite(out));
    if (both) slip_both += (out.status & data::EstimateStatus::kWheelSlip) != 0;
    if (one) slip_one += (out.status & data::EstimateStatus::kWheelSlip) != 0;
    if (t > 1.0) v_err = std::max(v_err, std::abs(out.v_m_s - steps[i].truth.v));
    if ((t > 3.2 && t < 5.0) || t > 5.2) {
      EXPECT_EQ(out.status & data::EstimateStatus::kWheelSlip, 0) << t;
    }
  }
  std::printf("slip: flagged %d/150 and %d/100 steps, max v error %.4f m/s\n", slip_both, slip_one,
              v_err);
  EXPECT_EQ(slip_both, 150);
  EXPECT_EQ(slip_one, 100);
  EXPECT_LT(v_err, 0.05);
}

struct Pose {
  const char* name;
  double theta, roll;
  data::Resting expected;
  bool legs_extended = false;
};

TEST_F(EstimatorTest, RestingPositionsFromStaticPoses) {
  const Pose poses[] = {
      {"upright", 0.02, 0.0, data::Resting::kNone},
      {"leaning", -0.4, 0.1, data::Resting::kNone},
      {"sitting", -1.0, 0.0, data::Resting::kSitting},
      {"laying", -1.65, 0.05, data::Resting::kLaying},
      {"laying past the vertical", -2.2, 0.0, data::Resting::kLaying},
      // Far back at nearly the laying tilt, but on the wheels: the legs are extended.
      {"sitting far back on extended legs", -1.48, 0.0, data::Resting::kSitting, true},
      {"laying flat, legs retracted", -1.57, 0.0, data::Resting::kLaying},
      {"planking", 1.25, -0.05, data::Resting::kPlanking},
      {"sideways left", 0.3, 1.45, data::Resting::kSideways},
      {"sideways right", -0.5, -1.4, data::Resting::kSideways},
  };
  SensorNoise n;
  n.gyro_bias_rad_s = {0.002, -0.002, 0.001};
  const auto legs = model::make_leg_kinematics(c.robot);
  const double q_extended = legs.hip_angle_max();
  ASSERT_GT(legs.height(q_extended), c.estimator.resting.laying_max_height_m + 0.05);
  for (const auto& p : poses) {
    Estimator est(c.robot, c.estimator);
    std::mt19937_64 rng(9);
    for (int i = 0; i < 1500; ++i) {
      const auto in = testing::static_pose(c, p.theta, p.roll, 1'000'000'000 + i * 1'000'000LL, n,
                                           rng, p.legs_extended ? q_extended : std::nan(""));
      const auto& out = est.update(in);
      ASSERT_TRUE(out.valid && finite(out));
      if (i == 300) {
        EXPECT_EQ(out.resting_position, data::Resting::kNone)
            << p.name << ": before the dwell time";
      }
    }
    const auto& out = est.last();
    EXPECT_EQ(out.resting_position, p.expected) << p.name;
    EXPECT_NEAR(testing::wrap(out.theta_rad - p.theta), 0, 1 * kDeg) << p.name;
    EXPECT_NEAR(out.roll_rad, p.roll, 1 * kDeg) << p.name;
  }
}

TEST_F(EstimatorTest, RestingHasHysteresisAndEndsWithMotion) {
  Estimator est(c.robot, c.estimator);
  std::mt19937_64 rng(4);
  SensorNoise n;
  std::int64_t stamp = 1'000'000'000;
  // From the configured sitting bound and its hysteresis band (config/controllers.yaml).
  const double bound = c.estimator.resting.sitting_theta_rad;
  const double band = c.estimator.resting.hysteresis_rad;
  double theta = bound - 0.05;
  auto feed = [&](double rate, int steps) {
    for (int i = 0; i < steps; ++i) {
      theta += rate * 1e-3;
      auto in = testing::static_pose(c, theta, 0.0, stamp, n, rng);
      in.imu.angular_velocity_rad_s[1] += rate;
      stamp += 1'000'000;
      est.update(in);
    }
  };
  feed(0, 1000);
  EXPECT_EQ(est.last().resting_position, data::Resting::kSitting);
  // Slowly up to 0.03 rad short of the band's edge: inside the hysteresis band, still sitting.
  const int in_band = static_cast<int>(std::lround((0.05 + band - 0.03) / 0.1 * 1000));
  feed(0.1, in_band);
  EXPECT_NEAR(est.last().theta_rad, bound + band - 0.03, 0.5 * kDeg);
  EXPECT_EQ(est.last().resting_position, data::Resting::kSitting);
  feed(0.1, 1000);  // on by 0.1 rad: out of the band
  EXPECT_EQ(est.last().resting_position, data::Resting::kNone);
  theta = -1.0;
  Estimator est2(c.robot, c.estimator);
  for (int i = 0; i < 1000; ++i) {
    est2.update(testing::static_pose(c, theta, 0, stamp + i * 1'000'000LL, n, rng));
  }
  EXPECT_EQ(est2.last().resting_position, data::Resting::kSitting);
  // The stand-up starts: the body turns at 2 rad/s, no longer resting at once.
  auto in = testing::static_pose(c, theta, 0, stamp + 1000 * 1'000'000LL, n, rng);
  in.imu.angular_velocity_rad_s[1] = 2.0;
  EXPECT_EQ(est2.update(in).resting_position, data::Resting::kNone);
}

TEST_F(EstimatorTest, MalformedInputIsRejectedCountedAndNeverPropagated) {
  const auto steps = drive(3);
  Estimator est(c.robot, c.estimator);
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  std::uint32_t expected_rejected = 0;
  for (std::size_t i = 0; i < 1000; ++i) est.update(steps[i].in);
  ASSERT_EQ(est.rejected_inputs(), 0u);

  auto expect_flagged = [&](const Estimate& out, std::uint16_t bits, const char* what) {
    EXPECT_TRUE(out.valid) << what;
    EXPECT_TRUE(finite(out)) << what;
    EXPECT_EQ(out.status & bits, bits) << what;
    EXPECT_EQ(out.rejected_inputs, expected_rejected) << what;
  };
  // A NaN gyro and an infinite accelerometer: predicted from the last good rates, flagged.
  FusedInput in = steps[1000].in;
  in.imu.angular_velocity_rad_s[1] = nan;
  ++expected_rejected;
  expect_flagged(est.update(in),
                 data::EstimateStatus::kInputRejected | data::EstimateStatus::kImuDropout,
                 "nan gyro");
  in = steps[1001].in;
  in.imu.linear_acceleration_m_s2[2] = inf;
  ++expected_rejected;
  expect_flagged(est.update(in),
                 data::EstimateStatus::kInputRejected | data::EstimateStatus::kImuDropout,
                 "inf accel");
  in = steps[1002].in;
  in.imu.angular_velocity_rad_s[0] = 1e6;  // beyond any gyro's range
  ++expected_rejected;
  expect_flagged(est.update(in), data::EstimateStatus::kInputRejected, "absurd rate");
  // Wheel and hip values.
  in = steps[1003].in;
  in.wheel.velocity_rad_s[1] = nan;
  ++expected_rejected;
  expect_flagged(est.update(in),
                 data::EstimateStatus::kInputRejected | data::EstimateStatus::kWheelDropout,
                 "nan wheel");
  in = steps[1004].in;
  in.hip.position_rad[0] = 5.0;  // far outside the mechanical range
  ++expected_rejected;
  expect_flagged(est.update(in),
                 data::EstimateStatus::kInputRejected | data::EstimateStatus::kHipDropout,
                 "hip out of range");
  in = steps[1005].in;
  in.hip.torque_nm[1] = -inf;
  ++expected_rejected;
  expect_flagged(est.update(in),
                 data::EstimateStatus::kInputRejected | data::EstimateStatus::kHipDropout,
                 "inf hip torque");

  // Time going backwards and a repeated stamp: no estimate at all.
  in = steps[1000].in;
  ++expected_rejected;
  EXPECT_FALSE(est.update(in).valid);
  in = steps[1005].in;
  ++expected_rejected;
  EXPECT_FALSE(est.update(in).valid);
  EXPECT_EQ(est.rejected_inputs(), expected_rejected);
  // The next good sample carries the flag once, then it clears.
  expect_flagged(est.update(steps[1006].in), data::EstimateStatus::kInputRejected,
                 "after backwards");
  EXPECT_EQ(est.update(steps[1007].in).status & data::EstimateStatus::kInputRejected, 0);

  // One stamp 100 s ahead is a corrupt stamp: rejected, and the stream goes on from before it.
  in = steps[1008].in;
  in.imu.header.stamp_ns += 100'000'000'000LL;
  ++expected_rejected;
  EXPECT_FALSE(est.update(in).valid);
  for (std::size_t i = 1008; i < 1100; ++i) {
    const auto& out = est.update(steps[i].in);
    EXPECT_TRUE(out.valid && finite(out));
  }
  EXPECT_EQ(est.rejected_inputs(), expected_rejected);
  EXPECT_NEAR(est.last().theta_rad, steps[1099].truth.theta, 0.5 * kDeg);
  EXPECT_NEAR(est.last().v_m_s, steps[1099].truth.v, 0.03);

  // A stream that really resumes 100 s later: the first sample is rejected, the second restarts.
  in = steps[1100].in;
  in.imu.header.stamp_ns += 100'000'000'000LL;
  ++expected_rejected;
  EXPECT_FALSE(est.update(in).valid);
  in = steps[1101].in;
  in.imu.header.stamp_ns += 100'000'000'000LL;
  const auto& restarted = est.update(in);
  EXPECT_TRUE(restarted.valid && finite(restarted));
  EXPECT_TRUE(restarted.status & data::EstimateStatus::kInitializing);
  EXPECT_TRUE(restarted.status & data::EstimateStatus::kImuDropout);
  EXPECT_EQ(est.rejected_inputs(), expected_rejected);

  // A sample that is malformed before anything else: no estimate, counted.
  Estimator fresh(c.robot, c.estimator);
  in = steps[0].in;
  in.imu.linear_acceleration_m_s2[0] = nan;
  EXPECT_FALSE(fresh.update(in).valid);
  EXPECT_EQ(fresh.rejected_inputs(), 1u);
  EXPECT_TRUE(fresh.update(steps[1].in).valid);
}

}  // namespace
}  // namespace ascento::estimator::testing
