// The supervisor in the closed loop: the Bullet simulator in lockstep and every component its own
// process over Fast DDS (issue 6): balance at standstill, follow a velocity setpoint, a killed
// estimator leads to the safe state within 10 steps, a rogue ctrl/lqr writer is rejected without
// changing the trajectory, and 60 s with the other core loaded give no safety trip.
#include <gtest/gtest.h>

#include <cmath>
#include <thread>

#include "stack_run.hpp"

using namespace ascento::closed_loop;

namespace {
// The safety trips of the last robot_mode; the caller holds w.mu.
int safety_trips(const Watcher& w) {
  return w.modes.empty() ? -1 : static_cast<int>(w.modes.back().safety_trips);
}
}  // namespace

TEST(SupervisorClosedLoop, BalancesAtStandstill) {
  StackRun run(RunOptions{.name = "standstill", .duration_s = 10});
  ASSERT_EQ(run.run(), 0) << run.launch_log() << run.log("simulator");
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  // Every step was answered: the lockstep simulator steps only on the command for its stamp.
  EXPECT_EQ(run.figure("steps"), "10000");
  double max_theta = 0, max_speed = 0;
  for (const auto& [t, s] : w.steps) {
    if (s.has_truth && t > 1'000'000'000) {
      max_theta = std::max(max_theta, std::abs(s.truth.theta_rad));
      max_speed = std::max(max_speed, std::abs(s.truth.v_m_s));
    }
  }
  EXPECT_LT(max_theta, 0.05);
  EXPECT_LT(max_speed, 0.05);
  EXPECT_EQ(run.figure("body_contact_steps"), "0");
  ASSERT_FALSE(w.modes.empty());
  EXPECT_EQ(w.modes.back().mode, ascento::data::Mode::kBalancing);
  EXPECT_EQ(w.modes.back().safety_trips, 0u);
  std::printf("standstill: max |theta| %.4f rad, max |v| %.4f m/s after 1 s\n", max_theta,
              max_speed);
}

TEST(SupervisorClosedLoop, FollowsAVelocitySetpoint) {
  StackRun run(RunOptions{
      .name = "velocity",
      .duration_s = 8,
      .operator_timeline = "[{t: 0.0, enable: true}, {t: 1.0, v: 0.5}, {t: 6.0, v: 0.0}]"});
  ASSERT_EQ(run.run(), 0) << run.launch_log() << run.log("simulator");
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  double sum = 0;
  int n = 0;
  for (const auto& [t, s] : w.steps) {
    if (s.has_truth && t >= 4'000'000'000 && t < 6'000'000'000) {
      sum += s.truth.v_m_s;
      ++n;
    }
  }
  ASSERT_GT(n, 1900);
  const double mean_v = sum / n;
  std::printf("velocity: mean v over 4-6 s %.3f m/s (setpoint 0.5), x at the end %s m\n", mean_v,
              run.figure("final_x_m").c_str());
  EXPECT_NEAR(mean_v, 0.5, 0.05);
  EXPECT_GT(std::stod(run.figure("final_x_m")), 2.0);
  EXPECT_EQ(safety_trips(w), 0);
}

TEST(SupervisorClosedLoop, KilledEstimatorLeadsToTheSafeStateWithinTenSteps) {
  StackRun run(RunOptions{.name = "killed", .duration_s = 4, .estimator_fatal = false});
  std::int64_t killed_at_sim = 0;
  ASSERT_EQ(run.run([&](StackRun& r) {
    // Kill the estimator once the simulation is past 2 s.
    ascento::testing::wait_until(
        [&] {
          std::lock_guard<std::mutex> l(r.watcher().mu);
          return !r.watcher().steps.empty() && r.watcher().steps.rbegin()->first > 2'000'000'000;
        },
        120);
    {
      std::lock_guard<std::mutex> l(r.watcher().mu);
      killed_at_sim = r.watcher().steps.rbegin()->first;
    }
    kill(r.pid_of("estimator"), SIGKILL);
  }),
            0)
      << run.launch_log();
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  std::int64_t last_estimate = -1, first_safe = -1;
  for (const auto& [t, s] : w.steps) {
    if (s.has_estimate) last_estimate = t;
  }
  for (const auto& [t, s] : w.steps) {
    // Step stamps only (the supervisor's last command at shutdown is stamped 1 ns after a step).
    if (t > last_estimate && t % 1'000'000 == 0 && s.has_command &&
        s.command.mode == data::to_underlying(data::Mode::kSafeStop)) {
      first_safe = t;
      break;
    }
  }
  ASSERT_GT(last_estimate, 0);
  ASSERT_GT(first_safe, 0) << "no safe command after the last estimate";
  const double steps = (first_safe - last_estimate) / 1e6;
  std::printf(
      "killed estimator at sim %.3f s: last estimate %.3f s, safe command %.3f s (%.0f steps)\n",
      killed_at_sim / 1e9, last_estimate / 1e9, first_safe / 1e9, steps);
  EXPECT_LE(steps, 10);
  // Nothing driven: the wheels at zero torque (a falling robot's, safe_state.stop_wheels) or
  // damped, the hips damped.
  const auto& c = w.steps.at(first_safe).command.targets;
  EXPECT_TRUE(c.wheel_mode != ascento::data::WheelMode::kTorque ||
              (c.wheel_torque_nm[0] == 0.0 && c.wheel_torque_nm[1] == 0.0));
  EXPECT_EQ(c.hip_mode[0], ascento::data::HipMode::kDamping);
  EXPECT_EQ(c.hip_mode[1], ascento::data::HipMode::kDamping);
  bool reported = false;
  for (const auto& m : w.modes)
    reported = reported || (m.mode == ascento::data::Mode::kSafeStop &&
                            m.reason == ascento::data::Reason::kEstimateStale);
  EXPECT_TRUE(reported);
}

TEST(SupervisorClosedLoop, RogueProposalsAreRejectedAndChangeNothing) {
  StackRun clean(RunOptions{.name = "clean", .duration_s = 3});
  ASSERT_EQ(clean.run(), 0) << clean.launch_log();
  StackRun rogue(RunOptions{
      .name = "rogue",
      .duration_s = 3,
      .extra_processes = {
          YAML::Load("{name: rogue, executable: " + std::string(std::getenv("ASCENTO_BUILD_DIR")) +
                     "/test_bin/closed_loop_rogue, ready: heartbeat, fatal: false}")}});
  ASSERT_EQ(rogue.run(), 0) << rogue.launch_log();
  const std::string h1 = clean.figure("state_hash"), h2 = rogue.figure("state_hash");
  std::uint32_t rejected = 0;
  {
    std::lock_guard<std::mutex> l(rogue.watcher().mu);
    std::string changes;  // what the supervisor said, for a failure's message
    for (const auto& m : rogue.watcher().modes) {
      rejected = std::max(rejected, m.rejected_proposals);
      changes += std::to_string(m.header.stamp_ns) + " " +
                 std::string(ascento::data::to_string(m.mode)) + ": " + m.detail.c_str() + "\n";
    }
    EXPECT_EQ(rogue.watcher().modes.back().safety_trips, 0u) << changes << rogue.launch_log();
  }
  std::printf("rogue: %u proposals rejected; trajectory hash %s (clean %s)\n", rejected, h2.c_str(),
              h1.c_str());
  EXPECT_GT(rejected, 100u);
  ASSERT_FALSE(h1.empty());
  EXPECT_EQ(h1, h2) << "the rogue changed the trajectory";
}

TEST(SupervisorClosedLoop, SixtySecondsWithTheOtherCoreLoadedGiveNoSafetyTrip) {
  std::atomic<bool> stop{false};
  std::thread load([&] {
    volatile std::uint64_t x = 0;
    while (!stop.load(std::memory_order_relaxed)) x = x + 1;
  });
  StackRun run(RunOptions{.name = "sixty", .duration_s = 60});
  const int rc = run.run();
  stop.store(true);
  load.join();
  ASSERT_EQ(rc, 0) << run.launch_log();
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  std::printf("60 s loaded: %s steps answered, real-time factor %s, safety trips %u\n",
              run.figure("steps").c_str(), run.figure("real_time_factor").c_str(),
              w.modes.back().safety_trips);
  EXPECT_EQ(run.figure("steps"), "60000");
  EXPECT_EQ(w.modes.back().safety_trips, 0u);
  EXPECT_EQ(w.modes.back().mode, ascento::data::Mode::kBalancing);
}
