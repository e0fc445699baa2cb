// Cost of one 1 kHz cycle of each driver core (frames in, frames out) and the wheel bus load,
// against the in-process emulators. Prints one JSON object.
#include <chrono>
#include <cstdio>

#include "ascento/hardware/can/fake_bus.hpp"
#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/hips/hip_emulator.hpp"
#include "ascento/hardware/serial/imu_bridge.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"
#include "ascento/hardware/wheels/epos4_emulator.hpp"

using namespace ascento::hardware;
namespace data = ascento::data;
using Clock = std::chrono::steady_clock;
constexpr std::int64_t kMs = 1'000'000;

// The driver's side of one cycle at t on `host`: frames in, the command, step, frames out.
// Returns the wall time of the work before sending (receive + command + step), ns.
template <class Driver>
double driver_cycle(can::FakeBus::Endpoint& host, Driver& drv, const data::ActuatorTargets& cmd,
                    std::int64_t t) {
  const auto a = Clock::now();
  can::StampedFrame f;
  while (host.receive(f)) drv.on_frame(f);
  drv.set_command(cmd, t);
  can::OutQueue q;
  drv.step(t, q);
  const auto b = Clock::now();
  can::send_all(host, q);
  return std::chrono::duration<double, std::nano>(b - a).count();
}

// The devices' side: every frame on `dev` offered to each emulator (`offer(emulator, frame, out)`),
// then each emulator polled (`poll(emulator, out)`), their answers sent.
template <class Emulator, class Offer, class Poll>
void devices_cycle(can::FakeBus::Endpoint& dev, Emulator& e1, Emulator& e2, Offer offer,
                   Poll poll) {
  can::StampedFrame f;
  can::OutQueue dq;
  while (dev.receive(f)) {
    offer(e1, f.frame, dq);
    offer(e2, f.frame, dq);
  }
  poll(e1, dq);
  poll(e2, dq);
  can::send_all(dev, dq);
}

int main() {
  // Wheels: bring up, then time driver-side work only (receive + command + step).
  can::FakeBus bus;
  auto& host = bus.add_endpoint();
  auto& dev = bus.add_endpoint();
  wheels::Epos4EmulatorConfig ec;
  ec.product_code = 0x65520000;
  wheels::Epos4Emulator e1(ec);
  ec.node_id = 2;
  wheels::Epos4Emulator e2(ec);
  wheels::Epos4Config dc;
  dc.product_code = 0x65520000;
  wheels::Epos4Driver drv(dc);
  drv.start(0);
  double driver_ns = 0;
  long timed = 0, bits = 0;
  data::ActuatorTargets cmd;
  cmd.wheel_mode = data::WheelMode::kTorque;
  cmd.wheel_torque_nm = {0.2, 0.2};
  for (std::int64_t k = 0, t = 0; k < 21000; ++k, t += kMs) {
    bus.set_time(t);
    const double ns = driver_cycle(host, drv, cmd, t);
    devices_cycle(
        dev, e1, e2,
        [t](wheels::Epos4Emulator& e, const can::Frame& fr, can::OutQueue& out) {
          e.on_frame(fr, t, out);
        },
        [t](wheels::Epos4Emulator& e, can::OutQueue& out) { e.poll(t, out); });
    if (k == 1000) bus.clear_log();
    if (k > 1000 && drv.phase() == wheels::Phase::kOperational) {
      driver_ns += ns;
      ++timed;
    }
  }
  for (const auto& l : bus.log()) bits += can::worst_case_bits(l.frame);
  const double seconds = 20.0;

  // Hips.
  can::FakeBus hbus;
  auto& hh = hbus.add_endpoint();
  auto& hd = hbus.add_endpoint();
  hips::SeaCanProtocol proto;
  hips::HipEmulatorConfig hc;
  hips::HipEmulator h1(hc);
  hc.actuator_id = 2;
  hc.start_raw_rad = 0.9;
  hips::HipEmulator h2(hc);
  hips::HipDriver hdrv(hips::HipConfig{}, proto);
  hdrv.start(0);
  data::ActuatorTargets hcmd;
  hcmd.hip_mode = {data::HipMode::kImpedance, data::HipMode::kImpedance};
  hcmd.hip_position_rad = {0.5, 0.5};
  hcmd.hip_kp_nm_rad = {50, 50};
  hcmd.hip_kd_nm_s_rad = {1, 1};
  double hip_ns = 0;
  long hip_timed = 0;
  for (std::int64_t k = 0, t = 0; k < 20000; ++k, t += kMs) {
    hbus.set_time(t);
    const double ns = driver_cycle(hh, hdrv, hcmd, t);
    devices_cycle(
        hd, h1, h2,
        [](hips::HipEmulator& e, const can::Frame& fr, can::OutQueue& out) { e.on_frame(fr, out); },
        [t](hips::HipEmulator& e, can::OutQueue& out) { e.poll(t + kMs, out); });
    if (hdrv.phase() == hips::HipPhase::kReady) {
      hip_ns += ns;
      ++hip_timed;
    }
  }

  // IMU parser: frames per second of CPU.
  serial::ImuParser p;
  serial::ImuRaw r;
  const int n = 200000;
  const auto a = Clock::now();
  for (int i = 0; i < n; ++i) {
    r.counter = static_cast<std::uint32_t>(i);
    const auto f = serial::encode_imu_frame(r);
    p.feed(f.data(), f.size(), i);
    data::Imu s;
    while (p.next(s)) {
    }
  }
  const double imu_ns = std::chrono::duration<double, std::nano>(Clock::now() - a).count() / n;

  std::printf(
      "{\"name\":\"hardware_cycle\",\"epos4_cycle_ns\":%.0f,\"hip_cycle_ns\":%.0f,"
      "\"imu_encode_parse_ns\":%.0f,\"wheel_bus_load_worst_case\":%.4f,\"wheel_bus_load_budget\":%."
      "2f,"
      "\"hip_ready\":%s}\n",
      timed ? driver_ns / timed : -1.0, hip_timed ? hip_ns / hip_timed : -1.0, imu_ns,
      bits / (seconds * 1e6), wheels::kBusLoadBudget, hip_timed ? "true" : "false");
  return 0;
}
