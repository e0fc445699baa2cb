// The fall-recovery controller in the closed loop (issue 8, paper IV-C and V-C): the Bullet
// simulator in lockstep and every component its own process over Fast DDS. From each of the
// paper's resting positions the scripted operator asks for a stand-up:
//   - laying, sitting, planking: the robot ends balancing with |v| < 0.05 m/s (held 0.5 s), and
//     the largest horizontal excursion of the axle midpoint from where it lay until then is
//     under 2 m;
//   - sideways: refused (not recoverable), the robot is not moved.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>

#include "stack_run.hpp"

using namespace ascento::closed_loop;

namespace {

struct StandUpFigures {
  std::int64_t stand_up_ns = -1;  // first command in STANDING_UP
  std::int64_t balanced_ns = -1;  // first step of 0.5 s balancing with |v| < 0.05 m/s after it
  double excursion_m = -1;        // largest horizontal distance of the axle midpoint from t = 0
  data::Resting resting{};        // resting position the estimator reported at the request
  std::vector<std::uint8_t> phases;
  std::string detail;
};

StandUpFigures measure(Watcher& w) {
  StandUpFigures f;
  for (const auto& m : w.maneuvers) {
    if (m.maneuver == data::Maneuver::kStandUp) {
      f.phases.push_back(m.phase);
      if (!m.detail.empty()) f.detail = m.detail;
    }
  }
  const auto& first = w.steps.begin()->second.truth;
  const double x0 = first.axle_midpoint_m[0], y0 = first.axle_midpoint_m[1];
  // Balanced: in BALANCING with |v| < 0.05 m/s for 0.5 s on end (a speed passing through zero
  // while the LQR still brakes does not count); the excursion is measured until then.
  constexpr std::int64_t kHeldNs = 500'000'000;
  double excursion = 0, excursion_at_start = 0;
  std::int64_t calm_since = -1;
  for (const auto& [t, s] : w.steps) {
    if (!s.has_truth || !s.has_command) continue;
    if (f.stand_up_ns < 0 && s.command.mode == data::to_underlying(data::Mode::kStandingUp)) {
      f.stand_up_ns = t;
      if (s.has_estimate) f.resting = s.estimate.resting_position;
    }
    excursion = std::max(
        excursion, std::hypot(s.truth.axle_midpoint_m[0] - x0, s.truth.axle_midpoint_m[1] - y0));
    const bool calm = f.stand_up_ns >= 0 &&
                      s.command.mode == data::to_underlying(data::Mode::kBalancing) &&
                      std::abs(s.truth.v_m_s) < 0.05;
    if (!calm) {
      calm_since = -1;
      continue;
    }
    if (calm_since < 0) {
      calm_since = t;
      excursion_at_start = excursion;
    }
    if (t - calm_since >= kHeldNs) {
      f.balanced_ns = calm_since;
      f.excursion_m = excursion_at_start;
      break;
    }
  }
  return f;
}

std::string phase_list(const StandUpFigures& f) {
  std::string s;
  for (auto p : f.phases) s += std::to_string(p) + " ";
  return s + f.detail;
}

// Stands up from `initial_state`; returns the figures and checks the robot still balances,
// upright and slow, at the end of the run.
void stand_up(const std::string& initial_state, double request_s, double duration_s,
              data::Resting resting) {
  RunOptions o{.name = "stand-up-" + initial_state,
               .duration_s = duration_s,
               .initial_state = initial_state,
               .operator_timeline = "[{t: 0.0, enable: true}, {t: " + std::to_string(request_s) +
                                    ", request: stand_up}]",
               .maneuvers = true};
  StackRun run(o);
  ASSERT_EQ(run.run(), 0) << run.launch_log() << run.log("simulator");
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  const StandUpFigures f = measure(w);
  std::printf("trace: %s\n", run.write_trace().c_str());
  ASSERT_GE(f.stand_up_ns, 0) << "never STANDING_UP; last mode: "
                              << (w.modes.empty() ? "none" : w.modes.back().detail.view());
  EXPECT_EQ(f.resting, resting);
  ASSERT_GE(f.balanced_ns, 0) << "not balancing with |v| < 0.05 m/s; phases " << phase_list(f)
                              << "; last mode: " << w.modes.back().detail.view();
  std::printf(
      "stand-up from %s: requested %.3f s, balancing and |v| < 0.05 m/s at %.3f s, "
      "axle excursion until then %.3f m, phases %s\n",
      initial_state.c_str(), f.stand_up_ns / 1e9, f.balanced_ns / 1e9, f.excursion_m,
      phase_list(f).c_str());
  EXPECT_LT(f.excursion_m, 2.0);
  const auto& last = w.steps.rbegin()->second;
  EXPECT_EQ(w.modes.back().mode, data::Mode::kBalancing) << w.modes.back().detail.view();
  EXPECT_EQ(w.modes.back().safety_trips, 0u);
  EXPECT_LT(std::abs(last.truth.theta_rad), 0.1);
}

}  // namespace

// Not met yet (measured with config/recovery.yaml as committed, see components/recovery/README.md):
// in the simulator's resting postures the wheel torque alone (3 Nm per wheel, the motors' peak is
// 3.5 Nm) does not bring the body up.
// - laying (theta -1.57 rad): retract and the controlled extraction work and reach SITTING at
//   2.6 s, but the backward torque lifts the body only to -1.37 rad and it falls back onto its
//   back; aborted at the apply-torque time-out.
// - sitting (theta -1.47 rad, the body's rear edge on the floor): the backward torque lifts the
//   body to -1.37 rad, then it tips over onto its back (laying, -1.57 rad); never upright.
// - planking (theta +1.05 rad): the forward torque makes the robot skid forward on its front edge
//   with theta staying above 0.95 rad; aborted once faster than apply_torque.max_speed_m_s
//   (1.5 m/s; without that limit it skidded 10.9 m at up to 5.8 m/s), never upright.
TEST(RecoveryClosedLoop, StandsUpFromLaying) {
  stand_up("laying", 2.0, 9.0, data::Resting::kLaying);
}
TEST(RecoveryClosedLoop, StandsUpFromSitting) {
  stand_up("sitting", 1.0, 6.0, data::Resting::kSitting);
}
TEST(RecoveryClosedLoop, StandsUpFromPlanking) {
  stand_up("planking", 2.0, 8.0, data::Resting::kPlanking);
}

TEST(RecoveryClosedLoop, SidewaysIsRefusedAsNotRecoverable) {
  RunOptions o{.name = "stand-up-sideways",
               .duration_s = 2.5,
               .initial_state = "sideways",
               .operator_timeline = "[{t: 0.0, enable: true}, {t: 2.0, request: stand_up}]",
               .maneuvers = true};
  StackRun run(o);
  ASSERT_EQ(run.run(), 0) << run.launch_log() << run.log("simulator");
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  bool refused = false, standing_up = false;
  for (const auto& m : w.modes) {
    refused =
        refused || std::string(m.detail).find("sideways: not recoverable") != std::string::npos;
    standing_up = standing_up || m.mode == data::Mode::kStandingUp;
  }
  EXPECT_TRUE(refused) << (w.modes.empty() ? "no robot_mode" : w.modes.back().detail.view());
  EXPECT_FALSE(standing_up);
  ASSERT_FALSE(w.modes.empty());
  EXPECT_EQ(w.modes.back().mode, data::Mode::kResting);
  // Nothing drove the wheels: the resting safe state's damping all along (and the supervisor's
  // shutdown command at the end, stamped 1 ns after its last step: zero torque).
  for (const auto& [t, s] : w.steps) {
    if (!s.has_command) continue;
    const auto& c = s.command.targets;
    if (t % 1'000'000 == 0) {
      ASSERT_NE(c.wheel_mode, data::WheelMode::kTorque) << t;
    } else {
      ASSERT_TRUE(c.wheel_mode != data::WheelMode::kTorque ||
                  (c.wheel_torque_nm[0] == 0.0 && c.wheel_torque_nm[1] == 0.0))
          << t;
    }
  }
}
