#include "ascento/hardware/hips/hip_emulator.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::hardware::hips {

void HipEmulator::on_frame(const can::Frame& f, can::OutQueue& out) noexcept {
  if (silent_ || f.extended) return;
  const std::uint32_t a = c_.actuator_id;
  if (f.id == SeaCanProtocol::kCommandBase + a && f.len >= 1) {
    switch (f.data[0]) {
      case SeaCanProtocol::kCmdIdentify:
        out.push(SeaCanProtocol::identity_frame(c_.actuator_id, c_.identity));
        break;
      case SeaCanProtocol::kCmdEnable:
        state_ = ActuatorState::kEnabled;
        error_ = 0;
        break;
      case SeaCanProtocol::kCmdDisable:
        state_ = ActuatorState::kDisabled;
        mode_ = data::HipMode::kDisabled;
        break;
      default:
        break;
    }
  } else if (f.id == SeaCanProtocol::kGainsBase + a && f.len == 5) {
    gains_.kp_nm_rad = (f.data[0] | (f.data[1] << 8)) * 1e-2;
    gains_.kd_nm_s_rad = (f.data[2] | (f.data[3] << 8)) * 1e-3;
    gains_.generation = f.data[4];
  } else if (f.id == SeaCanProtocol::kSetpointBase + a && f.len == 8) {
    ++setpoints_;
    const auto mode = static_cast<data::HipMode>(f.data[0]);
    if (f.data[0] > 4) return;
    if (state_ == ActuatorState::kEnabled) {
      if (f.data[7] != gains_.generation && mode != data::HipMode::kDisabled &&
          mode != data::HipMode::kTorque) {
        ++mismatches_;
        mode_ = data::HipMode::kDamping;  // never run new targets with stale gains
        sp_ = HipSetpoint{};
      } else {
        mode_ = mode;
        sp_.mode = mode;
        sp_.position_rad = static_cast<std::int16_t>(f.data[1] | (f.data[2] << 8)) * 1e-4;
        sp_.velocity_rad_s = static_cast<std::int16_t>(f.data[3] | (f.data[4] << 8)) * 1e-3;
        sp_.torque_ff_nm = static_cast<std::int16_t>(f.data[5] | (f.data[6] << 8)) * 1e-2;
      }
    }
    out.push(SeaCanProtocol::feedback_frame(c_.actuator_id, q_, v_, tau_, mode_, state_,
                                            gains_.generation));
  }
}

void HipEmulator::poll(std::int64_t now_ns, can::OutQueue& out) noexcept {
  if (last_ns_ < 0) last_ns_ = now_ns;
  const double dt_total = std::min(0.05, (now_ns - last_ns_) * 1e-9);
  last_ns_ = now_ns;
  const int n = std::max(1, static_cast<int>(dt_total / 1e-4));
  const double dt = dt_total / n;
  for (int k = 0; k < n && dt > 0; ++k) {
    double tau = 0.0;
    if (state_ == ActuatorState::kEnabled) {
      switch (mode_) {
        case data::HipMode::kDisabled:
          tau = 0;
          break;
        case data::HipMode::kTorque:
          tau = sp_.torque_ff_nm;
          break;
        case data::HipMode::kPosition:
        case data::HipMode::kImpedance:
          tau = gains_.kp_nm_rad * (sp_.position_rad - q_) +
                gains_.kd_nm_s_rad * (sp_.velocity_rad_s - v_) + sp_.torque_ff_nm;
          break;
        case data::HipMode::kDamping:
          tau = -gains_.kd_nm_s_rad * v_;
          break;
      }
    }
    tau = std::clamp(tau, -c_.max_torque_nm, c_.max_torque_nm);
    tau_ = tau;
    double ext = -c_.friction_nm_s_rad * v_;
    if (q_ > c_.raw_max_rad) ext += -5000.0 * (q_ - c_.raw_max_rad) - 50.0 * v_;
    if (q_ < c_.raw_min_rad) ext += -5000.0 * (q_ - c_.raw_min_rad) - 50.0 * v_;
    v_ += dt * (tau + ext) / c_.inertia_kg_m2;
    q_ += dt * v_;
  }
  if (!silent_ && now_ns - last_status_ns_ >= 100'000'000) {
    last_status_ns_ = now_ns;
    out.push(SeaCanProtocol::status_frame(c_.actuator_id, error_, c_.bus_voltage_v, 35.0));
  }
}

}  // namespace ascento::hardware::hips
