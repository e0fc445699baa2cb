// The teleop core on its own: axis shaping (deadzone, expo), scaling to the limits and their
// rate limits, the dead-man (nothing without it, a fresh press to arm), take-over then keep,
// release, the stop latch, request ids once per press, height steps within limits, finite
// commands whatever comes in; the keyboard's keys; the virtual game controller's timeline and
// the parameters' errors.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "ascento/teleop/keyboard.hpp"
#include "ascento/teleop/pad_timeline.hpp"
#include "ascento/teleop/teleop.hpp"
#include "ascento/teleop/teleop_config.hpp"

namespace ascento::teleop {
namespace {

constexpr std::int64_t kMs = 1'000'000;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// A device at `t_ms` for the core, one update per 20 ms period.
class Pad {
 public:
  explicit Pad(const TeleopConfig& c, std::uint32_t base = 100) : core(c, base) {
    in.connected = true;
  }
  const data::OperatorCommand* at(int t_ms) {
    const data::OperatorCommand* c = core.update(in, t_ms * kMs);
    in.clear_presses();
    return c;
  }
  // Holds the dead-man from `t_ms` on, after a period with it released (a press).
  const data::OperatorCommand* arm(int t_ms) {
    in.deadman = false;
    EXPECT_EQ(at(t_ms - 20), nullptr);
    in.deadman = true;
    return at(t_ms);
  }
  Teleop core;
  InputState in;
};

TeleopConfig gamepad_config() {
  TeleopConfig c;
  c.device = Device::kGamepad;
  return c;
}

TeleopConfig arm_takes_over() {
  TeleopConfig c = gamepad_config();
  c.gamepad.take_over_on_arm = true;
  return c;
}

TEST(ShapeAxis, DeadzoneScalingAndExpo) {
  const Shaping s{0.1, 0.0};
  EXPECT_EQ(shape_axis(0.0, s), 0.0);
  EXPECT_EQ(shape_axis(0.1, s), 0.0);
  EXPECT_EQ(shape_axis(-0.05, s), 0.0);
  EXPECT_NEAR(shape_axis(0.1 + 1e-9, s), 0.0, 1e-8);  // continuous at the edge
  EXPECT_NEAR(shape_axis(0.55, s), 0.5, 1e-12);
  EXPECT_NEAR(shape_axis(-0.55, s), -0.5, 1e-12);
  EXPECT_EQ(shape_axis(1.0, s), 1.0);
  EXPECT_EQ(shape_axis(-1.0, s), -1.0);
  EXPECT_EQ(shape_axis(3.0, s), 1.0);  // beyond full scale: clamped
  EXPECT_EQ(shape_axis(kNaN, s), 0.0);
  EXPECT_EQ(shape_axis(std::numeric_limits<double>::infinity(), s), 0.0);
  const Shaping e{0.0, 1.0};  // pure cube
  EXPECT_NEAR(shape_axis(0.5, e), 0.125, 1e-12);
  EXPECT_EQ(shape_axis(1.0, e), 1.0);
  const Shaping half{0.0, 0.5};
  EXPECT_NEAR(shape_axis(0.5, half), 0.5 * 0.5 + 0.5 * 0.125, 1e-12);
}

TEST(Teleop, SendsNothingWithoutTheDeadman) {
  Pad pad(arm_takes_over());
  pad.in.v_axis = 1.0;
  pad.in.press(Action::kTakeOver);
  pad.in.press(Action::kJump);
  for (int t = 0; t < 1000; t += 20) EXPECT_EQ(pad.at(t), nullptr) << t;
  EXPECT_FALSE(pad.core.status().armed);
  EXPECT_EQ(pad.core.status().commands, 0u);
  // Held but disconnected: nothing either.
  pad.in.deadman = true;
  pad.in.connected = false;
  EXPECT_EQ(pad.at(1000), nullptr);
}

TEST(Teleop, TakeOverOnTheFirstCommandThenKeep) {
  Pad pad(gamepad_config());
  // Armed, but control not taken yet (take_over_on_arm false): nothing sent.
  EXPECT_EQ(pad.arm(100), nullptr);
  EXPECT_TRUE(pad.core.status().armed);
  EXPECT_EQ(pad.at(120), nullptr);
  pad.in.press(Action::kTakeOver);
  const data::OperatorCommand* c = pad.at(140);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->control, data::Control::kTakeOver);
  EXPECT_TRUE(c->enable);
  EXPECT_EQ(c->header.stamp_ns, 140 * kMs);
  for (int t = 160; t < 400; t += 20) {
    c = pad.at(t);
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(c->control, data::Control::kKeep) << t;
    EXPECT_EQ(c->header.stamp_ns, t * kMs);
  }
  // Start again: one more take-over (control taken back from whoever took it meanwhile).
  pad.in.press(Action::kTakeOver);
  EXPECT_EQ(pad.at(400)->control, data::Control::kTakeOver);
  EXPECT_EQ(pad.at(420)->control, data::Control::kKeep);
}

TEST(Teleop, TakeOverOnArmEveryStretch) {
  Pad pad(arm_takes_over());
  for (int stretch = 0; stretch < 3; ++stretch) {
    const int t0 = 1000 * stretch + 100;
    const data::OperatorCommand* c = pad.arm(t0);
    ASSERT_NE(c, nullptr);
    EXPECT_EQ(c->control, data::Control::kTakeOver);
    EXPECT_EQ(pad.at(t0 + 20)->control, data::Control::kKeep);
    pad.in.deadman = false;
    EXPECT_EQ(pad.at(t0 + 40), nullptr);
    EXPECT_EQ(pad.at(t0 + 60), nullptr);
  }
}

TEST(Teleop, ReleasingTheDeadmanStopsAtOnceAndTheNextStretchStartsFromRest) {
  Pad pad(arm_takes_over());
  pad.in.v_axis = 1.0;
  ASSERT_NE(pad.arm(100), nullptr);
  for (int t = 120; t <= 1100; t += 20) ASSERT_NE(pad.at(t), nullptr);
  EXPECT_NEAR(pad.core.status().v_m_s, 1.5, 1e-9);  // 1.5 m/s^2 for 1 s
  pad.in.deadman = false;
  EXPECT_EQ(pad.at(1120), nullptr);
  EXPECT_EQ(pad.core.status().v_m_s, 0.0);
  pad.in.deadman = true;
  const data::OperatorCommand* c = pad.at(1140);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->v_m_s, 0.0);  // from rest, not from where the last stretch was
  EXPECT_NEAR(pad.at(1160)->v_m_s, 0.03, 1e-9);
}

TEST(Teleop, ScalesToTheLimitsAtTheirAccelerations) {
  TeleopConfig cfg = arm_takes_over();
  cfg.v_max_m_s = 2.0;
  cfg.omega_max_rad_s = 1.0;
  cfg.accel_max_m_s2 = 1.0;
  cfg.yaw_accel_max_rad_s2 = 2.0;
  Pad pad(cfg);
  pad.in.v_axis = 1.0;
  pad.in.omega_axis = -0.55;  // half of the travel beyond the deadzone
  ASSERT_NE(pad.arm(0), nullptr);
  double last_v = 0;
  for (int t = 20; t <= 3000; t += 20) {
    const data::OperatorCommand* c = pad.at(t);
    ASSERT_NE(c, nullptr);
    EXPECT_NEAR(c->v_m_s, std::min(2.0, t * 1e-3), 1e-9) << t;
    EXPECT_NEAR(c->omega_rad_s, std::max(-0.5, -2.0 * t * 1e-3), 1e-9) << t;
    EXPECT_GE(c->v_m_s, last_v);
    last_v = c->v_m_s;
  }
  // Back to centre: down at the same rate.
  pad.in.v_axis = 0.05;  // within the deadzone
  EXPECT_NEAR(pad.at(3500)->v_m_s, 1.5, 1e-9);
  EXPECT_NEAR(pad.at(5000)->v_m_s, 0.0, 1e-9);
  // Reverse.
  pad.in.v_axis = -1.0;
  EXPECT_NEAR(pad.at(8000)->v_m_s, -2.0, 1e-9);
}

TEST(Teleop, TimeGoingBackwardsMakesNoRampStep) {
  Pad pad(arm_takes_over());
  pad.in.v_axis = 1.0;
  ASSERT_NE(pad.arm(5000), nullptr);
  EXPECT_NEAR(pad.at(5100)->v_m_s, 0.15, 1e-9);
  EXPECT_NEAR(pad.at(100)->v_m_s, 0.15, 1e-9);  // a restarted simulation
  EXPECT_NEAR(pad.at(200)->v_m_s, 0.30, 1e-9);
}

TEST(Teleop, AHeldDeadmanCountsOnlyOncePressed) {
  Pad pad(arm_takes_over());
  pad.in.deadman = true;  // held from the first sample on
  EXPECT_EQ(pad.at(0), nullptr);
  EXPECT_TRUE(pad.core.status().held_too_early);
  EXPECT_EQ(pad.at(20), nullptr);
  ASSERT_NE(pad.arm(100), nullptr);
  // Lost while held, back while held: a new press is needed.
  pad.in.connected = false;
  EXPECT_EQ(pad.at(120), nullptr);
  pad.in.connected = true;
  EXPECT_EQ(pad.at(140), nullptr);
  EXPECT_TRUE(pad.core.status().held_too_early);
  ASSERT_NE(pad.arm(200), nullptr);
  // A non-finite axis is a fault: nothing, and a new press.
  pad.in.v_axis = kNaN;
  EXPECT_EQ(pad.at(220), nullptr);
  pad.in.v_axis = 0.5;
  EXPECT_EQ(pad.at(240), nullptr);
  ASSERT_NE(pad.arm(300), nullptr);
}

TEST(Teleop, RequestIdsIncrementOncePerPress) {
  Pad pad(arm_takes_over(), 41);
  ASSERT_NE(pad.arm(0), nullptr);
  EXPECT_EQ(pad.at(20)->request, data::Request::kNone);
  pad.in.press(Action::kJump);
  const data::OperatorCommand* c = pad.at(40);
  EXPECT_EQ(c->request, data::Request::kJump);
  EXPECT_EQ(c->request_id, 42u);
  // The request goes once; the id stays.
  for (int t = 60; t < 200; t += 20) {
    c = pad.at(t);
    EXPECT_EQ(c->request, data::Request::kNone);
    EXPECT_EQ(c->request_id, 42u);
  }
  pad.in.press(Action::kStandUp);
  c = pad.at(200);
  EXPECT_EQ(c->request, data::Request::kStandUp);
  EXPECT_EQ(c->request_id, 43u);
  // Two presses in one period are one request; sit-down before stand-up before jump.
  pad.in.press(Action::kJump);
  pad.in.press(Action::kJump);
  pad.in.press(Action::kSitDown);
  c = pad.at(220);
  EXPECT_EQ(c->request, data::Request::kSitDown);
  EXPECT_EQ(c->request_id, 44u);
  // Presses while not armed are dropped, not kept for later.
  pad.in.deadman = false;
  pad.in.press(Action::kJump);
  EXPECT_EQ(pad.at(240), nullptr);
  c = pad.arm(300);
  EXPECT_EQ(c->request, data::Request::kNone);
  EXPECT_EQ(c->request_id, 44u);
}

TEST(Teleop, PressesWaitForAClaim) {
  Pad pad(gamepad_config());
  EXPECT_EQ(pad.arm(0), nullptr);
  pad.in.press(Action::kJump);
  pad.in.press(Action::kHeightUp);
  EXPECT_EQ(pad.at(20), nullptr);
  pad.in.press(Action::kTakeOver);
  const data::OperatorCommand* c = pad.at(40);
  EXPECT_EQ(c->request, data::Request::kNone);
  EXPECT_EQ(c->h_m, 0.0);
}

TEST(Teleop, HeightStepsWithinTheLimits) {
  TeleopConfig cfg = arm_takes_over();
  cfg.height_min_m = 0.35;
  cfg.height_max_m = 0.60;
  cfg.height_step_m = 0.05;
  cfg.height_start_m = 0.45;
  Pad pad(cfg);
  EXPECT_EQ(pad.arm(0)->h_m, 0.0);  // no height request before the first step
  pad.in.press(Action::kHeightUp);
  EXPECT_NEAR(pad.at(20)->h_m, 0.50, 1e-12);
  for (int k = 0; k < 10; ++k) pad.in.press(Action::kHeightUp);
  EXPECT_NEAR(pad.at(40)->h_m, 0.60, 1e-12);
  EXPECT_NEAR(pad.at(60)->h_m, 0.60, 1e-12);  // kept
  for (int k = 0; k < 20; ++k) pad.in.press(Action::kHeightDown);
  EXPECT_NEAR(pad.at(80)->h_m, 0.35, 1e-12);
  pad.in.press(Action::kHeightUp);
  pad.in.press(Action::kHeightDown);
  EXPECT_NEAR(pad.at(100)->h_m, 0.35, 1e-12);
  // Down first from no request: from start_m.
  Pad other(cfg);
  ASSERT_NE(other.arm(0), nullptr);
  other.in.press(Action::kHeightDown);
  EXPECT_NEAR(other.at(20)->h_m, 0.40, 1e-12);
}

TEST(Teleop, StopLatchesUntilTakeOver) {
  Pad pad(gamepad_config());
  pad.in.v_axis = 1.0;
  EXPECT_EQ(pad.arm(0), nullptr);
  pad.in.press(Action::kTakeOver);
  ASSERT_NE(pad.at(20), nullptr);
  for (int t = 40; t <= 1000; t += 20) pad.at(t);
  ASSERT_GT(pad.core.status().v_m_s, 1.0);
  pad.in.press(Action::kStop);
  const data::OperatorCommand* c = pad.at(1020);
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->enable);
  EXPECT_EQ(c->v_m_s, 0.0);  // at once, no ramp
  EXPECT_EQ(c->omega_rad_s, 0.0);
  EXPECT_EQ(c->control, data::Control::kTakeOver);  // a stop is a take-over with enable false
  EXPECT_FALSE(pad.at(1040)->enable);
  EXPECT_EQ(pad.at(1040)->v_m_s, 0.0);
  // Across stretches.
  pad.in.deadman = false;
  EXPECT_EQ(pad.at(1060), nullptr);
  EXPECT_EQ(pad.arm(1100), nullptr);
  pad.in.press(Action::kStop);  // a stop claims even without take_over
  c = pad.at(1120);
  ASSERT_NE(c, nullptr);
  EXPECT_FALSE(c->enable);
  pad.in.press(Action::kTakeOver);
  c = pad.at(1140);
  EXPECT_TRUE(c->enable);
  EXPECT_EQ(c->control, data::Control::kTakeOver);
  EXPECT_NEAR(c->v_m_s, 0.03, 1e-9);  // the ramp goes on from 0
  EXPECT_NEAR(pad.at(1160)->v_m_s, 0.06, 1e-9);
  // Take over and stop in one period: stopped.
  pad.in.press(Action::kTakeOver);
  pad.in.press(Action::kStop);
  EXPECT_FALSE(pad.at(1180)->enable);
}

TEST(Teleop, ReleaseSendsOneReleaseThenNothing) {
  Pad pad(gamepad_config());
  pad.in.v_axis = 1.0;
  EXPECT_EQ(pad.arm(0), nullptr);
  pad.in.press(Action::kTakeOver);
  ASSERT_NE(pad.at(20), nullptr);
  ASSERT_NE(pad.at(40), nullptr);
  pad.in.press(Action::kRelease);
  const data::OperatorCommand* c = pad.at(60);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->control, data::Control::kRelease);
  EXPECT_EQ(c->v_m_s, 0.0);
  for (int t = 80; t < 400; t += 20) EXPECT_EQ(pad.at(t), nullptr) << t;
  pad.in.press(Action::kTakeOver);
  EXPECT_EQ(pad.at(400)->control, data::Control::kTakeOver);
  // Released while not claimed: nothing.
  Pad idle(gamepad_config());
  EXPECT_EQ(idle.arm(0), nullptr);
  idle.in.press(Action::kRelease);
  EXPECT_EQ(idle.at(20), nullptr);
}

TEST(Teleop, ShutdownReleasesAHeldClaimOnly) {
  Pad pad(arm_takes_over());
  EXPECT_EQ(pad.core.shutdown(0), nullptr);
  ASSERT_NE(pad.arm(100), nullptr);
  const data::OperatorCommand* c = pad.core.shutdown(150 * kMs);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->control, data::Control::kRelease);
  EXPECT_EQ(c->header.stamp_ns, 150 * kMs);
  EXPECT_EQ(c->v_m_s, 0.0);
  EXPECT_EQ(pad.core.shutdown(160 * kMs), nullptr);
  EXPECT_FALSE(pad.core.status().armed);
}

TEST(Teleop, CommandsAreFiniteAndWithinTheLimitsWhateverComesIn) {
  TeleopConfig cfg = arm_takes_over();
  Pad pad(cfg);
  std::mt19937 rng(7);
  const std::vector<double> odd{
      kNaN, std::numeric_limits<double>::infinity(), -1e300, 1e300, -1.0, 1.0, 0.0, 0.3};
  std::uniform_int_distribution<std::size_t> pick(0, odd.size() - 1);
  std::uniform_int_distribution<int> coin(0, 3);
  int t = 0, sent = 0;
  for (int k = 0; k < 20000; ++k) {
    t += coin(rng) == 0 ? -7 : 20;  // now and then backwards
    pad.in.connected = coin(rng) != 0;
    pad.in.deadman = coin(rng) != 0;
    pad.in.v_axis = odd[pick(rng)];
    pad.in.omega_axis = odd[pick(rng)];
    for (std::size_t a = 0; a < kActionCount; ++a) {
      if (coin(rng) == 0) pad.in.press(static_cast<Action>(a));
    }
    const data::OperatorCommand* c = pad.at(t);
    if (c == nullptr) continue;
    ++sent;
    ASSERT_TRUE(std::isfinite(c->v_m_s) && std::isfinite(c->omega_rad_s) && std::isfinite(c->h_m) &&
                std::isfinite(c->beta_rad));
    ASSERT_LE(std::abs(c->v_m_s), cfg.v_max_m_s);
    ASSERT_LE(std::abs(c->omega_rad_s), cfg.omega_max_rad_s);
    ASSERT_TRUE(c->h_m == 0 || (c->h_m >= cfg.height_min_m && c->h_m <= cfg.height_max_m));
    ASSERT_TRUE(data::is_known(c->control));
    ASSERT_TRUE(data::is_known(c->request));
  }
  EXPECT_GT(sent, 100);
}

// ---- keyboard ----

TEST(Keyboard, KeysStepToggleAndArm) {
  TeleopConfig cfg;
  cfg.device = Device::kKeyboard;
  KeyboardInput k(cfg);
  EXPECT_TRUE(k.state().connected);
  EXPECT_FALSE(k.state().deadman);
  k.on_byte('w');  // disarmed: nothing moves
  EXPECT_EQ(k.v_m_s(), 0.0);
  k.on_byte('e');
  EXPECT_TRUE(k.state().deadman);
  for (int i = 0; i < 3; ++i) k.on_byte('w');
  EXPECT_NEAR(k.v_m_s(), 0.3, 1e-12);
  EXPECT_NEAR(k.state().v_axis, 0.3 / 2.2, 1e-12);
  for (int i = 0; i < 100; ++i) k.on_byte('w');
  EXPECT_NEAR(k.v_m_s(), 2.2, 1e-9);
  EXPECT_NEAR(k.state().v_axis, 1.0, 1e-9);
  k.on_byte('a');
  EXPECT_NEAR(k.omega_rad_s(), 0.1, 1e-12);
  // Arrow keys: ESC [ D is left, ESC [ B down.
  for (unsigned char c : {'\x1b', '[', 'D'}) k.on_byte(c);
  EXPECT_NEAR(k.omega_rad_s(), 0.2, 1e-12);
  for (unsigned char c : {'\x1b', '[', 'B'}) k.on_byte(c);
  EXPECT_NEAR(k.v_m_s(), 2.1, 1e-9);
  k.on_byte('x');
  EXPECT_EQ(k.v_m_s(), 0.0);
  EXPECT_TRUE(k.state().deadman);
  k.on_byte('s');
  k.on_byte(' ');  // stop: disarmed and zero
  EXPECT_FALSE(k.state().deadman);
  EXPECT_EQ(k.v_m_s(), 0.0);
  EXPECT_EQ(k.state().v_axis, 0.0);
  EXPECT_FALSE(k.quit_requested());
}

TEST(Keyboard, ActionKeysArePresses) {
  TeleopConfig cfg;
  cfg.device = Device::kKeyboard;
  KeyboardInput k(cfg);
  k.on_byte('j');  // disarmed: ignored
  EXPECT_EQ(k.state().presses_of(Action::kJump), 0);
  k.on_byte('e');
  for (unsigned char c : {'j', 'u', 'n', 'b', 't', 'g', 'r', 'r', 'f'}) k.on_byte(c);
  EXPECT_EQ(k.state().presses_of(Action::kJump), 1);
  EXPECT_EQ(k.state().presses_of(Action::kStandUp), 1);
  EXPECT_EQ(k.state().presses_of(Action::kSitDown), 1);
  EXPECT_EQ(k.state().presses_of(Action::kStop), 1);
  EXPECT_EQ(k.state().presses_of(Action::kTakeOver), 1);
  EXPECT_EQ(k.state().presses_of(Action::kRelease), 1);
  EXPECT_EQ(k.state().presses_of(Action::kHeightUp), 2);
  EXPECT_EQ(k.state().presses_of(Action::kHeightDown), 1);
  k.on_byte('q');
  EXPECT_TRUE(k.quit_requested());
  EXPECT_FALSE(k.state().deadman);
  EXPECT_FALSE(k.state().connected);
}

TEST(Keyboard, DrivesTheCoreAndArmingTakesOver) {
  TeleopConfig cfg;
  cfg.device = Device::kKeyboard;
  KeyboardInput k(cfg);
  Teleop core(cfg);
  EXPECT_EQ(core.update(k.state(), 0), nullptr);
  k.on_byte('e');
  k.on_byte('w');
  const data::OperatorCommand* c = core.update(k.state(), 20 * kMs);
  ASSERT_NE(c, nullptr);
  EXPECT_EQ(c->control, data::Control::kTakeOver);
  c = core.update(k.state(), 1020 * kMs);
  EXPECT_NEAR(c->v_m_s, 0.1, 1e-9);  // no deadzone on the keyboard's steps
  k.on_byte(' ');
  EXPECT_EQ(core.update(k.state(), 1040 * kMs), nullptr);
}

// ---- the virtual game controller's timeline ----

std::string write_file(const std::string& name, const std::string& text) {
  std::string path =
      (std::filesystem::temp_directory_path() / ("teleop_core_test_" + name)).string();
  std::ofstream(path) << text;
  return path;
}

std::string load_error(const std::string& path) {
  try {
    load_pad_timeline(path);
  } catch (const params::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(PadTimeline, LoadsAndPlaysInOrder) {
  const std::string path = write_file("good.yaml", R"(virtual_gamepad:
  name: test pad
  timeline:
    - {t: 0.5, buttons: {leftshoulder: true, start: true}, axes: {lefty: -1.0, righttrigger: 0.5}}
    - {t: 0.6, buttons: {start: false}}
    - {t: 0.6, detach: true}
    - {t: 2.0, attach: true, quit: true}
)");
  PadTimeline t = load_pad_timeline(path);
  EXPECT_EQ(t.name, "test pad");
  ASSERT_EQ(t.events.size(), 4u);
  ASSERT_EQ(t.events[0].buttons.size(), 2u);
  EXPECT_EQ(t.events[0].buttons[1], (std::pair<std::string, bool>{"start", true}));
  ASSERT_EQ(t.events[0].axes.size(), 2u);
  EXPECT_EQ(t.events[0].axes[0].first, PadAxis::kLeftY);
  EXPECT_EQ(t.events[0].axes[0].second, -1.0);
  EXPECT_TRUE(t.events[2].detach);
  EXPECT_TRUE(t.events[3].attach && t.events[3].quit);
  PadTimelinePlayer player(t);
  EXPECT_TRUE(player.due(0.4).empty());
  EXPECT_EQ(player.due(0.5).size(), 1u);
  EXPECT_TRUE(player.due(0.5).empty());
  EXPECT_EQ(player.due(1.0).size(), 2u);
  EXPECT_EQ(player.due(9.0).size(), 1u);
  EXPECT_TRUE(player.due(10.0).empty());
}

TEST(PadTimeline, ErrorsNameTheFileLineAndKey) {
  const std::string button = write_file("button.yaml", R"(virtual_gamepad:
  timeline:
    - {t: 0.5, buttons: {leftshoulder: true}}
    - {t: 0.6, buttons: {shoulder: true}}
)");
  std::string e = load_error(button);
  EXPECT_NE(e.find(button + ":4"), std::string::npos) << e;
  EXPECT_NE(e.find("shoulder"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown game controller button"), std::string::npos) << e;

  const std::string axis = write_file("axis.yaml", R"(virtual_gamepad:
  timeline:
    - {t: 0.5, axes: {lefty: 1.5}}
)");
  e = load_error(axis);
  EXPECT_NE(e.find(axis + ":3"), std::string::npos) << e;
  EXPECT_NE(e.find("lefty"), std::string::npos) << e;

  const std::string order = write_file("order.yaml", R"(virtual_gamepad:
  timeline:
    - {t: 1.0, quit: true}
    - {t: 0.5, quit: true}
)");
  EXPECT_NE(load_error(order).find("sorted"), std::string::npos);

  const std::string both = write_file("both.yaml", R"(virtual_gamepad:
  timeline:
    - {t: 1.0, attach: true, detach: true}
)");
  EXPECT_NE(load_error(both).find("either"), std::string::npos);

  const std::string key = write_file("key.yaml", R"(virtual_gamepad:
  timeline:
    - {t: 1.0, press: a}
)");
  EXPECT_NE(load_error(key).find("press"), std::string::npos);

  const std::string yaml = write_file("yaml.yaml", "virtual_gamepad: [unclosed\n");
  EXPECT_NE(load_error(yaml).find(yaml), std::string::npos) << load_error(yaml);
  EXPECT_NE(load_error("/nonexistent/pad.yaml").find("/nonexistent/pad.yaml"), std::string::npos);
}

// ---- parameters ----

std::string config_error(const std::string& yaml, const std::vector<std::string>& overrides = {}) {
  try {
    load_teleop_config(params::Tree::from_string(yaml, "teleop.yaml", overrides));
  } catch (const params::ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(TeleopConfig, DefaultsWithoutASection) {
  const TeleopConfig c = load_teleop_config(params::Tree::from_string("{}", "empty.yaml"));
  EXPECT_EQ(c.device, Device::kGamepad);
  EXPECT_EQ(c.v_max_m_s, 2.2);
  EXPECT_EQ(c.omega_max_rad_s, 1.1);
  EXPECT_EQ(c.height_min_m, 0.31);
  EXPECT_EQ(c.height_max_m, 0.66);
  EXPECT_EQ(c.gamepad.deadman, "leftshoulder");
  EXPECT_EQ(c.gamepad.buttons[index_of(Action::kTakeOver)], "start");
  EXPECT_FALSE(profile_of(c).take_over_on_arm);
}

TEST(TeleopConfig, ReadsTheSectionAndRefusesBadValues) {
  const TeleopConfig c = load_teleop_config(params::Tree::from_string(
      "teleop: {device: spacemouse, v_max_m_s: 1.0, spacemouse: {v_axis: x, buttons: {jump: 3}}}",
      "t.yaml"));
  EXPECT_EQ(c.device, Device::kSpaceMouse);
  EXPECT_EQ(c.v_max_m_s, 1.0);
  EXPECT_EQ(c.spacemouse.v_axis, PuckAxis::kX);
  EXPECT_EQ(c.spacemouse.buttons[index_of(Action::kJump)], 3);
  EXPECT_TRUE(profile_of(c).take_over_on_arm);

  EXPECT_NE(config_error("teleop: {v_max_m_s: -1}").find("teleop.v_max_m_s"), std::string::npos);
  EXPECT_NE(config_error("teleop: {device: joystick}").find("gamepad, spacemouse or keyboard"),
            std::string::npos);
  EXPECT_NE(config_error("teleop: {rate_hz: 0}").find("teleop.rate_hz"), std::string::npos);
  EXPECT_NE(config_error("teleop: {gamepad: {buttons: {jump: z}}}").find("SDL names"),
            std::string::npos);
  EXPECT_NE(config_error("teleop: {gamepad: {buttons: {deadman: none}}}").find("deadman"),
            std::string::npos);
  EXPECT_NE(config_error("teleop: {gamepad: {buttons: {stop: leftshoulder}}}")
                .find("teleop.gamepad.buttons.stop"),
            std::string::npos);
  EXPECT_NE(config_error("teleop: {spacemouse: {buttons: {release: 0}}}").find("dead-man"),
            std::string::npos);
  EXPECT_NE(config_error("teleop: {gamepad: {v_axis: up}}").find("leftx"), std::string::npos);
  EXPECT_NE(config_error("teleop: {height: {min_m: 0.5, max_m: 0.4}}").find("height"),
            std::string::npos);
  EXPECT_NE(config_error("teleop: {height: {max_m: 0.9}}").find("robot.leg.height_max_m"),
            std::string::npos);
  EXPECT_NE(config_error("teleop: {spedd: 1}").find("spedd"), std::string::npos);
  EXPECT_NE(config_error("teleop: {device: spacemouse, virtual_gamepad: pad.yaml}")
                .find("virtual_gamepad"),
            std::string::npos);
  EXPECT_NE(config_error("teleop: {}", {"teleop.v_max_m_s=abc"}).find("command line"),
            std::string::npos);
}

}  // namespace
}  // namespace ascento::teleop
