// The programs the QEMU guest runs against a real kernel CAN stack (statically linked, no
// libraries in the guest). One binary, one sub-command each:
//   link <if> <bitrate> <restart_ms>       configure and bring up a real controller (rtnetlink)
//   emulator <if> <seconds> [product] [dds] two EPOS4 emulators (nodes 1 and 2) on the interface;
//                                          `dds`: the peer of the wheel_driver node (SIGUSR1: node
//                                          2 reports 38.0 V, SIGUSR2: both 46.0 V; checks at exit
//                                          that the node stopped the drives)
//   driver <if> ok|mismatch [link-cycle]   the EPOS4 driver at 1 kHz through SocketCanBus
//   errors <if>                            receive filters, stamps and error frames (vcan)
//   hip-emulator <if> <seconds> [dds]      two hip actuator emulators (ids 1 and 2); `dds`: as
//                                          for `emulator` (SIGUSR1: actuator 1 at 37.0 V)
//   hip-driver <if>                        the hip driver: zeroing, impedance, watchdog
// Results are printed as "RESULT <name> <value>" and "CHECK <name> PASS|FAIL <detail>" lines,
// which the host test reads from the serial console.
#include <linux/can.h>
#include <linux/can/error.h>
#include <net/if.h>
#include <signal.h>
#include <sys/socket.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <deque>
#include <string>

#include "ascento/hardware/can/socketcan_bus.hpp"
#include "ascento/hardware/hips/hip_driver.hpp"
#include "ascento/hardware/hips/hip_emulator.hpp"
#include "ascento/hardware/wheels/epos4_driver.hpp"
#include "ascento/hardware/wheels/epos4_emulator.hpp"
#include "guest_report.hpp"

namespace {

using namespace ascento::hardware;
namespace data = ascento::data;

constexpr std::int64_t kMs = 1'000'000;
constexpr std::uint32_t kProduct = 0x65520000;

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return static_cast<std::int64_t>(ts.tv_sec) * 1000000000LL + ts.tv_nsec;
}

void sleep_until(std::int64_t t) {
  timespec ts{static_cast<time_t>(t / 1000000000LL), static_cast<long>(t % 1000000000LL)};
  while (clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr) == EINTR) {
  }
}

ascento::hardware::qemu::GuestReport report("");
void check(const char* name, bool ok, const std::string& detail = "") {
  report.check(name, ok, detail);
}
void result(const char* name, double v) { report.result(name, v); }

// Frames a device could not hand to the kernel yet (ENOBUFS: the emulated controller has one
// transmit buffer and the guest's interrupt latency is long). A real drive queues them in its
// own transmit mailboxes, so the emulator keeps them, in order, instead of dropping them.
struct TxBacklog {
  std::deque<can::Frame> frames;
  std::uint64_t deferred = 0, dropped = 0;
  void add(const can::OutQueue& q) {
    for (const can::Frame& f : q) {
      if (frames.size() >= 512) {
        ++dropped;
        continue;
      }
      frames.push_back(f);
    }
  }
  void flush(can::Bus& bus) {
    while (!frames.empty() && bus.send(frames.front())) frames.pop_front();
    deferred += frames.empty() ? 0 : 1;
  }
};

volatile sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }
// The supply the emulated drives report (0x2200:01), switched by the DDS peer through signals.
volatile sig_atomic_t g_supply = 0;  // 0: unchanged, 1: node 2 low, 2: both recovered
void on_supply_signal(int sig) { g_supply = sig == SIGUSR1 ? 1 : 2; }

// Applies a supply switch signalled since the last call, `low()` after SIGUSR1 and
// `recovered()` (every channel at 46.0 V) after SIGUSR2, and says so on stdout:
// "<tag> <low_text>" or "<tag> 46.0V".
template <class Low, class Recovered>
void follow_supply_signal(int& applied, const char* tag, const char* low_text, Low low,
                          Recovered recovered) {
  if (g_supply == applied) return;
  applied = g_supply;
  if (applied == 1) low();
  if (applied == 2) recovered();
  std::printf("%s %s\n", tag, applied == 1 ? low_text : "46.0V");
  std::fflush(stdout);
}

int cmd_link(const std::string& itf, std::uint32_t bitrate, std::uint32_t restart_ms) {
  can::set_link_up(itf, false);
  int e = can::set_bitrate(itf, bitrate, restart_ms);
  check("link_bitrate", e == 0, itf + " " + std::strerror(e));
  e = can::set_link_up(itf, true);
  check("link_up", e == 0, itf + " " + std::strerror(e));
  return report.exit_status();
}

// With `dds`, at the emulators' exit: the wheel_driver node stopped both drives (its shutdown())
// and its torque commands reached them.
void check_node_stopped_drives(const wheels::Epos4Emulator& a, const wheels::Epos4Emulator& b,
                               double max_torque_nm) {
  // The node's shutdown(): zero torque, controlword 0x06 (output stage off), NMT pre-operational.
  const bool stopped = a.nmt_state() == canopen::NmtState::kPreOperational &&
                       b.nmt_state() == canopen::NmtState::kPreOperational &&
                       a.cia_state() != canopen::Cia402State::kOperationEnabled &&
                       b.cia_state() != canopen::Cia402State::kOperationEnabled &&
                       a.applied_torque_nm() == 0.0 && b.applied_torque_nm() == 0.0;
  check("dds_node_stopped_drives", stopped,
        "nmt " + std::to_string(static_cast<int>(a.nmt_state())) + "/" +
            std::to_string(static_cast<int>(b.nmt_state())) + " cia " +
            std::to_string(static_cast<int>(a.cia_state())) + "/" +
            std::to_string(static_cast<int>(b.cia_state())));
  check("dds_torque_reached_emulator", max_torque_nm > 0.3, std::to_string(max_torque_nm) + " Nm");
}

int cmd_emulator(const std::string& itf, double seconds, std::uint32_t product, bool dds) {
  signal(SIGTERM, on_signal);
  signal(SIGINT, on_signal);
  signal(SIGUSR1, on_supply_signal);
  signal(SIGUSR2, on_supply_signal);
  can::SocketCanBus bus(itf);
  wheels::Epos4EmulatorConfig c;
  c.product_code = product;
  c.node_id = 1;
  wheels::Epos4Emulator a(c);
  c.node_id = 2;
  wheels::Epos4Emulator b(c);
  can::OutQueue q;
  a.power_on(now_ns(), q);
  b.power_on(now_ns(), q);
  can::send_all(bus, q);
  std::printf("EMULATOR_READY %s\n", itf.c_str());
  std::fflush(stdout);
  const std::int64_t end = now_ns() + static_cast<std::int64_t>(seconds * 1e9);
  std::int64_t first_sync = -1, last_sync = -1;
  std::uint64_t syncs_seen = 0;
  bool started = false;
  TxBacklog backlog;
  double max_torque_nm = 0.0;
  int supply_applied = 0;
  while (!g_stop && now_ns() < end) {
    follow_supply_signal(
        supply_applied, "EMULATOR_SUPPLY", "node2=38.0V", [&] { b.set_supply_voltage(38.0); },
        [&] {
          a.set_supply_voltage(46.0);
          b.set_supply_voltage(46.0);
        });
    bus.wait_readable(backlog.frames.empty() ? kMs : kMs / 5);
    can::StampedFrame f;
    q.clear();
    while (bus.receive(f)) {
      if (f.frame.id == 0x080) {
        if (first_sync < 0) first_sync = f.stamp_ns;
        last_sync = f.stamp_ns;
        ++syncs_seen;
      }
      if (f.frame.id == 0x000 && f.frame.data[0] == 0x01) started = true;
      a.on_frame(f.frame, f.stamp_ns, q);
      b.on_frame(f.frame, f.stamp_ns, q);
      if (q.size() > can::kOutCapacity - 8) {
        backlog.add(q);
        q.clear();
      }
    }
    const std::int64_t t = now_ns();
    a.poll(t, q);
    b.poll(t, q);
    backlog.add(q);
    backlog.flush(bus);
    max_torque_nm = std::max(
        {max_torque_nm, std::fabs(a.applied_torque_nm()), std::fabs(b.applied_torque_nm())});
  }
  result("emu_tx_deferred_loops", static_cast<double>(backlog.deferred));
  result("emu_tx_dropped", static_cast<double>(backlog.dropped));
  result("emu_syncs", static_cast<double>(syncs_seen));
  if (syncs_seen > 1)
    result("emu_sync_rate_hz", (syncs_seen - 1) / ((last_sync - first_sync) * 1e-9));
  result("emu_nmt_started", started ? 1 : 0);
  result("emu_rpdos_applied", static_cast<double>(a.rpdos_applied() + b.rpdos_applied()));
  result("emu_final_cia_state_node1", static_cast<double>(a.cia_state()));
  result("emu_tx_failed", static_cast<double>(bus.stats().tx_failed));
  result("emu_max_applied_torque_nm", max_torque_nm);
  if (dds) check_node_stopped_drives(a, b, max_torque_nm);
  return 0;
}

struct Loop {
  can::SocketCanBus& bus;
  wheels::Epos4Driver& drv;
  std::int64_t next = 0;
  std::int64_t cycles = 0, overruns = 0;
  std::int64_t last_stamp = 0;
  bool stamps_ok = true;
  std::int64_t max_stamp_age_ns = 0;
  std::int64_t max_inversion_ns = 0;
  int rejected_ = 0;
  // `cmd` is offered, then `after` (a command the driver must reject), then the cycle runs.
  void cycle(const data::ActuatorTargets* cmd, const data::ActuatorTargets* after = nullptr) {
    can::StampedFrame f;
    while (bus.receive(f)) {
      const std::int64_t taken = now_ns();
      if (f.stamp_ns > taken) stamps_ok = false;  // a receive stamp is never in the future
      if (last_stamp - f.stamp_ns > max_inversion_ns) max_inversion_ns = last_stamp - f.stamp_ns;
      if (taken - f.stamp_ns > max_stamp_age_ns) max_stamp_age_ns = taken - f.stamp_ns;
      last_stamp = f.stamp_ns;
      drv.on_frame(f);
    }
    const std::int64_t t = now_ns();
    if (cmd) drv.set_command(*cmd, t);
    if (after) rejected_ += drv.set_command(*after, t) ? 0 : 1;
    can::OutQueue q;
    drv.step(t, q);
    can::send_all(bus, q);
    ++cycles;
    next += kMs;
    const std::int64_t done = now_ns();
    if (done > next) {
      ++overruns;
      if (done > next + 5 * kMs) next = done;  // do not burst to catch up
    }
    sleep_until(next);
  }
};

// 1 kHz torque commands (`cmd`) for two seconds: the loop's rate and stamps, the torques' round
// trip through the drives.
void driver_torque_phase(Loop& loop, const data::ActuatorTargets& cmd) {
  const std::int64_t c0 = loop.cycles, o0 = loop.overruns, ts0 = now_ns();
  const std::uint64_t hb0 = loop.drv.counters().heartbeats;
  while (now_ns() - ts0 < 2000 * kMs) loop.cycle(&cmd);
  const double secs = (now_ns() - ts0) * 1e-9;
  const double rate = (loop.cycles - c0) / secs;
  result("cycle_rate_hz", rate);
  result("overrun_cycles", static_cast<double>(loop.overruns - o0));
  result("max_stamp_age_us", loop.max_stamp_age_ns / 1e3);
  result("heartbeats_per_s", (loop.drv.counters().heartbeats - hb0) / secs);
  const auto& s = loop.drv.state();
  check("torque_round_trip",
        std::fabs(s.torque_nm[0] - 0.5) < 1e-6 && std::fabs(s.torque_nm[1] - 0.25) < 1e-6,
        std::to_string(s.torque_nm[0]) + " " + std::to_string(s.torque_nm[1]));
  check("wheels_turn_forward",
        s.velocity_rad_s[0] > 1.0 && s.velocity_rad_s[1] > 0.5 && s.position_rad[0] > 0,
        std::to_string(s.velocity_rad_s[0]) + " " + std::to_string(s.velocity_rad_s[1]));
  check("operational_throughout", loop.drv.phase() == wheels::Phase::kOperational,
        loop.drv.error());
  result("max_stamp_inversion_us", loop.max_inversion_ns / 1e3);
  check("receive_stamps_not_in_future", loop.stamps_ok);
  check("receive_stamps_recent", loop.max_stamp_age_ns < 300 * kMs);
  // Not asserted: with two vCPUs the controller interrupt may land on either CPU, and frames
  // queued on different CPUs can reach the socket out of stamp order (a kernel property).
  check("rx_no_overflow", loop.bus.stats().rx_overflows == 0,
        std::to_string(loop.bus.stats().rx_overflows));
}

// A NaN command after `cmd`: rejected, `cmd` stays.
void driver_malformed_phase(Loop& loop, const data::ActuatorTargets& cmd) {
  data::ActuatorTargets bad = cmd;
  bad.wheel_torque_nm[0] = NAN;
  bool kept = true;
  for (int i = 0; i < 5; ++i) {
    loop.cycle(&cmd, &bad);
    kept = kept && std::fabs(loop.drv.torque_sent_nm(0) - 0.5) < 1e-3;
  }
  check("nan_command_rejected", loop.rejected_ == 5, std::to_string(loop.rejected_));
  check("nan_command_not_sent", kept);
}

// Watchdog: commands stop; after 20 ms the driver sends zero torque and, a few cycles later,
// the drives report it; they stay enabled.
void driver_watchdog_phase(Loop& loop) {
  const auto& s = loop.drv.state();
  result("watchdog_trips_while_commanded", static_cast<double>(loop.drv.counters().watchdog_trips));
  const std::int64_t tw = now_ns();
  while (now_ns() - tw < 25 * kMs) loop.cycle(nullptr);
  // One more cycle: its step runs at least 25 ms after the last command even when the guest
  // stalled in the previous cycle's sleep (the loop above may end without a step that late).
  loop.cycle(nullptr);
  check("watchdog_zero_torque_sent", loop.drv.watchdog_active() &&
                                         loop.drv.torque_sent_nm(0) == 0.0 &&
                                         loop.drv.torque_sent_nm(1) == 0.0);
  // The drives' TPDOs confirm it; the guest's emulated CPU decides how long the trip takes.
  while (now_ns() - tw < 2000 * kMs && (s.torque_nm[0] != 0.0 || s.torque_nm[1] != 0.0))
    loop.cycle(nullptr);
  result("watchdog_zero_reported_after_ms", (now_ns() - tw) / 1e6);
  check("watchdog_zero_torque_reported", s.torque_nm[0] == 0.0 && s.torque_nm[1] == 0.0,
        std::to_string(s.torque_nm[0]));
  check("watchdog_keeps_enabled", loop.drv.phase() == wheels::Phase::kOperational);
}

// Recovery from a controller that leaves the bus, commanding `cmd`: link down, the driver faults
// (TPDOs stop), link up, fault reset, operational again. The emulated SJA1000 cannot be driven
// bus-off.
void driver_link_cycle_phase(Loop& loop, const std::string& itf, const data::ActuatorTargets& cmd) {
  const int restart_err = loop.bus.restart();
  result("restart_when_not_bus_off_errno", restart_err);
  check("restart_refused_when_active", restart_err != 0, std::strerror(restart_err));
  check("link_down", can::set_link_up(itf, false) == 0);
  const std::int64_t td = now_ns();
  const std::uint64_t failed_before = loop.bus.stats().tx_failed;
  std::int64_t detected = -1;
  while (now_ns() - td < 3000 * kMs &&
         (loop.drv.phase() != wheels::Phase::kFault || now_ns() - td < 50 * kMs)) {
    loop.cycle(&cmd);
    if (detected < 0 && loop.drv.phase() == wheels::Phase::kFault) detected = now_ns();
  }
  result("link_down_detected_ms", detected < 0 ? -1.0 : (detected - td) / 1e6);
  check("link_down_faults_driver", loop.drv.phase() == wheels::Phase::kFault, loop.drv.error());
  check("link_down_send_fails", loop.bus.stats().tx_failed > failed_before,
        std::to_string(loop.bus.stats().tx_failed - failed_before));
  std::printf("fault: %s, bus state %s\n", loop.drv.error(), can::to_string(loop.bus.state()));
  check("link_up", can::set_link_up(itf, true) == 0);
  for (int i = 0; i < 20; ++i) loop.cycle(nullptr);
  loop.drv.fault_reset(now_ns());
  const std::int64_t tr = now_ns();
  while (now_ns() - tr < 2000 * kMs && loop.drv.phase() != wheels::Phase::kOperational)
    loop.cycle(&cmd);
  check("recovered_after_link_cycle", loop.drv.phase() == wheels::Phase::kOperational,
        loop.drv.error());
  result("recovery_ms", (now_ns() - tr) / 1e6);
  const std::int64_t ta = now_ns();
  while (now_ns() - ta < 100 * kMs) loop.cycle(&cmd);
  check("torque_after_recovery", std::fabs(loop.drv.state().torque_nm[0] - 0.5) < 1e-6);
}

int cmd_driver(const std::string& itf, const std::string& expect, bool link_cycle) {
  // Only frames of nodes 1 and 2 (every function code): exercises CAN_RAW_FILTER.
  can::SocketCanBus bus(itf, {{0x001, 0x07F}, {0x002, 0x07F}});
  wheels::Epos4Config cfg;
  cfg.node_id = {1, 2};
  cfg.product_code = kProduct;
  cfg.enable_timeout_ns = 3000 * kMs;
  // The guest runs on an emulated CPU (no KVM) shared by the driver, the emulator and the
  // kernel: stalls of 10-20 ms happen there, which the robot's 10 ms PDO timeout would call a
  // dead node, and the machine running QEMU may be loaded too (stalls of 300+ ms were seen with
  // the host at load 8 on 2 cores). The watchdog keeps its robot value (20 ms): it counts from
  // the last command, which the loop gives in the same cycle.
  cfg.pdo_timeout_ns = 1000 * kMs;
  cfg.heartbeat_timeout_ns = 2000 * kMs;
  wheels::Epos4Driver drv(cfg);
  Loop loop{bus, drv};
  loop.next = now_ns();
  const std::int64_t t0 = now_ns();
  drv.start(t0);
  while (now_ns() - t0 < 5000 * kMs) {
    loop.cycle(nullptr);
    const auto p = drv.phase();
    if (p == wheels::Phase::kOperational || p == wheels::Phase::kIdentityMismatch ||
        p == wheels::Phase::kFailed || p == wheels::Phase::kFault)
      break;
  }
  std::printf("driver phase: %s %s\n", wheels::to_string(drv.phase()), drv.error());
  if (expect == "mismatch") {
    check("identity_mismatch_refused", drv.phase() == wheels::Phase::kIdentityMismatch,
          drv.error());
    return report.exit_status();
  }
  check("bring_up_operational", drv.phase() == wheels::Phase::kOperational, drv.error());
  result("bring_up_ms", (now_ns() - t0) / 1e6);
  if (drv.phase() != wheels::Phase::kOperational) return 1;

  // 1 kHz torque commands, then the error paths.
  data::ActuatorTargets cmd;
  cmd.wheel_mode = data::WheelMode::kTorque;
  cmd.wheel_torque_nm = {0.5, 0.25};
  driver_torque_phase(loop, cmd);
  driver_malformed_phase(loop, cmd);
  driver_watchdog_phase(loop);
  if (link_cycle) driver_link_cycle_phase(loop, itf, cmd);

  can::OutQueue q;
  drv.shutdown(q);
  check("shutdown_sent", can::send_all(bus, q) == static_cast<int>(q.size()));
  return report.exit_status();
}

int cmd_hip_emulator(const std::string& itf, double seconds, bool dds) {
  signal(SIGTERM, on_signal);
  signal(SIGUSR1, on_supply_signal);
  signal(SIGUSR2, on_supply_signal);
  can::SocketCanBus bus(itf);
  hips::HipEmulatorConfig c;
  c.actuator_id = 1;
  c.start_raw_rad = -0.7;  // close to the stops: zeroing takes about a second
  hips::HipEmulator a(c);
  c.actuator_id = 2;
  c.start_raw_rad = 1.2;
  hips::HipEmulator b(c);
  const std::int64_t end = now_ns() + static_cast<std::int64_t>(seconds * 1e9);
  int supply_applied = 0;
  while (!g_stop && now_ns() < end) {
    follow_supply_signal(
        supply_applied, "HIP_EMULATOR_SUPPLY", "actuator1=37.0V", [&] { a.set_bus_voltage(37.0); },
        [&] {
          a.set_bus_voltage(46.0);
          b.set_bus_voltage(46.0);
        });
    bus.wait_readable(kMs);
    can::OutQueue q;
    can::StampedFrame f;
    while (bus.receive(f)) {
      a.on_frame(f.frame, q);
      b.on_frame(f.frame, q);
    }
    const std::int64_t t = now_ns();
    a.poll(t, q);
    b.poll(t, q);
    can::send_all(bus, q);
  }
  result("hip_emu_setpoints", static_cast<double>(a.setpoints() + b.setpoints()));
  if (dds) {
    // The node's shutdown(): a damping setpoint, then disable.
    check(
        "dds_hip_node_stopped_actuators",
        a.state() == hips::ActuatorState::kDisabled && b.state() == hips::ActuatorState::kDisabled,
        "states " + std::to_string(static_cast<int>(a.state())) + "/" +
            std::to_string(static_cast<int>(b.state())));
  }
  return 0;
}

int cmd_hip_driver(const std::string& itf) {
  can::SocketCanBus bus(itf, {{0x180, 0x7E0}, {0x1C0, 0x7C0}});  // feedback, status, identity
  hips::HipConfig cfg;
  // Emulated CPU (see cmd_driver); 300 ms was exceeded by guest stalls on a loaded host, and
  // liveness is not what this run checks (zeroing, tracking, damping).
  cfg.feedback_timeout_ns = 1000 * kMs;
  hips::SeaCanProtocol proto;
  hips::HipDriver drv(cfg, proto);
  std::int64_t next = now_ns();
  auto cycle = [&](const data::ActuatorTargets* cmd) {
    can::drain(bus, drv);
    const std::int64_t t = now_ns();
    if (cmd) drv.set_command(*cmd, t);
    can::OutQueue q;
    drv.step(t, q);
    can::send_all(bus, q);
    next += kMs;
    if (now_ns() > next + 5 * kMs) next = now_ns();
    sleep_until(next);
  };
  const std::int64_t t0 = now_ns();
  drv.start(t0);
  while (now_ns() - t0 < 20000 * kMs && drv.phase() != hips::HipPhase::kReady &&
         drv.phase() != hips::HipPhase::kFailed && drv.phase() != hips::HipPhase::kFault)
    cycle(nullptr);
  result("hip_zeroing_ms", (now_ns() - t0) / 1e6);
  check("hip_zeroed", drv.phase() == hips::HipPhase::kReady && drv.zeroed(), drv.error());
  check("hip_zero_offsets",
        std::fabs(drv.zero_offset_rad(0) - (-1.0 + 0.1)) < 0.02 &&
            std::fabs(drv.zero_offset_rad(1) - (-1.5 + 0.1)) < 0.02,
        std::to_string(drv.zero_offset_rad(0)) + " " + std::to_string(drv.zero_offset_rad(1)));
  if (drv.phase() != hips::HipPhase::kReady) return 1;
  data::ActuatorTargets cmd;
  cmd.hip_mode = {data::HipMode::kImpedance, data::HipMode::kImpedance};
  cmd.hip_position_rad = {0.5, 0.7};
  cmd.hip_kp_nm_rad = {60, 60};
  cmd.hip_kd_nm_s_rad = {1.5, 1.5};
  const std::int64_t t1 = now_ns();
  while (now_ns() - t1 < 1500 * kMs) cycle(&cmd);
  const auto& s = drv.state();
  check("hip_tracks_target",
        std::fabs(s.position_rad[0] - 0.5) < 0.05 && std::fabs(s.position_rad[1] - 0.7) < 0.05,
        std::to_string(s.position_rad[0]) + " " + std::to_string(s.position_rad[1]));
  constexpr auto kImpedance = data::to_underlying(data::HipMode::kImpedance);
  constexpr auto kDamping = data::to_underlying(data::HipMode::kDamping);
  check("hip_reports_impedance", s.mode[0] == kImpedance && s.mode[1] == kImpedance &&
                                     s.drive_state[0] == data::DriveState::kEnabled);
  const std::int64_t t2 = now_ns();
  while (now_ns() - t2 < 2000 * kMs && !(s.mode[0] == kDamping && s.mode[1] == kDamping))
    cycle(nullptr);
  check("hip_watchdog_damping",
        drv.watchdog_active() && s.mode[0] == kDamping && s.mode[1] == kDamping);
  can::OutQueue q;
  drv.shutdown(q);
  check("hip_shutdown_sent", can::send_all(bus, q) == static_cast<int>(q.size()));
  return report.exit_status();
}

int raw_socket(const std::string& itf) {
  const int fd = socket(PF_CAN, SOCK_RAW, CAN_RAW);
  sockaddr_can a{};
  a.can_family = AF_CAN;
  a.can_ifindex = static_cast<int>(if_nametoindex(itf.c_str()));
  if (bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof(a)) != 0) {
    close(fd);
    return -1;
  }
  return fd;
}

void raw_send(int fd, std::uint32_t id, std::uint8_t d1 = 0) {
  can_frame f{};
  f.can_id = id;
  f.len = 8;
  f.data[1] = d1;
  if (write(fd, &f, sizeof(f)) != sizeof(f)) std::perror("raw write");
}

bool receive_within(can::SocketCanBus& bus, can::StampedFrame& f, std::int64_t ns) {
  const std::int64_t end = now_ns() + ns;
  while (now_ns() < end) {
    if (bus.receive(f)) return true;
    bus.wait_readable(kMs);
  }
  return false;
}

int cmd_errors(const std::string& itf) {
  can::SocketCanBus bus(itf, {{0x123, 0x7FF}});
  const int inj = raw_socket(itf);
  can::StampedFrame f;
  const std::int64_t before = now_ns();
  raw_send(inj, 0x123);
  const bool got = receive_within(bus, f, 200 * kMs);
  const std::int64_t after = now_ns();
  check("filter_pass", got && f.frame.id == 0x123);
  check("kernel_stamp_in_window", got && f.stamp_ns >= before - kMs && f.stamp_ns <= after,
        std::to_string((f.stamp_ns - before) / 1000) + " us after send");
  raw_send(inj, 0x124);
  check("filter_reject", !receive_within(bus, f, 50 * kMs));
  // Error frames as a controller driver would report them (CAN_ERR_FLAG frames looped back).
  raw_send(inj, CAN_ERR_FLAG | CAN_ERR_CRTL, CAN_ERR_CRTL_TX_PASSIVE);
  receive_within(bus, f, 50 * kMs);
  check("error_passive_seen", bus.state() == can::BusState::kErrorPassive,
        can::to_string(bus.state()));
  raw_send(inj, CAN_ERR_FLAG | CAN_ERR_BUSOFF);
  receive_within(bus, f, 50 * kMs);
  check("bus_off_seen", bus.state() == can::BusState::kBusOff && bus.stats().bus_off_events == 1,
        can::to_string(bus.state()));
  raw_send(inj, CAN_ERR_FLAG | CAN_ERR_RESTARTED);
  receive_within(bus, f, 50 * kMs);
  check("restarted_seen", bus.state() == can::BusState::kErrorActive && bus.stats().restarts == 1,
        can::to_string(bus.state()));
  result("error_frames", static_cast<double>(bus.stats().error_frames));
  // Round-trip latency through the kernel: 1000 frames, injector -> bus.
  std::int64_t total = 0;
  int n = 0;
  for (int i = 0; i < 1000; ++i) {
    const std::int64_t t = now_ns();
    raw_send(inj, 0x123);
    if (receive_within(bus, f, 100 * kMs)) {
      total += now_ns() - t;
      ++n;
    }
  }
  check("loopback_1000_frames", n == 1000, std::to_string(n));
  result("loopback_mean_us", n ? total / 1e3 / n : 0);
  close(inj);
  return report.exit_status();
}

}  // namespace

int main(int argc, char** argv) {
  const std::string cmd = argc > 1 ? argv[1] : "";
  try {
    if (cmd == "link" && argc == 5) {
      return cmd_link(argv[2], static_cast<std::uint32_t>(std::strtoul(argv[3], nullptr, 0)),
                      static_cast<std::uint32_t>(std::strtoul(argv[4], nullptr, 0)));
    }
    if (cmd == "emulator" && argc >= 4 && argc <= 6) {
      std::uint32_t product = kProduct;
      bool dds = false;
      for (int i = 4; i < argc; ++i) {
        if (std::string(argv[i]) == "dds")
          dds = true;
        else
          product = static_cast<std::uint32_t>(std::strtoul(argv[i], nullptr, 0));
      }
      return cmd_emulator(argv[2], std::atof(argv[3]), product, dds);
    }
    if (cmd == "driver" && (argc == 4 || argc == 5)) {
      return cmd_driver(argv[2], argv[3], argc == 5 && std::string(argv[4]) == "link-cycle");
    }
    if (cmd == "errors" && argc == 3) return cmd_errors(argv[2]);
    if (cmd == "hip-emulator" && (argc == 4 || (argc == 5 && std::string(argv[4]) == "dds")))
      return cmd_hip_emulator(argv[2], std::atof(argv[3]), argc == 5);
    if (cmd == "hip-driver" && argc == 3) return cmd_hip_driver(argv[2]);
  } catch (const std::exception& e) {
    std::printf("CHECK %s FAIL exception: %s\n", cmd.c_str(), e.what());
    return 2;
  }
  std::fprintf(stderr,
               "usage: %s link IF BITRATE RESTART_MS | emulator IF SECONDS [PRODUCT] [dds] | "
               "driver IF ok|mismatch [link-cycle] | errors IF | hip-emulator IF SECONDS [dds] | "
               "hip-driver IF\n",
               argv[0]);
  return 2;
}
