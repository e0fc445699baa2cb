// The hip actuator protocol layer. The ANYdrive CAN protocol is not public, so the driver talks
// to its actuators through this interface; `SeaCanProtocol` is a documented protocol of our own
// (hardware/README.md, "Hip actuator frames") that the emulator implements. A real protocol
// drops in as another HipProtocol implementation, the driver above it unchanged.
//
// All quantities at this layer are in the actuator's own frame (output shaft, its sign, its
// encoder zero); the driver applies direction and zero offset.
#pragma once

#include <cstdint>

#include "ascento/data/actuator.hpp"
#include "ascento/hardware/can/frame.hpp"

namespace ascento::hardware::hips {

// Power state an actuator reports.
enum class ActuatorState : std::uint8_t { kDisabled = 0, kEnabled = 1, kFault = 2 };

struct HipSetpoint {
  data::HipMode mode = data::HipMode::kDisabled;
  double position_rad = 0.0;    // |x| <= 3.2767 (SeaCanProtocol range)
  double velocity_rad_s = 0.0;  // |x| <= 32.767
  double torque_ff_nm = 0.0;    // |x| <= 327.67
};

struct HipGains {
  double kp_nm_rad = 0.0;       // 0..655.35
  double kd_nm_s_rad = 0.0;     // 0..65.535
  std::uint8_t generation = 0;  // setpoints name the gain set they were computed for
};

struct HipIdentity {
  std::uint32_t vendor = 0;
  std::uint16_t product = 0;
  std::uint16_t firmware = 0;
};

// What one received frame carried.
struct HipMessage {
  enum class Kind : std::uint8_t { kNone, kIdentity, kFeedback, kStatus };
  Kind kind = Kind::kNone;
  std::uint8_t actuator = 0;  // actuator (node) id
  HipIdentity identity;
  // kFeedback
  double position_rad = 0.0, velocity_rad_s = 0.0, torque_nm = 0.0;
  data::HipMode mode = data::HipMode::kDisabled;
  ActuatorState state = ActuatorState::kDisabled;
  std::uint8_t gains_generation = 0;
  // kStatus
  std::uint16_t error_code = 0;
  double bus_voltage_v = 0.0;
  double temperature_c = 0.0;
};

class HipProtocol {
 public:
  virtual ~HipProtocol() = default;
  virtual void request_identity(std::uint8_t actuator, can::OutQueue& out) noexcept = 0;
  // Power stage on (enable) or off; enabling also clears a latched fault.
  virtual void set_enabled(std::uint8_t actuator, bool enable, can::OutQueue& out) noexcept = 0;
  virtual void send_gains(std::uint8_t actuator, const HipGains& g,
                          can::OutQueue& out) noexcept = 0;
  // One setpoint per actuator per cycle; the actuator answers each with feedback.
  virtual void send_setpoint(std::uint8_t actuator, const HipSetpoint& s,
                             std::uint8_t gains_generation, can::OutQueue& out) noexcept = 0;
  virtual HipMessage decode(const can::Frame& f) const noexcept = 0;
};

// SeaCanProtocol frames (standard ids, little-endian, id = actuator 1..31):
//   0x100+id host->drive setpoint, 8 B: [0] mode (data::HipMode), [1..2] position int16 [1e-4 rad],
//            [3..4] velocity int16 [1e-3 rad/s], [5..6] torque_ff int16 [1e-2 Nm],
//            [7] gains generation the setpoint was computed with (drive rejects a mismatch
//            and holds damping: a lost gains frame never runs new targets with old gains)
//   0x140+id host->drive gains, 5 B: [0..1] kp uint16 [1e-2 Nm/rad], [2..3] kd uint16
//            [1e-3 Nm s/rad], [4] generation
//   0x160+id host->drive command, 1 B: 0x01 identify, 0x02 enable (clears fault), 0x03 disable
//   0x180+id drive->host feedback (answers each setpoint), 8 B: [0..1] position int16 [1e-4 rad],
//            [2..3] velocity int16 [1e-3 rad/s], [4..5] torque int16 [1e-2 Nm],
//            [6] mode (low nibble) | state (high nibble), [7] gains generation in use
//   0x1C0+id drive->host status (10 Hz), 6 B: [0..1] error code, [2..3] bus voltage uint16
//            [1e-2 V], [4] temperature int8 [deg C], [5] reserved
//   0x1E0+id drive->host identity, 8 B: [0..3] vendor, [4..5] product, [6..7] firmware
class SeaCanProtocol : public HipProtocol {
 public:
  static constexpr std::uint32_t kSetpointBase = 0x100, kGainsBase = 0x140, kCommandBase = 0x160,
                                 kFeedbackBase = 0x180, kStatusBase = 0x1C0, kIdentityBase = 0x1E0;
  static constexpr std::uint8_t kCmdIdentify = 0x01, kCmdEnable = 0x02, kCmdDisable = 0x03;

  void request_identity(std::uint8_t actuator, can::OutQueue& out) noexcept override;
  void set_enabled(std::uint8_t actuator, bool enable, can::OutQueue& out) noexcept override;
  void send_gains(std::uint8_t actuator, const HipGains& g, can::OutQueue& out) noexcept override;
  void send_setpoint(std::uint8_t actuator, const HipSetpoint& s, std::uint8_t gains_generation,
                     can::OutQueue& out) noexcept override;
  HipMessage decode(const can::Frame& f) const noexcept override;

  // Device-side encoders (emulator).
  static can::Frame feedback_frame(std::uint8_t actuator, double position_rad,
                                   double velocity_rad_s, double torque_nm, data::HipMode mode,
                                   ActuatorState state, std::uint8_t gains_generation) noexcept;
  static can::Frame status_frame(std::uint8_t actuator, std::uint16_t error_code,
                                 double bus_voltage_v, double temperature_c) noexcept;
  static can::Frame identity_frame(std::uint8_t actuator, const HipIdentity& id) noexcept;
};

// Saturating fixed-point conversion: round(x / scale) clamped to the int16 range.
std::int16_t to_fixed16(double x, double scale) noexcept;

}  // namespace ascento::hardware::hips
