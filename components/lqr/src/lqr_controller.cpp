#include "ascento/lqr/lqr_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <utility>

namespace ascento::lqr {

LqrController::LqrController(GainSchedule schedule, double torque_limit_nm)
    : schedule_(std::move(schedule)), limit_(torque_limit_nm) {
  if (!(limit_ > 0) || !std::isfinite(limit_)) {
    throw std::invalid_argument("LqrController: torque limit must be finite and > 0");
  }
  if (schedule_.points().size() < 2) {
    throw std::invalid_argument("LqrController: the gain schedule needs at least 2 heights");
  }
}

LqrOutput LqrController::update(const LqrInput& in) const noexcept {
  LqrOutput out;
  const bool finite = std::isfinite(in.theta_rad) && std::isfinite(in.theta_dot_rad_s) &&
                      std::isfinite(in.v_m_s) && std::isfinite(in.omega_rad_s) &&
                      std::isfinite(in.h_m) && std::isfinite(in.v_ref_m_s) &&
                      std::isfinite(in.omega_ref_rad_s) && std::isfinite(in.position_error_m) &&
                      std::isfinite(in.a_ref_m_s2);
  if (!finite) {
    out.status = LqrStatus::kNonFiniteInput;
    return out;
  }
  Matrix24 K;
  Eigen::Vector2d k_position;
  Eigen::Vector2d feedforward;
  double theta_eq = 0;
  schedule_.interpolate(in.h_m, K, k_position, feedforward, theta_eq);
  if (in.plain_gains) schedule_.interpolate_plain(in.h_m, K);
  const Eigen::Vector2d ff = feedforward * in.a_ref_m_s2;
  out.error_state = Vector4(in.theta_rad - theta_eq - ff(0), in.theta_dot_rad_s,
                            in.v_m_s - in.v_ref_m_s, in.omega_rad_s - in.omega_ref_rad_s);
  Eigen::Vector2d u = Eigen::Vector2d::Constant(ff(1)) - K * out.error_state;
  if (schedule_.has_integral() && !in.plain_gains) u -= k_position * in.position_error_m;
  if (!u.allFinite()) {
    out.status = LqrStatus::kNonFiniteOutput;
    out.error_state.setZero();
    return out;
  }
  // Balance before turning: the pitch/speed loop lives in the common mode of the two torques,
  // yaw in the difference. Clipping each wheel alone would shave the balancing torque of the
  // wheel that turns harder.
  double common = 0.5 * (u(0) + u(1));
  double diff = 0.5 * (u(1) - u(0));
  const double c_lim = std::clamp(common, -limit_, limit_);
  const double room = limit_ - std::abs(c_lim);
  const double d_lim = std::clamp(diff, -room, room);
  if (c_lim != common || d_lim != diff) out.status = LqrStatus::kSaturated;
  common = c_lim;
  diff = d_lim;
  out.wheel_torque_nm = {common - diff, common + diff};
  return out;
}

VelocityIntegrator::VelocityIntegrator(double limit_m) : limit_(limit_m) {
  if (!(limit_ > 0) || !std::isfinite(limit_)) {
    throw std::invalid_argument("VelocityIntegrator: limit must be finite and > 0");
  }
}

void VelocityIntegrator::update(double v_error, double dt, bool saturated) noexcept {
  if (!std::isfinite(v_error) || !std::isfinite(dt) || !(dt > 0)) return;
  const double next = std::clamp(p_ + dt * v_error, -limit_, limit_);
  // Saturated: the torque the integral asks for is not delivered, so charging it further would
  // only store an overshoot for later; discharging is always allowed.
  if (saturated && std::abs(next) > std::abs(p_)) return;
  p_ = next;
}

}  // namespace ascento::lqr
