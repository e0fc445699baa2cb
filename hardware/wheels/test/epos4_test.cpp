// EPOS4 driver core against the in-process emulator on a fake bus. The frames expected at
// bring-up are written out here from CiA 301 (NMT, SYNC, expedited SDO, PDO parameter objects)
// and CiA 402 (objects 0x6040/0x6041/0x6060/0x6071/0x6076/0x6077, controlwords), not taken
// from the emulator.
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
#include "ascento/hardware/wheels/canopen.hpp"
#include "ascento/hardware/wheels/epos4_config.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"
#include "ascento/hardware/wheels/epos4_emulator.hpp"
#include "config_refusals.hpp"

namespace {

using namespace ascento::hardware;
namespace data = ascento::data;
using can::Frame;
using can::make_frame;
using wheels::Epos4Driver;
using wheels::Phase;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint32_t kProduct = 0x65520000;

Frame f8(std::uint32_t id, std::array<std::uint8_t, 8> d) {
  Frame f;
  f.id = id;
  f.len = 8;
  f.data = d;
  return f;
}

wheels::Epos4Config driver_config() {
  wheels::Epos4Config c;
  c.node_id = {1, 2};
  c.product_code = kProduct;
  return c;
}

wheels::Epos4EmulatorConfig emu_config(std::uint8_t node) {
  wheels::Epos4EmulatorConfig e;
  e.node_id = node;
  e.product_code = kProduct | 0x0102;  // a hardware revision in the low word
  e.rated_torque_mnm = 1000;
  return e;
}

struct Rig {
  explicit Rig(const wheels::Epos4EmulatorConfig& e1 = emu_config(1),
               const wheels::Epos4EmulatorConfig& e2 = emu_config(2),
               const wheels::Epos4Config& dc = driver_config())
      : host(bus.add_endpoint()),
        dev(bus.add_endpoint()),
        emu{wheels::Epos4Emulator(e1), wheels::Epos4Emulator(e2)},
        drv(dc) {
    can::OutQueue q;
    for (auto& e : emu) e.power_on(0, q);
    can::send_all(dev, q);
    drv.start(0);
  }
  void cycle() {
    bus.set_time(t);
    can::StampedFrame f;
    while (host.receive(f)) drv.on_frame(f);
    can::OutQueue q;
    if (command) drv.set_command(cmd, t);
    drv.step(t, q);
    can::send_all(host, q);
    device_side();
    t += kMs;
  }
  void device_side() {
    can::OutQueue dq;
    can::StampedFrame f;
    while (dev.receive(f)) {
      for (auto& e : emu) e.on_frame(f.frame, t, dq);
    }
    for (auto& e : emu) e.poll(t, dq);
    can::send_all(dev, dq);
  }
  void cycles(int n) {
    for (int i = 0; i < n; ++i) cycle();
  }
  // From now on the driver is offered torque mode with `nm` every cycle; runs `n` cycles.
  void command_torque(std::array<double, 2> nm, int n) {
    command = true;
    cmd.wheel_mode = data::WheelMode::kTorque;
    cmd.wheel_torque_nm = nm;
    cycles(n);
  }
  bool run_until(Phase p, int max_cycles = 3000) {
    for (int i = 0; i < max_cycles && drv.phase() != p; ++i) cycle();
    return drv.phase() == p;
  }
  std::vector<Frame> host_frames() const {
    std::vector<Frame> v;
    for (const auto& l : bus.log()) {
      if (l.sender == 0) v.push_back(l.frame);
    }
    return v;
  }
  can::FakeBus bus;
  can::FakeBus::Endpoint& host;
  can::FakeBus::Endpoint& dev;
  wheels::Epos4Emulator emu[2];
  Epos4Driver drv;
  std::int64_t t = 0;
  bool command = false;
  data::ActuatorTargets cmd;
};

TEST(Canopen, FramesMatchTheSpecification) {
  using namespace canopen;
  EXPECT_EQ(nmt_frame(NmtCommand::kStart, 1), make_frame(0x000, {0x01, 0x01}));
  EXPECT_EQ(nmt_frame(NmtCommand::kEnterPreOperational, 2), make_frame(0x000, {0x80, 0x02}));
  EXPECT_EQ(nmt_frame(NmtCommand::kResetCommunication, 0), make_frame(0x000, {0x82, 0x00}));
  EXPECT_EQ(sync_frame(), make_frame(0x080, {}));
  EXPECT_EQ(sdo_download(1, 0x6060, 0x00, 10, 1),
            f8(0x601, {0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0}));
  EXPECT_EQ(sdo_download(1, 0x1017, 0x00, 100, 2),
            f8(0x601, {0x2B, 0x17, 0x10, 0x00, 0x64, 0, 0, 0}));
  EXPECT_EQ(sdo_download(2, 0x1600, 0x01, 0x60710010, 4),
            f8(0x602, {0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x71, 0x60}));
  EXPECT_EQ(sdo_upload_request(1, 0x1018, 0x01), f8(0x601, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}));
  EXPECT_EQ(heartbeat_frame(3, NmtState::kOperational), make_frame(0x703, {0x05}));

  const SdoMessage up = parse_sdo(f8(0x581, {0x43, 0x18, 0x10, 0x01, 0xFB, 0, 0, 0}), false);
  EXPECT_EQ(up.kind, SdoMessage::Kind::kUploadReply);
  EXPECT_EQ(up.index, 0x1018);
  EXPECT_EQ(up.sub, 0x01);
  EXPECT_EQ(up.value, 0xFBu);
  EXPECT_EQ(up.size, 4);
  const SdoMessage one =
      parse_sdo(f8(0x581, {0x4F, 0x60, 0x60, 0x00, 0x0A, 0xEE, 0xEE, 0xEE}), false);
  EXPECT_EQ(one.size, 1);
  EXPECT_EQ(one.value, 0x0Au);  // bytes beyond the indicated size are not data
  const SdoMessage ab =
      parse_sdo(f8(0x581, {0x80, 0x60, 0x60, 0x00, 0x30, 0x00, 0x09, 0x06}), false);
  EXPECT_EQ(ab.kind, SdoMessage::Kind::kAbort);
  EXPECT_EQ(ab.value, 0x06090030u);
  EXPECT_EQ(parse_sdo(f8(0x581, {0x60, 0x17, 0x10, 0, 0, 0, 0, 0}), false).kind,
            SdoMessage::Kind::kDownloadAck);
  // Segmented upload initiate (0x41) is not expedited: not taken as data.
  EXPECT_EQ(parse_sdo(f8(0x581, {0x41, 0x08, 0x10, 0, 9, 0, 0, 0}), false).kind,
            SdoMessage::Kind::kUnsupported);
  EXPECT_EQ(parse_sdo(make_frame(0x581, {0x43, 0x18}), false).kind, SdoMessage::Kind::kUnsupported);
}

TEST(Canopen, StatuswordMasksFollowCia402) {
  using canopen::Cia402State;
  using canopen::decode_statusword;
  const std::pair<std::uint16_t, Cia402State> words[] = {
      {0x0000, Cia402State::kNotReadyToSwitchOn},
      {0x0040, Cia402State::kSwitchOnDisabled},
      {0x0250, Cia402State::kSwitchOnDisabled},
      {0x0021, Cia402State::kReadyToSwitchOn},
      {0x0231, Cia402State::kReadyToSwitchOn},
      {0x0023, Cia402State::kSwitchedOn},
      {0x0027, Cia402State::kOperationEnabled},
      {0x0637, Cia402State::kOperationEnabled},
      {0x0007, Cia402State::kQuickStopActive},
      {0x000F, Cia402State::kFaultReactionActive},
      {0x0008, Cia402State::kFault},
      {0x0218, Cia402State::kFault}};
  for (const auto& [word, state] : words) {
    EXPECT_EQ(decode_statusword(word), state) << "statusword 0x" << std::hex << word;
  }
  EXPECT_EQ(canopen::controlword_towards_enabled(Cia402State::kSwitchOnDisabled), 0x0006);
  EXPECT_EQ(canopen::controlword_towards_enabled(Cia402State::kReadyToSwitchOn), 0x0007);
  EXPECT_EQ(canopen::controlword_towards_enabled(Cia402State::kSwitchedOn), 0x000F);
  EXPECT_EQ(canopen::controlword_towards_enabled(Cia402State::kFault), 0x0080);
}

TEST(CanFrame, WorstCaseBitsIncludeStuffing) {
  // Standard frame: 47 + 8n bits nominal; stuffing over the 34 + 8n bits from SOF to CRC adds
  // at most (34 + 8n - 1) / 4.
  EXPECT_EQ(can::nominal_bits(make_frame(0x080, {})), 47);
  EXPECT_EQ(can::worst_case_bits(make_frame(0x080, {})), 55);
  EXPECT_EQ(can::worst_case_bits(make_frame(0x201, {1, 2, 3, 4})), 95);
  EXPECT_EQ(can::worst_case_bits(f8(0x181, {})), 135);
  Frame ext = f8(0x1234567, {});
  ext.extended = true;
  EXPECT_EQ(can::nominal_bits(ext), 131);
  EXPECT_EQ(can::worst_case_bits(ext), 131 + 29);
}

// The full bring-up of node 1, as the specification spells it.
std::vector<Frame> expected_bring_up_node1() {
  const std::uint32_t q = 0x601;
  return {
      make_frame(0x000, {0x80, 0x01}),                          // NMT enter pre-operational
      f8(q, {0x40, 0x18, 0x10, 0x01, 0, 0, 0, 0}),              // upload vendor id
      f8(q, {0x40, 0x18, 0x10, 0x02, 0, 0, 0, 0}),              // upload product code
      f8(q, {0x2B, 0x17, 0x10, 0x00, 0x64, 0x00, 0, 0}),        // heartbeat 100 ms
      f8(q, {0x23, 0x06, 0x10, 0x00, 0xE8, 0x03, 0x00, 0x00}),  // cycle period 1000 us
      f8(q, {0x23, 0x05, 0x10, 0x00, 0x80, 0x00, 0x00, 0x00}),  // COB-ID SYNC 0x080
      f8(q, {0x2F, 0xC2, 0x60, 0x01, 0x01, 0, 0, 0}),           // interpolation period 1
      f8(q, {0x2F, 0xC2, 0x60, 0x02, 0xFD, 0, 0, 0}),           // x 10^-3 s
      f8(q, {0x2F, 0x60, 0x60, 0x00, 0x0A, 0, 0, 0}),           // mode of operation CST
      f8(q, {0x40, 0x76, 0x60, 0x00, 0, 0, 0, 0}),              // upload motor rated torque
      f8(q, {0x23, 0x00, 0x14, 0x01, 0x01, 0x02, 0x00, 0x80}),  // RPDO1 off
      f8(q, {0x2F, 0x00, 0x16, 0x00, 0x00, 0, 0, 0}),           // RPDO1 mapping cleared
      f8(q, {0x23, 0x00, 0x16, 0x01, 0x10, 0x00, 0x40, 0x60}),  // 0x6040, 16 bit
      f8(q, {0x23, 0x00, 0x16, 0x02, 0x10, 0x00, 0x71, 0x60}),  // 0x6071, 16 bit
      f8(q, {0x2F, 0x00, 0x16, 0x00, 0x02, 0, 0, 0}),           // two entries
      f8(q, {0x2F, 0x00, 0x14, 0x02, 0x01, 0, 0, 0}),           // synchronous
      f8(q, {0x23, 0x00, 0x14, 0x01, 0x01, 0x02, 0x00, 0x00}),  // RPDO1 on at 0x201
      f8(q, {0x23, 0x01, 0x14, 0x01, 0x01, 0x03, 0x00, 0x80}),  // RPDO2 off
      f8(q, {0x23, 0x02, 0x14, 0x01, 0x01, 0x04, 0x00, 0x80}),  // RPDO3 off
      f8(q, {0x23, 0x03, 0x14, 0x01, 0x01, 0x05, 0x00, 0x80}),  // RPDO4 off
      f8(q, {0x23, 0x00, 0x18, 0x01, 0x81, 0x01, 0x00, 0x80}),  // TPDO1 off
      f8(q, {0x2F, 0x00, 0x1A, 0x00, 0x00, 0, 0, 0}),
      f8(q, {0x23, 0x00, 0x1A, 0x01, 0x20, 0x00, 0x64, 0x60}),  // 0x6064, 32 bit
      f8(q, {0x23, 0x00, 0x1A, 0x02, 0x20, 0x00, 0x6C, 0x60}),  // 0x606C, 32 bit
      f8(q, {0x2F, 0x00, 0x1A, 0x00, 0x02, 0, 0, 0}),
      f8(q, {0x2F, 0x00, 0x18, 0x02, 0x01, 0, 0, 0}),           // every SYNC
      f8(q, {0x23, 0x00, 0x18, 0x01, 0x81, 0x01, 0x00, 0x00}),  // TPDO1 on at 0x181
      f8(q, {0x23, 0x01, 0x18, 0x01, 0x81, 0x02, 0x00, 0x80}),  // TPDO2 off
      f8(q, {0x2F, 0x01, 0x1A, 0x00, 0x00, 0, 0, 0}),
      f8(q, {0x23, 0x01, 0x1A, 0x01, 0x10, 0x00, 0x77, 0x60}),  // 0x6077, 16 bit
      f8(q, {0x23, 0x01, 0x1A, 0x02, 0x10, 0x00, 0x41, 0x60}),  // 0x6041, 16 bit
      f8(q, {0x2F, 0x01, 0x1A, 0x00, 0x02, 0, 0, 0}),
      f8(q, {0x2F, 0x01, 0x18, 0x02, 0x01, 0, 0, 0}),
      f8(q, {0x23, 0x01, 0x18, 0x01, 0x81, 0x02, 0x00, 0x00}),  // TPDO2 on at 0x281
      f8(q, {0x23, 0x02, 0x18, 0x01, 0x81, 0x03, 0x00, 0x80}),  // TPDO3 off
      f8(q, {0x2F, 0x02, 0x1A, 0x00, 0x00, 0, 0, 0}),
      f8(q, {0x23, 0x02, 0x1A, 0x01, 0x10, 0x01, 0x00, 0x22}),  // 0x2200:01, 16 bit
      f8(q, {0x23, 0x02, 0x1A, 0x02, 0x10, 0x00, 0x3F, 0x60}),  // 0x603F, 16 bit
      f8(q, {0x2F, 0x02, 0x1A, 0x00, 0x02, 0, 0, 0}),
      f8(q, {0x2F, 0x02, 0x18, 0x02, 0x64, 0, 0, 0}),           // every 100 SYNCs
      f8(q, {0x23, 0x02, 0x18, 0x01, 0x81, 0x03, 0x00, 0x00}),  // TPDO3 on at 0x381
      f8(q, {0x23, 0x03, 0x18, 0x01, 0x81, 0x04, 0x00, 0x80}),  // TPDO4 off
      make_frame(0x000, {0x01, 0x01}),                          // NMT start
      // CiA 402: RPDO1 = controlword | target torque 0, then SYNC.
      make_frame(0x201, {0x00, 0x00, 0x00, 0x00}),  // statusword not seen yet: disable voltage
      make_frame(0x201, {0x06, 0x00, 0x00, 0x00}),  // switch-on disabled -> shutdown
      make_frame(0x201, {0x07, 0x00, 0x00, 0x00}),  // ready to switch on -> switch on
      make_frame(0x201, {0x0F, 0x00, 0x00, 0x00}),  // switched on -> enable operation
  };
}

TEST(Epos4Driver, BringUpFramesArePinnedByteForByte) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational)) << rig.drv.error();
  std::vector<Frame> node1;
  int syncs = 0;
  for (const Frame& f : rig.host_frames()) {
    const bool to_node1 = (f.id == 0x000 && f.data[1] == 1) || f.id == 0x601 || f.id == 0x201;
    if (to_node1) node1.push_back(f);
    if (f.id == 0x080) ++syncs;
  }
  const auto expected = expected_bring_up_node1();
  ASSERT_GE(node1.size(), expected.size());
  for (std::size_t i = 0; i < expected.size(); ++i) {
    EXPECT_EQ(node1[i], expected[i]) << "frame " << i << " id 0x" << std::hex << node1[i].id;
  }
  // Once operational, the RPDO carries enable operation (0x0F).
  EXPECT_EQ(node1.back(), make_frame(0x201, {0x0F, 0x00, 0x00, 0x00}));
  EXPECT_GE(syncs, 4);
  EXPECT_EQ(rig.drv.rated_torque_nm(0), 1.0);
  EXPECT_EQ(rig.emu[0].mode_of_operation(), 10);
  EXPECT_EQ(rig.emu[1].cia_state(), canopen::Cia402State::kOperationEnabled);
  EXPECT_EQ(rig.drv.state().drive_state[0], data::DriveState::kEnabled);
  EXPECT_EQ(rig.drv.state().drive_state[1], data::DriveState::kEnabled);
}

TEST(Epos4Driver, TorqueCommandsReachTheDrivesScaledAndSigned) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational)) << rig.drv.error();
  rig.command_torque({0.5, 0.25}, 200);
  // Rated torque 1 Nm: 0.5 Nm is 500 per mille; the right motor is mounted mirrored.
  EXPECT_EQ(rig.emu[0].target_torque_permille(), 500);
  EXPECT_EQ(rig.emu[1].target_torque_permille(), -250);
  EXPECT_NEAR(rig.emu[0].applied_torque_nm(), 0.5, 1e-9);
  const auto& s = rig.drv.state();
  EXPECT_NEAR(s.torque_nm[0], 0.5, 1e-9);
  EXPECT_NEAR(s.torque_nm[1], 0.25, 1e-9);
  // Both wheels accelerate forward in robot convention.
  EXPECT_GT(s.velocity_rad_s[0], 1.0);
  EXPECT_GT(s.velocity_rad_s[1], 0.5);
  EXPECT_GT(s.position_rad[0], 0.0);
  EXPECT_GT(s.position_rad[1], 0.0);
  EXPECT_NEAR(s.bus_voltage_v[0], 44.4, 1e-9);
  // Clamp at max torque: 10 Nm asked, 3.5 Nm sent.
  rig.cmd.wheel_torque_nm = {10.0, -10.0};
  rig.cycle();
  rig.cycle();
  EXPECT_EQ(rig.emu[0].target_torque_permille(), 3500);
  EXPECT_EQ(rig.emu[1].target_torque_permille(), 3500);
  EXPECT_GT(rig.drv.counters().torque_clamped, 0u);
}

TEST(Epos4Driver, DampingModeOpposesWheelVelocity) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  rig.command_torque({0.5, 0.5}, 100);
  rig.cmd.wheel_mode = data::WheelMode::kDamping;
  rig.cmd.wheel_damping_nm_s_rad = 0.05;
  rig.cycle();
  rig.cycle();
  const double v = rig.drv.state().velocity_rad_s[0];
  ASSERT_GT(v, 0.5);
  EXPECT_LT(rig.drv.torque_sent_nm(0), 0.0);
  EXPECT_NEAR(rig.drv.torque_sent_nm(0), -0.05 * v, 0.01);
}

TEST(Epos4Driver, IdentityMismatchNeverEnablesAnyMotor) {
  for (int which = 0; which < 2; ++which) {
    auto e1 = emu_config(1);
    auto e2 = emu_config(2);
    if (which == 0)
      e1.vendor_id = 0x00000123;  // another vendor on node 1
    else
      e2.product_code = 0x61500000;  // another product on node 2
    Rig rig(e1, e2);
    rig.cycles(500);
    EXPECT_EQ(rig.drv.phase(), Phase::kIdentityMismatch);
    EXPECT_NE(std::string(rig.drv.error()).find(which == 0 ? "vendor" : "product"),
              std::string::npos)
        << rig.drv.error();
    for (const Frame& f : rig.host_frames()) {
      EXPECT_FALSE(f.id == 0x000 && f.data[0] == 0x01) << "NMT start sent";
      EXPECT_FALSE(f.id == 0x201 || f.id == 0x202) << "RPDO sent";
      // Nothing beyond the identity uploads was written to either node.
      if (f.id == 0x601 || f.id == 0x602) {
        EXPECT_EQ(f.data[0], 0x40);
      }
    }
    EXPECT_EQ(rig.emu[0].nmt_state(), canopen::NmtState::kPreOperational);
    EXPECT_EQ(rig.emu[1].cia_state(), canopen::Cia402State::kSwitchOnDisabled);
  }
}

TEST(Epos4Driver, WatchdogZeroesTorqueWhenCommandsStop) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  rig.command_torque({1.0, 1.0}, 10);
  EXPECT_FALSE(rig.drv.watchdog_active());
  EXPECT_EQ(rig.emu[0].target_torque_permille(), 1000);
  rig.command = false;  // the supervisor goes silent
  rig.cycles(19);
  EXPECT_EQ(rig.emu[0].target_torque_permille(), 1000) << "tripped before 20 ms";
  rig.cycles(3);
  EXPECT_TRUE(rig.drv.watchdog_active());
  EXPECT_EQ(rig.emu[0].target_torque_permille(), 0);
  EXPECT_EQ(rig.emu[1].target_torque_permille(), 0);
  EXPECT_EQ(rig.drv.counters().watchdog_trips, 1u);
  // The drive stays enabled: a fresh command acts at once.
  rig.command = true;
  rig.cycle();
  rig.cycle();
  EXPECT_EQ(rig.emu[0].target_torque_permille(), 1000);
}

TEST(Epos4Driver, MalformedCommandsAreRejected) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  data::ActuatorTargets good;
  good.wheel_mode = data::WheelMode::kTorque;
  good.wheel_torque_nm = {0.3, 0.3};
  ASSERT_TRUE(rig.drv.set_command(good, rig.t));
  rig.cycles(3);
  EXPECT_EQ(rig.emu[0].target_torque_permille(), 300);
  auto nan = good;
  nan.wheel_torque_nm[1] = std::nan("");
  auto inf = good;
  inf.wheel_torque_nm[0] = INFINITY;
  auto mode = good;
  mode.wheel_mode = static_cast<data::WheelMode>(9);
  auto damping = good;
  damping.wheel_mode = data::WheelMode::kDamping;
  damping.wheel_damping_nm_s_rad = -1.0;
  for (const auto& bad : {nan, inf, mode, damping}) {
    EXPECT_FALSE(rig.drv.set_command(bad, rig.t));
    rig.cycle();
    EXPECT_EQ(rig.emu[0].target_torque_permille(), 300);
    EXPECT_EQ(rig.emu[1].target_torque_permille(), -300);
  }
  EXPECT_EQ(rig.drv.counters().commands_rejected, 4u);
}

using ascento::hardware::testing::kNonFinite;
using ascento::hardware::testing::member_paths;
using ascento::hardware::testing::set_member;

// A valid command with every member non-zero, in the mode that reads `path`.
data::ActuatorTargets valid_command(const std::string& path) {
  data::ActuatorTargets c;
  c.wheel_mode =
      path.rfind("wheel_damping", 0) == 0 ? data::WheelMode::kDamping : data::WheelMode::kTorque;
  c.wheel_torque_nm = {0.3, -0.2};
  c.wheel_damping_nm_s_rad = 0.05;
  c.hip_mode = {data::HipMode::kImpedance, data::HipMode::kImpedance};
  for (auto* a : {&c.hip_position_rad, &c.hip_velocity_rad_s, &c.hip_torque_ff_nm, &c.hip_kp_nm_rad,
                  &c.hip_kd_nm_s_rad}) {
    *a = {0.5, 0.25};
  }
  return c;
}

// Two rigs brought up alike and offered `good` every cycle; then each is offered a command of its
// own every cycle, and what they send is compared frame by frame (for fewer cycles than the
// watchdog's timeout, so a rejected command leaves the last valid one in force).
struct RigPair {
  explicit RigPair(const data::ActuatorTargets& good) {
    for (Rig* r : {&ref, &bad}) {
      EXPECT_TRUE(r->run_until(Phase::kOperational)) << r->drv.error();
      r->command_torque({0.5, 0.5}, 100);  // the wheels turn: damping has a velocity to act on
      r->cmd = good;
      r->cycles(2);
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
    ASSERT_LT(n * kMs, driver_config().command_timeout_ns);
    ASSERT_GT(std::fabs(ref.drv.state().velocity_rad_s[0]), 0.5);
    ref.cycles(n);
    bad.cycles(n);
    const auto want = ref.host_frames();
    const auto got = bad.host_frames();
    ASSERT_FALSE(want.empty());
    ASSERT_EQ(got.size(), want.size());
    for (std::size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i], want[i]) << "frame " << i;
    for (int m = 0; m < 2; ++m) EXPECT_EQ(bad.drv.torque_sent_nm(m), ref.drv.torque_sent_nm(m));
  }
  Rig ref, bad;
};

// Every member non-finite in turn: a wheel member is rejected and counted; a hip member is not
// read (set_command reads the wheel members only). Either way every frame sent is the one of a
// run offered the valid command instead.
TEST(Epos4Driver, EveryNonFiniteMemberIsRejectedOrIgnoredAndNothingSentChanges) {
  const std::vector<std::string> paths = member_paths();
  ASSERT_GE(paths.size(), 13u);  // the walk reaches every member of actuator.idl
  for (const std::string& path : paths) {
    for (const auto& [name, value] : kNonFinite) {
      SCOPED_TRACE(path + " " + name);
      const data::ActuatorTargets good = valid_command(path);
      RigPair pair(good);
      data::ActuatorTargets spoiled = good;
      set_member(spoiled, path, value);
      const bool wheel = path.rfind("wheel_", 0) == 0;
      EXPECT_EQ(pair.offer(good, spoiled).second, !wheel);
      pair.expect_same_frames_for(5);
      if (wheel) {
        EXPECT_GT(pair.bad.drv.counters().commands_rejected, 0u);
      } else {
        EXPECT_EQ(pair.bad.drv.counters().commands_rejected, 0u);
      }
    }
  }
}

// Beyond the torque limit (just and far): what is sent is what the limit itself sends, and the
// clamp is counted. A negative damping is rejected.
TEST(Epos4Driver, TorqueBeyondTheLimitSendsTheLimitAndNegativeDampingIsRejected) {
  const double limit = driver_config().max_torque_nm;
  for (int m = 0; m < 2; ++m) {
    for (double sign : {1.0, -1.0}) {
      for (double over : {limit * (1 + 1e-6), 1e9}) {
        SCOPED_TRACE("wheel_torque_nm[" + std::to_string(m) + "] = " + std::to_string(sign * over));
        RigPair pair(valid_command("wheel_torque_nm"));
        data::ActuatorTargets at = valid_command("wheel_torque_nm");
        at.wheel_torque_nm[m] = sign * limit;
        data::ActuatorTargets beyond = at;
        beyond.wheel_torque_nm[m] = sign * over;
        EXPECT_EQ(pair.offer(at, beyond), std::pair(true, true));
        pair.expect_same_frames_for(5);
        EXPECT_GT(pair.bad.drv.counters().torque_clamped, pair.ref.drv.counters().torque_clamped);
        EXPECT_EQ(pair.bad.emu[m].target_torque_permille(),
                  static_cast<int>(sign * driver_config().direction[m] * limit * 1000));
      }
    }
  }
  for (double d : {-1e-9, -1e9}) {
    SCOPED_TRACE("wheel_damping_nm_s_rad = " + std::to_string(d));
    const data::ActuatorTargets good = valid_command("wheel_damping_nm_s_rad");
    RigPair pair(good);
    data::ActuatorTargets spoiled = good;
    spoiled.wheel_damping_nm_s_rad = d;
    EXPECT_EQ(pair.offer(good, spoiled), std::pair(true, false));
    pair.expect_same_frames_for(5);
    EXPECT_GT(pair.bad.drv.counters().commands_rejected, 0u);
  }
}

TEST(Epos4Driver, HeartbeatLossFaultsAndZeroesTorque) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  rig.command_torque({1.0, 1.0}, 5);
  rig.emu[1].set_silent(true);  // node 2 dies
  ASSERT_TRUE(rig.run_until(Phase::kFault, 400));
  EXPECT_NE(std::string(rig.drv.error()).find("node 2"), std::string::npos) << rig.drv.error();
  EXPECT_EQ(rig.drv.state().drive_state[1], data::DriveState::kOffline);
  rig.cycle();
  rig.cycle();
  EXPECT_EQ(rig.emu[0].target_torque_permille(), 0);  // the healthy wheel gets zero torque too
}

TEST(Epos4Driver, DriveFaultThenFaultResetRecovers) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  can::OutQueue q;
  rig.emu[0].inject_fault(0x3210, q);  // overvoltage
  can::send_all(rig.dev, q);
  ASSERT_TRUE(rig.run_until(Phase::kFault, 10));
  EXPECT_EQ(rig.drv.state().error_code[0], 0x3210);
  EXPECT_EQ(rig.drv.state().drive_state[0], data::DriveState::kFault);
  EXPECT_GE(rig.drv.counters().emergencies, 1u);
  rig.bus.clear_log();
  rig.drv.fault_reset(rig.t);
  ASSERT_TRUE(rig.run_until(Phase::kOperational, 100)) << rig.drv.error();
  bool reset_sent = false;
  for (const Frame& f : rig.host_frames()) reset_sent |= f == make_frame(0x201, {0x80, 0, 0, 0});
  EXPECT_TRUE(reset_sent);
}

TEST(Epos4Driver, PersistentFaultFailsBringUp) {
  Rig rig;
  rig.emu[0].set_fault_persistent(true);
  can::OutQueue q;
  rig.emu[0].inject_fault(0x7300, q);
  can::send_all(rig.dev, q);
  ASSERT_TRUE(rig.run_until(Phase::kFailed, 1000));
  EXPECT_NE(std::string(rig.drv.error()).find("fault persists"), std::string::npos)
      << rig.drv.error();
}

// A restart from operation (a bring-up retry, a reboot of the host side): the drives hold their
// last target torque, and pre-operational stops them hearing PDOs, so zero torque and shutdown
// go out first. Found by fuzz_epos4 (test/fuzz/regressions/epos4/restart-keeps-torque.bin).
TEST(Epos4Driver, RestartFromOperationStopsTheDrivesFirst) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational)) << rig.drv.error();
  rig.command_torque({2.0, 2.0}, 5);
  ASSERT_NEAR(rig.emu[1].applied_torque_nm(), -2.0, 1e-9);
  rig.command = false;
  rig.drv.restart(rig.t);
  rig.cycles(3);
  for (int m = 0; m < 2; ++m) {
    EXPECT_EQ(rig.emu[m].applied_torque_nm(), 0.0) << m;
    EXPECT_NE(rig.emu[m].cia_state(), canopen::Cia402State::kOperationEnabled) << m;
  }
}

TEST(Epos4Driver, QuickStopAndReEnable) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  rig.drv.quick_stop();
  rig.cycle();
  rig.cycle();
  EXPECT_EQ(rig.drv.controlword_sent(0), 0x0002);
  EXPECT_EQ(rig.emu[0].cia_state(), canopen::Cia402State::kQuickStopActive);
  EXPECT_EQ(rig.drv.phase(), Phase::kOperational);
  rig.drv.enable_after_stop();
  rig.cycles(10);
  EXPECT_EQ(rig.drv.phase(), Phase::kOperational);
  EXPECT_EQ(rig.emu[0].cia_state(), canopen::Cia402State::kOperationEnabled);
}

TEST(Epos4Driver, ShutdownStopsTheDrives) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  can::OutQueue q;
  rig.drv.shutdown(q);
  ASSERT_EQ(q.size(), 5u);
  EXPECT_EQ(q[0], make_frame(0x201, {0x06, 0x00, 0x00, 0x00}));
  EXPECT_EQ(q[1], make_frame(0x202, {0x06, 0x00, 0x00, 0x00}));
  EXPECT_EQ(q[2], make_frame(0x080, {}));
  EXPECT_EQ(q[3], make_frame(0x000, {0x80, 0x01}));
  EXPECT_EQ(q[4], make_frame(0x000, {0x80, 0x02}));
  can::send_all(rig.host, q);
  rig.device_side();
  EXPECT_EQ(rig.emu[0].cia_state(), canopen::Cia402State::kReadyToSwitchOn);
  EXPECT_EQ(rig.emu[1].nmt_state(), canopen::NmtState::kPreOperational);
  can::OutQueue after;
  rig.drv.step(rig.t, after);
  EXPECT_TRUE(after.empty());
}

TEST(Epos4Driver, LowSupplyVoltageRequestsSitDownWithAReasonAndClearsWithHysteresis) {
  auto dc = driver_config();
  dc.supply.low_v = 39.6;
  dc.supply.low_time_ns = 2000 * kMs;
  dc.supply.clear_v = 45.6;
  dc.supply.clear_time_ns = 1000 * kMs;
  Rig rig(emu_config(1), emu_config(2), dc);
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  rig.cycles(1000);
  EXPECT_FALSE(rig.drv.sit_down_requested());
  EXPECT_STREQ(rig.drv.sit_down_reason(), "");
  EXPECT_NEAR(rig.drv.state().bus_voltage_v[0], 44.4, 1e-9);  // 0x2200:01 in TPDO3, 0.1 V
  // A sag shorter than the time (a jump) does not request anything.
  rig.emu[1].set_supply_voltage(36.5);
  rig.cycles(1500);
  rig.emu[1].set_supply_voltage(44.0);
  rig.cycles(300);
  EXPECT_FALSE(rig.drv.sit_down_requested()) << "a 1.5 s sag must not request a sit-down";
  // The right drive reports 38.0 V (TPDO3 every 100 SYNCs): requested 2 s after the first low one.
  rig.emu[1].set_supply_voltage(38.0);
  rig.cycles(1800);
  EXPECT_FALSE(rig.drv.sit_down_requested()) << "must be debounced";
  rig.cycles(400);
  ASSERT_TRUE(rig.drv.sit_down_requested());
  EXPECT_STREQ(rig.drv.sit_down_reason(), "wheel supply 38.0 V below 39.6 V for 2.0 s (right)");
  EXPECT_NEAR(rig.drv.state().bus_voltage_v[1], 38.0, 1e-9);
  EXPECT_EQ(rig.drv.phase(), Phase::kOperational) << "low battery is a request, not a fault";
  // At rest between the thresholds: held.
  rig.emu[1].set_supply_voltage(43.0);
  rig.cycles(3000);
  EXPECT_TRUE(rig.drv.sit_down_requested());
  // Held across a restart of the bring-up (the battery did not recover by it).
  rig.drv.restart(rig.t);
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  EXPECT_TRUE(rig.drv.sit_down_requested());
  // Both drives at 46 V for the clear time: withdrawn.
  rig.emu[0].set_supply_voltage(46.0);
  rig.emu[1].set_supply_voltage(46.0);
  rig.cycles(800);
  EXPECT_TRUE(rig.drv.sit_down_requested());
  rig.cycles(500);
  EXPECT_FALSE(rig.drv.sit_down_requested());
  EXPECT_STREQ(rig.drv.sit_down_reason(), "");
}

TEST(Epos4Driver, SdoTimeoutFailsBringUp) {
  auto e2 = emu_config(2);
  e2.answer_sdo = false;
  Rig rig(emu_config(1), e2);
  ASSERT_TRUE(rig.run_until(Phase::kFailed, 1000));
  EXPECT_NE(std::string(rig.drv.error()).find("node 2: no SDO answer for 1018:01"),
            std::string::npos)
      << rig.drv.error();
  EXPECT_EQ(rig.emu[1].sdo_requests(), 3u);  // first try plus two retries
}

TEST(Epos4Driver, BusLoadAtOneKilohertzIsWithinBudget) {
  Rig rig;
  ASSERT_TRUE(rig.run_until(Phase::kOperational));
  rig.command_torque({0.1, 0.1}, 100);
  rig.bus.clear_log();
  rig.cycles(1000);  // one second at 1 kHz
  long bits = 0;
  int syncs = 0, tpdo1 = 0;
  for (const auto& l : rig.bus.log()) {
    bits += can::worst_case_bits(l.frame);
    syncs += l.frame.id == 0x080;
    tpdo1 += l.frame.id == 0x181 || l.frame.id == 0x182;
  }
  const double load = bits / 1.0e6;  // 1 Mbit/s
  EXPECT_EQ(syncs, 1000);
  EXPECT_EQ(tpdo1, 2000);
  EXPECT_LE(load, wheels::kBusLoadBudget);
  EXPECT_GT(load, 0.70);  // the header's 705 bits per cycle
  RecordProperty("bus_load_worst_case", std::to_string(load));
}

// What loading the `wheels` section of `yaml` (file "w.yaml") throws ("" if it loads).
std::string load_error(const std::string& yaml) {
  return loader_test::load_error(wheels::load_epos4_config, yaml, "w.yaml", "wheels");
}
void expect_refusals(std::initializer_list<loader_test::Refusal> refusals) {
  loader_test::expect_refusals(wheels::load_epos4_config, "w.yaml", "wheels", refusals);
}

TEST(Epos4Config, LoadsAndNamesBadKeys) {
  using ascento::params::ConfigError;
  using ascento::params::Tree;
  const auto tree = Tree::from_string(
      "wheels:\n  node_id: [1, 2]\n  product_code: 0x65520000\n  command_timeout_ms: 15\n",
      "w.yaml");
  const auto c = wheels::load_epos4_config(tree.section("wheels"));
  EXPECT_EQ(c.product_code, 0x65520000u);
  EXPECT_EQ(c.command_timeout_ns, 15 * kMs);
  const std::string typo =
      load_error("wheels:\n  node_id: [1, 2]\n  product_code: 1\n  comand_timeout_ms: 15\n");
  EXPECT_NE(typo.find("w.yaml:4"), std::string::npos) << typo;
  EXPECT_NE(typo.find("comand_timeout_ms"), std::string::npos) << typo;
  const auto same = Tree::from_string("wheels:\n  node_id: [3, 3]\n  product_code: 1\n", "w.yaml");
  EXPECT_THROW(wheels::load_epos4_config(same.section("wheels")), ConfigError);
}

// Keys read across others: the key that is off is named, at its line when the file gives it (else
// at the section's).
TEST(Epos4Config, TimeoutsShorterThanTheCyclesTheyWatchAreNamed) {
  const std::string base = "wheels:\n  node_id: [1, 2]\n  product_code: 1\n  cycle_ms: 10\n";
  expect_refusals({
      {base + "  command_timeout_ms: 5\n  pdo_timeout_ms: 20\n",
       "w.yaml:5: wheels.command_timeout_ms: must be >= cycle_ms (10 ms)"},
      {base + "  pdo_timeout_ms: 19.5\n",
       "w.yaml:5: wheels.pdo_timeout_ms: must be >= two cycles (2 x cycle_ms = 20 ms)"},
      // The default pdo_timeout_ms (10) against a 10 ms cycle: no line of its own.
      {base, "w.yaml:2: wheels.pdo_timeout_ms: must be >= two cycles (2 x cycle_ms = 20 ms)"},
      {"wheels:\n  node_id: [1, 2]\n  product_code: 1\n"
       "  heartbeat_period_ms: 400\n  heartbeat_timeout_ms: 400\n",
       "w.yaml:5: wheels.heartbeat_timeout_ms: must exceed heartbeat_period_ms (400 ms)"},
      {base + "  pdo_timeout_ms: 20\n", ""},
  });
}

TEST(Epos4Config, BadValuesAreNamedAtTheirLine) {
  const std::string base = "wheels:\n  node_id: [1, 2]\n  product_code: 1\n";
  expect_refusals({
      {base + "  max_torque_nm: 25\n",
       "w.yaml:4: wheels.max_torque_nm: must be in [0.01, 20] (got 25)"},
      {base + "  cycle_ms: 1.5\n", "w.yaml:4: wheels.cycle_ms: expected an integer, got '1.5'"},
      {base + "  direction: [1, 0]\n", "w.yaml:4: wheels.direction[1]: must be +1 or -1 (got 0)"},
      {base + "  interface: can_wheels_far_too_long\n",
       "w.yaml:4: wheels.interface: expected an interface name of 1..15 characters"},
      {base + "  heartbeat_period_ms: 0\n",
       "w.yaml:4: wheels.heartbeat_period_ms: must be in [1, 10000] (got 0)"},
      {"wheels:\n  node_id: [1, 128]\n  product_code: 1\n",
       "w.yaml:2: wheels.node_id[1]: must be in [1, 127] (got 128)"},
      // An identity code is 32 bits: a negative or wider value is refused, not wrapped.
      {base + "  vendor_id: -1\n", "w.yaml:4: wheels.vendor_id: expected an integer, got '-1'"},
      {base + "  product_code_mask: 0x1FFFFFFFF\n",
       "w.yaml:4: wheels.product_code_mask: expected an integer, got '0x1FFFFFFFF'"},
      {"wheels:\n  node_id: [1, 2]\n", "w.yaml:2: wheels.product_code: missing (required)"},
  });
}

// Milliseconds in the file, nanoseconds in the config; the table shows the file's unit.
TEST(Epos4Config, DurationsAreReadInMillisecondsAndTabledSo) {
  const auto tree = ascento::params::Tree::from_string(
      "wheels:\n  node_id: [1, 2]\n  product_code: 0xFFFFFFFF\n  cycle_ms: 2\n"
      "  heartbeat_timeout_ms: 350.5\n  low_voltage_clear_time_ms: 0.25\n",
      "w.yaml");
  const auto c = wheels::load_epos4_config(tree.section("wheels"));
  EXPECT_EQ(c.product_code, 0xFFFFFFFFu);
  EXPECT_EQ(c.cycle_ns, 2 * kMs);
  EXPECT_EQ(c.heartbeat_timeout_ns, 350'500'000);
  EXPECT_EQ(c.supply.clear_time_ns, 250'000);
  EXPECT_EQ(c.pdo_timeout_ns, wheels::Epos4Config{}.pdo_timeout_ns);  // absent: the default
  bool seen_timeout = false, seen_vendor = false;
  for (const auto& r : ascento::params::table_rows<wheels::Epos4Config>()) {
    if (r.key == "command_timeout_ms") {
      seen_timeout = true;
      EXPECT_EQ(r.type, "number");
      EXPECT_EQ(r.default_value, "20");
      EXPECT_EQ(r.range, "[1, 1000]");
      EXPECT_EQ(r.unit, "ms");
    }
    if (r.key == "vendor_id") {
      seen_vendor = true;
      EXPECT_EQ(r.default_value, "0x000000FB");
    }
  }
  EXPECT_TRUE(seen_timeout && seen_vendor);
}

TEST(Epos4Config, LowVoltageKeysLoadAndAClearThresholdWithoutHysteresisIsRefusedAtItsLine) {
  using ascento::params::Tree;
  const auto tree = Tree::from_string(
      "wheels:\n  node_id: [1, 2]\n  product_code: 1\n  low_voltage_v: 21.0\n"
      "  low_voltage_time_ms: 1500\n  low_voltage_clear_v: 22.8\n"
      "  low_voltage_clear_time_ms: 3000\n",
      "w.yaml");
  const auto c = wheels::load_epos4_config(tree.section("wheels"));
  EXPECT_DOUBLE_EQ(c.supply.low_v, 21.0);
  EXPECT_EQ(c.supply.low_time_ns, 1500 * kMs);
  EXPECT_DOUBLE_EQ(c.supply.clear_v, 22.8);
  EXPECT_EQ(c.supply.clear_time_ns, 3000 * kMs);
  // A clear threshold below the request threshold.
  const std::string bad = load_error(
      "wheels:\n  node_id: [1, 2]\n  product_code: 1\n  low_voltage_v: 40.0\n"
      "  low_voltage_clear_v: 39.0\n");
  EXPECT_NE(bad.find("w.yaml:5"), std::string::npos) << bad;
  EXPECT_NE(bad.find("low_voltage_clear_v"), std::string::npos) << bad;
}

// A mapping may hold 8 entries (8 bytes): a count beyond, up to the byte's 255, is refused at once
// rather than walked.
TEST(Epos4Emulator, MappingCountBeyondEightIsRefused) {
  wheels::Epos4Emulator emu(emu_config(1));
  can::OutQueue out;
  emu.power_on(0, out);
  auto write = [&](std::uint16_t index, std::uint8_t sub, std::uint32_t value, int size) {
    out.clear();
    emu.on_frame(canopen::sdo_download(1, index, sub, value, size), 0, out);
    for (const can::Frame& f : out) {
      if (f.id == 0x581) return canopen::parse_sdo(f, false);
    }
    return canopen::SdoMessage{};
  };
  // The RPDO is disabled first: its mapping is writable only then.
  ASSERT_EQ(write(0x1400, 0x01, 0x80000201u, 4).kind, canopen::SdoMessage::Kind::kDownloadAck);
  for (std::uint32_t n : {9u, 200u, 255u}) {
    const auto reply = write(0x1600, 0x00, n, 1);
    EXPECT_EQ(reply.kind, canopen::SdoMessage::Kind::kAbort) << n;
    EXPECT_EQ(reply.value, canopen::kAbortNotMappable) << n;
  }
}

}  // namespace
