// The hip driver core: two series-elastic hip actuators on their own CAN bus, through a
// HipProtocol. Frames in, frames out, time passed in (ns, monotonic).
//
// Start-up: identity check of both actuators (refuses to enable an actuator that does not
// identify as expected, and then enables neither), enable, zeroing, then commands are applied.
// Zeroing (`ZeroingMethod::kEndStop`): each hip is driven slowly towards its mechanical end stop
// (impedance mode, kp = 0, velocity target `search_velocity_rad_s`, damping chosen so the torque
// never exceeds `search_torque_nm`) until it stalls against it (|velocity| < stall velocity and
// |torque| > 80 % of the search torque for `stall_time`); the joint angle there is defined as
// `endstop_angle_rad`. `ZeroingMethod::kOffset` takes `zero_offset_rad` from the configuration
// (actuators with an absolute output encoder).
// Safety: no valid command for `command_timeout` -> damping (kd = `safe_damping_nm_s_rad`);
// malformed or non-finite commands are rejected; targets are clamped to the joint limits, the
// torque limit and the gain limits; shutdown() sends damping then disables; a silent actuator
// (no feedback for `feedback_timeout`) or a faulted one puts both hips into damping; low bus
// voltage raises a sit-down request.
#pragma once

#include <array>
#include <cstdint>
#include <string>

#include "ascento/data/actuator.hpp"
#include "ascento/data/sensors.hpp"
#include "ascento/hardware/can/frame.hpp"
#include "ascento/hardware/command_watchdog.hpp"
#include "ascento/hardware/hips/hip_protocol.hpp"
#include "ascento/hardware/supply_monitor.hpp"

namespace ascento::hardware::hips {

enum class ZeroingMethod : std::uint8_t { kEndStop, kOffset };

struct HipConfig {
  std::string interface = "can_hips";             // SocketCAN interface (the node opens it)
  std::array<std::uint8_t, 2> actuator_id{1, 2};  // [left, right], 1..31, distinct
  std::array<int, 2> direction{1, -1};            // actuator sign to the joint convention
  std::uint32_t vendor = 0x41534541;              // expected identity ("ASEA")
  std::uint16_t product = 0x0040;
  double min_angle_rad = -0.2, max_angle_rad = 2.0;  // joint limits (targets are clamped)
  double max_torque_nm = 40.0;                       // |torque_ff| and zeroing limit
  double max_kp_nm_rad = 400.0, max_kd_nm_s_rad = 20.0;
  double position_kp_nm_rad = 100.0;  // gains for HIP_MODE_POSITION
  double position_kd_nm_s_rad = 2.0;
  double safe_damping_nm_s_rad = 3.0;  // watchdog / fault / shutdown damping
  ZeroingMethod zeroing = ZeroingMethod::kEndStop;
  double endstop_angle_rad = -0.1;      // joint angle at the end stop
  double search_velocity_rad_s = -0.3;  // towards the stop (joint frame)
  double search_torque_nm = 4.0;
  double stall_velocity_rad_s = 0.02;
  std::int64_t stall_time_ns = 100'000'000;
  std::int64_t zeroing_timeout_ns = 10'000'000'000;
  std::array<double, 2> zero_offset_rad{0.0, 0.0};  // kOffset: joint = dir * raw - offset
  SupplyLimits supply{};  // bus voltage (status frame) -> sit-down request (supply_monitor.hpp)
  std::int64_t command_timeout_ns = 20'000'000;
  std::int64_t feedback_timeout_ns = 10'000'000;
  std::int64_t identify_timeout_ns = 500'000'000;
  int gains_refresh_cycles = 100;  // resend gains this often
};

// The `hips:` keys and their loader: hip_config.hpp.
void validate(const HipConfig& c);  // throws std::invalid_argument

enum class HipPhase : std::uint8_t {
  kIdle,
  kIdentifying,
  kZeroing,
  kReady,
  kFault,
  kIdentityMismatch,
  kFailed,
  kStopped
};
const char* to_string(HipPhase p) noexcept;

struct HipCounters {
  std::uint64_t commands_rejected = 0, clamped = 0, watchdog_trips = 0, feedback = 0;
};

class HipDriver {
 public:
  HipDriver(const HipConfig& c, HipProtocol& protocol);  // validates; throws std::invalid_argument

  void start(std::int64_t now_ns) noexcept;
  void on_frame(const can::StampedFrame& f) noexcept;
  // Offers the hip fields of `cmd` (hip_mode, hip_position_rad, ... [left, right], joint
  // convention); the wheel fields are ignored. False (nothing changes) for an unknown mode, a
  // non-finite value or a negative gain; accepted values are clamped to the configured limits.
  bool set_command(const data::ActuatorTargets& cmd, std::int64_t now_ns) noexcept;
  void step(std::int64_t now_ns, can::OutQueue& out) noexcept;
  // From kFault: enable again; keeps the zero unless an actuator reset (then zeroes it again).
  void fault_reset(std::int64_t now_ns) noexcept;
  void shutdown(can::OutQueue& out) noexcept;  // damping setpoint, then disable

  HipPhase phase() const noexcept { return phase_; }
  // The latest state; header.stamp_ns is the receive stamp of the latest feedback frame (the
  // node fills the header's seq and source); mode holds the data::HipMode value each actuator
  // reports running.
  const data::HipState& state() const noexcept { return state_; }
  bool zeroed() const noexcept { return zeroed_[0] && zeroed_[1]; }
  double zero_offset_rad(int i) const noexcept { return offset_[i]; }
  // Low battery (supply_monitor.hpp): held until the supply recovered.
  bool sit_down_requested() const noexcept { return supply_.requested(); }
  const char* sit_down_reason() const noexcept { return supply_.reason(); }
  bool watchdog_active() const noexcept { return watchdog_.active(); }
  const HipCounters& counters() const noexcept { return counters_; }
  const char* error() const noexcept { return error_; }
  // The setpoint last sent to actuator i (actuator frame) and its gains.
  const HipSetpoint& setpoint_sent(int i) const noexcept { return sent_[i]; }
  const HipGains& gains_sent(int i) const noexcept { return gains_[i]; }

 private:
  void fail(HipPhase p, const char* fmt, ...) noexcept;
  void emit(int i, data::HipMode mode, double pos, double vel, double tau, double kp, double kd,
            can::OutQueue& out) noexcept;
  void zeroing_step(int i, std::int64_t now_ns, can::OutQueue& out) noexcept;
  // The stages of step(): ask for and check the identities, then enable; fail on silent
  // actuators; drive the end-stop search; send the command (or damping once it is stale).
  void identify_step(std::int64_t now_ns, can::OutQueue& out) noexcept;
  void check_feedback(std::int64_t now_ns) noexcept;
  void zeroing_phase_step(std::int64_t now_ns, can::OutQueue& out) noexcept;
  void ready_step(std::int64_t now_ns, can::OutQueue& out) noexcept;
  void emit_command(int i, can::OutQueue& out) noexcept;  // cmd_ of actuator i, by its mode
  void emit_safe_damping(int i, can::OutQueue& out) noexcept;
  void enable_both(std::int64_t now_ns, can::OutQueue& out) noexcept;

  HipConfig c_;
  HipProtocol& proto_;
  HipPhase phase_ = HipPhase::kIdle;
  std::int64_t phase_since_ns_ = 0;
  std::array<bool, 2> identified_{};
  std::array<bool, 2> zeroed_{};
  std::array<std::int64_t, 2> stall_since_{-1, -1};
  std::array<double, 2> raw_pos_{}, raw_vel_{}, raw_torque_{};
  std::array<double, 2> offset_{};
  std::array<ActuatorState, 2> act_state_{};
  std::array<std::int64_t, 2> last_feedback_ns_{};
  std::array<bool, 2> feedback_seen_{};
  std::array<HipSetpoint, 2> sent_{};
  std::array<HipGains, 2> gains_{};
  std::array<bool, 2> gains_valid_{};
  int cycles_since_gains_ = 0;
  std::int64_t identify_sent_ns_ = -1;
  std::int64_t enable_sent_ns_ = 0;
  data::ActuatorTargets cmd_{};
  CommandWatchdog watchdog_;
  SupplyMonitor supply_;
  bool enabled_sent_ = false;
  bool stop_first_ = false;  // a restart with the actuators enabled: damping before identifying
  HipCounters counters_;
  data::HipState state_{};
  char error_[160] = "";
};

}  // namespace ascento::hardware::hips
