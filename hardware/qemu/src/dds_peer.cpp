// The DDS side of the wheel_driver node inside the QEMU guest: the node process drives the two
// EPOS4 emulators over real kernel CAN (the emulated SJA1000 pair); this program is the rest of
// the stack as the node sees it. It publishes actuator_command, reads wheel_state and the node's
// heartbeat over Fast DDS (UDP on the guest's loopback), switches the emulators' supply voltage
// through signals, and prints "CHECK dds_<name> PASS|FAIL <detail>" and "RESULT dds_<name> <v>"
// lines for the host test.
//   ascento_can_dds_peer wheels|hips EMULATOR_PID COMMAND_TIMEOUT_MS LOW_VOLTAGE_TIME_MS
//   CLEAR_TIME_MS
// (`hips`: the hip_driver node against the hip actuator emulators, hip_state instead of
// wheel_state.)
// The three times are what the node was started with (-p wheels.*), so the bounds checked here
// are the node's own.
#include <signal.h>
#include <sys/types.h>
#include <time.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <limits>
#include <mutex>
#include <string>
#include <thread>

#include "ascento/data/actuator.hpp"
#include "ascento/data/sensors.hpp"
#include "ascento/data/system.hpp"
#include "ascento/framework/context.hpp"
#include "ascento/framework/node.hpp"
#include "ascento/topics.hpp"
#include "guest_report.hpp"

namespace {

namespace fw = ascento::fw;
namespace data = ascento::data;
namespace topics = ascento::topics;

constexpr std::int64_t kMs = 1'000'000;
constexpr auto kDriveEnabled = data::DriveState::kEnabled;
// 200 Hz, not the supervisor's 1 kHz: the guest's CPU is emulated and shared with the node, the
// emulator and the kernel; the node's watchdog in the guest is set to match (see guest_init.sh).
constexpr std::int64_t kCommandPeriodNs = 5 * kMs;

std::int64_t now_ns() {
  timespec ts{};
  clock_gettime(CLOCK_MONOTONIC, &ts);
  return std::int64_t{ts.tv_sec} * 1'000'000'000 + ts.tv_nsec;
}

ascento::hardware::qemu::GuestReport report("dds_");
void check(const char* name, bool ok, const std::string& detail = "") {
  report.check(name, ok, detail);
}
void result(const char* name, double v) { report.result(name, v); }

std::string fmt(const char* f, double a, double b = 0, double c = 0, double d = 0) {
  char buf[160];
  std::snprintf(buf, sizeof buf, f, a, b, c, d);
  return buf;
}

class Peer : public fw::Node {
 public:
  using Node::Node;
};

// What arrived from the node (state topic and its heartbeat), under one mutex. `watch`, if set,
// sees every state sample as it arrives (with the mutex held).
template <class State>
struct Seen {
  std::mutex m;
  State state;
  std::int64_t state_rx_ns = 0;
  std::uint64_t states = 0;
  data::Heartbeat heartbeat;
  std::uint64_t heartbeats = 0;
  std::function<void(const State&)> watch;
};

// Subscribes `peer` to `topic` and to the heartbeats of `node` into `seen`.
template <class State>
fw::Subscription<State>& follow(Peer& peer, Seen<State>& seen, const data::Topic<State>& topic,
                                const std::string& node) {
  auto& sub = peer.subscribe(topic, [&seen](const State& s, const fw::SampleMeta&) {
    std::lock_guard<std::mutex> l(seen.m);
    seen.state = s;
    seen.state_rx_ns = now_ns();
    ++seen.states;
    if (seen.watch) seen.watch(s);
  });
  peer.subscribe(topics::kHeartbeat,
                 [&seen, node](const data::Heartbeat& h, const fw::SampleMeta&) {
                   if (h.name.view() != node) return;
                   std::lock_guard<std::mutex> l(seen.m);
                   seen.heartbeat = h;
                   ++seen.heartbeats;
                 });
  return sub;
}

template <class State>
bool wait_for(Seen<State>& seen, std::int64_t timeout_ns, const std::function<bool()>& pred) {
  const std::int64_t end = now_ns() + timeout_ns;
  while (now_ns() < end) {
    {
      std::lock_guard<std::mutex> l(seen.m);
      if (pred()) return true;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  std::lock_guard<std::mutex> l(seen.m);
  return pred();
}

data::ActuatorCommand wheel_command(data::WheelMode mode, double left, double right) {
  data::ActuatorCommand c;
  c.targets.wheel_mode = mode;
  c.targets.wheel_torque_nm = {left, right};
  c.targets.hip_mode = {data::HipMode::kDamping, data::HipMode::kDamping};
  c.targets.hip_kd_nm_s_rad = {1.0, 1.0};
  return c;
}

// Publishes `c` every `period_ns` for `duration_ns`; returns the time of the last write.
std::int64_t publish_for(fw::Publisher<data::ActuatorCommand>& pub, data::ActuatorCommand c,
                         std::int64_t period_ns, std::int64_t duration_ns, int* count = nullptr) {
  const std::int64_t end = now_ns() + duration_ns;
  std::int64_t next = now_ns(), last = 0;
  while (now_ns() < end) {
    c.header.stamp_ns = now_ns();
    pub.publish(c);
    last = now_ns();
    if (count) ++*count;
    next += period_ns;
    timespec ts{static_cast<time_t>(next / 1'000'000'000), static_cast<long>(next % 1'000'000'000)};
    clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
  }
  return last;
}

// Discovery: the node's command reader and state writer matched (30 s at most).
template <class State>
bool wait_matched(Seen<State>& seen, fw::Publisher<data::ActuatorCommand>& pub,
                  fw::Subscription<State>& state_sub) {
  return wait_for(seen, 30'000 * kMs,
                  [&] { return pub.matched_readers() >= 1 && state_sub.matched_writers() >= 1; });
}

// The low-battery phase: SIGUSR1 to the emulator makes one channel report a low supply; the
// node's heartbeat must then request a sit-down no sooner than low_time_ns after the signal,
// with a reason that starts with `head` and ends with `tail`; SIGUSR2 recovers every channel and
// the request must be withdrawn no sooner than clear_time_ns after it. Checks and results are
// named with `prefix`.
struct SupplyPhase {
  std::string prefix, head, tail;
  std::int64_t low_time_ns = 0, clear_time_ns = 0;
  std::function<void(std::int64_t)> on_low;  // after SIGUSR1 (its time), before the wait
  std::function<void()> while_requested;     // more checks with the request (mutex held)
  bool reason_cleared = false;               // the withdrawal also empties the reason
};

template <class State>
void run_supply_phase(Seen<State>& seen, pid_t emulator, const SupplyPhase& p) {
  auto name = [&](const char* n) { return p.prefix + n; };
  kill(emulator, SIGUSR1);
  const std::int64_t tl = now_ns();
  if (p.on_low) p.on_low(tl);
  const bool requested = wait_for(seen, p.low_time_ns + 15000 * kMs, [&] {
    return seen.heartbeat.request == data::NodeRequest::kSitDown;
  });
  // From the signal: the first low reading follows it, so the request cannot come sooner than
  // low_voltage_time after it.
  const std::int64_t req_after = now_ns() - tl;
  result(name("sit_down_request_after_s").c_str(), req_after * 1e-9);
  {
    std::lock_guard<std::mutex> l(seen.m);
    const std::string reason = seen.heartbeat.request_reason.c_str();
    check(name("sit_down_requested").c_str(), requested && req_after >= p.low_time_ns,
          fmt("%.2f s after the supply dropped (low_voltage_time %.1f s)", req_after * 1e-9,
              p.low_time_ns * 1e-9));
    check(name("sit_down_reason").c_str(),
          reason.compare(0, p.head.size(), p.head) == 0 && reason.size() >= p.tail.size() &&
              reason.compare(reason.size() - p.tail.size(), p.tail.size(), p.tail) == 0,
          "'" + reason + "'");
    if (p.while_requested) p.while_requested();
  }
  // Charged pack: every channel at 46.0 V for the clear time withdraws the request.
  kill(emulator, SIGUSR2);
  const std::int64_t tr = now_ns();
  const bool withdrawn = wait_for(seen, p.clear_time_ns + 15000 * kMs, [&] {
    return seen.heartbeat.request == data::NodeRequest::kNone;
  });
  const std::int64_t wd_after = now_ns() - tr;
  result(name("request_withdrawn_after_s").c_str(), wd_after * 1e-9);
  std::lock_guard<std::mutex> l(seen.m);
  const bool cleared = !p.reason_cleared || seen.heartbeat.request_reason.view().empty();
  check(name("sit_down_withdrawn").c_str(), withdrawn && wd_after >= p.clear_time_ns && cleared,
        fmt("%.2f s after the recovery (clear time %.1f s)", wd_after * 1e-9,
            p.clear_time_ns * 1e-9));
}

// One run of the peer against one node: what arrived from it (declared before the participant:
// DDS callbacks may run until the node is destroyed), the participant, the subscription to the
// node's state topic and heartbeat, the actuator_command publisher, and when it was activated.
template <class State>
struct Session {
  Seen<State> seen;
  fw::Context ctx{
      fw::ContextOptions{.process_name = "can_dds_peer", .domain_id = fw::resolve_domain_id()}};
  Peer peer{ctx, "can_dds_peer"};
  fw::Subscription<State>& state_sub;
  fw::Publisher<data::ActuatorCommand>& pub;
  std::int64_t t0 = 0;

  Session(const data::Topic<State>& topic, const std::string& node)
      : state_sub(follow(peer, seen, topic, node)),
        pub(peer.create_publisher(topics::kActuatorCommand)) {
    peer.activate();
    t0 = now_ns();
  }

  // The end of a complete run: its wall time as `wall_result`, then the node may go.
  int finish(const char* wall_result) {
    result(wall_result, (now_ns() - t0) * 1e-9);
    peer.shutdown();
    return report.exit_status();
  }
};

// The wheel_driver node with the two EPOS4 emulators: one member function per phase, in order.
struct WheelRun : Session<data::WheelState> {
  pid_t emulator;
  std::int64_t command_timeout_ns, low_time_ns, clear_time_ns;
  // Envelope of the wheel torques reported while watching.
  double watched_max_torque = 0.0;
  std::uint64_t watched = 0;

  WheelRun(pid_t emulator_pid, std::int64_t command_timeout, std::int64_t low_time,
           std::int64_t clear_time)
      : Session(topics::kWheelState, "wheel_driver"),
        emulator(emulator_pid),
        command_timeout_ns(command_timeout),
        low_time_ns(low_time),
        clear_time_ns(clear_time) {}

  void watch_torque(const data::WheelState& s) {
    watched_max_torque =
        std::max({watched_max_torque, std::fabs(s.torque_nm[0]), std::fabs(s.torque_nm[1])});
    ++watched;
  }

  // 1. Discovery and the node's bring-up over the kernel CAN bus, seen in wheel_state. False if
  //    the node never matched or never enabled both drives (nothing else can be checked then).
  bool bring_up() {
    const bool matched = wait_matched(seen, pub, state_sub);
    check("discovery", matched,
          "actuator_command readers " + std::to_string(pub.matched_readers()));
    result("discovery_s", (now_ns() - t0) * 1e-9);
    const bool enabled = wait_for(seen, 30'000 * kMs, [&] {
      return seen.states > 0 && seen.state.drive_state[0] == kDriveEnabled &&
             seen.state.drive_state[1] == kDriveEnabled;
    });
    check("wheel_state_enabled", enabled, "both drives DRIVE_STATE_ENABLED in wheel_state");
    if (!matched || !enabled) return false;
    const bool hb = wait_for(seen, 5000 * kMs, [&] {
      return seen.heartbeats > 0 && seen.heartbeat.state == data::NodeState::kActive;
    });
    check("heartbeat_active", hb);
    // The supply comes in TPDO3, every 100 SYNCs: the first one after the drives were enabled.
    wait_for(seen, 5000 * kMs,
             [&] { return seen.state.bus_voltage_v[0] > 0 && seen.state.bus_voltage_v[1] > 0; });
    std::lock_guard<std::mutex> l(seen.m);
    check("no_request_at_start", seen.heartbeat.request == data::NodeRequest::kNone,
          "request " + std::to_string(data::to_underlying(seen.heartbeat.request)));
    check("bus_voltage_reported",
          std::fabs(seen.state.bus_voltage_v[0] - 44.4) < 0.05 &&
              std::fabs(seen.state.bus_voltage_v[1] - 44.4) < 0.05,
          fmt("%.1f / %.1f V", seen.state.bus_voltage_v[0], seen.state.bus_voltage_v[1]));
    return true;
  }

  // Publishes `c` every command period for 600 ms and keeps, per wheel, the range of the torques
  // in every new wheel_state sample meanwhile; returns the number of samples.
  std::uint64_t hold_torque(data::ActuatorCommand c, double (&min_t)[2], double (&max_t)[2]) {
    std::uint64_t samples = 0;
    const std::int64_t end = now_ns() + 600 * kMs;
    std::int64_t next = now_ns();
    std::uint64_t last_states = 0;
    while (now_ns() < end) {
      c.header.stamp_ns = now_ns();
      pub.publish(c);
      {
        std::lock_guard<std::mutex> l(seen.m);
        if (seen.states != last_states) {
          last_states = seen.states;
          ++samples;
          for (int i = 0; i < 2; ++i) {
            min_t[i] = std::min(min_t[i], seen.state.torque_nm[i]);
            max_t[i] = std::max(max_t[i], seen.state.torque_nm[i]);
          }
        }
      }
      next += kCommandPeriodNs;
      timespec ts{static_cast<time_t>(next / 1'000'000'000),
                  static_cast<long>(next % 1'000'000'000)};
      clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
    }
    return samples;
  }

  // 2. Torque commands through DDS -> node -> RPDO1 -> emulator -> TPDO2 -> wheel_state.
  //    Left forward, right backward: 0x6071 carries the mirrored sign, 0x6077 brings it back.
  //    Returns the time of the last command.
  std::int64_t torque_round_trip() {
    const double left = 0.5, right = -0.3;
    const auto torque = wheel_command(data::WheelMode::kTorque, left, right);
    std::uint64_t states_before;
    double pos_before[2];
    {
      std::lock_guard<std::mutex> l(seen.m);
      states_before = seen.states;
      pos_before[0] = seen.state.position_rad[0];
      pos_before[1] = seen.state.position_rad[1];
    }
    const std::int64_t tc = now_ns();
    std::int64_t first_match_ns = -1;
    std::thread watcher([&] {
      wait_for(seen, 1500 * kMs, [&] {
        return std::fabs(seen.state.torque_nm[0] - left) < 0.002 &&
               std::fabs(seen.state.torque_nm[1] - right) < 0.002;
      });
      first_match_ns = now_ns();
    });
    publish_for(pub, torque, kCommandPeriodNs, 1000 * kMs);
    watcher.join();
    // The last 600 ms of commands: every sample must show the commanded torques.
    double min_t[2] = {1e9, 1e9}, max_t[2] = {-1e9, -1e9};
    const std::uint64_t samples = hold_torque(torque, min_t, max_t);
    const std::int64_t last_cmd = now_ns();
    std::lock_guard<std::mutex> l(seen.m);
    const double rate = (seen.states - states_before) / ((now_ns() - tc) * 1e-9);
    result("wheel_state_rate_hz", rate);
    result("command_to_state_ms", (first_match_ns - tc) * 1e-6);
    // 0x6071 / 0x6077 are per mille of the rated torque (1 Nm in the emulator): 1 mNm steps.
    check("torque_round_trip",
          samples > 10 && min_t[0] > left - 0.002 && max_t[0] < left + 0.002 &&
              min_t[1] > right - 0.002 && max_t[1] < right + 0.002,
          fmt("left %.3f..%.3f right %.3f..%.3f Nm", min_t[0], max_t[0], min_t[1], max_t[1]) +
              " over " + std::to_string(samples) + " samples");
    const double dl = seen.state.position_rad[0] - pos_before[0];
    const double dr = seen.state.position_rad[1] - pos_before[1];
    check("wheels_follow_emulator",
          seen.state.velocity_rad_s[0] > 0 && seen.state.velocity_rad_s[1] < 0 && dl > 0 && dr < 0,
          fmt("velocity %.2f / %.2f rad/s, moved %.2f / %.2f rad", seen.state.velocity_rad_s[0],
              seen.state.velocity_rad_s[1], dl, dr));
    // The stamp is the TPDO1 kernel receive time (CLOCK_MONOTONIC in the guest).
    const std::int64_t age = seen.state_rx_ns - seen.state.header.stamp_ns;
    check("state_stamped_at_receive", age >= 0 && age < 200 * kMs,
          fmt("stamp %.2f ms before delivery", age * 1e-6));
    return last_cmd;
  }

  // 3. The peer goes silent: the node's watchdog zeroes the torque, the drives stay enabled.
  void watchdog(std::int64_t last_cmd) {
    const bool zeroed = wait_for(seen, command_timeout_ns + 2000 * kMs, [&] {
      return seen.state.torque_nm[0] == 0.0 && seen.state.torque_nm[1] == 0.0;
    });
    const std::int64_t zero_after = now_ns() - last_cmd;
    result("watchdog_zero_ms", zero_after * 1e-6);
    // Only the upper bound is the watchdog's: the node may not have received the last commands
    // (best effort, a stalled guest), so "not too early" is what torque_round_trip showed (every
    // sample at the commanded torque while commands came).
    check("watchdog_zero_torque", zeroed && zero_after <= command_timeout_ns + 500 * kMs,
          fmt("zero torque %.1f ms after the last command (timeout %.0f ms)", zero_after * 1e-6,
              command_timeout_ns * 1e-6));
    std::lock_guard<std::mutex> l(seen.m);
    check("watchdog_keeps_enabled",
          seen.state.drive_state[0] == kDriveEnabled && seen.state.drive_state[1] == kDriveEnabled);
  }

  // 4. Malformed commands: non-finite torques and an unknown mode move nothing.
  void malformed() {
    std::uint32_t rejected_before;
    {
      std::lock_guard<std::mutex> l(seen.m);
      rejected_before = seen.heartbeat.loop.rejected_inputs;
      watched_max_torque = 0;
      watched = 0;
      seen.watch = [this](const data::WheelState& s) { watch_torque(s); };
    }
    int bad_sent = 0;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    publish_for(pub, wheel_command(data::WheelMode::kTorque, nan, 2.0), kCommandPeriodNs, 300 * kMs,
                &bad_sent);
    publish_for(pub, wheel_command(data::WheelMode::kTorque, 1.0, -inf), kCommandPeriodNs,
                300 * kMs, &bad_sent);
    publish_for(pub, wheel_command(static_cast<data::WheelMode>(7), 1.0, 1.0), kCommandPeriodNs,
                300 * kMs, &bad_sent);
    std::this_thread::sleep_for(std::chrono::milliseconds(400));  // a heartbeat (10 Hz) after them
    std::lock_guard<std::mutex> l(seen.m);
    seen.watch = nullptr;
    const std::uint32_t rejected = seen.heartbeat.loop.rejected_inputs - rejected_before;
    result("malformed_sent", bad_sent);
    result("malformed_rejected", rejected);
    check("malformed_moves_nothing", watched > 10 && watched_max_torque == 0.0,
          fmt("max |torque| %.4f Nm over %.0f samples", watched_max_torque,
              static_cast<double>(watched)));
    // Best effort over the guest's loopback: each refused command is counted by the node.
    check("malformed_counted_in_heartbeat",
          rejected >= static_cast<std::uint32_t>(bad_sent) * 9 / 10 &&
              rejected <= static_cast<std::uint32_t>(bad_sent),
          std::to_string(rejected) + " of " + std::to_string(bad_sent));
    check("malformed_keeps_enabled",
          seen.state.drive_state[0] == kDriveEnabled && seen.state.drive_state[1] == kDriveEnabled);
  }

  // 5. Low battery: the right drive reports 38.0 V -> the heartbeat carries a sit-down request.
  void low_battery() {
    SupplyPhase phase{"", "wheel supply 38.0 V below 39.6 V for ", "(right)", low_time_ns,
                      clear_time_ns};
    phase.on_low = [&](std::int64_t since) {
      const bool low_seen = wait_for(
          seen, 3000 * kMs, [&] { return std::fabs(seen.state.bus_voltage_v[1] - 38.0) < 0.05; });
      result("low_voltage_seen_after_s", (now_ns() - since) * 1e-9);
      check("low_voltage_in_wheel_state", low_seen, fmt("%.1f V", seen.state.bus_voltage_v[1]));
    };
    phase.while_requested = [&] {
      check("sit_down_keeps_enabled", seen.state.drive_state[0] == kDriveEnabled &&
                                          seen.state.drive_state[1] == kDriveEnabled);
    };
    phase.reason_cleared = true;
    run_supply_phase(seen, emulator, phase);
  }

  int run() {
    if (!bring_up()) return 1;
    watchdog(torque_round_trip());
    malformed();
    low_battery();
    return finish("peer_wall_s");
  }
};

data::ActuatorCommand hip_command(data::HipMode mode, std::array<double, 2> position,
                                  std::array<double, 2> kp, std::array<double, 2> kd) {
  data::ActuatorCommand c;
  c.targets.wheel_mode = data::WheelMode::kDisabled;
  c.targets.hip_mode = {mode, mode};
  c.targets.hip_position_rad = position;
  c.targets.hip_kp_nm_rad = kp;
  c.targets.hip_kd_nm_s_rad = kd;
  return c;
}

// The hip_driver node on its own bus (vcan0) with the two hip actuator emulators: zeroing, then
// impedance targets through DDS, the watchdog's damping, malformed commands, low battery; one
// member function per phase, in order.
struct HipRun : Session<data::HipState> {
  pid_t emulator;
  std::int64_t command_timeout_ns, low_time_ns, clear_time_ns;
  std::uint64_t watched = 0, not_damping = 0;
  std::int64_t last_cmd = 0;  // the time of the last impedance command

  HipRun(pid_t emulator_pid, std::int64_t command_timeout, std::int64_t low_time,
         std::int64_t clear_time)
      : Session(topics::kHipState, "hip_driver"),
        emulator(emulator_pid),
        command_timeout_ns(command_timeout),
        low_time_ns(low_time),
        clear_time_ns(clear_time) {}

  bool discovery() {
    const bool matched = wait_matched(seen, pub, state_sub);
    check("hip_discovery", matched,
          "actuator_command readers " + std::to_string(pub.matched_readers()));
    return matched;
  }

  // Zeroing against the end stops (about a second), then the targets apply: publish impedance
  // targets until both joints are there. False if they never were.
  bool zero_and_track() {
    const std::array<double, 2> target{0.6, 0.4};
    const auto impedance = hip_command(data::HipMode::kImpedance, target, {60.0, 60.0}, {2.0, 2.0});
    bool tracking = false;
    {
      data::ActuatorCommand c = impedance;
      std::int64_t next = now_ns();
      const std::int64_t end = next + 20'000 * kMs;
      int settled = 0;
      while (now_ns() < end && settled < 50) {
        c.header.stamp_ns = now_ns();
        pub.publish(c);
        last_cmd = now_ns();
        {
          std::lock_guard<std::mutex> l(seen.m);
          const bool there = seen.states > 0 &&
                             std::fabs(seen.state.position_rad[0] - target[0]) < 0.03 &&
                             std::fabs(seen.state.position_rad[1] - target[1]) < 0.03 &&
                             seen.state.mode[0] == data::to_underlying(data::HipMode::kImpedance) &&
                             seen.state.mode[1] == data::to_underlying(data::HipMode::kImpedance);
          settled = there ? settled + 1 : 0;  // 50 commands (250 ms) in a row at the target
        }
        next += kCommandPeriodNs;
        timespec ts{static_cast<time_t>(next / 1'000'000'000),
                    static_cast<long>(next % 1'000'000'000)};
        clock_nanosleep(CLOCK_MONOTONIC, TIMER_ABSTIME, &ts, nullptr);
      }
      tracking = settled >= 50;
    }
    result("hip_tracking_after_s", (now_ns() - t0) * 1e-9);
    std::lock_guard<std::mutex> l(seen.m);
    check("hip_zeroed_and_tracking", tracking,
          fmt("joints %.3f / %.3f rad (targets %.1f / %.1f)", seen.state.position_rad[0],
              seen.state.position_rad[1], target[0], target[1]));
    check("hip_enabled",
          seen.state.drive_state[0] == kDriveEnabled && seen.state.drive_state[1] == kDriveEnabled);
    return tracking;
  }

  // Silence: the watchdog puts both hips into damping.
  void watchdog() {
    const bool damped = wait_for(seen, command_timeout_ns + 2000 * kMs, [&] {
      return seen.state.mode[0] == data::to_underlying(data::HipMode::kDamping) &&
             seen.state.mode[1] == data::to_underlying(data::HipMode::kDamping);
    });
    const std::int64_t damped_after = now_ns() - last_cmd;
    result("hip_watchdog_damping_ms", damped_after * 1e-6);
    check("hip_watchdog_damping", damped && damped_after <= command_timeout_ns + 500 * kMs,
          fmt("damping %.1f ms after the last command (timeout %.0f ms)", damped_after * 1e-6,
              command_timeout_ns * 1e-6));
  }

  void watch_damping(const data::HipState& h) {
    ++watched;
    if (h.mode[0] != data::to_underlying(data::HipMode::kDamping) ||
        h.mode[1] != data::to_underlying(data::HipMode::kDamping))
      ++not_damping;
  }

  // Malformed: non-finite target, non-finite and negative gains, an unknown mode: the hips stay
  // in damping (nothing of them is sent), each one counted.
  void malformed() {
    std::uint32_t rejected_before;
    {
      std::lock_guard<std::mutex> l(seen.m);
      rejected_before = seen.heartbeat.loop.rejected_inputs;
      seen.watch = [this](const data::HipState& h) { watch_damping(h); };
    }
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const double inf = std::numeric_limits<double>::infinity();
    int bad_sent = 0;
    publish_for(pub, hip_command(data::HipMode::kImpedance, {nan, 0.5}, {60, 60}, {2, 2}),
                kCommandPeriodNs, 250 * kMs, &bad_sent);
    publish_for(pub, hip_command(data::HipMode::kImpedance, {1.0, 1.0}, {inf, 60}, {2, 2}),
                kCommandPeriodNs, 250 * kMs, &bad_sent);
    publish_for(pub, hip_command(data::HipMode::kImpedance, {1.0, 1.0}, {60, 60}, {2, -1}),
                kCommandPeriodNs, 250 * kMs, &bad_sent);
    publish_for(pub, hip_command(static_cast<data::HipMode>(9), {1.0, 1.0}, {60, 60}, {2, 2}),
                kCommandPeriodNs, 250 * kMs, &bad_sent);
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    std::lock_guard<std::mutex> l(seen.m);
    seen.watch = nullptr;
    const std::uint32_t rejected = seen.heartbeat.loop.rejected_inputs - rejected_before;
    result("hip_malformed_sent", bad_sent);
    result("hip_malformed_rejected", rejected);
    check(
        "hip_malformed_moves_nothing", watched > 10 && not_damping == 0,
        std::to_string(not_damping) + " of " + std::to_string(watched) + " samples not in damping");
    check("hip_malformed_counted_in_heartbeat",
          rejected >= static_cast<std::uint32_t>(bad_sent) * 9 / 10 &&
              rejected <= static_cast<std::uint32_t>(bad_sent),
          std::to_string(rejected) + " of " + std::to_string(bad_sent));
  }

  int run() {
    if (!discovery() || !zero_and_track()) return 1;
    watchdog();
    malformed();
    // Low battery: actuator 1 reports 37.0 V (status frame, 10 Hz).
    run_supply_phase(seen, emulator,
                     SupplyPhase{"hip_", "hip supply 37.0 V below 39.6 V for ", "(left)",
                                 low_time_ns, clear_time_ns});
    return finish("hip_peer_wall_s");
  }
};
}  // namespace

int main(int argc, char** argv) {
  const std::string what = argc > 1 ? argv[1] : "";
  if (argc != 6 || (what != "wheels" && what != "hips")) {
    std::fprintf(stderr,
                 "usage: %s wheels|hips EMULATOR_PID COMMAND_TIMEOUT_MS LOW_VOLTAGE_TIME_MS "
                 "CLEAR_TIME_MS\n",
                 argv[0]);
    return 2;
  }
  try {
    const auto emulator = static_cast<pid_t>(std::atol(argv[2]));
    const std::int64_t cmd = std::atol(argv[3]) * kMs, low = std::atol(argv[4]) * kMs,
                       clear = std::atol(argv[5]) * kMs;
    return what == "wheels" ? WheelRun(emulator, cmd, low, clear).run()
                            : HipRun(emulator, cmd, low, clear).run();
  } catch (const std::exception& e) {
    std::printf("CHECK dds_peer FAIL exception: %s\n", e.what());
    return 1;
  }
}
