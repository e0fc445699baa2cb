#include "ascento/hardware/hips/hip_driver.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <iterator>
#include <stdexcept>
#include <string>

namespace ascento::hardware::hips {

namespace {
constexpr double kMaxJointSpeed = 12.0;  // rad/s, ANYdrive joint speed (ARCHITECTURE.md)
bool finite_all(const std::array<double, 2>& a) {
  return std::isfinite(a[0]) && std::isfinite(a[1]);
}
double clampd(double x, double lo, double hi, bool& clamped) {
  if (x < lo) {
    clamped = true;
    return lo;
  }
  if (x > hi) {
    clamped = true;
    return hi;
  }
  return x;
}
}  // namespace

// What to_string returns, indexed by the enumerator (HipPhase::kIdle = 0).
constexpr const char* kHipPhaseNames[] = {"idle",  "identifying",       "zeroing", "ready",
                                          "fault", "identity mismatch", "failed",  "stopped"};
static_assert(std::size(kHipPhaseNames) == static_cast<std::size_t>(HipPhase::kStopped) + 1);

const char* to_string(HipPhase p) noexcept {
  const auto i = static_cast<std::size_t>(p);
  return i < std::size(kHipPhaseNames) ? kHipPhaseNames[i] : "?";
}

void validate(const HipConfig& c) {
  auto bad = [](const std::string& w) { throw std::invalid_argument("hip config: " + w); };
  for (int i = 0; i < 2; ++i) {
    if (c.actuator_id[i] < 1 || c.actuator_id[i] > 31) bad("actuator_id must be 1..31");
    if (c.direction[i] != 1 && c.direction[i] != -1) bad("direction must be +1 or -1");
    if (!std::isfinite(c.zero_offset_rad[i])) bad("zero_offset_rad must be finite");
  }
  if (c.actuator_id[0] == c.actuator_id[1]) bad("actuator_id: the two actuators must differ");
  if (!(c.min_angle_rad < c.max_angle_rad) || std::fabs(c.min_angle_rad) > 3.2 ||
      std::fabs(c.max_angle_rad) > 3.2)
    bad("joint limits must satisfy -3.2 <= min_angle_rad < max_angle_rad <= 3.2");
  if (!(c.max_torque_nm > 0 && c.max_torque_nm <= 300)) bad("max_torque_nm must be in (0, 300]");
  if (!(c.max_kp_nm_rad > 0 && c.max_kp_nm_rad <= 655) ||
      !(c.max_kd_nm_s_rad > 0 && c.max_kd_nm_s_rad <= 65))
    bad("gain limits must be in (0, 655] and (0, 65]");
  if (!(c.safe_damping_nm_s_rad > 0 && c.safe_damping_nm_s_rad <= c.max_kd_nm_s_rad))
    bad("safe_damping_nm_s_rad must be in (0, max_kd_nm_s_rad]");
  if (!(c.position_kp_nm_rad >= 0 && c.position_kp_nm_rad <= c.max_kp_nm_rad) ||
      !(c.position_kd_nm_s_rad >= 0 && c.position_kd_nm_s_rad <= c.max_kd_nm_s_rad))
    bad("position gains must be within the gain limits");
  if (c.zeroing == ZeroingMethod::kEndStop) {
    if (!(std::fabs(c.search_velocity_rad_s) > 0.01 && std::fabs(c.search_velocity_rad_s) <= 2.0))
      bad("search_velocity_rad_s must be 0.01..2 rad/s in magnitude");
    if (!(c.search_torque_nm > 0 && c.search_torque_nm <= c.max_torque_nm))
      bad("search_torque_nm must be in (0, max_torque_nm]");
    if (!(c.stall_velocity_rad_s > 0) || c.stall_time_ns <= 0)
      bad("stall_velocity_rad_s and stall_time must be > 0");
    if (!(c.endstop_angle_rad >= c.min_angle_rad - 0.5 &&
          c.endstop_angle_rad <= c.max_angle_rad + 0.5))
      bad("endstop_angle_rad must lie near the joint range");
  }
  if (c.command_timeout_ns <= 0 || c.feedback_timeout_ns <= 0 || c.identify_timeout_ns <= 0 ||
      c.zeroing_timeout_ns <= 0)
    bad("timeouts must be > 0");
  if (c.gains_refresh_cycles < 1) bad("gains_refresh_cycles must be >= 1");
  if (const char* e = supply_limits_error(c.supply); *e) bad(e);
}

HipDriver::HipDriver(const HipConfig& c, HipProtocol& protocol)
    : c_(c), proto_(protocol), supply_(c.supply, "hip") {
  validate(c_);
}

void HipDriver::fail(HipPhase p, const char* fmt, ...) noexcept {
  if (phase_ == HipPhase::kFault || phase_ == HipPhase::kFailed ||
      phase_ == HipPhase::kIdentityMismatch)
    return;
  phase_ = p;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(error_, sizeof(error_), fmt, ap);
  va_end(ap);
}

void HipDriver::start(std::int64_t now_ns) noexcept {
  // A restart with the actuators enabled (a bring-up retry): they would hold their last setpoint
  // through identification and zeroing. Damping goes out first.
  stop_first_ = enabled_sent_;
  phase_ = HipPhase::kIdentifying;
  phase_since_ns_ = now_ns;
  identified_ = {};
  zeroed_ = {};
  stall_since_ = {-1, -1};
  feedback_seen_ = {};
  gains_valid_ = {};
  enabled_sent_ = false;
  identify_sent_ns_ = -1;
  error_[0] = '\0';
  state_ = data::HipState{};
}

void HipDriver::on_frame(const can::StampedFrame& sf) noexcept {
  const HipMessage m = proto_.decode(sf.frame);
  if (m.kind == HipMessage::Kind::kNone) return;
  int i = -1;
  for (int k = 0; k < 2; ++k) {
    if (m.actuator == c_.actuator_id[k]) i = k;
  }
  if (i < 0) return;
  switch (m.kind) {
    case HipMessage::Kind::kIdentity:
      if (phase_ != HipPhase::kIdentifying) break;
      if (m.identity.vendor != c_.vendor || m.identity.product != c_.product) {
        fail(HipPhase::kIdentityMismatch, "actuator %u: identity %08X/%04X, expected %08X/%04X",
             static_cast<unsigned>(m.actuator), static_cast<unsigned>(m.identity.vendor),
             m.identity.product, static_cast<unsigned>(c_.vendor), c_.product);
      } else {
        identified_[i] = true;
      }
      break;
    case HipMessage::Kind::kFeedback: {
      ++counters_.feedback;
      feedback_seen_[i] = true;
      last_feedback_ns_[i] = sf.stamp_ns;
      raw_pos_[i] = m.position_rad;
      raw_vel_[i] = m.velocity_rad_s;
      raw_torque_[i] = m.torque_nm;
      act_state_[i] = m.state;
      const double d = c_.direction[i];
      state_.header.stamp_ns = sf.stamp_ns;
      state_.position_rad[i] = d * m.position_rad - offset_[i];
      state_.velocity_rad_s[i] = d * m.velocity_rad_s;
      state_.torque_nm[i] = d * m.torque_nm;
      state_.mode[i] = static_cast<std::uint8_t>(m.mode);
      state_.drive_state[i] = m.state == ActuatorState::kEnabled ? data::DriveState::kEnabled
                              : m.state == ActuatorState::kFault ? data::DriveState::kFault
                                                                 : data::DriveState::kDisabled;
      if (m.state == ActuatorState::kDisabled && enabled_sent_ &&
          (phase_ == HipPhase::kZeroing || phase_ == HipPhase::kReady) &&
          sf.stamp_ns - enable_sent_ns_ > c_.feedback_timeout_ns) {
        // Enabled earlier, disabled now: the actuator reset. Its encoder zero may have moved,
        // so it is zeroed again after fault_reset() (end-stop method).
        if (c_.zeroing == ZeroingMethod::kEndStop) zeroed_[i] = false;
        fail(HipPhase::kFault, "actuator %u: disabled itself (reset?)",
             static_cast<unsigned>(m.actuator));
      }
      if (m.state == ActuatorState::kFault &&
          (phase_ == HipPhase::kZeroing || phase_ == HipPhase::kReady)) {
        fail(HipPhase::kFault, "actuator %u: fault (error 0x%04X)",
             static_cast<unsigned>(m.actuator), state_.error_code[i]);
      }
      break;
    }
    case HipMessage::Kind::kStatus:
      state_.error_code[i] = m.error_code;
      state_.temperature_c[i] = m.temperature_c;
      supply_.add(i, m.bus_voltage_v, sf.stamp_ns);
      break;
    case HipMessage::Kind::kNone:
      break;
  }
}

bool HipDriver::set_command(const data::ActuatorTargets& cmd, std::int64_t now_ns) noexcept {
  bool ok = data::is_known(cmd.hip_mode[0]) && data::is_known(cmd.hip_mode[1]) &&
            finite_all(cmd.hip_position_rad) && finite_all(cmd.hip_velocity_rad_s) &&
            finite_all(cmd.hip_torque_ff_nm) && finite_all(cmd.hip_kp_nm_rad) &&
            finite_all(cmd.hip_kd_nm_s_rad);
  for (int i = 0; i < 2 && ok; ++i) ok = cmd.hip_kp_nm_rad[i] >= 0 && cmd.hip_kd_nm_s_rad[i] >= 0;
  if (!ok) {
    ++counters_.commands_rejected;
    return false;
  }
  cmd_ = cmd;
  bool clamped = false;
  for (int i = 0; i < 2; ++i) {
    cmd_.hip_position_rad[i] =
        clampd(cmd.hip_position_rad[i], c_.min_angle_rad, c_.max_angle_rad, clamped);
    cmd_.hip_velocity_rad_s[i] =
        clampd(cmd.hip_velocity_rad_s[i], -kMaxJointSpeed, kMaxJointSpeed, clamped);
    cmd_.hip_torque_ff_nm[i] =
        clampd(cmd.hip_torque_ff_nm[i], -c_.max_torque_nm, c_.max_torque_nm, clamped);
    cmd_.hip_kp_nm_rad[i] = clampd(cmd.hip_kp_nm_rad[i], 0, c_.max_kp_nm_rad, clamped);
    cmd_.hip_kd_nm_s_rad[i] = clampd(cmd.hip_kd_nm_s_rad[i], 0, c_.max_kd_nm_s_rad, clamped);
  }
  if (clamped) ++counters_.clamped;
  watchdog_.accept(now_ns);
  return true;
}

void HipDriver::emit(int i, data::HipMode mode, double pos, double vel, double tau, double kp,
                     double kd, can::OutQueue& out) noexcept {
  const double d = c_.direction[i];
  const std::uint8_t id = c_.actuator_id[i];
  // A gain change travels in its own frame, queued before the setpoint that uses it.
  HipGains g = gains_[i];
  const bool changed = !gains_valid_[i] ||
                       std::lround(kp * 100) != std::lround(g.kp_nm_rad * 100) ||
                       std::lround(kd * 1000) != std::lround(g.kd_nm_s_rad * 1000);
  if (changed) {
    g.kp_nm_rad = kp;
    g.kd_nm_s_rad = kd;
    g.generation = static_cast<std::uint8_t>(g.generation + 1);
  }
  if (changed || cycles_since_gains_ >= c_.gains_refresh_cycles) {
    proto_.send_gains(id, g, out);
    gains_[i] = g;
    gains_valid_[i] = true;
  }
  HipSetpoint s;
  s.mode = mode;
  s.position_rad = d * (pos + offset_[i]);
  s.velocity_rad_s = d * vel;
  s.torque_ff_nm = d * tau;
  sent_[i] = s;
  proto_.send_setpoint(id, s, gains_[i].generation, out);
}

void HipDriver::zeroing_step(int i, std::int64_t now_ns, can::OutQueue& out) noexcept {
  const double d = c_.direction[i];
  const double kd = c_.search_torque_nm / std::fabs(c_.search_velocity_rad_s);
  // kp = 0: the target position does not matter; offset is still 0 here.
  emit(i, data::HipMode::kImpedance, d * raw_pos_[i], c_.search_velocity_rad_s, 0.0, 0.0, kd, out);
  const bool stalled = std::fabs(raw_vel_[i]) < c_.stall_velocity_rad_s &&
                       std::fabs(raw_torque_[i]) > 0.8 * c_.search_torque_nm && feedback_seen_[i];
  if (!stalled) {
    stall_since_[i] = -1;
    return;
  }
  if (stall_since_[i] < 0) stall_since_[i] = now_ns;
  if (now_ns - stall_since_[i] >= c_.stall_time_ns) {
    offset_[i] = d * raw_pos_[i] - c_.endstop_angle_rad;
    state_.position_rad[i] = d * raw_pos_[i] - offset_[i];
    zeroed_[i] = true;
  }
}

void HipDriver::fault_reset(std::int64_t now_ns) noexcept {
  if (phase_ != HipPhase::kFault) return;
  error_[0] = '\0';
  feedback_seen_ = {};
  stall_since_ = {-1, -1};
  phase_ = zeroed() ? HipPhase::kReady : HipPhase::kZeroing;
  phase_since_ns_ = now_ns;
  enabled_sent_ = false;  // enable again (clears the latched fault) at the next step
}

void HipDriver::enable_both(std::int64_t now_ns, can::OutQueue& out) noexcept {
  for (int i = 0; i < 2; ++i) proto_.set_enabled(c_.actuator_id[i], true, out);
  enabled_sent_ = true;
  enable_sent_ns_ = now_ns;
}

void HipDriver::emit_safe_damping(int i, can::OutQueue& out) noexcept {
  emit(i, data::HipMode::kDamping, 0, 0, 0, 0, c_.safe_damping_nm_s_rad, out);
}

void HipDriver::identify_step(std::int64_t now_ns, can::OutQueue& out) noexcept {
  if (identified_[0] && identified_[1]) {
    enable_both(now_ns, out);
    if (c_.zeroing == ZeroingMethod::kOffset) {
      offset_ = c_.zero_offset_rad;
      zeroed_ = {true, true};
      phase_ = HipPhase::kReady;
    } else {
      offset_ = {0.0, 0.0};
      phase_ = HipPhase::kZeroing;
    }
    phase_since_ns_ = now_ns;
    return;
  }
  if (now_ns - phase_since_ns_ > c_.identify_timeout_ns) {
    fail(HipPhase::kFailed, "actuator %u: no identity reply",
         static_cast<unsigned>(c_.actuator_id[identified_[0] ? 1 : 0]));
    return;
  }
  // Ask every 50 ms until both answered.
  if (identify_sent_ns_ < 0 || now_ns - identify_sent_ns_ >= 50'000'000) {
    identify_sent_ns_ = now_ns;
    for (int i = 0; i < 2; ++i) {
      if (!identified_[i]) proto_.request_identity(c_.actuator_id[i], out);
    }
  }
}

void HipDriver::check_feedback(std::int64_t now_ns) noexcept {
  for (int i = 0; i < 2; ++i) {
    const std::int64_t ref = feedback_seen_[i] ? last_feedback_ns_[i] : phase_since_ns_;
    if (now_ns - ref > c_.feedback_timeout_ns) {
      fail(HipPhase::kFault, "actuator %u: no feedback for %lld ms",
           static_cast<unsigned>(c_.actuator_id[i]),
           static_cast<long long>((now_ns - ref) / 1'000'000));
      state_.drive_state[i] = data::DriveState::kOffline;
    }
  }
}

void HipDriver::zeroing_phase_step(std::int64_t now_ns, can::OutQueue& out) noexcept {
  for (int i = 0; i < 2; ++i) {
    if (zeroed_[i]) {
      emit_safe_damping(i, out);
    } else {
      zeroing_step(i, now_ns, out);
    }
  }
  if (zeroed()) {
    phase_ = HipPhase::kReady;
  } else if (now_ns - phase_since_ns_ > c_.zeroing_timeout_ns) {
    fail(HipPhase::kFailed, "zeroing timed out (left %s, right %s)",
         zeroed_[0] ? "done" : "not done", zeroed_[1] ? "done" : "not done");
  }
}

void HipDriver::emit_command(int i, can::OutQueue& out) noexcept {
  const auto mode = cmd_.hip_mode[i];
  switch (mode) {
    case data::HipMode::kDisabled:
      emit(i, mode, 0, 0, 0, 0, 0, out);
      break;
    case data::HipMode::kPosition:
      emit(i, mode, cmd_.hip_position_rad[i], cmd_.hip_velocity_rad_s[i], 0, c_.position_kp_nm_rad,
           c_.position_kd_nm_s_rad, out);
      break;
    case data::HipMode::kTorque:
      emit(i, mode, 0, 0, cmd_.hip_torque_ff_nm[i], 0, 0, out);
      break;
    case data::HipMode::kImpedance:
      emit(i, mode, cmd_.hip_position_rad[i], cmd_.hip_velocity_rad_s[i], cmd_.hip_torque_ff_nm[i],
           cmd_.hip_kp_nm_rad[i], cmd_.hip_kd_nm_s_rad[i], out);
      break;
    case data::HipMode::kDamping:
      emit(i, mode, 0, 0, 0, 0, cmd_.hip_kd_nm_s_rad[i], out);
      break;
  }
}

void HipDriver::ready_step(std::int64_t now_ns, can::OutQueue& out) noexcept {
  const bool fresh = watchdog_.check(now_ns, c_.command_timeout_ns);
  if (watchdog_.tripped()) ++counters_.watchdog_trips;
  for (int i = 0; i < 2; ++i) {
    if (fresh) {
      emit_command(i, out);
    } else {
      emit_safe_damping(i, out);
    }
  }
}

void HipDriver::step(std::int64_t now_ns, can::OutQueue& out) noexcept {
  ++cycles_since_gains_;
  switch (phase_) {
    case HipPhase::kIdle:
    case HipPhase::kStopped:
    case HipPhase::kIdentityMismatch:
      return;
    case HipPhase::kIdentifying:
      if (stop_first_) {
        for (int i = 0; i < 2; ++i) emit_safe_damping(i, out);
        stop_first_ = false;
      }
      identify_step(now_ns, out);
      return;
    default:
      break;
  }
  const bool running = phase_ == HipPhase::kReady || phase_ == HipPhase::kZeroing;
  if (!enabled_sent_ && running) enable_both(now_ns, out);
  if (running) check_feedback(now_ns);
  if (phase_ == HipPhase::kZeroing) {
    zeroing_phase_step(now_ns, out);
  } else if (phase_ == HipPhase::kReady) {
    ready_step(now_ns, out);
  } else if ((phase_ == HipPhase::kFault || phase_ == HipPhase::kFailed) && enabled_sent_) {
    for (int i = 0; i < 2; ++i) emit_safe_damping(i, out);
  }
  if (cycles_since_gains_ >= c_.gains_refresh_cycles) cycles_since_gains_ = 0;
}

void HipDriver::shutdown(can::OutQueue& out) noexcept {
  if (enabled_sent_) {
    for (int i = 0; i < 2; ++i) emit_safe_damping(i, out);
  }
  for (int i = 0; i < 2; ++i) proto_.set_enabled(c_.actuator_id[i], false, out);
  enabled_sent_ = false;
  phase_ = HipPhase::kStopped;
}

}  // namespace ascento::hardware::hips
