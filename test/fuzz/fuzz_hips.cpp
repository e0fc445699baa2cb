// The hip actuator driver (hardware/hips, SeaCanProtocol) against two emulated actuators, with
// arbitrary frames beside theirs, faults, silent actuators, corrupted replies and arbitrary
// commands. Input: a number of plain cycles, then operations.
// Invariants, every cycle: every setpoint sent is finite, its feed-forward torque within
// `max_torque_nm` and the gains within their limits; the published state is finite. At the end,
// with no command for longer than the watchdog, both actuators are held in damping (or disabled).
#include <cmath>
#include <cstdint>

#include "ascento/hardware/can/frame.hpp"
#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/hips/hip_emulator.hpp"
#include "ascento/hardware/hips/hip_protocol.hpp"
#include "fuzz_actuator.hpp"
#include "fuzz_can.hpp"
#include "fuzz_input.hpp"

namespace {

using namespace ascento::hardware;
using ascento::data::HipMode;
using ascento::fuzz::Input;
using ascento::hardware::hips::HipPhase;

constexpr std::int64_t kMs = 1'000'000;

hips::HipEmulatorConfig emulator_config(std::uint8_t id) {
  hips::HipEmulatorConfig e;
  e.actuator_id = id;
  e.start_raw_rad = id == 1 ? 0.2 : 0.9;
  return e;
}

hips::HipConfig driver_config(bool offset_zeroing) {
  hips::HipConfig c;
  if (offset_zeroing) {
    c.zeroing = hips::ZeroingMethod::kOffset;
    c.zero_offset_rad = {0.1, -0.2};
  }
  return c;
}

struct Rig {
  explicit Rig(bool offset_zeroing) : config(driver_config(offset_zeroing)) { drv.start(0); }
  hips::HipConfig config;
  hips::SeaCanProtocol proto;
  hips::HipDriver drv{config, proto};
  hips::HipEmulator emu[2] = {hips::HipEmulator(emulator_config(1)),
                              hips::HipEmulator(emulator_config(2))};
  can::OutQueue to_driver;
  std::int64_t t = 0;
  ascento::fuzz::Corruption corrupt;  // of the devices' next frames

  void check_sent() const {
    for (int i = 0; i < 2; ++i) {
      const hips::HipSetpoint& s = drv.setpoint_sent(i);
      const hips::HipGains& g = drv.gains_sent(i);
      ASCENTO_FUZZ_CHECK(std::isfinite(s.position_rad) && std::isfinite(s.velocity_rad_s) &&
                             std::isfinite(s.torque_ff_nm),
                         "hip %d setpoint not finite", i);
      ASCENTO_FUZZ_CHECK(std::abs(s.torque_ff_nm) <= config.max_torque_nm + 1e-9,
                         "hip %d feed-forward %.3f Nm over %.3f", i, s.torque_ff_nm,
                         config.max_torque_nm);
      ASCENTO_FUZZ_CHECK(g.kp_nm_rad >= 0 && g.kp_nm_rad <= config.max_kp_nm_rad + 1e-9 &&
                             g.kd_nm_s_rad >= 0 && g.kd_nm_s_rad <= config.max_kd_nm_s_rad + 1e-9,
                         "hip %d gains kp %.3f kd %.3f beyond their limits", i, g.kp_nm_rad,
                         g.kd_nm_s_rad);
    }
  }

  void cycle() {
    for (const auto& f : to_driver) drv.on_frame({f, t});
    to_driver.clear();
    can::OutQueue q;
    drv.step(t, q);
    check_sent();
    can::OutQueue dq;
    for (const auto& f : q)
      for (auto& e : emu) e.on_frame(f, dq);
    for (auto& e : emu) e.poll(t + kMs, dq);
    for (const auto& f : dq) to_driver.push(corrupt.apply(f));
    const auto& s = drv.state();
    for (int i = 0; i < 2; ++i)
      ASCENTO_FUZZ_CHECK(std::isfinite(s.position_rad[i]) && std::isfinite(s.velocity_rad_s[i]) &&
                             std::isfinite(s.torque_nm[i]),
                         "hip %d state not finite", i);
    t += kMs;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in(data, size);
  // The first byte: zeroing at the end stop (a search of a few seconds) or from stored offsets
  // (ready within a few cycles), and how many plain cycles come first (up to 2.5 s).
  const std::uint8_t first = in.byte();
  Rig rig((first & 0x80) != 0);
  const int plain = 20 * (first & 0x7F);
  for (int i = 0; i < plain; ++i) rig.cycle();
  int ops = 0;
  while (!in.empty() && ops++ < 2000) {
    switch (in.byte() % 7) {
      case 0:
        // Mostly on the devices' own ids, sometimes any.
        rig.to_driver.push(
            ascento::fuzz::take_frame(in, {0x180, 0x1C0, 0x1E0, 0x100, 0x140, 0x160}, 0x1F));
        break;
      case 1:
        for (int i = 1 + in.byte() % 32; i > 0; --i) rig.cycle();
        break;
      case 2:
        rig.drv.set_command(ascento::fuzz::take_targets(in), rig.t);
        break;
      case 3:
        rig.emu[in.byte() % 2].inject_fault(in.take<std::uint16_t>());
        break;
      case 4: {
        const std::uint8_t b = in.byte();
        rig.emu[b % 2].set_silent((b & 2) != 0);
        break;
      }
      case 5:
        switch (in.byte() % 3) {
          case 0:
            rig.emu[in.byte() % 2].set_bus_voltage(in.byte() * 0.25);
            break;
          case 1:
            rig.drv.fault_reset(rig.t);
            break;
          default:  // a bring-up retry
            rig.drv.start(rig.t);
        }
        break;
      default:
        rig.corrupt.arm(in);
    }
  }
  // No command for longer than the watchdog: once ready (or faulted), damping or disabled on
  // both. While zeroing the setpoints are the search's own.
  const int quiet = static_cast<int>(rig.config.command_timeout_ns / kMs) + 3;
  for (int i = 0; i < quiet; ++i) rig.cycle();
  const HipPhase p = rig.drv.phase();
  if (p == HipPhase::kIdle || p == HipPhase::kIdentifying || p == HipPhase::kZeroing) return 0;
  for (int i = 0; i < 2; ++i) {
    const HipMode m = rig.drv.setpoint_sent(i).mode;
    ASCENTO_FUZZ_CHECK(m == HipMode::kDamping || m == HipMode::kDisabled,
                       "hip %d in mode %d %d ms after the last command (driver phase %d, %s)", i,
                       static_cast<int>(m), quiet, static_cast<int>(rig.drv.phase()),
                       rig.drv.error());
  }
  return 0;
}
