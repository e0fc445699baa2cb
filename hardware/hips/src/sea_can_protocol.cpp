#include <cmath>

#include "ascento/hardware/hips/hip_protocol.hpp"

namespace ascento::hardware::hips {

namespace {
std::uint8_t lo(std::int32_t v) { return static_cast<std::uint8_t>(v & 0xFF); }
std::uint8_t hi(std::int32_t v) { return static_cast<std::uint8_t>((v >> 8) & 0xFF); }
std::int16_t s16(const can::Frame& f, int i) {
  return static_cast<std::int16_t>(f.data[i] | (f.data[i + 1] << 8));
}
std::uint16_t u16(const can::Frame& f, int i) {
  return static_cast<std::uint16_t>(f.data[i] | (f.data[i + 1] << 8));
}
std::uint16_t to_ufixed16(double x, double scale) {
  if (!(x > 0)) return 0;
  const double v = std::round(x / scale);
  return static_cast<std::uint16_t>(v > 65535 ? 65535 : v);
}
}  // namespace

std::int16_t to_fixed16(double x, double scale) noexcept {
  if (!std::isfinite(x)) return 0;
  double v = std::round(x / scale);
  if (v > 32767) v = 32767;
  if (v < -32768) v = -32768;
  return static_cast<std::int16_t>(v);
}

void SeaCanProtocol::request_identity(std::uint8_t a, can::OutQueue& out) noexcept {
  out.push(can::make_frame(kCommandBase + a, {kCmdIdentify}));
}

void SeaCanProtocol::set_enabled(std::uint8_t a, bool enable, can::OutQueue& out) noexcept {
  out.push(can::make_frame(kCommandBase + a, {enable ? kCmdEnable : kCmdDisable}));
}

void SeaCanProtocol::send_gains(std::uint8_t a, const HipGains& g, can::OutQueue& out) noexcept {
  const std::uint16_t kp = to_ufixed16(g.kp_nm_rad, 1e-2), kd = to_ufixed16(g.kd_nm_s_rad, 1e-3);
  out.push(can::make_frame(kGainsBase + a, {lo(kp), hi(kp), lo(kd), hi(kd), g.generation}));
}

void SeaCanProtocol::send_setpoint(std::uint8_t a, const HipSetpoint& s, std::uint8_t gen,
                                   can::OutQueue& out) noexcept {
  const std::int16_t p = to_fixed16(s.position_rad, 1e-4), v = to_fixed16(s.velocity_rad_s, 1e-3),
                     t = to_fixed16(s.torque_ff_nm, 1e-2);
  out.push(can::make_frame(kSetpointBase + a, {static_cast<std::uint8_t>(s.mode), lo(p), hi(p),
                                               lo(v), hi(v), lo(t), hi(t), gen}));
}

can::Frame SeaCanProtocol::feedback_frame(std::uint8_t a, double pos, double vel, double torque,
                                          data::HipMode mode, ActuatorState state,
                                          std::uint8_t gen) noexcept {
  const std::int16_t p = to_fixed16(pos, 1e-4), v = to_fixed16(vel, 1e-3),
                     t = to_fixed16(torque, 1e-2);
  return can::make_frame(kFeedbackBase + a,
                         {lo(p), hi(p), lo(v), hi(v), lo(t), hi(t),
                          static_cast<std::uint8_t>(static_cast<std::uint8_t>(mode) |
                                                    (static_cast<std::uint8_t>(state) << 4)),
                          gen});
}

can::Frame SeaCanProtocol::status_frame(std::uint8_t a, std::uint16_t error, double volts,
                                        double temp) noexcept {
  const std::uint16_t v = to_ufixed16(volts, 1e-2);
  const auto t = static_cast<std::int8_t>(std::lround(std::fmax(-128, std::fmin(127, temp))));
  return can::make_frame(kStatusBase + a,
                         {lo(error), hi(error), lo(v), hi(v), static_cast<std::uint8_t>(t), 0});
}

can::Frame SeaCanProtocol::identity_frame(std::uint8_t a, const HipIdentity& id) noexcept {
  return can::make_frame(
      kIdentityBase + a,
      {static_cast<std::uint8_t>(id.vendor), static_cast<std::uint8_t>(id.vendor >> 8),
       static_cast<std::uint8_t>(id.vendor >> 16), static_cast<std::uint8_t>(id.vendor >> 24),
       lo(id.product), hi(id.product), lo(id.firmware), hi(id.firmware)});
}

HipMessage SeaCanProtocol::decode(const can::Frame& f) const noexcept {
  HipMessage m;
  if (f.extended || f.rtr) return m;
  const std::uint32_t base = f.id & ~0x1Fu;
  m.actuator = static_cast<std::uint8_t>(f.id & 0x1F);
  if (base == kFeedbackBase && f.len == 8) {
    m.kind = HipMessage::Kind::kFeedback;
    m.position_rad = s16(f, 0) * 1e-4;
    m.velocity_rad_s = s16(f, 2) * 1e-3;
    m.torque_nm = s16(f, 4) * 1e-2;
    const std::uint8_t mode = f.data[6] & 0x0F, state = f.data[6] >> 4;
    if (!data::is_known(static_cast<data::HipMode>(mode)) || state > 2) {
      return HipMessage{};  // malformed: ignored
    }
    m.mode = static_cast<data::HipMode>(mode);
    m.state = static_cast<ActuatorState>(state);
    m.gains_generation = f.data[7];
  } else if (base == kStatusBase && f.len == 6) {
    m.kind = HipMessage::Kind::kStatus;
    m.error_code = u16(f, 0);
    m.bus_voltage_v = u16(f, 2) * 1e-2;
    m.temperature_c = static_cast<std::int8_t>(f.data[4]);
  } else if (base == kIdentityBase && f.len == 8) {
    m.kind = HipMessage::Kind::kIdentity;
    m.identity.vendor = f.data[0] | (f.data[1] << 8) | (f.data[2] << 16) |
                        (static_cast<std::uint32_t>(f.data[3]) << 24);
    m.identity.product = u16(f, 4);
    m.identity.firmware = u16(f, 6);
  }
  return m;
}

}  // namespace ascento::hardware::hips
