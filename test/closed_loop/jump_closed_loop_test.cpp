// The jump controller in the closed loop (issue 8, paper IV-B and V-B): the Bullet simulator in
// lockstep and every component its own process over Fast DDS. The operator's client (this test)
// sets `jump_params` and a scripted operator sends the jump request; the figures are measured on
// the simulator's ground truth:
//   - on the spot: apex clearance of the wheels' lowest point within 0.03 m of the 0.10 m asked
//     (the calibrated take-off model's tolerance), printed beside its prediction (maneuver_status
//     at take-off); balancing again, |theta| < 5 deg one second after touchdown;
//   - while driving at 1 m/s: the same apex and landing criteria, the estimator's theta error
//     through the jump < 2 deg;
//   - onto the 0.10 m step with 0.9 m of run-up and 0.9 m of room after it: both wheels on the
//     step for >= 3 s, no body contact with the step, |theta| < 5 deg one second after landing,
//     the estimator's theta error < 2 deg; run-up and landing distances printed.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "stack_run.hpp"

using namespace ascento::closed_loop;

namespace {

constexpr double kWheelRadius = 0.10;  // robot.yaml wheel.radius_m
constexpr double kDeg = M_PI / 180.0;
constexpr std::int64_t kSecond = 1'000'000'000;

double wheel_bottom(const Sample& s) { return s.truth.axle_midpoint_m[2] - kWheelRadius; }
bool both_wheels(const Sample& s) { return s.truth.wheel_contact[0] && s.truth.wheel_contact[1]; }
bool any_wheel(const Sample& s) { return s.truth.wheel_contact[0] || s.truth.wheel_contact[1]; }

// What one jump did, from the ground truth, the estimates and the jump controller's statuses.
struct JumpFigures {
  std::int64_t start_ns = -1;      // RETRACT entered
  std::int64_t takeoff_ns = -1;    // last step with a wheel on the ground before the flight
  std::int64_t touchdown_ns = -1;  // first step with a wheel on the ground after it
  std::int64_t done_ns = -1;       // DONE (jump controller)
  double predicted_apex_m = -1;    // maneuver_status value at take-off
  double apex_m = -1;              // highest wheel bottom in flight, above the take-off floor
  double takeoff_floor_m = 0;
  double takeoff_x_m = 0, touchdown_x_m = 0, start_x_m = 0;
  double max_theta_error_rad = 0;  // |estimate - truth| from RETRACT to touchdown + 1 s
  double theta_1s_after_rad = 99;
  std::vector<std::uint8_t> phases;  // maneuver_status phases in order
  std::string abort_detail;
};

JumpFigures measure(Watcher& w) {
  JumpFigures f;
  for (const auto& m : w.maneuvers) {
    if (m.maneuver != data::Maneuver::kJump) continue;
    f.phases.push_back(m.phase);
    if (m.phase == data::JumpPhase::kRetract && f.start_ns < 0) f.start_ns = m.header.stamp_ns;
    if (m.phase == data::JumpPhase::kFlight) f.predicted_apex_m = m.value;
    if (m.phase == data::JumpPhase::kDone) f.done_ns = m.header.stamp_ns;
    if (m.phase == data::JumpPhase::kAborted) f.abort_detail = m.detail;
  }
  if (f.start_ns < 0) return f;
  // The flight: from the last step with a wheel on the ground after EXTRACT began to the first
  // step with one on the ground again (at least 20 ms later, so a skid of one wheel is no flight).
  std::int64_t extract_ns = -1;
  for (const auto& m : w.maneuvers) {
    if (m.maneuver == data::Maneuver::kJump && m.phase == data::JumpPhase::kExtract) {
      extract_ns = m.header.stamp_ns;
      break;
    }
  }
  if (extract_ns < 0) return f;
  std::int64_t last_ground = -1, airborne_since = -1;
  for (const auto& [t, s] : w.steps) {
    if (t < extract_ns || !s.has_truth) continue;
    if (any_wheel(s)) {
      if (airborne_since >= 0 && t - airborne_since >= 20'000'000) {
        f.takeoff_ns = last_ground;
        f.touchdown_ns = t;
        break;
      }
      airborne_since = -1;
      last_ground = t;
    } else if (airborne_since < 0) {
      airborne_since = t;
    }
  }
  if (f.takeoff_ns < 0 || f.touchdown_ns < 0) return f;
  const auto& s0 = w.steps.at(f.start_ns);
  const auto& sto = w.steps.at(f.takeoff_ns);
  const auto& std_ = w.steps.at(f.touchdown_ns);
  f.start_x_m = s0.truth.axle_midpoint_m[0];
  f.takeoff_x_m = sto.truth.axle_midpoint_m[0];
  f.touchdown_x_m = std_.truth.axle_midpoint_m[0];
  f.takeoff_floor_m = wheel_bottom(sto);
  for (auto it = w.steps.find(f.takeoff_ns); it != w.steps.find(f.touchdown_ns); ++it) {
    if (it->second.has_truth)
      f.apex_m = std::max(f.apex_m, wheel_bottom(it->second) - f.takeoff_floor_m);
  }
  for (const auto& [t, s] : w.steps) {
    if (t < f.start_ns || t > f.touchdown_ns + kSecond) continue;
    if (s.has_truth && s.has_estimate) {
      f.max_theta_error_rad =
          std::max(f.max_theta_error_rad, std::abs(s.estimate.theta_rad - s.truth.theta_rad));
    }
  }
  const auto after = w.steps.find(f.touchdown_ns + kSecond);
  if (after != w.steps.end() && after->second.has_truth)
    f.theta_1s_after_rad = after->second.truth.theta_rad;
  return f;
}

std::string phase_list(const JumpFigures& f) {
  std::string s;
  for (auto p : f.phases) s += std::to_string(p) + " ";
  return s;
}

// The paper's phase sequence, each reported once, in order.
void expect_full_sequence(const JumpFigures& f) {
  const std::vector<std::uint8_t> want = {data::JumpPhase::kRetract, data::JumpPhase::kTrigger,
                                          data::JumpPhase::kExtract, data::JumpPhase::kFlight,
                                          data::JumpPhase::kLand,    data::JumpPhase::kDone};
  ASSERT_GE(f.phases.size(), want.size()) << phase_list(f) << f.abort_detail;
  EXPECT_EQ(std::vector<std::uint8_t>(f.phases.begin(), f.phases.begin() + want.size()), want)
      << phase_list(f) << f.abort_detail;
}

// The robot balances at the end, never tripped the supervisor, and went back from JUMPING to
// BALANCING because the jump was done.
void expect_balancing_after(Watcher& w) {
  ASSERT_FALSE(w.modes.empty());
  EXPECT_EQ(w.modes.back().mode, data::Mode::kBalancing) << w.modes.back().detail.view();
  EXPECT_EQ(w.modes.back().safety_trips, 0u);
  bool done = false;
  for (const auto& m : w.modes) {
    done = done || (m.mode == data::Mode::kBalancing && m.reason == data::Reason::kManeuverDone);
  }
  EXPECT_TRUE(done) << "no BALANCING with reason MANEUVER_DONE";
}

// Runs the stack, prints where its trace went and measures the jump: the paper's full phase
// sequence and a flight in the ground truth (fatal failures end the caller via HasFatalFailure).
void run_jump(StackRun& run, JumpFigures& f) {
  ASSERT_EQ(run.run(), 0) << run.launch_log() << run.log("simulator");
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  f = measure(w);
  std::printf("trace: %s\n", run.write_trace().c_str());
  expect_full_sequence(f);
  ASSERT_GT(f.touchdown_ns, 0) << "no flight seen in the ground truth";
}

}  // namespace

TEST(JumpClosedLoop, OnTheSpotClearsTenCentimetresAndBalancesAfterLanding) {
  RunOptions o{
      .name = "jump-on-spot",
      .duration_s = 4.0,
      .operator_timeline = "[{t: 0.0, enable: true}, {t: 0.5, request: jump}]",
      .maneuvers = true,
      .jump_params = {.publish = true, .preset = data::JumpPreset::kOnSpot, .height_m = 0.10}};
  StackRun run(o);
  JumpFigures f;
  run_jump(run, f);
  if (::testing::Test::HasFatalFailure()) return;
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  std::printf(
      "jump on the spot: apex clearance %.3f m (take-off model %.3f m), take-off %.3f s, "
      "touchdown %.3f s, |theta| 1 s after touchdown %.2f deg, theta error %.2f deg\n",
      f.apex_m, f.predicted_apex_m, f.takeoff_ns / 1e9, f.touchdown_ns / 1e9,
      std::abs(f.theta_1s_after_rad) / kDeg, f.max_theta_error_rad / kDeg);
  EXPECT_NEAR(f.apex_m, 0.10, 0.03);
  EXPECT_NEAR(f.predicted_apex_m, 0.10, 0.005);
  EXPECT_LT(std::abs(f.theta_1s_after_rad), 5 * kDeg);
  expect_balancing_after(w);
}

TEST(JumpClosedLoop, WhileDrivingAtOneMetrePerSecondLandsAndBalances) {
  RunOptions o{
      .name = "jump-driving",
      .duration_s = 5.0,
      .operator_timeline = "[{t: 0.0, enable: true}, {t: 0.2, v: 1.0}, {t: 1.2, request: jump}]",
      .maneuvers = true,
      .jump_params = {.publish = true,
                      .preset = data::JumpPreset::kWhileDriving,
                      .height_m = 0.10,
                      .forward_velocity_m_s = 1.0}};
  StackRun run(o);
  JumpFigures f;
  run_jump(run, f);
  if (::testing::Test::HasFatalFailure()) return;
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  // The velocity the jump was triggered at: the ground truth when the extraction began (at take-off
  // itself the legs' push makes the axle's velocity jump).
  double v_takeoff = 0;
  for (const auto& m : w.maneuvers) {
    if (m.maneuver == data::Maneuver::kJump && m.phase == data::JumpPhase::kExtract) {
      v_takeoff = w.steps.at(m.header.stamp_ns).truth.v_m_s;
    }
  }
  std::printf(
      "jump while driving: v at the extraction %.2f m/s, apex clearance %.3f m (model %.3f m), "
      "flight "
      "%.3f m, |theta| 1 s after touchdown %.2f deg, estimator theta error %.2f deg\n",
      v_takeoff, f.apex_m, f.predicted_apex_m, f.touchdown_x_m - f.takeoff_x_m,
      std::abs(f.theta_1s_after_rad) / kDeg, f.max_theta_error_rad / kDeg);
  EXPECT_NEAR(v_takeoff, 1.0, 0.2);
  EXPECT_NEAR(f.apex_m, 0.10, 0.03);
  EXPECT_LT(std::abs(f.theta_1s_after_rad), 5 * kDeg);
  EXPECT_LT(f.max_theta_error_rad, 2 * kDeg);
  expect_balancing_after(w);
}

// The paper's step jump (V-B). `estimator_only`: check only the estimator's theta error through
// the jump (a test of its own, see below).
static void step_jump(bool estimator_only) {
  // sim/worlds/step_10cm.yaml: the step's edge at x = 1.5 m; the robot starts 0.9 m before it.
  constexpr double kEdge = 1.5, kRunUp = 0.9, kRoom = 0.9, kStepHeight = 0.10;
  RunOptions o{.name = "jump-step",
               .duration_s = 6.0,
               .initial_state = "before_step_10cm",
               .operator_timeline =
                   "[{t: 0.0, enable: true}, {t: 0.25, v: 0.65, request: jump}, {t: 2.5, v: 0.0}]",
               .maneuvers = true,
               .world = "step_10cm",
               .jump_params = {.publish = true, .preset = data::JumpPreset::kOntoStep}};
  StackRun run(o);
  JumpFigures f;
  run_jump(run, f);
  if (::testing::Test::HasFatalFailure()) return;
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  const double start_x = w.steps.begin()->second.truth.axle_midpoint_m[0];
  // Wheels on the step: both in contact and their bottom at the step's height; the longest run.
  std::int64_t on_since = -1, on_longest = 0;
  double max_x = 0;
  bool body_contact = false;
  for (const auto& [t, s] : w.steps) {
    if (!s.has_truth) continue;
    max_x = std::max(max_x, s.truth.axle_midpoint_m[0]);
    if (t >= f.start_ns) body_contact = body_contact || s.truth.body_contact;
    const bool on = both_wheels(s) && std::abs(wheel_bottom(s) - kStepHeight) < 0.02;
    if (on && on_since < 0) on_since = t;
    if (!on) on_since = -1;
    if (on_since >= 0) on_longest = std::max(on_longest, t - on_since);
  }
  std::printf(
      "jump onto the step: run-up %.3f m from the start to take-off (%.3f m to the edge), "
      "take-off %.3f m before the edge, landing %.3f m after the edge, furthest %.3f m after it, "
      "apex clearance %.3f m (model %.3f m), wheels on the step %.2f s, body contact %s, "
      "|theta| 1 s after landing %.2f deg, estimator theta error %.2f deg\n",
      f.takeoff_x_m - start_x, kEdge - start_x, kEdge - f.takeoff_x_m, f.touchdown_x_m - kEdge,
      max_x - kEdge, f.apex_m, f.predicted_apex_m, on_longest / 1e9, body_contact ? "yes" : "no",
      std::abs(f.theta_1s_after_rad) / kDeg, f.max_theta_error_rad / kDeg);
  if (estimator_only) {
    EXPECT_LT(f.max_theta_error_rad, 2 * kDeg);
    return;
  }
  EXPECT_NEAR(kEdge - start_x, kRunUp, 0.02);
  EXPECT_GE(on_longest, 3 * kSecond);
  EXPECT_FALSE(body_contact);
  EXPECT_LE(max_x - kEdge, kRoom);
  EXPECT_LT(std::abs(f.theta_1s_after_rad), 5 * kDeg);
  expect_balancing_after(w);
}

TEST(JumpClosedLoop, OntoATenCentimetreStepWithPaperRunUpAndRoom) { step_jump(false); }

// The estimator's theta error through the step jump (1.1 deg measured). It was 2.9 deg while
// the estimator assumed an uncalibrated gyro (initial bias uncertainty 0.05 rad/s): the hard
// start of the run-up, 0.1 s after power-on, then pulled the bias estimate with it.
TEST(JumpClosedLoop, EstimatorThetaErrorThroughTheStepJumpBelowTwoDegrees) { step_jump(true); }
