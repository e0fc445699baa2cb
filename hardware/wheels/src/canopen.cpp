#include "ascento/hardware/wheels/canopen.hpp"

#include <iterator>

namespace ascento::hardware::canopen {

namespace {
Frame sdo_frame(std::uint32_t id, std::uint8_t cmd, std::uint16_t index, std::uint8_t sub,
                std::uint32_t value) noexcept {
  Frame f;
  f.id = id;
  f.len = 8;  // SDO frames are always 8 bytes long (CiA 301), unused bytes zero
  f.data = {cmd,
            static_cast<std::uint8_t>(index & 0xFF),
            static_cast<std::uint8_t>(index >> 8),
            sub,
            static_cast<std::uint8_t>(value & 0xFF),
            static_cast<std::uint8_t>((value >> 8) & 0xFF),
            static_cast<std::uint8_t>((value >> 16) & 0xFF),
            static_cast<std::uint8_t>((value >> 24) & 0xFF)};
  return f;
}
std::uint32_t masked(std::uint32_t v, int size) noexcept {
  return size >= 4 ? v : (v & ((1u << (8 * size)) - 1u));
}
int clamp_size(int size) noexcept { return (size == 1 || size == 2 || size == 3) ? size : 4; }
}  // namespace

Frame nmt_frame(NmtCommand cmd, std::uint8_t node) noexcept {
  return can::make_frame(kNmtCobId, {static_cast<std::uint8_t>(cmd), node});
}

Frame sync_frame() noexcept { return can::make_frame(kSyncCobId, {}); }

Frame heartbeat_frame(std::uint8_t node, NmtState s) noexcept {
  return can::make_frame(kHeartbeatBase + node, {static_cast<std::uint8_t>(s)});
}

Frame sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                   int size) noexcept {
  size = clamp_size(size);
  const auto cmd = static_cast<std::uint8_t>(0x23 | ((4 - size) << 2));
  return sdo_frame(kSdoRxBase + node, cmd, index, sub, masked(value, size));
}

Frame sdo_upload_request(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept {
  return sdo_frame(kSdoRxBase + node, 0x40, index, sub, 0);
}

Frame sdo_download_ack(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept {
  return sdo_frame(kSdoTxBase + node, 0x60, index, sub, 0);
}

Frame sdo_upload_reply(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                       std::uint32_t value, int size) noexcept {
  size = clamp_size(size);
  const auto cmd = static_cast<std::uint8_t>(0x43 | ((4 - size) << 2));
  return sdo_frame(kSdoTxBase + node, cmd, index, sub, masked(value, size));
}

Frame sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                bool from_server) noexcept {
  return sdo_frame((from_server ? kSdoTxBase : kSdoRxBase) + node, 0x80, index, sub, code);
}

SdoMessage parse_sdo(const Frame& f, bool request) noexcept {
  SdoMessage m;
  if (f.len != 8 || f.rtr) return m;
  const std::uint8_t cmd = f.data[0];
  m.index = static_cast<std::uint16_t>(f.data[1] | (f.data[2] << 8));
  m.sub = f.data[3];
  const std::uint32_t raw = f.data[4] | (f.data[5] << 8) | (f.data[6] << 16) |
                            (static_cast<std::uint32_t>(f.data[7]) << 24);
  const int ccs = cmd >> 5;  // command specifier
  const bool expedited = (cmd & 0x02) != 0;
  const bool size_indicated = (cmd & 0x01) != 0;
  const int size = size_indicated ? 4 - ((cmd >> 2) & 0x03) : 0;
  if (cmd == 0x80) {
    m.kind = SdoMessage::Kind::kAbort;
    m.value = raw;
    return m;
  }
  if (request) {
    if (ccs == 1 && expedited) {
      m.kind = SdoMessage::Kind::kDownloadRequest;
      m.size = size;
      m.value = masked(raw, size == 0 ? 4 : size);
    } else if (ccs == 2 && (cmd & 0x1F) == 0) {
      m.kind = SdoMessage::Kind::kUploadRequest;
    }
  } else {
    if (cmd == 0x60) {
      m.kind = SdoMessage::Kind::kDownloadAck;
    } else if (ccs == 2 && expedited) {
      m.kind = SdoMessage::Kind::kUploadReply;
      m.size = size;
      m.value = masked(raw, size == 0 ? 4 : size);
    }
  }
  return m;
}

Cia402State decode_statusword(std::uint16_t sw) noexcept {
  if ((sw & 0x004F) == 0x0000) return Cia402State::kNotReadyToSwitchOn;
  if ((sw & 0x004F) == 0x0040) return Cia402State::kSwitchOnDisabled;
  if ((sw & 0x006F) == 0x0021) return Cia402State::kReadyToSwitchOn;
  if ((sw & 0x006F) == 0x0023) return Cia402State::kSwitchedOn;
  if ((sw & 0x006F) == 0x0027) return Cia402State::kOperationEnabled;
  if ((sw & 0x006F) == 0x0007) return Cia402State::kQuickStopActive;
  if ((sw & 0x004F) == 0x000F) return Cia402State::kFaultReactionActive;
  if ((sw & 0x004F) == 0x0008) return Cia402State::kFault;
  return Cia402State::kUnknown;
}

// What to_string returns, indexed by the enumerator (Cia402State::kNotReadyToSwitchOn = 0).
constexpr const char* kCia402StateNames[] = {"not ready to switch on",
                                             "switch on disabled",
                                             "ready to switch on",
                                             "switched on",
                                             "operation enabled",
                                             "quick stop active",
                                             "fault reaction active",
                                             "fault",
                                             "unknown"};
static_assert(std::size(kCia402StateNames) == static_cast<std::size_t>(Cia402State::kUnknown) + 1);

const char* to_string(Cia402State s) noexcept {
  const auto i = static_cast<std::size_t>(s);
  return i < std::size(kCia402StateNames) ? kCia402StateNames[i] : "?";
}

std::uint16_t controlword_towards_enabled(Cia402State s) noexcept {
  switch (s) {
    case Cia402State::kSwitchOnDisabled:
      return kCwShutdown;  // transition 2
    case Cia402State::kReadyToSwitchOn:
      return kCwSwitchOn;                 // transition 3
    case Cia402State::kSwitchedOn:        // transition 4
    case Cia402State::kOperationEnabled:  // stay
      return kCwEnableOperation;
    case Cia402State::kFault:
      return kCwFaultReset;  // transition 15
    // Quick stop: leave it through switch-on disabled (transition 12), which works for every
    // quick stop option code, where the direct return (transition 16) depends on it. Otherwise
    // (not ready, fault reaction): wait with the output off.
    default:
      return kCwDisableVoltage;
  }
}

}  // namespace ascento::hardware::canopen
