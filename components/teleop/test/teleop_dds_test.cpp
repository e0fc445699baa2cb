// The real ascento-teleop process over DDS, on sim time this test publishes (`clock`, as the
// simulator would), heard on operator_command:
//  - VirtualGamepad: an SDL virtual game controller driven by a timeline file: commands only
//    while the dead-man is held and control was taken (take-over first, then keep, the ramp to
//    the stick), one jump request, none after the release, none after the controller is
//    unplugged, the timeline's quit ending the process with status 0.
//  - SpaceMouse: the fake spacenavd: commands while button 0 is held (the dead-man takes over),
//    none stamped after its release, after the daemon reports the device removed, or after the
//    daemon is killed, and a message saying so.
//  - BadInput: a malformed timeline, a missing file, no controller, no daemon, bad parameters,
//    usage errors: a message naming what is wrong and the documented exit status, no crash.
// The assertions are on stamps (sim time the test holds still while it changes the input) and
// on the commands' content, never on wall-clock rates.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/framework/process.hpp"
#include "teleop_test_util.hpp"

namespace ascento::teleop::testing {
namespace {

using ascento::testing::bin_path;
using ascento::testing::make_temp_dir;
using ascento::testing::source_path;

// This test's participant: hears operator_command, publishes the clock.
class Operator final : public fw::Node {
 public:
  explicit Operator(fw::Context& ctx)
      : Node(ctx, "teleop_test"), clock_(create_publisher(topics::kClock)) {
    commands_ = &subscribe(topics::kOperatorCommand, [this](const data::OperatorCommand& c,
                                                            const fw::SampleMeta&) { log.add(c); });
  }
  // Sim time from the current time to `to_s` in 10 ms steps, `wall_ms` of wall time per step.
  void advance_to(double to_s, int wall_ms = 5) {
    while (now_ns_ < static_cast<std::int64_t>(std::llround(to_s * 1e9))) {
      now_ns_ += 10'000'000;
      publish_clock();
      std::this_thread::sleep_for(std::chrono::milliseconds(wall_ms));
    }
  }
  // The same time again, for `wall_ms`: the time a test holds still while it changes the input.
  void hold(int wall_ms) {
    for (int k = 0; k < wall_ms / 10; ++k) {
      publish_clock();
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }
  double now_s() const { return now_ns_ * 1e-9; }
  bool matched() const {
    return commands_->matched_writers() >= 1 && clock_.matched_readers() >= 1;
  }
  CommandLog log;

 private:
  void publish_clock() {
    data::Clock c;
    c.header.stamp_ns = now_ns_;
    c.step = static_cast<std::uint64_t>(now_ns_ / 1'000'000);
    c.mode = data::ClockMode::kLockstep;
    c.real_time_factor = 2.0;
    clock_.publish(c);
  }
  fw::Publisher<data::Clock>& clock_;
  fw::Subscription<data::OperatorCommand>* commands_ = nullptr;
  std::int64_t now_ns_ = 0;
};

struct Session {
  Session() {
    fw::ContextOptions o;
    o.process_name = "teleop_test";
    o.domain_id = fw::resolve_domain_id();
    ctx = std::make_unique<fw::Context>(o);
    op = std::make_unique<Operator>(*ctx);
    op->activate();
  }
  ~Session() { op->shutdown(); }
  std::unique_ptr<fw::Context> ctx;
  std::unique_ptr<Operator> op;
};

// The header seq counts up by one per sample of one writer, and source_id is the node's.
void expect_one_writer(const std::vector<data::OperatorCommand>& all) {
  for (std::size_t i = 0; i < all.size(); ++i) {
    EXPECT_EQ(all[i].header.source_id, fw::source_id_of("teleop"));
    if (i > 0) {
      EXPECT_EQ(all[i].header.seq, all[i - 1].header.seq + 1) << i;
    }
  }
}

TEST(VirtualGamepad, CommandsOnlyWhileTheDeadmanIsHeldAndNoneAfterTheControllerIsRemoved) {
  const std::string dir = make_temp_dir("teleop-gamepad");
  const std::string pad = write_file(dir + "/pad.yaml", R"(virtual_gamepad:
  name: teleop test pad
  timeline:
    - {t: 1.0, buttons: {leftshoulder: true, start: true}, axes: {lefty: -1.0, rightx: 0.55}}
    - {t: 1.2, buttons: {start: false, a: true}}
    - {t: 1.21, buttons: {a: false}}
    - {t: 2.0, buttons: {leftshoulder: false}}
    - {t: 3.0, buttons: {leftshoulder: true}}
    - {t: 3.5, buttons: {start: true}}
    - {t: 3.6, buttons: {start: false}}
    - {t: 4.0, detach: true}
    - {t: 5.0, quit: true}
)");
  Session s;
  auto teleop =
      ChildProcess::spawn({bin_path("ascento-teleop"), "--virtual-gamepad", pad, "--sim-time"});
  ASSERT_TRUE(wait_until([&] { return s.op->matched(); }, 30)) << teleop.stderr_text();
  ASSERT_TRUE(wait_until([&] { return contains(teleop.stderr_text(), "game controller"); }, 30))
      << teleop.stderr_text();
  // Held still inside each window now and then, so a loaded machine's late periods still fall
  // into it.
  s.op->advance_to(1.5);
  s.op->hold(300);
  s.op->advance_to(3.8);
  s.op->hold(300);
  s.op->advance_to(5.0);
  s.op->hold(200);
  ASSERT_EQ(teleop.wait_for_exit(20), 0) << teleop.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  const std::vector<data::OperatorCommand> all = s.op->log.all();
  const std::string err = teleop.stderr_text();

  // Only in [1.0, 2.0) (held, taken over at once by start) and [3.5, 4.0) (held again at 3.0,
  // but control taken only with start at 3.5; unplugged at 4.0).
  const auto first = stamped_in(all, 1.0, 2.0);
  const auto second = stamped_in(all, 3.5, 4.0);
  EXPECT_EQ(first.size() + second.size(), all.size()) << err;
  ASSERT_GE(first.size(), 5u) << err;
  ASSERT_GE(second.size(), 3u) << err;
  expect_one_writer(all);
  // Full forward on the left stick: 2.2 m/s; right stick at 0.55: half the travel beyond the
  // 0.1 deadzone, clockwise: -0.55 rad/s (SDL's 16-bit axis: 1e-3).
  expect_stretch(first, 2.2, -0.55, 2e-3);
  expect_stretch(second, 2.2, -0.55, 2e-3);
  // One jump request with a new id, then REQUEST_NONE with that id.
  int jumps = 0;
  const std::uint32_t base = first.front().request_id;
  for (const auto& c : all) {
    if (c.request == data::Request::kJump) {
      ++jumps;
      EXPECT_EQ(c.request_id, base + 1);
      EXPECT_GE(c.header.stamp_ns, 1'200'000'000);
    } else {
      EXPECT_EQ(c.request, data::Request::kNone);
    }
  }
  EXPECT_EQ(jumps, 1) << err;
  EXPECT_EQ(all.back().request_id, base + 1);
  EXPECT_TRUE(contains(err, "dead-man released: stopped sending")) << err;
  EXPECT_TRUE(contains(err, "press start to take over")) << err;
  EXPECT_TRUE(contains(err, "removed: stopped sending")) << err;
  std::printf("virtual gamepad: %zu commands in [1, 2) s, %zu in [3.5, 4) s, none elsewhere\n",
              first.size(), second.size());
}

TEST(SpaceMouse, CommandsWhileButtonZeroIsHeldAndNoneOnceTheDaemonIsLost) {
  const std::string dir = make_temp_dir("teleop-spacemouse");
  FakeSpacenavd daemon(dir);
  Session s;
  auto teleop = ChildProcess::spawn({bin_path("ascento-teleop"), "--spacemouse", "--sim-time"},
                                    {"SPNAV_SOCKET=" + daemon.socket_path()});
  ASSERT_TRUE(wait_until([&] { return s.op->matched(); }, 30)) << teleop.stderr_text();
  ASSERT_TRUE(wait_until([&] { return daemon.clients() == 1; }, 30))
      << teleop.stderr_text() << daemon.output();
  ASSERT_TRUE(wait_until([&] { return contains(teleop.stderr_text(), "through spacenavd"); }, 30))
      << teleop.stderr_text();
  EXPECT_TRUE(contains(teleop.stderr_text(), "SpaceMouse Compact (fake)")) << teleop.stderr_text();
  s.op->advance_to(1.0);
  EXPECT_EQ(s.op->log.size(), 0u);

  // Pushed fully forward and twisted to the left, button 0 held: (1.0, 2.0].
  ASSERT_EQ(daemon.send("motion 0 0 -350 0 224 0"), "ok");
  ASSERT_EQ(daemon.send("press 0"), "ok");
  s.op->advance_to(2.0);
  s.op->hold(100);
  ASSERT_EQ(daemon.send("release 0"), "ok");
  s.op->advance_to(2.5);
  // Held again: (2.5, 2.8], then the daemon reports the SpaceMouse unplugged.
  ASSERT_EQ(daemon.send("press 0"), "ok");
  s.op->advance_to(2.8);
  s.op->hold(100);
  ASSERT_EQ(daemon.send("device-removed"), "ok");
  s.op->advance_to(3.0);
  // Plugged in again: the dead-man must be pressed anew; (3.0, 3.5], then the daemon dies.
  ASSERT_EQ(daemon.send("device-added"), "ok");
  ASSERT_TRUE(wait_until([&] { return contains(teleop.stderr_text(), "SpaceMouse added"); }, 20));
  ASSERT_EQ(daemon.send("press 0"), "ok");
  s.op->hold(200);
  s.op->advance_to(3.5);
  s.op->hold(100);
  daemon.kill();
  s.op->advance_to(4.0);
  ASSERT_TRUE(wait_until([&] { return contains(teleop.stderr_text(), "lost spacenavd"); }, 20))
      << teleop.stderr_text();
  s.op->hold(300);
  teleop.send_signal(SIGINT);
  ASSERT_EQ(teleop.wait_for_exit(20), 0) << teleop.stderr_text();
  std::this_thread::sleep_for(std::chrono::milliseconds(200));

  const std::vector<data::OperatorCommand> all = s.op->log.all();
  const std::string err = teleop.stderr_text();
  // Stamps: the time the input came is held still, so a command of the old input may carry it,
  // none a later one.
  const auto first = stamped_in(all, 1.0, 2.001);
  const auto second = stamped_in(all, 2.5, 2.801);
  const auto third = stamped_in(all, 3.0, 3.501);
  EXPECT_EQ(first.size() + second.size() + third.size(), all.size()) << err;
  ASSERT_GE(first.size(), 5u) << err;
  ASSERT_GE(second.size(), 2u) << err;
  ASSERT_GE(third.size(), 2u) << err;
  expect_one_writer(all);
  // -350 of a 350 full scale, inverted: 1 -> 2.2 m/s; ry 224: 0.64, 0.6 of the travel beyond the
  // 0.1 deadzone -> 0.66 rad/s, counter-clockwise. Each stretch takes over (take_over_on_arm).
  expect_stretch(first, 2.2, 0.66);
  expect_stretch(second, 2.2, 0.66);
  EXPECT_EQ(third.front().control, data::Control::kTakeOver);
  EXPECT_TRUE(contains(err, "dead-man released: stopped sending")) << err;
  EXPECT_TRUE(contains(err, "SpaceMouse removed: stopped sending")) << err;
  EXPECT_TRUE(contains(err, "lost spacenavd (the daemon closed the connection): stopped sending"))
      << err;
  std::printf(
      "spacemouse: %zu, %zu, %zu commands in the three stretches, none after the daemon "
      "died\n",
      first.size(), second.size(), third.size());
}

// ---- bad input ----

struct TeleopRun {
  int status = -1;
  std::string err;
};

TeleopRun run_teleop(const std::vector<std::string>& args,
                     const std::vector<std::string>& env = {}) {
  std::vector<std::string> argv{bin_path("ascento-teleop")};
  argv.insert(argv.end(), args.begin(), args.end());
  auto p = ChildProcess::spawn(argv, env);
  const auto rc = p.wait_for_exit(30);
  TeleopRun r;
  r.status = rc ? *rc : -1;
  r.err = p.stderr_text() + p.stdout_text();
  return r;
}

TEST(BadInput, AMalformedTimelineFileIsAConfigurationError) {
  const std::string dir = make_temp_dir("teleop-bad");
  const std::string bad = write_file(dir + "/pad.yaml", R"(virtual_gamepad:
  timeline:
    - {t: 1.0, buttons: {leftshoulder: true}}
    - {t: 2.0, buttons: {trigger: true}}
)");
  TeleopRun r = run_teleop({"--virtual-gamepad", bad});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(contains(r.err, bad + ":4")) << r.err;
  EXPECT_TRUE(contains(r.err, "trigger")) << r.err;

  const std::string broken = write_file(dir + "/broken.yaml", "virtual_gamepad: {timeline: [\n");
  r = run_teleop({"--virtual-gamepad", broken});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(contains(r.err, broken)) << r.err;

  r = run_teleop({"--virtual-gamepad", dir + "/missing.yaml"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(contains(r.err, dir + "/missing.yaml")) << r.err;
}

TEST(BadInput, AMissingDeviceSaysWhatIsMissing) {
  // No game controller on a test machine (SDL lists none here).
  TeleopRun r = run_teleop({"--gamepad"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "no game controller found")) << r.err;

  if (::access("/var/run/spnav.sock", F_OK) == 0) {
    GTEST_SKIP() << "a spacenavd runs on this machine (/var/run/spnav.sock)";
  }
  const std::string dir = make_temp_dir("teleop-nodaemon");
  r = run_teleop({"--spacemouse"}, {"SPNAV_SOCKET=" + dir + "/none.sock"});
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "cannot reach spacenavd")) << r.err;
  EXPECT_TRUE(contains(r.err, dir + "/none.sock")) << r.err;
}

TEST(BadInput, BadParametersStopBeforeAnythingRuns) {
  TeleopRun r = run_teleop({"-p", "teleop.v_max_m_s=-1"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "teleop.v_max_m_s")) << r.err;
  r = run_teleop(
      {"--config", source_path("config/teleop.yaml"), "-p", "teleop.gamepad.buttons.jump=trigger"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "teleop.gamepad.buttons.jump")) << r.err;
  EXPECT_TRUE(contains(r.err, "SDL names")) << r.err;
  r = run_teleop({"--config", source_path("config/robot.yaml"), "--config",
                  source_path("config/teleop.yaml"), "-p", "teleop.height.max_m=0.7"});
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_TRUE(contains(r.err, "robot.leg.height_max_m")) << r.err;
}

TEST(BadInput, UsageHelpAndSummary) {
  TeleopRun r = run_teleop({"--gamepad", "--keyboard"});
  EXPECT_EQ(r.status, 64) << r.err;
  EXPECT_TRUE(contains(r.err, "one device only")) << r.err;
  r = run_teleop({"--summary"});
  EXPECT_EQ(r.status, 0);
  EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
  r = run_teleop({"--help"});
  EXPECT_EQ(r.status, 0);
  EXPECT_TRUE(contains(r.err, "dead-man")) << r.err;
  // Through the `ascento` dispatcher too.
  auto p = ChildProcess::spawn({bin_path("ascento"), "teleop", "--summary"});
  EXPECT_EQ(p.wait_for_exit(20), 0);
  EXPECT_TRUE(contains(p.stdout_text(), "dead-man")) << p.stdout_text();
}

TEST(BadInput, TheKeyboardOnAClosedInputQuitsCleanly) {
  const std::string dir = make_temp_dir("teleop-keyboard");
  process::SpawnSpec spec;
  spec.argv = {bin_path("ascento-teleop"), "--keyboard"};
  spec.stdin_null = true;
  spec.err = process::Stream::file(dir + "/err.txt");
  spec.out = process::Stream::file(dir + "/out.txt");
  const process::Spawned p = process::spawn(spec);
  ASSERT_TRUE(p.started()) << p.error;
  const auto rc = process::wait_for_exit(p.pid, 30);
  const std::string err = process::read_text_file(dir + "/err.txt");
  ASSERT_TRUE(rc.has_value()) << err;
  EXPECT_EQ(*rc, 0) << err;
  EXPECT_TRUE(contains(err, "end of input: quitting")) << err;
}

}  // namespace
}  // namespace ascento::teleop::testing
