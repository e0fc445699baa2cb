// Hip driver core against two emulated actuators on a fake bus.
#include <gtest/gtest.h>

#include <array>
#include <ascento/framework/params.hpp>
#include <cmath>
#include <limits>
#include <string>
#include <type_traits>
#include <vector>

#include "actuator_members.hpp"
#include "ascento/hardware/can/fake_bus.hpp"
#include "ascento/hardware/hips/hip_config.hpp"
#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/hips/hip_emulator.hpp"
#include "config_refusals.hpp"

namespace {

using namespace ascento::hardware;
using can::make_frame;
namespace data = ascento::data;
using data::HipMode;
using hips::HipPhase;

constexpr std::int64_t kMs = 1'000'000;

hips::HipEmulatorConfig emu(std::uint8_t id) {
  hips::HipEmulatorConfig e;
  e.actuator_id = id;
  e.start_raw_rad = id == 1 ? 0.2 : 0.9;
  return e;
}

struct Rig {
  explicit Rig(const hips::HipEmulatorConfig& a = emu(1), const hips::HipEmulatorConfig& b = emu(2),
               const hips::HipConfig& c = hips::HipConfig{})
      : host(bus.add_endpoint()),
        dev(bus.add_endpoint()),
        e{hips::HipEmulator(a), hips::HipEmulator(b)},
        drv(c, proto) {
    drv.start(0);
  }
  void cycle() {
    bus.set_time(t);
    can::StampedFrame f;
    while (host.receive(f)) drv.on_frame(f);
    if (command) drv.set_command(cmd, t);
    can::OutQueue q;
    drv.step(t, q);
    can::send_all(host, q);
    can::OutQueue dq;
    while (dev.receive(f)) {
      for (auto& x : e) x.on_frame(f.frame, dq);
    }
    for (auto& x : e) x.poll(t + kMs, dq);
    can::send_all(dev, dq);
    t += kMs;
  }
  void cycles(int n) {
    for (int i = 0; i < n; ++i) cycle();
  }
  // Both hips in torque mode with feed-forward `nm` (the command offered while `command`).
  void torque_mode(std::array<double, 2> nm) {
    cmd.hip_mode = {data::HipMode::kTorque, data::HipMode::kTorque};
    cmd.hip_torque_ff_nm = nm;
  }
  bool run_until(HipPhase p, int max_cycles) {
    for (int i = 0; i < max_cycles && drv.phase() != p; ++i) cycle();
    return drv.phase() == p;
  }
  can::FakeBus bus;
  can::FakeBus::Endpoint& host;
  can::FakeBus::Endpoint& dev;
  hips::SeaCanProtocol proto;
  hips::HipEmulator e[2];
  hips::HipDriver drv;
  std::int64_t t = 0;
  bool command = false;
  data::ActuatorTargets cmd;
};

TEST(SeaCanProtocol, FrameLayoutIsAsDocumented) {
  hips::SeaCanProtocol p;
  can::OutQueue q;
  hips::HipSetpoint s;
  s.mode = data::HipMode::kImpedance;
  s.position_rad = 0.5;     // 5000 x 1e-4
  s.velocity_rad_s = -1.0;  // -1000 x 1e-3
  s.torque_ff_nm = 2.5;     // 250 x 1e-2
  p.send_setpoint(2, s, 7, q);
  p.send_gains(2, {100.0, 2.0, 3}, q);
  p.set_enabled(1, true, q);
  p.request_identity(1, q);
  ASSERT_EQ(q.size(), 4u);
  EXPECT_EQ(q[0], make_frame(0x102, {0x03, 0x88, 0x13, 0x18, 0xFC, 0xFA, 0x00, 0x07}));
  EXPECT_EQ(q[1], make_frame(0x142, {0x10, 0x27, 0xD0, 0x07, 0x03}));
  EXPECT_EQ(q[2], make_frame(0x161, {0x02}));
  EXPECT_EQ(q[3], make_frame(0x161, {0x01}));
  const auto fb = p.decode(make_frame(0x182, {0x10, 0x27, 0x0C, 0xFE, 0xE8, 0x03, 0x13, 0x05}));
  EXPECT_EQ(fb.kind, hips::HipMessage::Kind::kFeedback);
  EXPECT_EQ(fb.actuator, 2);
  EXPECT_DOUBLE_EQ(fb.position_rad, 1.0);
  EXPECT_DOUBLE_EQ(fb.velocity_rad_s, -0.5);
  EXPECT_DOUBLE_EQ(fb.torque_nm, 10.0);
  EXPECT_EQ(fb.mode, data::HipMode::kImpedance);
  EXPECT_EQ(fb.state, hips::ActuatorState::kEnabled);
  EXPECT_EQ(fb.gains_generation, 5);
  // Unknown mode/state nibbles and wrong lengths are not taken as feedback.
  EXPECT_EQ(p.decode(make_frame(0x182, {0, 0, 0, 0, 0, 0, 0x09, 0})).kind,
            hips::HipMessage::Kind::kNone);
  EXPECT_EQ(p.decode(make_frame(0x182, {0, 0, 0})).kind, hips::HipMessage::Kind::kNone);
  // Saturation instead of wrap-around.
  EXPECT_EQ(hips::to_fixed16(5.0, 1e-4), 32767);
  EXPECT_EQ(hips::to_fixed16(-5.0, 1e-4), -32768);
  EXPECT_EQ(hips::to_fixed16(NAN, 1e-4), 0);
}

TEST(HipDriver, ZeroesAgainstTheEndStops) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(HipPhase::kReady, 8000))
      << hips::to_string(rig.drv.phase()) << " " << rig.drv.error();
  EXPECT_TRUE(rig.drv.zeroed());
  // Left (direction +1) hits raw -1.0, right (-1) hits raw +1.5; both are joint angle -0.1 there.
  EXPECT_NEAR(rig.drv.zero_offset_rad(0), -1.0 + 0.1, 0.01);
  EXPECT_NEAR(rig.drv.zero_offset_rad(1), -1.5 + 0.1, 0.01);
  EXPECT_NEAR(rig.drv.state().position_rad[0], -0.1, 0.01);
  EXPECT_NEAR(rig.drv.state().position_rad[1], -0.1, 0.01);
  // Zeroing never pushed harder than the search torque.
  EXPECT_LE(std::fabs(rig.e[0].torque_nm()), 4.0 + 0.01);
}

TEST(HipDriver, OffsetZeroingSkipsTheSearch) {
  hips::HipConfig c;
  c.zeroing = hips::ZeroingMethod::kOffset;
  c.zero_offset_rad = {0.1, -0.2};
  Rig rig(emu(1), emu(2), c);
  ASSERT_TRUE(rig.run_until(HipPhase::kReady, 100));
  rig.cycle();
  rig.cycle();
  EXPECT_NEAR(rig.drv.state().position_rad[0], 0.2 - 0.1, 1e-3);
  EXPECT_NEAR(rig.drv.state().position_rad[1], -0.9 + 0.2, 1e-3);
}

struct ReadyRig : Rig {
  ReadyRig() {
    EXPECT_TRUE(run_until(HipPhase::kReady, 8000)) << drv.error();
    command = true;
  }
};

TEST(HipDriver, PositionModeTracksTheTargetOnBothSides) {
  ReadyRig rig;
  rig.cmd.hip_mode = {HipMode::kPosition, HipMode::kPosition};
  rig.cmd.hip_position_rad = {0.8, 0.6};
  rig.cycles(1500);
  EXPECT_NEAR(rig.drv.state().position_rad[0], 0.8, 0.02);
  EXPECT_NEAR(rig.drv.state().position_rad[1], 0.6, 0.02);
  EXPECT_EQ(rig.e[0].mode(), data::HipMode::kPosition);
  EXPECT_DOUBLE_EQ(rig.e[0].gains().kp_nm_rad, 100.0);
  EXPECT_EQ(rig.drv.state().mode[1], data::to_underlying(HipMode::kPosition));
  EXPECT_EQ(rig.drv.state().drive_state[1], data::DriveState::kEnabled);
}

TEST(HipDriver, TorqueAndImpedanceModes) {
  ReadyRig rig;
  rig.torque_mode({1.5, 1.5});
  rig.cycles(3);
  EXPECT_NEAR(rig.e[0].torque_nm(), 1.5, 1e-9);
  EXPECT_NEAR(rig.e[1].torque_nm(), -1.5, 1e-9);  // mirrored actuator
  rig.cmd.hip_mode = {HipMode::kImpedance, HipMode::kImpedance};
  rig.cmd.hip_position_rad = {0.5, 0.5};
  rig.cmd.hip_kp_nm_rad = {50.0, 60.0};
  rig.cmd.hip_kd_nm_s_rad = {1.0, 1.5};
  rig.cmd.hip_torque_ff_nm = {0.0, 0.0};
  const auto gen = rig.e[1].gains().generation;
  rig.cycles(1500);
  EXPECT_DOUBLE_EQ(rig.e[1].gains().kp_nm_rad, 60.0);
  EXPECT_DOUBLE_EQ(rig.e[1].gains().kd_nm_s_rad, 1.5);
  EXPECT_EQ(rig.e[1].gains().generation, static_cast<std::uint8_t>(gen + 1));
  EXPECT_NEAR(rig.drv.state().position_rad[1], 0.5, 0.02);
  EXPECT_EQ(rig.e[0].generation_mismatches(), 0u);
  // Out-of-range targets are clamped to the joint limits and gain limits.
  rig.cmd.hip_position_rad = {5.0, -5.0};
  rig.cmd.hip_kp_nm_rad = {1000.0, 50.0};
  EXPECT_TRUE(rig.drv.set_command(rig.cmd, rig.t));
  rig.cycle();
  EXPECT_DOUBLE_EQ(rig.e[0].gains().kp_nm_rad, 400.0);
  EXPECT_GT(rig.drv.counters().clamped, 0u);
  EXPECT_NEAR(rig.drv.setpoint_sent(0).position_rad, 2.0 + rig.drv.zero_offset_rad(0), 1e-9);
}

// A restart (a bring-up retry) with the actuators enabled: before identifying again, they are
// put in damping, so they do not hold the last command through identification and zeroing.
TEST(HipDriver, RestartWithTheActuatorsEnabledDampsThemFirst) {
  ReadyRig rig;
  rig.torque_mode({5.0, 5.0});
  rig.cycles(3);
  ASSERT_NEAR(rig.e[0].torque_nm(), 5.0, 1e-9);
  rig.command = false;
  rig.drv.start(rig.t);
  rig.cycles(2);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(rig.e[i].mode(), HipMode::kDamping) << i;
    EXPECT_EQ(rig.drv.setpoint_sent(i).mode, HipMode::kDamping) << i;
  }
}

TEST(HipDriver, LostGainsFrameNeverRunsNewTargetsWithOldGains) {
  ReadyRig rig;
  rig.cmd.hip_mode = {HipMode::kImpedance, HipMode::kImpedance};
  rig.cmd.hip_position_rad = {0.3, 0.3};
  rig.cmd.hip_kp_nm_rad = {20.0, 20.0};
  rig.cmd.hip_kd_nm_s_rad = {1.0, 1.0};
  rig.cycles(10);
  rig.cmd.hip_kp_nm_rad = {80.0, 20.0};  // new gains for the left hip only
  rig.bus.drop_next(1);                  // ... and its gains frame is lost
  rig.cycle();
  EXPECT_EQ(rig.e[0].generation_mismatches(), 1u);
  EXPECT_EQ(rig.e[0].mode(), data::HipMode::kDamping);
  rig.cycles(150);  // the periodic gains refresh repairs it
  EXPECT_DOUBLE_EQ(rig.e[0].gains().kp_nm_rad, 80.0);
  EXPECT_EQ(rig.e[0].mode(), data::HipMode::kImpedance);
}

TEST(HipDriver, WatchdogFallsBackToDamping) {
  ReadyRig rig;
  rig.torque_mode({2.0, 2.0});
  rig.cycles(5);
  rig.command = false;
  rig.cycles(19);
  EXPECT_EQ(rig.e[0].mode(), data::HipMode::kTorque) << "tripped before 20 ms";
  rig.cycles(3);
  EXPECT_TRUE(rig.drv.watchdog_active());
  EXPECT_EQ(rig.e[0].mode(), data::HipMode::kDamping);
  EXPECT_EQ(rig.e[1].mode(), data::HipMode::kDamping);
  EXPECT_DOUBLE_EQ(rig.e[0].gains().kd_nm_s_rad, 3.0);
  EXPECT_EQ(rig.drv.counters().watchdog_trips, 1u);
}

TEST(HipDriver, MalformedCommandsAreRejected) {
  ReadyRig rig;
  rig.torque_mode({1.0, 1.0});
  rig.cycles(3);
  rig.command = false;
  data::ActuatorTargets bad = rig.cmd;
  bad.hip_torque_ff_nm[1] = NAN;
  EXPECT_FALSE(rig.drv.set_command(bad, rig.t));
  bad = rig.cmd;
  bad.hip_mode[0] = static_cast<HipMode>(7);
  EXPECT_FALSE(rig.drv.set_command(bad, rig.t));
  bad = rig.cmd;
  bad.hip_kd_nm_s_rad[0] = -1;
  EXPECT_FALSE(rig.drv.set_command(bad, rig.t));
  rig.cycle();
  EXPECT_NEAR(rig.e[1].torque_nm(), -1.0, 1e-9);
  EXPECT_EQ(rig.drv.counters().commands_rejected, 3u);
}

using ascento::hardware::testing::kNonFinite;
using ascento::hardware::testing::member_paths;
using ascento::hardware::testing::set_member;

// A valid command with every member non-zero; impedance, the mode that sends every hip member.
data::ActuatorTargets valid_command() {
  data::ActuatorTargets c;
  c.wheel_mode = data::WheelMode::kTorque;
  c.wheel_torque_nm = {0.3, -0.2};
  c.wheel_damping_nm_s_rad = 0.05;
  c.hip_mode = {HipMode::kImpedance, HipMode::kImpedance};
  c.hip_position_rad = {0.5, 0.6};
  c.hip_velocity_rad_s = {0.2, -0.3};
  c.hip_torque_ff_nm = {1.5, -2.0};
  c.hip_kp_nm_rad = {50.0, 60.0};
  c.hip_kd_nm_s_rad = {1.0, 1.5};
  return c;
}

// Two rigs brought up alike (offset zeroing: ready at once) and offered `good` every cycle; then
// each is offered a command of its own every cycle, and what they send is compared frame by
// frame (for fewer cycles than the watchdog's timeout, so a rejected command leaves the last
// valid one in force).
struct HipRigPair {
  static hips::HipConfig config() {
    hips::HipConfig c;
    c.zeroing = hips::ZeroingMethod::kOffset;
    c.zero_offset_rad = {0.1, -0.2};
    return c;
  }
  HipRigPair() : ref(emu(1), emu(2), config()), bad(emu(1), emu(2), config()) {
    for (Rig* r : {&ref, &bad}) {
      EXPECT_TRUE(r->run_until(HipPhase::kReady, 100)) << r->drv.error();
      r->command = true;
      r->cmd = valid_command();
      r->cycles(5);
      r->bus.clear_log();
    }
  }
  // Offers the commands at once (their answers: set_command's) and from then on every cycle.
  std::pair<bool, bool> offer(const data::ActuatorTargets& to_ref,
                              const data::ActuatorTargets& to_bad) {
    ref.cmd = to_ref;
    bad.cmd = to_bad;
    return {ref.drv.set_command(to_ref, ref.t), bad.drv.set_command(to_bad, bad.t)};
  }
  void expect_same_frames_for(int n) {
    ASSERT_LT(n * kMs, config().command_timeout_ns);
    ref.cycles(n);
    bad.cycles(n);
    const auto host_frames = [](const Rig& r) {
      std::vector<can::Frame> v;
      for (const auto& l : r.bus.log()) {
        if (l.sender == 0) v.push_back(l.frame);
      }
      return v;
    };
    const auto want = host_frames(ref);
    const auto got = host_frames(bad);
    ASSERT_FALSE(want.empty());
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], want[i]) << "frame " << i;
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(bad.drv.setpoint_sent(i).position_rad, ref.drv.setpoint_sent(i).position_rad);
      EXPECT_EQ(bad.drv.setpoint_sent(i).velocity_rad_s, ref.drv.setpoint_sent(i).velocity_rad_s);
      EXPECT_EQ(bad.drv.setpoint_sent(i).torque_ff_nm, ref.drv.setpoint_sent(i).torque_ff_nm);
      EXPECT_EQ(bad.drv.gains_sent(i).kp_nm_rad, ref.drv.gains_sent(i).kp_nm_rad);
      EXPECT_EQ(bad.drv.gains_sent(i).kd_nm_s_rad, ref.drv.gains_sent(i).kd_nm_s_rad);
    }
  }
  Rig ref, bad;
};

// Every member non-finite in turn: a hip member is rejected and counted; a wheel member is not
// read (set_command reads the hip members only). Either way every frame sent is the one of a run
// offered the valid command instead.
TEST(HipDriver, EveryNonFiniteMemberIsRejectedOrIgnoredAndNothingSentChanges) {
  const std::vector<std::string> paths = member_paths();
  ASSERT_GE(paths.size(), 13u);  // the walk reaches every member of actuator.idl
  for (const std::string& path : paths) {
    for (const auto& [name, value] : kNonFinite) {
      SCOPED_TRACE(path + " " + name);
      HipRigPair pair;
      data::ActuatorTargets spoiled = valid_command();
      set_member(spoiled, path, value);
      const bool hip = path.rfind("hip_", 0) == 0;
      EXPECT_EQ(pair.offer(valid_command(), spoiled).second, !hip);
      pair.expect_same_frames_for(5);
      if (hip) {
        EXPECT_GT(pair.bad.drv.counters().commands_rejected, 0u);
      } else {
        EXPECT_EQ(pair.bad.drv.counters().commands_rejected, 0u);
      }
    }
  }
}

// Every hip member just and far beyond its limit: what is sent is what the limit itself sends,
// and the clamp is counted; a negative gain is rejected instead.
TEST(HipDriver, EveryMemberBeyondItsLimitSendsTheLimitAndNegativeGainsAreRejected) {
  const hips::HipConfig c = HipRigPair::config();
  const double kJointSpeed = 12.0;  // rad/s, hip_driver.cpp's kMaxJointSpeed
  struct Limit {
    const char* member;
    double lo, hi;
    bool lo_rejects;  // below lo: rejected (a negative gain), not clamped
  };
  const Limit limits[] = {
      {"hip_position_rad", c.min_angle_rad, c.max_angle_rad, false},
      {"hip_velocity_rad_s", -kJointSpeed, kJointSpeed, false},
      {"hip_torque_ff_nm", -c.max_torque_nm, c.max_torque_nm, false},
      {"hip_kp_nm_rad", 0, c.max_kp_nm_rad, true},
      {"hip_kd_nm_s_rad", 0, c.max_kd_nm_s_rad, true},
  };
  const auto just = [](double x, double dir) {
    return x + dir * std::max(1e-6, 1e-6 * std::abs(x));
  };
  for (const Limit& l : limits) {
    for (int i = 0; i < 2; ++i) {
      const std::string path = std::string(l.member) + "[" + std::to_string(i) + "]";
      const std::pair<double, double> cases[] = {
          {l.hi, just(l.hi, 1)}, {l.hi, 1e9}, {l.lo, just(l.lo, -1)}, {l.lo, -1e9}};
      for (const auto& [at_limit, beyond] : cases) {
        SCOPED_TRACE(path + " = " + std::to_string(beyond));
        HipRigPair pair;
        data::ActuatorTargets at = valid_command();
        set_member(at, path, at_limit);
        data::ActuatorTargets over = valid_command();
        set_member(over, path, beyond);
        if (l.lo_rejects && beyond < l.lo) {
          EXPECT_EQ(pair.offer(valid_command(), over), std::pair(true, false));
          pair.expect_same_frames_for(5);
          EXPECT_GT(pair.bad.drv.counters().commands_rejected, 0u);
        } else {
          EXPECT_EQ(pair.offer(at, over), std::pair(true, true));
          pair.expect_same_frames_for(5);
          EXPECT_GT(pair.bad.drv.counters().clamped, pair.ref.drv.counters().clamped);
        }
      }
    }
  }
}

TEST(HipDriver, IdentityMismatchNeverEnables) {
  auto b = emu(2);
  b.identity.product = 0x0041;
  Rig rig(emu(1), b);
  rig.cycles(300);
  EXPECT_EQ(rig.drv.phase(), HipPhase::kIdentityMismatch);
  EXPECT_NE(std::string(rig.drv.error()).find("actuator 2"), std::string::npos) << rig.drv.error();
  for (const auto& l : rig.bus.log()) {
    if (l.sender != 0) continue;
    EXPECT_FALSE((l.frame.id & ~0x1Fu) == 0x160 && l.frame.data[0] == 0x02) << "enable sent";
    EXPECT_NE(l.frame.id & ~0x1Fu, 0x100u) << "setpoint sent";
  }
  EXPECT_EQ(rig.e[0].state(), hips::ActuatorState::kDisabled);
}

TEST(HipDriver, SilentActuatorFaultsAndDampsTheOther) {
  ReadyRig rig;
  rig.torque_mode({2.0, 2.0});
  rig.cycles(5);
  rig.e[1].set_silent(true);
  ASSERT_TRUE(rig.run_until(HipPhase::kFault, 30));
  EXPECT_EQ(rig.drv.state().drive_state[1], data::DriveState::kOffline);
  rig.cycle();
  EXPECT_EQ(rig.e[0].mode(), data::HipMode::kDamping);
  rig.e[1].set_silent(false);
  rig.drv.fault_reset(rig.t);
  rig.cycles(5);
  EXPECT_EQ(rig.drv.phase(), HipPhase::kReady);
  EXPECT_EQ(rig.e[1].mode(), data::HipMode::kTorque);
}

TEST(HipDriver, ActuatorResetFaultsAndIsZeroedAgain) {
  ReadyRig rig;
  rig.cmd.hip_mode = {HipMode::kDamping, HipMode::kDamping};
  rig.cmd.hip_kd_nm_s_rad = {1.0, 1.0};
  rig.cycles(5);
  can::OutQueue ignored;
  rig.e[0].on_frame(make_frame(0x161, {0x03}), ignored);  // the actuator drops out (reset)
  ASSERT_TRUE(rig.run_until(HipPhase::kFault, 30));
  EXPECT_NE(std::string(rig.drv.error()).find("disabled itself"), std::string::npos);
  EXPECT_FALSE(rig.drv.zeroed());
  rig.drv.fault_reset(rig.t);
  rig.cycles(3);
  EXPECT_EQ(rig.drv.phase(), HipPhase::kZeroing);
  ASSERT_TRUE(rig.run_until(HipPhase::kReady, 8000)) << rig.drv.error();
  EXPECT_NEAR(rig.drv.zero_offset_rad(0), -0.9, 0.01);
}

TEST(HipDriver, LowVoltageRequestsSitDownAndShutdownDisables) {
  ReadyRig rig;
  rig.cmd.hip_mode = {HipMode::kDamping, HipMode::kDamping};
  rig.cmd.hip_kd_nm_s_rad = {1.0, 1.0};
  rig.e[0].set_bus_voltage(37.0);  // status frames at 10 Hz
  rig.cycles(1800);
  EXPECT_FALSE(rig.drv.sit_down_requested()) << "the default 2 s have not passed";
  rig.cycles(400);
  ASSERT_TRUE(rig.drv.sit_down_requested());
  EXPECT_STREQ(rig.drv.sit_down_reason(), "hip supply 37.0 V below 39.6 V for 2.0 s (left)");
  EXPECT_EQ(rig.drv.phase(), HipPhase::kReady) << "low battery is a request, not a fault";
  // Recovered to rest voltage between the thresholds: held; at 46 V on both for 5 s: withdrawn.
  rig.e[0].set_bus_voltage(43.0);
  rig.cycles(2000);
  EXPECT_TRUE(rig.drv.sit_down_requested());
  rig.e[0].set_bus_voltage(46.0);
  rig.e[1].set_bus_voltage(46.0);
  rig.cycles(5300);
  EXPECT_FALSE(rig.drv.sit_down_requested());
  EXPECT_STREQ(rig.drv.sit_down_reason(), "");
  rig.e[0].set_bus_voltage(37.0);
  rig.cycles(2200);
  EXPECT_TRUE(rig.drv.sit_down_requested());
  can::OutQueue q;
  rig.drv.shutdown(q);
  ASSERT_GE(q.size(), 4u);
  EXPECT_EQ(q[q.size() - 2], make_frame(0x161, {0x03}));
  EXPECT_EQ(q[q.size() - 1], make_frame(0x162, {0x03}));
  EXPECT_EQ(rig.drv.setpoint_sent(0).mode, data::HipMode::kDamping);
  can::send_all(rig.host, q);
  can::StampedFrame f;
  can::OutQueue dq;
  while (rig.dev.receive(f)) {
    for (auto& x : rig.e) x.on_frame(f.frame, dq);
  }
  EXPECT_EQ(rig.e[0].state(), hips::ActuatorState::kDisabled);
  EXPECT_EQ(rig.e[1].state(), hips::ActuatorState::kDisabled);
}

TEST(HipConfig, LoadsAndRejects) {
  using ascento::params::ConfigError;
  using ascento::params::Tree;
  const auto ok = Tree::from_string(
      "hips:\n  actuator_id: [1, 2]\n  zeroing: offset\n  zero_offset_rad: [0.1, 0.2]\n", "h.yaml");
  const auto c = hips::load_hip_config(ok.section("hips"));
  EXPECT_EQ(c.zeroing, hips::ZeroingMethod::kOffset);
  EXPECT_DOUBLE_EQ(c.zero_offset_rad[1], 0.2);
  const auto bad = Tree::from_string("hips:\n  actuator_id: [1, 2]\n  zeroing: magic\n", "h.yaml");
  try {
    hips::load_hip_config(bad.section("hips"));
    FAIL();
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("h.yaml:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("hips.zeroing: must be endstop or offset (got 'magic')"),
              std::string::npos)
        << e.what();
  }
}

// Each text (file "h.yaml") refused with exactly its error ("" for one that must load).
void expect_refusals(std::initializer_list<loader_test::Refusal> refusals) {
  loader_test::expect_refusals(hips::load_hip_config, "h.yaml", "hips", refusals);
}

TEST(HipConfig, ZeroOffsetBelongsToOffsetZeroingOnly) {
  expect_refusals({
      {"hips:\n  actuator_id: [1, 2]\n  zeroing: offset\n",
       "h.yaml:2: hips.zero_offset_rad: missing (required)"},
      {"hips:\n  actuator_id: [1, 2]\n  zero_offset_rad: [0.1, 0.2]\n",
       "h.yaml:3: hips.zero_offset_rad: unknown key (misspelt?)"},
      {"hips:\n  actuator_id: [1, 2]\n  zeroing: offset\n"
       "  zero_offset_rad: [0.1, 7]\n",
       "h.yaml:4: hips.zero_offset_rad[1]: must be in [-6.3, 6.3] (got 7)"},
  });
}

TEST(HipConfig, BadValuesAndKeysAcrossOthersAreNamedAtTheirLine) {
  const std::string base = "hips:\n  actuator_id: [1, 2]\n";
  expect_refusals({
      {base + "  max_kp_nm_rad: 50\n  position_kp_nm_rad: 51\n",
       "h.yaml:4: hips.position_kp_nm_rad: must be in [0, max_kp_nm_rad (50)] (got 51)"},
      // A lowered limit bounds the defaults below it too (safe damping 3 above 2.5).
      {base + "  max_kd_nm_s_rad: 2.5\n",
       "h.yaml:2: hips.safe_damping_nm_s_rad: must not exceed max_kd_nm_s_rad (2.5)"},
      {base + "  search_velocity_rad_s: 0\n",
       "h.yaml:3: hips.search_velocity_rad_s: must exceed 0.01 rad/s in magnitude "
       "(zeroing: endstop)"},
      {base + "  endstop_angle_rad: 2.6\n",
       "h.yaml:3: hips.endstop_angle_rad: must lie within 0.5 rad of [min_angle_rad, "
       "max_angle_rad]"},
      {base + "  min_angle_rad: 2.0\n", "h.yaml:2: hips.max_angle_rad: must exceed min_angle_rad"},
      {"hips:\n  actuator_id: [2, 2]\n",
       "h.yaml:2: hips.actuator_id: the two actuators must have different ids"},
      {base + "  stall_time_ms: 0.5\n",
       "h.yaml:3: hips.stall_time_ms: must be in [1, 5000] (got 0.5)"},
      {base + "  low_voltage_clear_v: 30\n",
       "h.yaml:3: hips.low_voltage_clear_v: must exceed low_voltage_v (39.60 V): the "
       "hysteresis"},
      // Offset zeroing does not search: the search keys' cross checks do not apply.
      {base + "  zeroing: offset\n  zero_offset_rad: [0, 0]\n"
              "  search_velocity_rad_s: 0\n",
       ""},
  });
}

}  // namespace
