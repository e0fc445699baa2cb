// The estimator in the first full balance loop (issue 7): simulator in lockstep, estimator, LQR
// and supervisor each their own process; the estimate is compared with the simulator's ground
// truth step by step.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>

#include "stack_run.hpp"

using namespace ascento::closed_loop;

namespace {
struct Rms {
  double sum = 0;
  int n = 0;
  void add(double e) {
    sum += e * e;
    ++n;
  }
  double value() const { return n ? std::sqrt(sum / n) : NAN; }
};
double wrap(double a) { return std::remainder(a, 2 * M_PI); }

// The angle between the estimated and the true up direction in the body frame: the tilt error
// over the full sphere (theta alone is ill-conditioned near |roll| = 90 degrees, sideways).
double tilt_error_rad(const data::StateEstimate& e, const data::GroundTruth& g) {
  const double th = e.theta_rad, ro = e.roll_rad;
  const double ue[3] = {-std::cos(ro) * std::sin(th), std::sin(ro), std::cos(ro) * std::cos(th)};
  // Truth: the world z axis in the body frame, R^T e_z, from the body-to-world quaternion.
  const auto& q = g.orientation_xyzw;
  const double x = q[0], y = q[1], z = q[2], w = q[3];
  const double ut[3] = {2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)};
  double dot = 0;
  for (int i = 0; i < 3; ++i) dot += ue[i] * ut[i];
  return std::acos(std::clamp(dot, -1.0, 1.0));
}
}  // namespace

TEST(EstimatorClosedLoop, TiltAndVelocityWhileBalancingAndDriving) {
  StackRun run(RunOptions{
      .name = "accuracy",
      .duration_s = 10,
      .operator_timeline = "[{t: 0.0, enable: true}, {t: 4.0, v: 0.8}, {t: 9.0, v: 0.0}]"});
  ASSERT_EQ(run.run(), 0) << run.launch_log();
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  Rms theta_balance, theta_drive, v_drive;
  double yaw_err_end = 0;
  int both = 0;
  for (const auto& [t, s] : w.steps) {
    if (!s.has_truth || !s.has_estimate) continue;
    ++both;
    const double et = s.estimate.theta_rad - s.truth.theta_rad;
    // The filter settles for about 1 s after start (INITIALIZING covers the first 0.2 s only).
    if (t > 1'000'000'000 && t < 4'000'000'000) theta_balance.add(et);
    if (t > 5'000'000'000 && t < 9'000'000'000) {
      theta_drive.add(et);
      v_drive.add(s.estimate.v_m_s - s.truth.v_m_s);
    }
    yaw_err_end = wrap(s.estimate.gamma_rad - s.truth.gamma_rad);
  }
  EXPECT_GT(both, 9900);
  const double deg = 180 / M_PI;
  std::printf(
      "estimator: theta RMS error %.3f deg balancing, %.3f deg driving at 0.8 m/s; v RMS error "
      "%.4f m/s; "
      "yaw error after 10 s %.3f deg\n",
      theta_balance.value() * deg, theta_drive.value() * deg, v_drive.value(), yaw_err_end * deg);
  EXPECT_LT(theta_balance.value() * deg, 0.5);
  EXPECT_LT(theta_drive.value() * deg, 0.5);
  EXPECT_LT(v_drive.value(), 0.05);
}

// A 0.1 s wheel-encoder dropout while balancing: flagged while it lasts, cleared after, the
// velocity estimate recovers and the robot stays up (in lockstep the estimator gives up on a
// missing sample after sync.exact_wait_s of wall time).
TEST(EstimatorClosedLoop, WheelDropoutIsFlaggedAndTheEstimateRecovers) {
  StackRun run(RunOptions{.name = "dropout",
                          .duration_s = 5,
                          .sim_params = {{"simulator.disturbances",
                                          "[{kind: sensor_dropout, sensor: wheel, start_s: 2.0, "
                                          "duration_s: 0.1}]"},
                                         {"simulator.lockstep.expect_readers.wheel_state", "1"}}});
  ASSERT_EQ(run.run(), 0) << run.launch_log();
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  bool flagged_during = false, flagged_after = false;
  Rms after;
  for (const auto& [t, s] : w.steps) {
    if (!s.has_estimate) continue;
    const bool f = s.estimate.status & data::EstimateStatus::kWheelDropout;
    if (t > 2'010'000'000 && t < 2'100'000'000 && f) flagged_during = true;
    if (t > 3'000'000'000) {
      flagged_after = flagged_after || f;
      if (s.has_truth) after.add(s.estimate.v_m_s - s.truth.v_m_s);
    }
  }
  std::printf("wheel dropout 0.1 s: v RMS error %.4f m/s from 1 s after it, max |theta| %s rad\n",
              after.value(), run.figure("max_abs_theta_rad").c_str());
  EXPECT_TRUE(flagged_during) << "the dropout was not flagged";
  EXPECT_FALSE(flagged_after) << "still flagged 0.9 s after the data came back";
  EXPECT_LT(after.value(), 0.05);
  EXPECT_EQ(run.figure("body_contact_steps"), "0");
}

// Each of the paper's four resting positions, the robot enabled (the supervisor holds the
// posture): the resting position is recognised and the tilt is right.
TEST(EstimatorClosedLoop, RestingPositionsAndTiltInEachOfThem) {
  const std::vector<std::pair<std::string, data::Resting>> cases = {
      {"laying", data::Resting::kLaying},
      {"sitting", data::Resting::kSitting},
      {"planking", data::Resting::kPlanking},
      {"sideways", data::Resting::kSideways}};
  for (const auto& [state, expected] : cases) {
    StackRun run(RunOptions{.name = "rest-" + state,
                            .duration_s = 1.5,
                            .initial_state = state,
                            .enable_without_operator = true});
    ASSERT_EQ(run.run(), 0) << state << "\n" << run.launch_log();
    auto& w = run.watcher();
    std::lock_guard<std::mutex> l(w.mu);
    const auto& last = w.steps.rbegin()->second;
    const Sample* s = nullptr;
    for (auto it = w.steps.rbegin(); it != w.steps.rend(); ++it) {
      if (it->second.has_estimate && it->second.has_truth) {
        s = &it->second;
        break;
      }
    }
    (void)last;
    ASSERT_NE(s, nullptr);
    std::printf(
        "%-9s estimate: resting %u theta %.1f deg roll %.1f deg h %.3f m, tilt error %.2f deg; "
        "truth theta %.1f deg roll %.1f deg, wheels on the floor %d%d, body %d\n",
        state.c_str(), static_cast<unsigned>(data::to_underlying(s->estimate.resting_position)),
        s->estimate.theta_rad * 180 / M_PI, s->estimate.roll_rad * 180 / M_PI, s->estimate.h_m,
        tilt_error_rad(s->estimate, s->truth) * 180 / M_PI, s->truth.theta_rad * 180 / M_PI,
        s->truth.roll_rad * 180 / M_PI, s->truth.wheel_contact[0], s->truth.wheel_contact[1],
        s->truth.body_contact);
    // The robot really lies in that posture (what touches the floor, as in sim_core_test).
    const bool w0 = s->truth.wheel_contact[0], w1 = s->truth.wheel_contact[1];
    EXPECT_TRUE(s->truth.body_contact) << state;
    if (expected == data::Resting::kLaying) {
      EXPECT_TRUE(!w0 && !w1) << state;
    }
    if (expected == data::Resting::kSitting || expected == data::Resting::kPlanking) {
      EXPECT_TRUE(w0 && w1) << state;
    }
    if (expected == data::Resting::kSideways) {
      EXPECT_NE(w0, w1) << state;
    }
    EXPECT_EQ(s->estimate.resting_position, expected) << state;
    EXPECT_LT(tilt_error_rad(s->estimate, s->truth) * 180 / M_PI, 3.0) << state;
  }
}

// Yaw drift over 60 s (issue 7 asks for the figure): the heading is integrated from the gyro
// (its bias estimated at standstill) fused with the wheels' differential speed, so it drifts;
// the run balances 5 s, then drives a 0.6 m/s loop at 0.4 rad/s and comes back to standstill.
// Composed deployment: 60 s of simulated time in about 20 s.
TEST(EstimatorClosedLoop, YawDriftOverSixtySecondsIsReported) {
  StackRun run(RunOptions{.name = "yaw60",
                          .composed = true,
                          .duration_s = 60,
                          .operator_timeline =
                              "[{t: 0.0, enable: true}, {t: 5.0, v: 0.6, omega: 0.4}, "
                              "{t: 55.0, v: 0.0, omega: 0.0}]"});
  ASSERT_EQ(run.run(), 0) << run.launch_log();
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  double yaw0 = NAN, yaw_end = NAN, turned = 0, last_truth = NAN;
  for (const auto& [t, s] : w.steps) {
    if (!s.has_truth || !s.has_estimate) continue;
    const double err = wrap(s.estimate.gamma_rad - s.truth.gamma_rad);
    if (std::isnan(yaw0) && t > 1'000'000'000) yaw0 = err;
    yaw_end = err;
    if (!std::isnan(last_truth)) turned += std::abs(wrap(s.truth.gamma_rad - last_truth));
    last_truth = s.truth.gamma_rad;
  }
  const double drift_deg = wrap(yaw_end - yaw0) * 180 / M_PI;
  std::printf(
      "yaw drift over 60 s: %.3f deg after turning %.0f deg in total (%.4f deg per turned rad)\n",
      drift_deg, turned * 180 / M_PI, drift_deg / turned);
  EXPECT_GT(turned, 15.0) << "the robot did not drive the loop";
  EXPECT_EQ(run.figure("body_contact_steps"), "0");
  // A heading error of a few degrees a minute is what the wheels and a calibrated gyro give;
  // beyond 5 degrees something is wrong with the fusion.
  EXPECT_LT(std::abs(drift_deg), 5.0);
}
