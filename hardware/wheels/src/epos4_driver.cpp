#include "ascento/hardware/wheels/epos4_driver.hpp"

#include <cmath>
#include <cstdarg>
#include <cstdio>
#include <iterator>
#include <stdexcept>

namespace ascento::hardware::wheels {

using namespace canopen;

data::DriveState drive_state_of(Cia402State s) noexcept {
  using data::DriveState;
  switch (s) {
    case Cia402State::kNotReadyToSwitchOn:
    case Cia402State::kSwitchOnDisabled:
    case Cia402State::kReadyToSwitchOn:
      return DriveState::kDisabled;
    case Cia402State::kSwitchedOn:
      return DriveState::kSwitchedOn;
    case Cia402State::kOperationEnabled:
      return DriveState::kEnabled;
    case Cia402State::kQuickStopActive:
      return DriveState::kQuickStop;
    case Cia402State::kFaultReactionActive:
    case Cia402State::kFault:
      return DriveState::kFault;
    case Cia402State::kUnknown:
      return DriveState::kUnknown;
  }
  return DriveState::kUnknown;
}

// What to_string returns, indexed by the enumerator (Phase::kIdle = 0).
constexpr const char* kPhaseNames[] = {
    "idle",  "identifying",       "configuring", "enabling", "operational",
    "fault", "identity mismatch", "failed",      "stopped"};
static_assert(std::size(kPhaseNames) == static_cast<std::size_t>(Phase::kStopped) + 1);

const char* to_string(Phase p) noexcept {
  const auto i = static_cast<std::size_t>(p);
  return i < std::size(kPhaseNames) ? kPhaseNames[i] : "?";
}

void validate(const Epos4Config& c) {
  auto bad = [](const std::string& what) { throw std::invalid_argument("epos4 config: " + what); };
  for (int i = 0; i < 2; ++i) {
    if (c.node_id[i] < 1 || c.node_id[i] > 127) bad("node_id must be 1..127");
    if (c.direction[i] != 1 && c.direction[i] != -1) bad("direction must be +1 or -1");
  }
  if (c.node_id[0] == c.node_id[1]) bad("node_id: the two nodes must differ");
  if (!(c.increments_per_rev > 0) || !std::isfinite(c.increments_per_rev))
    bad("increments_per_rev must be > 0");
  if (!(c.velocity_unit_rad_s > 0) || !std::isfinite(c.velocity_unit_rad_s))
    bad("velocity_unit_rad_s must be > 0");
  if (!(c.max_torque_nm > 0 && c.max_torque_nm <= 20)) bad("max_torque_nm must be in (0, 20]");
  if (const char* e = supply_limits_error(c.supply); *e) bad(e);
  if (c.cycle_ns < 1'000'000 || c.cycle_ns > 100'000'000 || c.cycle_ns % 1'000'000 != 0)
    bad("cycle_ns must be a whole number of milliseconds, 1..100 (0x60C2 is written in ms)");
  if (c.command_timeout_ns < c.cycle_ns) bad("command_timeout_ns must be >= one cycle");
  if (c.sdo_timeout_ns <= 0 || c.sdo_retries < 0) bad("sdo_timeout_ns > 0, sdo_retries >= 0");
  if (c.heartbeat_period_ms == 0) bad("heartbeat_period_ms must be > 0");
  if (c.heartbeat_timeout_ns <= static_cast<std::int64_t>(c.heartbeat_period_ms) * 1'000'000)
    bad("heartbeat_timeout_ns must exceed the heartbeat period");
  if (c.pdo_timeout_ns < 2 * c.cycle_ns) bad("pdo_timeout_ns must be >= two cycles");
  if (c.slow_pdo_divider < 1 || c.slow_pdo_divider > 240) bad("slow_pdo_divider must be 1..240");
  if (c.enable_timeout_ns <= 0 || c.max_fault_resets < 0)
    bad("enable_timeout_ns > 0, max_fault_resets >= 0");
}

std::vector<Epos4Driver::SdoStep> Epos4Driver::bring_up_script(const Epos4Config& c,
                                                               std::uint8_t node) {
  const std::uint32_t n = node;
  std::vector<SdoStep> s = {
      {true, 0x1018, 0x01, 0, 4},  // identity: vendor id
      {true, 0x1018, 0x02, 0, 4},  // identity: product code
      {false, 0x1017, 0x00, c.heartbeat_period_ms, 2},
      {false, 0x1006, 0x00, static_cast<std::uint32_t>(c.cycle_ns / 1000), 4},
      {false, 0x1005, 0x00, kSyncCobId, 4},  // consume SYNC at 0x080 (bit 30 clear: no producer)
      // Interpolation time period 0x60C2 = value x 10^index s: the cycle the CST mode expects.
      {false, 0x60C2, 0x01, static_cast<std::uint32_t>(c.cycle_ns / 1'000'000), 1},
      {false, 0x60C2, 0x02, static_cast<std::uint8_t>(-3), 1},
      {false, 0x6060, 0x00, static_cast<std::uint8_t>(kModeCyclicSyncTorque), 1},
      {true, 0x6076, 0x00, 0, 4},  // motor rated torque [mNm]: the unit of 0x6071 / 0x6077
      // RPDO1: controlword | target torque, applied at the next SYNC (transmission type 1).
      {false, 0x1400, 0x01, kPdoCobIdInvalid | (kRpdo1Base + n), 4},
      {false, 0x1600, 0x00, 0, 1},
      {false, 0x1600, 0x01, 0x60400010, 4},
      {false, 0x1600, 0x02, 0x60710010, 4},
      {false, 0x1600, 0x00, 2, 1},
      {false, 0x1400, 0x02, 1, 1},
      {false, 0x1400, 0x01, kRpdo1Base + n, 4},
      // RPDO2..4 off: nothing but RPDO1 may command the drive.
      {false, 0x1401, 0x01, kPdoCobIdInvalid | (kRpdo2Base + n), 4},
      {false, 0x1402, 0x01, kPdoCobIdInvalid | (kRpdo3Base + n), 4},
      {false, 0x1403, 0x01, kPdoCobIdInvalid | (kRpdo4Base + n), 4},
      // TPDO1: position actual | velocity actual, every SYNC.
      {false, 0x1800, 0x01, kPdoCobIdInvalid | (kTpdo1Base + n), 4},
      {false, 0x1A00, 0x00, 0, 1},
      {false, 0x1A00, 0x01, 0x60640020, 4},
      {false, 0x1A00, 0x02, 0x606C0020, 4},
      {false, 0x1A00, 0x00, 2, 1},
      {false, 0x1800, 0x02, 1, 1},
      {false, 0x1800, 0x01, kTpdo1Base + n, 4},
      // TPDO2: torque actual | statusword, every SYNC.
      {false, 0x1801, 0x01, kPdoCobIdInvalid | (kTpdo2Base + n), 4},
      {false, 0x1A01, 0x00, 0, 1},
      {false, 0x1A01, 0x01, 0x60770010, 4},
      {false, 0x1A01, 0x02, 0x60410010, 4},
      {false, 0x1A01, 0x00, 2, 1},
      {false, 0x1801, 0x02, 1, 1},
      {false, 0x1801, 0x01, kTpdo2Base + n, 4},
      // TPDO3: supply voltage | error code, every slow_pdo_divider SYNCs.
      {false, 0x1802, 0x01, kPdoCobIdInvalid | (kTpdo3Base + n), 4},
      {false, 0x1A02, 0x00, 0, 1},
      {false, 0x1A02, 0x01, 0x22000110, 4},
      {false, 0x1A02, 0x02, 0x603F0010, 4},
      {false, 0x1A02, 0x00, 2, 1},
      {false, 0x1802, 0x02, static_cast<std::uint32_t>(c.slow_pdo_divider), 1},
      {false, 0x1802, 0x01, kTpdo3Base + n, 4},
      {false, 0x1803, 0x01, kPdoCobIdInvalid | (kTpdo4Base + n), 4},
  };
  return s;
}

Epos4Driver::Epos4Driver(const Epos4Config& config)
    : config_(config), supply_(config.supply, "wheel") {
  validate(config_);
  for (int i = 0; i < 2; ++i) {
    motors_[i].node = config_.node_id[i];
    motors_[i].script = bring_up_script(config_, config_.node_id[i]);
  }
}

void Epos4Driver::fail(Phase p, const char* fmt, ...) noexcept {
  if (phase_ == Phase::kFault || phase_ == Phase::kFailed || phase_ == Phase::kIdentityMismatch) {
    return;  // keep the first reason
  }
  phase_ = p;
  va_list ap;
  va_start(ap, fmt);
  std::vsnprintf(error_, sizeof(error_), fmt, ap);
  va_end(ap);
}

void Epos4Driver::start(std::int64_t now_ns) noexcept {
  // A restart from operation (a reboot, a bring-up retry): the drives hold their last target
  // torque until told otherwise, and pre-operational stops them hearing PDOs. Zero torque and
  // shutdown go out first.
  stop_first_ = nmt_started_;
  for (Motor& m : motors_) {
    m.step = 0;
    m.sdo_pending = false;
    m.sdo_tries = 0;
    m.configured = false;
    m.heartbeat_seen = false;
    m.pdo_seen = false;
    m.pos_init = false;
    m.cia = Cia402State::kUnknown;
    m.statusword = 0;
    m.controlword = kCwDisableVoltage;
    m.fault_resets = 0;
    m.torque_sent_nm = 0.0;
  }
  phase_ = Phase::kIdentifying;
  phase_since_ns_ = now_ns;
  nmt_started_ = false;
  needs_bring_up_ = false;
  preop_sent_ = false;
  quick_stop_ = false;
  error_[0] = '\0';
  state_ = data::WheelState{};
}

bool Epos4Driver::set_command(const data::ActuatorTargets& cmd, std::int64_t now_ns) noexcept {
  bool ok = data::is_known(cmd.wheel_mode);
  for (double t : cmd.wheel_torque_nm) ok = ok && std::isfinite(t);
  ok = ok && std::isfinite(cmd.wheel_damping_nm_s_rad) && cmd.wheel_damping_nm_s_rad >= 0.0;
  if (!ok) {
    ++counters_.commands_rejected;
    return false;
  }
  if (cmd.wheel_mode == data::WheelMode::kTorque) {
    for (double t : cmd.wheel_torque_nm) {
      if (std::fabs(t) > config_.max_torque_nm) ++counters_.torque_clamped;
    }
  }
  command_ = cmd;
  watchdog_.accept(now_ns);
  return true;
}

void Epos4Driver::quick_stop() noexcept { quick_stop_ = true; }

void Epos4Driver::enable_after_stop() noexcept {
  if (!quick_stop_) return;
  quick_stop_ = false;
  // The drives went through quick stop: bring them back through the state machine.
  if (phase_ == Phase::kOperational) phase_ = Phase::kEnabling;
  phase_since_ns_ = -1;  // restarted at the next step()
}

void Epos4Driver::fault_reset(std::int64_t now_ns) noexcept {
  if (phase_ != Phase::kFault) return;
  if (!nmt_started_ || needs_bring_up_) {
    start(now_ns);
    return;
  }
  for (Motor& m : motors_) m.fault_resets = 0;
  error_[0] = '\0';
  phase_ = Phase::kEnabling;
  phase_since_ns_ = now_ns;
}

void Epos4Driver::on_frame(const can::StampedFrame& sf) noexcept {
  const can::Frame& f = sf.frame;
  if (f.extended || f.rtr) return;
  for (int i = 0; i < 2; ++i) {
    Motor& m = motors_[i];
    const std::uint32_t n = m.node;
    if (f.id == kSdoTxBase + n) {
      handle_sdo_reply(m, f);
    } else if (f.id == kHeartbeatBase + n && f.len >= 1) {
      ++counters_.heartbeats;
      m.heartbeat_seen = true;
      m.last_heartbeat_ns = sf.stamp_ns;
      if (f.data[0] == static_cast<std::uint8_t>(NmtState::kBootUp)) {
        // The node (re)booted: it lost its configuration.
        if (nmt_started_) {
          fail(Phase::kFault, "node %u rebooted (boot-up message)", static_cast<unsigned>(n));
          needs_bring_up_ = true;  // its configuration is gone: fault_reset() redoes the bring-up
          state_.drive_state[i] = data::DriveState::kOffline;
        } else if (m.step > 0 && (phase_ == Phase::kIdentifying || phase_ == Phase::kConfiguring)) {
          start(sf.stamp_ns);
        }
      }
    } else if (f.id == kTpdo1Base + n && f.len >= 8) {
      const std::int32_t raw =
          static_cast<std::int32_t>(f.data[0] | (f.data[1] << 8) | (f.data[2] << 16) |
                                    (static_cast<std::uint32_t>(f.data[3]) << 24));
      const std::int32_t vel =
          static_cast<std::int32_t>(f.data[4] | (f.data[5] << 8) | (f.data[6] << 16) |
                                    (static_cast<std::uint32_t>(f.data[7]) << 24));
      if (!m.pos_init) {
        m.unwrapped_pos = raw;
        m.pos_init = true;
      } else {
        // Modular difference: the 32-bit counter may wrap, the unwrapped position does not.
        m.unwrapped_pos += static_cast<std::int32_t>(static_cast<std::uint32_t>(raw) -
                                                     static_cast<std::uint32_t>(m.last_raw_pos));
      }
      m.last_raw_pos = raw;
      const double dir = config_.direction[i];
      state_.position_rad[i] =
          dir * static_cast<double>(m.unwrapped_pos) / config_.increments_per_rev * 2.0 * M_PI;
      state_.velocity_rad_s[i] = dir * vel * config_.velocity_unit_rad_s;
      state_.header.stamp_ns = sf.stamp_ns;
      m.last_pdo_ns = sf.stamp_ns;
      m.pdo_seen = true;
    } else if (f.id == kTpdo2Base + n && f.len >= 4) {
      const auto permille = static_cast<std::int16_t>(f.data[0] | (f.data[1] << 8));
      m.statusword = static_cast<std::uint16_t>(f.data[2] | (f.data[3] << 8));
      m.cia = decode_statusword(m.statusword);
      state_.torque_nm[i] = config_.direction[i] * permille * m.rated_torque_nm / 1000.0;
      state_.statusword[i] = m.statusword;
      state_.drive_state[i] = drive_state_of(m.cia);
    } else if (f.id == kTpdo3Base + n && f.len >= 4) {
      const double v = 0.1 * static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
      state_.bus_voltage_v[i] = v;
      state_.error_code[i] = static_cast<std::uint16_t>(f.data[2] | (f.data[3] << 8));
      supply_.add(i, v, sf.stamp_ns);
    } else if (f.id == kEmcyBase + n && f.len >= 2) {
      ++counters_.emergencies;
      state_.error_code[i] = static_cast<std::uint16_t>(f.data[0] | (f.data[1] << 8));
    }
  }
}

void Epos4Driver::handle_sdo_reply(Motor& m, const can::Frame& f) noexcept {
  if (!m.sdo_pending || m.step >= m.script.size()) return;
  const SdoStep& s = m.script[m.step];
  const SdoMessage r = parse_sdo(f, false);
  if (r.index != s.index || r.sub != s.sub) return;  // a late reply to an earlier try
  const unsigned node = m.node;
  if (r.kind == SdoMessage::Kind::kAbort) {
    fail(Phase::kFailed, "node %u: SDO abort 0x%08X on %04X:%02X", node,
         static_cast<unsigned>(r.value), s.index, s.sub);
    return;
  }
  if (s.upload) {
    if (r.kind != SdoMessage::Kind::kUploadReply) return;
    if (s.index == 0x1018 && s.sub == 0x01 && r.value != config_.vendor_id) {
      fail(Phase::kIdentityMismatch, "node %u: vendor id 0x%08X, expected 0x%08X", node,
           static_cast<unsigned>(r.value), static_cast<unsigned>(config_.vendor_id));
      return;
    }
    if (s.index == 0x1018 && s.sub == 0x02 &&
        (r.value & config_.product_code_mask) !=
            (config_.product_code & config_.product_code_mask)) {
      fail(Phase::kIdentityMismatch, "node %u: product code 0x%08X, expected 0x%08X (mask 0x%08X)",
           node, static_cast<unsigned>(r.value), static_cast<unsigned>(config_.product_code),
           static_cast<unsigned>(config_.product_code_mask));
      return;
    }
    if (s.index == 0x6076) {
      if (r.value == 0 || r.value > 100000) {
        fail(Phase::kFailed, "node %u: motor rated torque 0x6076 = %u mNm is not plausible", node,
             static_cast<unsigned>(r.value));
        return;
      }
      m.rated_torque_nm = r.value / 1000.0;
    }
  } else if (r.kind != SdoMessage::Kind::kDownloadAck) {
    return;
  }
  m.sdo_pending = false;
  ++m.step;
  if (m.step == m.script.size()) m.configured = true;
}

void Epos4Driver::progress_sdo(Motor& m, std::int64_t now_ns, can::OutQueue& out) noexcept {
  const std::size_t limit = phase_ == Phase::kIdentifying ? 2 : m.script.size();
  if (m.step >= limit) return;
  const SdoStep& s = m.script[m.step];
  if (m.sdo_pending) {
    if (now_ns - m.sdo_sent_ns < config_.sdo_timeout_ns) return;
    ++counters_.sdo_timeouts;
    if (m.sdo_tries > config_.sdo_retries) {
      fail(Phase::kFailed, "node %u: no SDO answer for %04X:%02X", static_cast<unsigned>(m.node),
           s.index, s.sub);
      return;
    }
  }
  out.push(s.upload ? sdo_upload_request(m.node, s.index, s.sub)
                    : sdo_download(m.node, s.index, s.sub, s.value, s.size));
  m.sdo_tries = m.sdo_pending ? m.sdo_tries + 1 : 1;
  m.sdo_pending = true;
  m.sdo_sent_ns = now_ns;
}

void Epos4Driver::check_liveness(std::int64_t now_ns) noexcept {
  for (int i = 0; i < 2; ++i) {
    Motor& m = motors_[i];
    const unsigned n = m.node;
    const std::int64_t hb_ref = m.heartbeat_seen ? m.last_heartbeat_ns : phase_since_ns_;
    bool offline = false;
    if (now_ns - hb_ref > config_.heartbeat_timeout_ns) {
      fail(Phase::kFault, "node %u: no heartbeat for %lld ms", n,
           static_cast<long long>((now_ns - hb_ref) / 1'000'000));
      offline = true;
    }
    if (phase_ == Phase::kOperational && now_ns - m.last_pdo_ns > config_.pdo_timeout_ns) {
      fail(Phase::kFault, "node %u: no TPDO for %lld ms", n,
           static_cast<long long>((now_ns - m.last_pdo_ns) / 1'000'000));
      offline = true;
    }
    if (offline) state_.drive_state[i] = data::DriveState::kOffline;
    if (m.cia == Cia402State::kFault || m.cia == Cia402State::kFaultReactionActive) {
      if (phase_ == Phase::kOperational) {
        fail(Phase::kFault, "node %u: drive fault, error code 0x%04X", n, state_.error_code[i]);
      }
    } else if (phase_ == Phase::kOperational && !quick_stop_ &&
               m.cia != Cia402State::kOperationEnabled) {
      fail(Phase::kFault, "node %u: drive left operation enabled (%s)", n, to_string(m.cia));
    }
  }
}

std::int16_t Epos4Driver::torque_to_permille(const Motor& m, double torque_nm, int idx) noexcept {
  if (!(m.rated_torque_nm > 0)) return 0;
  double t = torque_nm;
  if (t > config_.max_torque_nm) t = config_.max_torque_nm;
  if (t < -config_.max_torque_nm) t = -config_.max_torque_nm;
  double pm = std::round(config_.direction[idx] * t / m.rated_torque_nm * 1000.0);
  if (pm > 32767) pm = 32767;
  if (pm < -32768) pm = -32768;
  return static_cast<std::int16_t>(pm);
}

void Epos4Driver::emit_cyclic(std::int64_t now_ns, can::OutQueue& out) noexcept {
  const bool fresh = watchdog_.check(now_ns, config_.command_timeout_ns);
  if (watchdog_.tripped() && phase_ == Phase::kOperational) ++counters_.watchdog_trips;
  for (int i = 0; i < 2; ++i) {
    Motor& m = motors_[i];
    double torque = 0.0;
    std::uint16_t cw = kCwShutdown;
    if (phase_ == Phase::kOperational || phase_ == Phase::kEnabling) {
      if (quick_stop_) {
        cw = kCwQuickStop;
      } else if (m.cia == Cia402State::kFault) {
        // Fault reset acts on a rising edge of bit 7: alternate 0x00 and 0x80.
        if (m.controlword == kCwFaultReset) {
          cw = kCwDisableVoltage;
        } else {
          cw = kCwFaultReset;
          if (phase_ == Phase::kEnabling && ++m.fault_resets > config_.max_fault_resets) {
            fail(Phase::kFailed, "node %u: fault persists after %d resets (error 0x%04X)",
                 static_cast<unsigned>(m.node), config_.max_fault_resets, state_.error_code[i]);
            cw = kCwDisableVoltage;
          }
        }
      } else {
        cw = controlword_towards_enabled(m.cia);
      }
      if (phase_ == Phase::kOperational && fresh && !quick_stop_) {
        switch (command_.wheel_mode) {
          case data::WheelMode::kTorque:
            torque = command_.wheel_torque_nm[i];
            break;
          case data::WheelMode::kDamping:
            torque = -command_.wheel_damping_nm_s_rad * state_.velocity_rad_s[i];
            break;
          case data::WheelMode::kDisabled:
            torque = 0.0;
            break;
        }
        if (!std::isfinite(torque)) torque = 0.0;
      }
    }
    const std::int16_t pm = torque_to_permille(m, torque, i);
    m.torque_sent_nm = config_.direction[i] * pm * m.rated_torque_nm / 1000.0;
    m.controlword = cw;
    out.push(
        can::make_frame(kRpdo1Base + m.node,
                        {static_cast<std::uint8_t>(cw & 0xFF), static_cast<std::uint8_t>(cw >> 8),
                         static_cast<std::uint8_t>(pm & 0xFF),
                         static_cast<std::uint8_t>((static_cast<std::uint16_t>(pm) >> 8) & 0xFF)}));
  }
  out.push(sync_frame());
}

void Epos4Driver::step(std::int64_t now_ns, can::OutQueue& out) noexcept {
  ++counters_.cycles;
  if (phase_since_ns_ < 0) phase_since_ns_ = now_ns;
  switch (phase_) {
    case Phase::kIdle:
    case Phase::kStopped:
    case Phase::kIdentityMismatch:
      return;
    case Phase::kIdentifying:
    case Phase::kConfiguring: {
      if (!preop_sent_) {
        if (stop_first_) {
          for (const Motor& m : motors_)
            out.push(can::make_frame(kRpdo1Base + m.node, {0x06, 0x00, 0x00, 0x00}));
          out.push(sync_frame());
          stop_first_ = false;
        }
        for (const Motor& m : motors_)
          out.push(nmt_frame(NmtCommand::kEnterPreOperational, m.node));
        preop_sent_ = true;
        return;
      }
      for (Motor& m : motors_) progress_sdo(m, now_ns, out);
      if (phase_ == Phase::kIdentifying && motors_[0].step >= 2 && motors_[1].step >= 2) {
        phase_ = Phase::kConfiguring;
        for (Motor& m : motors_) progress_sdo(m, now_ns, out);
      }
      if (phase_ == Phase::kConfiguring && motors_[0].configured && motors_[1].configured) {
        for (const Motor& m : motors_) out.push(nmt_frame(NmtCommand::kStart, m.node));
        nmt_started_ = true;
        phase_ = Phase::kEnabling;
        phase_since_ns_ = now_ns;
      }
      return;
    }
    case Phase::kEnabling:
      check_liveness(now_ns);
      if (phase_ == Phase::kEnabling) {
        if (motors_[0].cia == Cia402State::kOperationEnabled &&
            motors_[1].cia == Cia402State::kOperationEnabled && !quick_stop_) {
          phase_ = Phase::kOperational;
        } else if (now_ns - phase_since_ns_ > config_.enable_timeout_ns) {
          fail(Phase::kFailed, "CiA 402 enable timed out (left: %s, right: %s)",
               to_string(motors_[0].cia), to_string(motors_[1].cia));
        }
      }
      break;
    case Phase::kOperational:
      check_liveness(now_ns);
      break;
    case Phase::kFault:
    case Phase::kFailed:
      break;
  }
  // Once the nodes are operational, SYNC and RPDOs never stop: a drive left without them would
  // keep applying its last torque target. In fault/failed phases they carry zero torque, 0x06.
  if (nmt_started_) emit_cyclic(now_ns, out);
}

void Epos4Driver::shutdown(can::OutQueue& out) noexcept {
  if (nmt_started_) {
    for (Motor& m : motors_) {
      m.controlword = kCwShutdown;
      m.torque_sent_nm = 0.0;
      out.push(can::make_frame(kRpdo1Base + m.node, {0x06, 0x00, 0x00, 0x00}));
    }
    out.push(sync_frame());
  }
  for (const Motor& m : motors_) out.push(nmt_frame(NmtCommand::kEnterPreOperational, m.node));
  nmt_started_ = false;
  phase_ = Phase::kStopped;
}

}  // namespace ascento::hardware::wheels
