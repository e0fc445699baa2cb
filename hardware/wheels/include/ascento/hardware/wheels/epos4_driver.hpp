// The wheel motor driver core: two Maxon EPOS4 controllers on one CAN bus, CANopen CiA 301/402,
// cyclic synchronous torque mode. Frames in, frames out; time is passed in (ns, monotonic).
//
// Bring-up, per node, before anything is enabled:
//   1. NMT enter pre-operational.
//   2. SDO upload 0x1018:01 vendor id and 0x1018:02 product code; a mismatch stops the bring-up of
//      every node (phase kIdentityMismatch): no motor of the bus is ever enabled.
//   3. SDO downloads: heartbeat producer time 0x1017, communication cycle period 0x1006, COB-ID
//      SYNC 0x1005 = 0x80, interpolation time period 0x60C2 (1 x 10^-3 s), mode of operation
//      0x6060 = 10 (CST); upload motor rated torque 0x6076 (torque scaling);
//      PDO mapping (each PDO disabled while mapped, CiA 301 7.4.8):
//        RPDO1 0x200+id: controlword 0x6040 (16) | target torque 0x6071 (16), synchronous
//        TPDO1 0x180+id: position actual 0x6064 (32) | velocity actual 0x606C (32), every SYNC
//        TPDO2 0x280+id: torque actual 0x6077 (16) | statusword 0x6041 (16), every SYNC
//        TPDO3 0x380+id: power supply voltage 0x2200:01 (16, 0.1 V) | error code 0x603F (16),
//                        every `slow_pdo_divider` SYNCs
//        RPDO2..4 and TPDO4 disabled.
//   4. When every node is configured: NMT start, then the CiA 402 state machine through the
//      RPDO1 controlword (0x06 -> 0x07 -> 0x0F, fault reset 0x80 on a rising edge) until every
//      node reports operation enabled.
// Every cycle (step): RPDO1 of each node, then one SYNC (the host is the SYNC producer).
// Heartbeats (0x700+id) are consumed: a silent node, a node that rebooted, a PDO gap, a fault or
// a bus that went off leave the driver sending zero torque; restart() runs the bring-up again.
//
// Bus load at 1 kHz, two nodes, 1 Mbit/s, worst-case bit stuffing (can/frame.hpp):
//   SYNC 55 + 2 x RPDO1 (4 B) 95 + 2 x TPDO1 (8 B) 135 + 2 x TPDO2 (4 B) 95 = 705 bits per cycle,
//   TPDO3 and heartbeats add < 5 bits per cycle on average: <= 71 % of the bus (nominal 59 %).
//   kBusLoadBudget = 0.75 is the budget the tests check against the frames actually sent.
#pragma once

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "ascento/data/actuator.hpp"
#include "ascento/data/sensors.hpp"
#include "ascento/hardware/can/frame.hpp"
#include "ascento/hardware/command_watchdog.hpp"
#include "ascento/hardware/supply_monitor.hpp"
#include "ascento/hardware/wheels/canopen.hpp"

namespace ascento::hardware::wheels {

inline constexpr double kBusLoadBudget = 0.75;

// The WheelState.drive_state a CiA 402 state reports.
data::DriveState drive_state_of(canopen::Cia402State s) noexcept;

struct Epos4Config {
  std::string interface = "can_wheels";       // SocketCAN interface (the node opens it)
  std::array<std::uint8_t, 2> node_id{1, 2};  // CANopen node ids [left, right], 1..127, distinct
  // +1 or -1: motor positive direction to robot "forward" (mirrored mounting: opposite signs).
  std::array<int, 2> direction{1, -1};
  std::uint32_t vendor_id = 0x000000FB;              // 0x1018:01 expected (Maxon Motor)
  std::uint32_t product_code = 0;                    // 0x1018:02 expected, compared under the mask
  std::uint32_t product_code_mask = 0xFFFF0000;      // the low word carries the hardware revision
  double increments_per_rev = 20000.0;               // 0x6064 increments per wheel revolution (> 0)
  double velocity_unit_rad_s = 0.10471975511965977;  // one 0x606C unit in rad/s (rpm default)
  double max_torque_nm = 3.5;  // commands are clamped to +- this (0 < x <= 20)
  // Motor supply (0x2200:01 in TPDO3) -> sit-down request: below low_v (12S LiPo at 3.3 V/cell)
  // for low_time, cleared at clear_v (3.8 V/cell) for clear_time (supply_monitor.hpp).
  SupplyLimits supply{};
  std::int64_t cycle_ns = 1'000'000;             // SYNC period, whole ms, 0x1006 [us]
  std::int64_t command_timeout_ns = 20'000'000;  // watchdog: no valid command -> zero torque
  std::int64_t sdo_timeout_ns = 50'000'000;
  int sdo_retries = 2;
  std::uint16_t heartbeat_period_ms = 100;          // written to 0x1017
  std::int64_t heartbeat_timeout_ns = 350'000'000;  // no heartbeat -> node offline
  std::int64_t pdo_timeout_ns = 10'000'000;         // no TPDO while operational -> offline
  std::int64_t enable_timeout_ns = 2'000'000'000;   // CiA 402 state machine must finish by then
  int slow_pdo_divider = 100;                       // TPDO3 every n SYNCs (1..240)
  int max_fault_resets = 3;                         // automatic fault resets during bring-up
};

// The `wheels:` keys and their loader: epos4_config.hpp.
// Checks ranges and cross-field rules; throws std::invalid_argument naming the field.
void validate(const Epos4Config& c);

enum class Phase : std::uint8_t {
  kIdle,              // constructed, bring-up not started
  kIdentifying,       // reading 0x1018
  kConfiguring,       // SDO downloads and PDO mapping
  kEnabling,          // NMT started, CiA 402 state machine running
  kOperational,       // every node operation enabled: commands are applied
  kFault,             // a node faulted, went silent or rebooted: zero torque until restart()
  kIdentityMismatch,  // a node did not identify as expected: never enabled
  kFailed,            // bring-up failed (SDO abort/timeout, enable timeout)
  kStopped,           // shutdown() ran
};
const char* to_string(Phase p) noexcept;

struct Epos4Counters {
  std::uint64_t commands_rejected = 0;  // malformed or non-finite commands
  std::uint64_t torque_clamped = 0;
  std::uint64_t watchdog_trips = 0;  // transitions into the stale-command state
  std::uint64_t sdo_timeouts = 0;
  std::uint64_t heartbeats = 0;
  std::uint64_t emergencies = 0;
  std::uint64_t cycles = 0;
};

class Epos4Driver {
 public:
  explicit Epos4Driver(const Epos4Config& config);  // validates; throws std::invalid_argument

  // Starts (or restarts) the bring-up from NMT pre-operational.
  void start(std::int64_t now_ns) noexcept;
  void restart(std::int64_t now_ns) noexcept { start(now_ns); }

  // Feeds one received frame (any id; unrelated frames are ignored).
  void on_frame(const can::StampedFrame& f) noexcept;

  // Offers the wheel fields of `cmd` (wheel_mode, wheel_torque_nm [left, right], positive drives
  // forward, wheel_damping_nm_s_rad >= 0); the hip fields are ignored. Returns false and leaves
  // everything unchanged if it is malformed (unknown mode, non-finite or negative values): the
  // previous valid command stays until the watchdog.
  bool set_command(const data::ActuatorTargets& cmd, std::int64_t now_ns) noexcept;

  // One cycle: bring-up progress, or RPDO1 per node then SYNC. Appends to `out`.
  void step(std::int64_t now_ns, can::OutQueue& out) noexcept;

  // Quick stop (controlword 0x02) on both nodes; commands are ignored until enable_after_stop().
  void quick_stop() noexcept;
  void enable_after_stop() noexcept;
  // Operator fault reset: from kFault, tries to bring the drives back to operation enabled.
  void fault_reset(std::int64_t now_ns) noexcept;

  // Stop on shutdown: zero torque and controlword 0x06 (shutdown: output stage off), a SYNC to
  // apply them, then NMT enter pre-operational (PDOs stop). Safe to call in any phase.
  void shutdown(can::OutQueue& out) noexcept;

  Phase phase() const noexcept { return phase_; }
  // The latest state; header.stamp_ns is the receive stamp of the latest TPDO1 (the node fills
  // the header's seq and source).
  const data::WheelState& state() const noexcept { return state_; }
  // Low battery (supply_monitor.hpp): held until the supply recovered; survives restart().
  bool sit_down_requested() const noexcept { return supply_.requested(); }
  // Why ("wheel supply 38.9 V below 39.6 V for 2.0 s (left)"), "" when not requested.
  const char* sit_down_reason() const noexcept { return supply_.reason(); }
  bool watchdog_active() const noexcept { return watchdog_.active(); }
  const Epos4Counters& counters() const noexcept { return counters_; }
  // Why the driver is in kFault/kFailed/kIdentityMismatch ("" otherwise); fixed buffer.
  const char* error() const noexcept { return error_; }
  // Scaling read from 0x6076 [Nm] (0 before it was read).
  double rated_torque_nm(int motor) const noexcept { return motors_[motor].rated_torque_nm; }
  // The torque target last sent for a motor [Nm, robot forward positive].
  double torque_sent_nm(int motor) const noexcept { return motors_[motor].torque_sent_nm; }
  std::uint16_t controlword_sent(int motor) const noexcept { return motors_[motor].controlword; }
  const Epos4Config& config() const noexcept { return config_; }

  // The SDO steps of the bring-up of `node` (for tests and documentation).
  struct SdoStep {
    bool upload;
    std::uint16_t index;
    std::uint8_t sub;
    std::uint32_t value;
    int size;
  };
  static std::vector<SdoStep> bring_up_script(const Epos4Config& c, std::uint8_t node);

 private:
  struct Motor {
    std::uint8_t node = 0;
    std::vector<SdoStep> script;
    std::size_t step = 0;
    bool sdo_pending = false;
    std::int64_t sdo_sent_ns = 0;
    int sdo_tries = 0;
    bool configured = false;
    double rated_torque_nm = 0.0;
    std::int64_t last_heartbeat_ns = 0;
    bool heartbeat_seen = false;
    std::int64_t last_pdo_ns = 0;
    bool pdo_seen = false;
    bool pos_init = false;
    std::int32_t last_raw_pos = 0;
    std::int64_t unwrapped_pos = 0;
    std::uint16_t statusword = 0;
    canopen::Cia402State cia = canopen::Cia402State::kUnknown;
    std::uint16_t controlword = 0;
    int fault_resets = 0;
    double torque_sent_nm = 0.0;
  };

  void fail(Phase p, const char* fmt, ...) noexcept;
  void progress_sdo(Motor& m, std::int64_t now_ns, can::OutQueue& out) noexcept;
  void handle_sdo_reply(Motor& m, const can::Frame& f) noexcept;
  void check_liveness(std::int64_t now_ns) noexcept;
  void emit_cyclic(std::int64_t now_ns, can::OutQueue& out) noexcept;
  std::int16_t torque_to_permille(const Motor& m, double torque_nm, int idx) noexcept;

  Epos4Config config_;
  std::array<Motor, 2> motors_;
  Phase phase_ = Phase::kIdle;
  std::int64_t phase_since_ns_ = 0;
  data::ActuatorTargets command_{};
  CommandWatchdog watchdog_;
  bool quick_stop_ = false;
  bool nmt_started_ = false;
  bool needs_bring_up_ = false;
  SupplyMonitor supply_;
  bool preop_sent_ = false;
  bool stop_first_ = false;  // a restart from operation: zero torque and shutdown before pre-op
  Epos4Counters counters_;
  data::WheelState state_{};
  char error_[160] = "";
};

}  // namespace ascento::hardware::wheels
