#include "ascento/hardware/wheels/epos4_emulator.hpp"

#include <cmath>

namespace ascento::hardware::wheels {

using namespace canopen;

Epos4Emulator::Epos4Emulator(const Epos4EmulatorConfig& c) : config_(c) {
  const std::uint32_t n = c.node_id;
  define(0x1000, 0, 0x00020192, 4, false);  // device type: CiA 402 drive
  define(0x1005, 0, 0x80, 4, true);         // COB-ID SYNC
  define(0x1006, 0, 0, 4, true);            // communication cycle period [us]
  define(0x1017, 0, 0, 2, true);            // producer heartbeat time [ms]
  define(0x1018, 0, 4, 1, false);
  define(0x1018, 1, c.vendor_id, 4, false);
  define(0x1018, 2, c.product_code, 4, false);
  define(0x1018, 3, 0x01700000, 4, false);
  define(0x1018, 4, 0x12345678, 4, false);
  // PDOs: the device powers up with its own default mappings, which the driver replaces.
  const std::uint32_t rpdo_base[4] = {kRpdo1Base, kRpdo2Base, kRpdo3Base, kRpdo4Base};
  const std::uint32_t tpdo_base[4] = {kTpdo1Base, kTpdo2Base, kTpdo3Base, kTpdo4Base};
  for (int p = 0; p < 4; ++p) {
    define(static_cast<std::uint16_t>(0x1400 + p), 1, rpdo_base[p] + n, 4, true);
    define(static_cast<std::uint16_t>(0x1400 + p), 2, 0xFF, 1, true);
    define(static_cast<std::uint16_t>(0x1800 + p), 1, tpdo_base[p] + n, 4, true);
    define(static_cast<std::uint16_t>(0x1800 + p), 2, 0xFF, 1, true);
    define(static_cast<std::uint16_t>(0x1600 + p), 0, 1, 1, true);
    define(static_cast<std::uint16_t>(0x1A00 + p), 0, 1, 1, true);
    for (std::uint8_t s = 1; s <= 8; ++s) {
      define(static_cast<std::uint16_t>(0x1600 + p), s, s == 1 ? 0x60400010 : 0, 4, true);
      define(static_cast<std::uint16_t>(0x1A00 + p), s, s == 1 ? 0x60410010 : 0, 4, true);
    }
  }
  define(0x2200, 1, 0, 2, false);    // power supply voltage [0.1 V]
  define(0x603F, 0, 0, 2, false);    // error code
  define(0x6040, 0, 0, 2, true);     // controlword
  define(0x6041, 0, 0, 2, false);    // statusword
  define(0x6060, 0, 0xFF, 1, true);  // modes of operation (-1: none chosen yet)
  define(0x6061, 0, 0xFF, 1, false);
  define(0x6064, 0, 0, 4, false);  // position actual [inc]
  define(0x606C, 0, 0, 4, false);  // velocity actual [rpm]
  define(0x6071, 0, 0, 2, true);   // target torque [per mille of rated]
  define(0x60C2, 0, 2, 1, false);  // interpolation time period: value x 10^index s
  define(0x60C2, 1, 1, 1, true);
  define(0x60C2, 2, 0xFD, 1, true);
  define(0x6076, 0, c.rated_torque_mnm, 4, true);
  define(0x6077, 0, 0, 2, false);  // torque actual [per mille of rated]
}

void Epos4Emulator::define(std::uint16_t i, std::uint8_t s, std::uint32_t v, std::uint8_t size,
                           bool w) {
  od_[key(i, s)] = Entry{v, size, w};
}

std::uint32_t Epos4Emulator::object(std::uint16_t index, std::uint8_t sub) const noexcept {
  auto it = od_.find(key(index, sub));
  return it == od_.end() ? 0 : it->second.value;
}

void Epos4Emulator::set(std::uint16_t i, std::uint8_t s, std::uint32_t v) noexcept {
  auto it = od_.find(key(i, s));
  if (it != od_.end()) it->second.value = v;
}

std::uint16_t Epos4Emulator::statusword() const noexcept {
  switch (st_) {
    case St::kSwitchOnDisabled:
      return 0x0240;
    case St::kReady:
      return 0x0231;
    case St::kSwitchedOn:
      return 0x0233;
    case St::kEnabled:
      return 0x0237;
    case St::kQuickStop:
      return 0x0217;
    case St::kFault:
      return 0x0218;
  }
  return 0;
}

std::int8_t Epos4Emulator::mode_of_operation() const noexcept {
  return static_cast<std::int8_t>(object(0x6060, 0) & 0xFF);
}

std::int16_t Epos4Emulator::target_torque_permille() const noexcept {
  return static_cast<std::int16_t>(object(0x6071, 0) & 0xFFFF);
}

void Epos4Emulator::power_on(std::int64_t now_ns, can::OutQueue& out) noexcept {
  nmt_ = NmtState::kPreOperational;
  last_heartbeat_ns_ = now_ns;
  if (!silent_) out.push(heartbeat_frame(config_.node_id, NmtState::kBootUp));
}

void Epos4Emulator::poll(std::int64_t now_ns, can::OutQueue& out) noexcept {
  const std::uint32_t period_ms = object(0x1017, 0);
  if (period_ms == 0 || silent_ || nmt_ == NmtState::kBootUp) return;
  if (now_ns - last_heartbeat_ns_ >= static_cast<std::int64_t>(period_ms) * 1'000'000) {
    last_heartbeat_ns_ = now_ns;
    out.push(heartbeat_frame(config_.node_id, nmt_));
  }
}

void Epos4Emulator::inject_fault(std::uint16_t error_code, can::OutQueue& out) noexcept {
  st_ = St::kFault;
  set(0x603F, 0, error_code);
  out.push(can::make_frame(kEmcyBase + config_.node_id,
                           {static_cast<std::uint8_t>(error_code & 0xFF),
                            static_cast<std::uint8_t>(error_code >> 8), 0x01, 0, 0, 0, 0, 0}));
}

void Epos4Emulator::on_frame(const can::Frame& f, std::int64_t now_ns,
                             can::OutQueue& out) noexcept {
  if (silent_ || f.extended || f.rtr) return;
  const std::uint32_t n = config_.node_id;
  if (f.id == kNmtCobId && f.len >= 2 && (f.data[1] == 0 || f.data[1] == n)) {
    switch (static_cast<NmtCommand>(f.data[0])) {
      case NmtCommand::kStart:
        nmt_ = NmtState::kOperational;
        break;
      case NmtCommand::kStop:
        nmt_ = NmtState::kStopped;
        break;
      case NmtCommand::kEnterPreOperational:
        nmt_ = NmtState::kPreOperational;
        break;
      case NmtCommand::kResetNode:
      case NmtCommand::kResetCommunication:
        nmt_ = NmtState::kPreOperational;
        out.push(heartbeat_frame(config_.node_id, NmtState::kBootUp));
        break;
    }
    // Leaving operational stops the drive (CiA 402 abort connection: disable the output stage).
    if (nmt_ != NmtState::kOperational && st_ == St::kEnabled) st_ = St::kSwitchOnDisabled;
    return;
  }
  if (f.id == kSdoRxBase + n && nmt_ != NmtState::kStopped) {
    handle_sdo(f, out);
    return;
  }
  if (nmt_ != NmtState::kOperational) return;
  if (f.id == kSyncCobId && f.len == 0) {
    on_sync(now_ns, out);
    return;
  }
  for (int p = 0; p < 4; ++p) {
    const std::uint32_t cob = object(static_cast<std::uint16_t>(0x1400 + p), 1);
    if ((cob & kPdoCobIdInvalid) == 0 && f.id == (cob & 0x7FF)) {
      rpdo_pending_[p] = true;
      for (int b = 0; b < 8; ++b) rpdo_buf_[p][b] = f.data[b];
    }
  }
}

std::uint32_t Epos4Emulator::write_check(std::uint16_t i, std::uint8_t s,
                                         std::uint32_t v) const noexcept {
  // Mapping objects are writable only while their PDO is disabled (CiA 301 7.4.8).
  if ((i >= 0x1600 && i <= 0x1603) || (i >= 0x1A00 && i <= 0x1A03)) {
    const std::uint16_t comm = static_cast<std::uint16_t>(i - 0x200);
    if ((object(comm, 1) & kPdoCobIdInvalid) == 0) return kAbortDeviceState;
    if (s == 0) {
      // Enabling a mapping: every entry must be a known, mappable object, 8 bytes at most.
      // More than 8 entries is refused before they are walked (a sub-index is one byte).
      if (v > 8) return kAbortNotMappable;
      int bits = 0;
      for (std::uint32_t e = 1; e <= v; ++e) {
        const std::uint32_t m = object(i, static_cast<std::uint8_t>(e));
        const auto oi = static_cast<std::uint16_t>(m >> 16);
        const auto os = static_cast<std::uint8_t>((m >> 8) & 0xFF);
        auto it = od_.find(key(oi, os));
        if (it == od_.end() || it->second.size * 8 != static_cast<int>(m & 0xFF))
          return kAbortNotMappable;
        bits += m & 0xFF;
      }
      if (bits > 64) return kAbortNotMappable;
    }
  }
  if (i == 0x6060 && s == 0) {
    const auto mode = static_cast<std::int8_t>(v & 0xFF);
    if (mode != 10 && mode != 8 && mode != 9 && mode != 1 && mode != 3) return kAbortValueRange;
  }
  return 0;
}

void Epos4Emulator::handle_sdo(const can::Frame& f, can::OutQueue& out) noexcept {
  ++sdo_requests_;
  if (!config_.answer_sdo) return;
  const std::uint8_t n = config_.node_id;
  const SdoMessage m = parse_sdo(f, true);
  auto it = od_.find(key(m.index, m.sub));
  switch (m.kind) {
    case SdoMessage::Kind::kUploadRequest:
      if (it == od_.end()) {
        out.push(sdo_abort(n, m.index, m.sub, kAbortNoObject, true));
      } else {
        std::uint32_t v = it->second.value;
        if (m.index == 0x6041) v = statusword();
        if (m.index == 0x2200)
          v = static_cast<std::uint32_t>(std::lround(config_.supply_voltage_v * 10));
        out.push(sdo_upload_reply(n, m.index, m.sub, v, it->second.size));
      }
      break;
    case SdoMessage::Kind::kDownloadRequest: {
      if (it == od_.end()) {
        out.push(sdo_abort(n, m.index, m.sub, kAbortNoObject, true));
        break;
      }
      if (!it->second.writable) {
        out.push(sdo_abort(n, m.index, m.sub, kAbortReadOnly, true));
        break;
      }
      if (m.size != 0 && m.size != it->second.size) {
        out.push(sdo_abort(n, m.index, m.sub, kAbortLength, true));
        break;
      }
      if (const std::uint32_t abort = write_check(m.index, m.sub, m.value)) {
        out.push(sdo_abort(n, m.index, m.sub, abort, true));
        break;
      }
      it->second.value = m.value;
      if (m.index == 0x6040) apply_controlword(static_cast<std::uint16_t>(m.value));
      out.push(sdo_download_ack(n, m.index, m.sub));
      break;
    }
    default:
      out.push(sdo_abort(n, m.index, m.sub, kAbortBadCommand, true));
  }
}

void Epos4Emulator::apply_controlword(std::uint16_t cw) noexcept {
  const bool reset_edge = (cw & 0x80) && !(last_cw_ & 0x80);
  last_cw_ = cw;
  if (st_ == St::kFault) {
    if (reset_edge && !fault_persistent_) {
      st_ = St::kSwitchOnDisabled;
      set(0x603F, 0, 0);
    }
    return;
  }
  const bool shutdown = (cw & 0x87) == 0x06;
  const bool switch_on = (cw & 0x8F) == 0x07;
  const bool enable = (cw & 0x8F) == 0x0F;
  const bool disable_voltage = (cw & 0x82) == 0x00;
  const bool quick_stop = (cw & 0x86) == 0x02;
  switch (st_) {
    case St::kSwitchOnDisabled:
      if (shutdown) st_ = St::kReady;
      break;
    case St::kReady:
      if (switch_on)
        st_ = St::kSwitchedOn;
      else if (disable_voltage || quick_stop)
        st_ = St::kSwitchOnDisabled;
      break;
    case St::kSwitchedOn:
      if (enable)
        st_ = St::kEnabled;
      else if (shutdown)
        st_ = St::kReady;
      else if (disable_voltage || quick_stop)
        st_ = St::kSwitchOnDisabled;
      break;
    case St::kEnabled:
      if (switch_on)
        st_ = St::kSwitchedOn;
      else if (shutdown)
        st_ = St::kReady;
      else if (disable_voltage)
        st_ = St::kSwitchOnDisabled;
      else if (quick_stop)
        st_ = St::kQuickStop;
      break;
    case St::kQuickStop:
      if (disable_voltage) st_ = St::kSwitchOnDisabled;
      break;
    case St::kFault:
      break;
  }
}

void Epos4Emulator::on_sync(std::int64_t now_ns, can::OutQueue& out) noexcept {
  ++syncs_;
  // RPDOs received since the last SYNC take effect now (synchronous transmission type).
  for (int p = 0; p < 4; ++p) {
    if (!rpdo_pending_[p]) continue;
    rpdo_pending_[p] = false;
    ++rpdos_applied_;
    const auto map = static_cast<std::uint16_t>(0x1600 + p);
    int bit = 0;
    for (std::uint8_t e = 1; e <= object(map, 0) && e <= 8; ++e) {
      const std::uint32_t m = object(map, e);
      const int bits = static_cast<int>(m & 0xFF);
      std::uint32_t v = 0;
      for (int b = 0; b < bits / 8 && bit / 8 + b < 8; ++b)
        v |= std::uint32_t{rpdo_buf_[p][bit / 8 + b]} << (8 * b);
      bit += bits;
      const auto oi = static_cast<std::uint16_t>(m >> 16);
      const auto os = static_cast<std::uint8_t>((m >> 8) & 0xFF);
      set(oi, os, v);
      if (oi == 0x6040) apply_controlword(static_cast<std::uint16_t>(v));
    }
  }
  // Motor model over the time since the previous SYNC.
  const double dt = last_sync_ns_ < 0 ? 0.0 : std::min(0.01, (now_ns - last_sync_ns_) * 1e-9);
  last_sync_ns_ = now_ns;
  const bool torque_on = st_ == St::kEnabled && mode_of_operation() == kModeCyclicSyncTorque;
  applied_torque_nm_ =
      torque_on ? target_torque_permille() * static_cast<double>(config_.rated_torque_mnm) * 1e-6
                : 0.0;
  velocity_ +=
      dt * (applied_torque_nm_ - config_.friction_nm_s_rad * velocity_) / config_.inertia_kg_m2;
  if (st_ == St::kQuickStop) velocity_ *= 0.5;  // quick stop ramp, fast
  position_ += dt * velocity_;
  set(0x6064, 0,
      static_cast<std::uint32_t>(static_cast<std::int32_t>(
          std::llround(position_ / (2 * M_PI) * config_.increments_per_rev))));
  set(0x606C, 0,
      static_cast<std::uint32_t>(
          static_cast<std::int32_t>(std::lround(velocity_ * 60.0 / (2 * M_PI)))));
  set(0x6077, 0,
      static_cast<std::uint16_t>(
          static_cast<std::int16_t>(torque_on ? target_torque_permille() : 0)));
  set(0x6041, 0, statusword());
  set(0x2200, 1, static_cast<std::uint32_t>(std::lround(config_.supply_voltage_v * 10)));
  for (int p = 0; p < 4; ++p) {
    const auto comm = static_cast<std::uint16_t>(0x1800 + p);
    const std::uint32_t cob = object(comm, 1);
    const std::uint32_t type = object(comm, 2);
    if ((cob & kPdoCobIdInvalid) || type == 0 || type > 240) continue;
    if (++sync_count_[p] % type != 0) continue;
    const auto map = static_cast<std::uint16_t>(0x1A00 + p);
    can::Frame tf;
    tf.id = cob & 0x7FF;
    int bit = 0;
    for (std::uint8_t e = 1; e <= object(map, 0) && e <= 8; ++e) {
      const std::uint32_t m = object(map, e);
      const int bits = static_cast<int>(m & 0xFF);
      const std::uint32_t v =
          object(static_cast<std::uint16_t>(m >> 16), static_cast<std::uint8_t>((m >> 8) & 0xFF));
      for (int b = 0; b < bits / 8 && bit / 8 + b < 8; ++b)
        tf.data[bit / 8 + b] = static_cast<std::uint8_t>(v >> (8 * b));
      bit += bits;
    }
    tf.len = static_cast<std::uint8_t>(bit / 8 > 8 ? 8 : bit / 8);
    out.push(tf);
  }
}

}  // namespace ascento::hardware::wheels
