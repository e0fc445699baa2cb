// The EPOS4 CANopen driver (hardware/wheels) against two emulated drives, with arbitrary frames
// on the bus beside theirs, drive faults, silent nodes, corrupted replies and arbitrary commands.
// Input: a number of plain cycles, then operations (frame, cycles, command, fault, ...).
// Invariants, every cycle: no torque sent beyond `max_torque_nm` (by the rated torque the driver
// believes); the state it publishes is finite. At the end, with no command for longer than the
// watchdog, both drives are sent zero torque.
#include <cmath>
#include <cstdint>

#include "ascento/hardware/can/frame.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"
#include "ascento/hardware/wheels/epos4_emulator.hpp"
#include "fuzz_actuator.hpp"
#include "fuzz_can.hpp"
#include "fuzz_input.hpp"

namespace {

using namespace ascento::hardware;
using ascento::fuzz::Input;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint32_t kProduct = 0x65520000;

wheels::Epos4Config driver_config() {
  wheels::Epos4Config c;
  c.node_id = {1, 2};
  c.product_code = kProduct;
  return c;
}

wheels::Epos4EmulatorConfig emulator_config(std::uint8_t node) {
  wheels::Epos4EmulatorConfig e;
  e.node_id = node;
  e.product_code = kProduct | 0x0102;
  return e;
}

struct Rig {
  wheels::Epos4Driver drv{driver_config()};
  wheels::Epos4Emulator emu[2] = {wheels::Epos4Emulator(emulator_config(1)),
                                  wheels::Epos4Emulator(emulator_config(2))};
  can::OutQueue to_driver;  // the devices' frames (and injected ones) for the next cycle
  std::int64_t t = 0;
  ascento::fuzz::Corruption corrupt;  // of the devices' next frames
  std::int16_t last_pm[2] = {0, 0};

  Rig() {
    for (auto& e : emu) e.power_on(0, to_driver);
    drv.start(0);
  }

  void check_sent(const can::OutQueue& q) {
    const auto& c = drv.config();
    for (const auto& f : q) {
      for (int m = 0; m < 2; ++m) {
        if (f.id != 0x200u + c.node_id[m] || f.len < 4) continue;
        const auto pm = static_cast<std::int16_t>(f.data[2] | (f.data[3] << 8));
        last_pm[m] = pm;
        const double nm = std::abs(pm * drv.rated_torque_nm(m) / 1000.0);
        ASCENTO_FUZZ_CHECK(nm <= c.max_torque_nm + drv.rated_torque_nm(m) / 1000.0,
                           "motor %d sent %.4f Nm (%d per mille of %.4f Nm), limit %.4f", m, nm, pm,
                           drv.rated_torque_nm(m), c.max_torque_nm);
      }
    }
  }

  void cycle() {
    for (const auto& f : to_driver) drv.on_frame({f, t});
    to_driver.clear();
    can::OutQueue q;
    drv.step(t, q);
    check_sent(q);
    can::OutQueue dq;
    for (const auto& f : q)
      for (auto& e : emu) e.on_frame(f, t, dq);
    for (auto& e : emu) e.poll(t, dq);
    for (const auto& f : dq) to_driver.push(corrupt.apply(f));
    const auto& s = drv.state();
    for (int m = 0; m < 2; ++m) {
      ASCENTO_FUZZ_CHECK(std::isfinite(s.torque_nm[m]) && std::isfinite(s.velocity_rad_s[m]) &&
                             std::isfinite(s.position_rad[m]) && std::isfinite(s.bus_voltage_v[m]),
                         "wheel %d state not finite", m);
    }
    t += kMs;
  }
};

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  Input in(data, size);
  Rig rig;
  // Bring-up first, as far as the input says (up to about half a second).
  const int plain = 2 * in.byte();
  for (int i = 0; i < plain; ++i) rig.cycle();
  int ops = 0;
  while (!in.empty() && ops++ < 2000) {
    switch (in.byte() % 8) {
      case 0:
        // Mostly on the devices' own ids, sometimes any.
        rig.to_driver.push(
            ascento::fuzz::take_frame(in, {0x080, 0x180, 0x280, 0x380, 0x580, 0x700, 0x000}, 0x7F));
        break;
      case 1:
        for (int i = 1 + in.byte() % 32; i > 0; --i) rig.cycle();
        break;
      case 2:
        rig.drv.set_command(ascento::fuzz::take_targets(in), rig.t);
        break;
      case 3:
        rig.emu[in.byte() % 2].inject_fault(in.take<std::uint16_t>(), rig.to_driver);
        break;
      case 4: {
        const std::uint8_t b = in.byte();
        rig.emu[b % 2].set_silent((b & 2) != 0);
        break;
      }
      case 5:
        switch (in.byte() % 4) {
          case 0:
            rig.drv.fault_reset(rig.t);
            break;
          case 1:
            rig.drv.quick_stop();
            break;
          case 2:
            rig.drv.enable_after_stop();
            break;
          default:
            rig.drv.restart(rig.t);
        }
        break;
      case 6:
        rig.emu[in.byte() % 2].set_supply_voltage(in.byte() * 0.25);
        break;
      default:
        rig.corrupt.arm(in);
    }
  }
  // No command for longer than the watchdog: zero torque on both drives.
  const int quiet = static_cast<int>(rig.drv.config().command_timeout_ns / kMs) + 3;
  for (int i = 0; i < quiet; ++i) rig.cycle();
  for (int m = 0; m < 2; ++m)
    ASCENTO_FUZZ_CHECK(rig.last_pm[m] == 0,
                       "motor %d still sent %d per mille %d ms after the last command", m,
                       rig.last_pm[m], quiet);
  return 0;
}
