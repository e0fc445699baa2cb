// ascento teleop in the closed loop: the Bullet simulator and the balancing stack (estimator,
// LQR, supervisor: config/deployments/sim-balance.yaml, test/closed_loop/stack_run.hpp) in
// lockstep paced at most at wall speed (simulator.lockstep.max_rate_factor 1.0, so teleop's
// wall-clock commands meet sim time), with ascento-teleop as a process of the deployment on
// --sim-time. The operator takes over and drives forward at full deflection (v_max 1.0 m/s),
// then lets go of the dead-man: the robot must have driven forward, and must come to rest
// balancing once the supervisor finds the operator silent. Once with the virtual game controller,
// once with a SpaceMouse behind the fake spacenavd.
//
// Why these bounds: teleop and the supervisor each ramp v at 1.5 m/s^2, so the reference reaches
// 1.0 m/s 0.7 s after the take-over; the supervisor's closed-loop test shows the LQR within
// 0.05 m/s of a velocity setpoint a few seconds on, so 1 s after the ramp the robot is past
// 0.6 m/s. After the release the supervisor waits its 250 silent steps (0.25 s), ramps the
// reference to 0 in 0.7 s and the LQR settles: 2 s later |v| is below 0.1 m/s.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <string>

#include "stack_run.hpp"
#include "teleop_test_util.hpp"

namespace ascento::teleop::testing {
namespace {

namespace cl = ascento::closed_loop;

constexpr double kDurationS = 6.5;
constexpr double kReleaseSettleS = 2.0;  // from the release to the rest checks

// This test's own participant hearing operator_command (the run's watcher hears the rest).
class CommandWatcher final : public fw::Node {
 public:
  explicit CommandWatcher(fw::Context& ctx) : Node(ctx, "teleop_closed_loop_test") {
    subscribe(topics::kOperatorCommand,
              [this](const data::OperatorCommand& c, const fw::SampleMeta&) { log.add(c); });
  }
  CommandLog log;
};

struct Watched {
  std::unique_ptr<fw::Context> ctx;
  std::unique_ptr<CommandWatcher> node;
  Watched() {
    fw::ContextOptions o;
    o.process_name = "teleop_closed_loop_test";
    o.domain_id = fw::resolve_domain_id();
    ctx = std::make_unique<fw::Context>(o);
    node = std::make_unique<CommandWatcher>(*ctx);
    node->activate();
  }
  ~Watched() { node->shutdown(); }
};

cl::RunOptions run_options(const std::string& name, const std::string& teleop_entry) {
  cl::RunOptions o;
  o.name = name;
  o.duration_s = kDurationS;
  o.sim_params = {{"simulator.lockstep.max_rate_factor", "1.0"}};
  o.extra_processes = {YAML::Load(teleop_entry)};
  return o;
}

// The latest step the run's watcher has seen [s of sim time].
double sim_now(cl::StackRun& r) {
  std::lock_guard<std::mutex> l(r.watcher().mu);
  return r.watcher().steps.empty() ? 0.0 : r.watcher().steps.rbegin()->first * 1e-9;
}

// Drove forward from the take-over, came to rest balancing after the release.
void expect_drove_and_came_to_rest(cl::StackRun& run, const std::vector<data::OperatorCommand>& all,
                                   double take_over_s, double release_s) {
  ASSERT_GE(all.size(), 20u) << run.log("teleop");
  EXPECT_EQ(all.front().control, data::Control::kTakeOver);
  for (const auto& c : all) {
    EXPECT_GE(c.header.stamp_ns * 1e-9, take_over_s - 1e-9);
    // The dead-man let go at release_s: nothing after it (a period and the watcher's lag).
    EXPECT_LT(c.header.stamp_ns * 1e-9, release_s + 0.2);
    EXPECT_TRUE(c.enable);
  }
  auto& w = run.watcher();
  std::lock_guard<std::mutex> l(w.mu);
  double v_sum = 0, x_at_release = 0, x_end = 0, max_rest_v = 0, max_theta = 0;
  int n = 0, rest_n = 0;
  for (const auto& [t, s] : w.steps) {
    if (!s.has_truth) continue;
    const double ts = t * 1e-9;
    max_theta = std::max(max_theta, std::abs(s.truth.theta_rad));
    if (ts >= release_s - 0.5 && ts < release_s) {
      v_sum += s.truth.v_m_s;
      ++n;
    }
    if (ts <= release_s) x_at_release = s.truth.axle_midpoint_m[0];
    if (ts >= release_s + kReleaseSettleS) {
      max_rest_v = std::max(max_rest_v, std::abs(s.truth.v_m_s));
      ++rest_n;
    }
    x_end = s.truth.axle_midpoint_m[0];
  }
  ASSERT_GT(n, 400);
  ASSERT_GT(rest_n, 400);
  const double v_mean = v_sum / n;
  std::printf(
      "%s: mean v %.3f m/s over the 0.5 s before the release, x %.2f m at the release, %.2f m at "
      "the end, max |v| %.3f m/s from %.1f s after the release, max |theta| %.3f rad\n",
      run.dir().c_str(), v_mean, x_at_release, x_end, max_rest_v, kReleaseSettleS, max_theta);
  EXPECT_GT(v_mean, 0.6);
  EXPECT_GT(x_at_release, 0.5);
  EXPECT_LT(max_rest_v, 0.1);
  ASSERT_FALSE(w.modes.empty());
  EXPECT_EQ(w.modes.back().mode, data::Mode::kBalancing);
  EXPECT_EQ(w.modes.back().safety_trips, 0u);
  // The supervisor gave the silent operator's control up (and saw one take-over).
  bool lost = false;
  for (const auto& m : w.modes) {
    lost = lost || (m.reason == data::Reason::kControl && contains(m.detail.c_str(), "silent"));
  }
  EXPECT_TRUE(lost);
  EXPECT_EQ(w.modes.back().control_source, 0u);
}

TEST(TeleopClosedLoop, GamepadDrivesForwardAndTheRobotComesToRestAfterTheRelease) {
  const std::string dir = ascento::testing::make_temp_dir("teleop-closed-loop-pad");
  // The dead-man and start at 1.5 s (teleop reads the released controller before: arming takes a
  // press), let go at 3.5 s.
  const std::string pad = write_file(dir + "/pad.yaml", R"(virtual_gamepad:
  timeline:
    - {t: 1.5, buttons: {leftshoulder: true, start: true}, axes: {lefty: -1.0}}
    - {t: 1.6, buttons: {start: false}}
    - {t: 3.5, buttons: {leftshoulder: false}, axes: {lefty: 0.0}}
)");
  Watched watched;
  cl::StackRun run(run_options(
      "teleop-gamepad", "{name: teleop, executable: ascento-teleop, args: [--virtual-gamepad, " +
                            pad + ", --sim-time, -p, teleop.v_max_m_s=1.0], fatal: false}"));
  ASSERT_EQ(run.run(), 0) << run.launch_log() << run.log("teleop");
  expect_drove_and_came_to_rest(run, watched.node->log.all(), 1.5, 3.5);
  EXPECT_TRUE(contains(run.log("teleop"), "dead-man released: stopped sending"))
      << run.log("teleop");
}

TEST(TeleopClosedLoop, SpaceMouseDrivesForwardAndTheRobotComesToRestAfterTheRelease) {
  const std::string dir = ascento::testing::make_temp_dir("teleop-closed-loop-puck");
  FakeSpacenavd daemon(dir);
  Watched watched;
  cl::StackRun run(
      run_options("teleop-spacemouse",
                  "{name: teleop, executable: ascento-teleop, args: [--spacemouse, --sim-time, -p, "
                  "teleop.v_max_m_s=1.0], env: {SPNAV_SOCKET: " +
                      daemon.socket_path() + "}, fatal: false}"));
  double pressed_s = 0, released_s = 0;
  const int rc = run.run([&](cl::StackRun& r) {
    ASSERT_TRUE(wait_until([&] { return sim_now(r) >= 1.5; }, 120)) << r.launch_log();
    ASSERT_EQ(daemon.clients(), 1) << r.log("teleop");
    pressed_s = sim_now(r);
    ASSERT_EQ(daemon.send("motion 0 0 -350 0 0 0"), "ok");
    ASSERT_EQ(daemon.send("press 0"), "ok");
    ASSERT_TRUE(wait_until([&] { return sim_now(r) >= 3.5; }, 120));
    ASSERT_EQ(daemon.send("release 0"), "ok");
    released_s = sim_now(r);
    ASSERT_EQ(daemon.send("motion 0 0 0 0 0 0"), "ok");
  });
  ASSERT_EQ(rc, 0) << run.launch_log() << run.log("teleop");
  ASSERT_GT(released_s, pressed_s);
  expect_drove_and_came_to_rest(run, watched.node->log.all(), pressed_s, released_s);
  EXPECT_TRUE(contains(run.log("teleop"), "dead-man released: stopped sending"))
      << run.log("teleop");
}

}  // namespace
}  // namespace ascento::teleop::testing
