// CANopen (CiA 301) and drive profile (CiA 402) encodings: COB-IDs, NMT, SYNC, expedited SDO,
// heartbeat and the CiA 402 statusword/controlword. Pure functions, used by the EPOS4 driver
// (client side) and by the EPOS4 emulator (server side).
#pragma once

#include <cstdint>

#include "ascento/hardware/can/frame.hpp"

namespace ascento::hardware::canopen {

using can::Frame;

// Predefined connection set (CiA 301 7.3.5): function code + node id (1..127).
inline constexpr std::uint32_t kNmtCobId = 0x000;
inline constexpr std::uint32_t kSyncCobId = 0x080;
inline constexpr std::uint32_t kEmcyBase = 0x080;
inline constexpr std::uint32_t kTpdo1Base = 0x180;
inline constexpr std::uint32_t kRpdo1Base = 0x200;
inline constexpr std::uint32_t kTpdo2Base = 0x280;
inline constexpr std::uint32_t kRpdo2Base = 0x300;
inline constexpr std::uint32_t kTpdo3Base = 0x380;
inline constexpr std::uint32_t kRpdo3Base = 0x400;
inline constexpr std::uint32_t kTpdo4Base = 0x480;
inline constexpr std::uint32_t kRpdo4Base = 0x500;
inline constexpr std::uint32_t kSdoTxBase = 0x580;  // server -> client (responses)
inline constexpr std::uint32_t kSdoRxBase = 0x600;  // client -> server (requests)
inline constexpr std::uint32_t kHeartbeatBase = 0x700;
inline constexpr std::uint32_t kPdoCobIdInvalid = 0x80000000u;  // bit 31 of a PDO COB-ID entry

enum class NmtCommand : std::uint8_t {
  kStart = 0x01,
  kStop = 0x02,
  kEnterPreOperational = 0x80,
  kResetNode = 0x81,
  kResetCommunication = 0x82,
};

// NMT state byte of a heartbeat (boot-up message = 0x00).
enum class NmtState : std::uint8_t {
  kBootUp = 0x00,
  kStopped = 0x04,
  kOperational = 0x05,
  kPreOperational = 0x7F,
};

// NMT node control: id 0x000, [command, node] (node 0 addresses every node).
Frame nmt_frame(NmtCommand cmd, std::uint8_t node) noexcept;
// SYNC without counter: id 0x080, no data.
Frame sync_frame() noexcept;
Frame heartbeat_frame(std::uint8_t node, NmtState s) noexcept;

// Expedited SDO download (CiA 301 7.2.4.3.3): command 0x2F / 0x2B / 0x23 for 1 / 2 / 4 bytes
// (n = 4 - size, e = 1, s = 1), then index (little-endian), subindex, data (little-endian).
// `size` must be 1, 2 or 4 (anything else is treated as 4).
Frame sdo_download(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t value,
                   int size) noexcept;
// SDO upload request: command 0x40, index, subindex, zero data.
Frame sdo_upload_request(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept;

// Server-side replies.
Frame sdo_download_ack(std::uint8_t node, std::uint16_t index, std::uint8_t sub) noexcept;  // 0x60
// Expedited upload reply: 0x4F / 0x4B / 0x43 for 1 / 2 / 4 bytes.
Frame sdo_upload_reply(std::uint8_t node, std::uint16_t index, std::uint8_t sub,
                       std::uint32_t value, int size) noexcept;
Frame sdo_abort(std::uint8_t node, std::uint16_t index, std::uint8_t sub, std::uint32_t code,
                bool from_server) noexcept;  // 0x80

// SDO abort codes used here (CiA 301 table 22).
inline constexpr std::uint32_t kAbortTimeout = 0x05040000;
inline constexpr std::uint32_t kAbortBadCommand = 0x05040001;
inline constexpr std::uint32_t kAbortReadOnly = 0x06010002;
inline constexpr std::uint32_t kAbortNoObject = 0x06020000;
inline constexpr std::uint32_t kAbortNotMappable = 0x06040041;
inline constexpr std::uint32_t kAbortLength = 0x06070010;
inline constexpr std::uint32_t kAbortValueRange = 0x06090030;
inline constexpr std::uint32_t kAbortDeviceState = 0x08000022;

// A decoded SDO frame (either direction).
struct SdoMessage {
  enum class Kind : std::uint8_t {
    kDownloadRequest,  // 0x2F/0x2B/0x27/0x23 (and 0x22 with size unspecified)
    kDownloadAck,      // 0x60
    kUploadRequest,    // 0x40
    kUploadReply,      // 0x4F/0x4B/0x47/0x43 (and 0x42)
    kAbort,            // 0x80
    kUnsupported,      // segmented or block transfer, or malformed
  };
  Kind kind = Kind::kUnsupported;
  std::uint16_t index = 0;
  std::uint8_t sub = 0;
  std::uint32_t value = 0;  // data, or the abort code for kAbort
  int size = 0;             // bytes of data (1..4), 0 where not indicated
};
// `request` selects how to read the command byte: true for frames on 0x600+id.
SdoMessage parse_sdo(const Frame& f, bool request) noexcept;

// CiA 402 controlwords (0x6040) sent by the driver.
inline constexpr std::uint16_t kCwDisableVoltage = 0x0000;
inline constexpr std::uint16_t kCwQuickStop = 0x0002;
inline constexpr std::uint16_t kCwShutdown = 0x0006;
inline constexpr std::uint16_t kCwSwitchOn = 0x0007;  // also "disable operation"
inline constexpr std::uint16_t kCwEnableOperation = 0x000F;
inline constexpr std::uint16_t kCwFaultReset = 0x0080;  // acts on the rising edge of bit 7

// CiA 402 power state machine states, as decoded from the statusword (0x6041).
enum class Cia402State : std::uint8_t {
  kNotReadyToSwitchOn,   // xxxx xxxx x0xx 0000  (mask 0x004F == 0x0000)
  kSwitchOnDisabled,     // xxxx xxxx x1xx 0000  (mask 0x004F == 0x0040)
  kReadyToSwitchOn,      // xxxx xxxx x01x 0001  (mask 0x006F == 0x0021)
  kSwitchedOn,           // xxxx xxxx x01x 0011  (mask 0x006F == 0x0023)
  kOperationEnabled,     // xxxx xxxx x01x 0111  (mask 0x006F == 0x0027)
  kQuickStopActive,      // xxxx xxxx x00x 0111  (mask 0x006F == 0x0007)
  kFaultReactionActive,  // xxxx xxxx x0xx 1111  (mask 0x004F == 0x000F)
  kFault,                // xxxx xxxx x0xx 1000  (mask 0x004F == 0x0008)
  kUnknown,
};
Cia402State decode_statusword(std::uint16_t sw) noexcept;
const char* to_string(Cia402State s) noexcept;
// The controlword that moves a drive one step from `s` towards operation enabled.
std::uint16_t controlword_towards_enabled(Cia402State s) noexcept;

// Modes of operation (0x6060).
inline constexpr std::int8_t kModeCyclicSyncTorque = 10;

}  // namespace ascento::hardware::canopen
