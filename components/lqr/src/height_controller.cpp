#include "ascento/lqr/height_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ascento::lqr {

HeightController::HeightController(const model::LegKinematics& legs,
                                   const HeightControllerConfig& config, double load_per_leg_n)
    : legs_(legs), config_(config), load_n_(load_per_leg_n) {
  if (!(config_.height_rate_m_s > 0) || !(config_.hip_rate_rad_s > 0)) {
    throw std::invalid_argument("HeightController: rate limits must be > 0");
  }
  if (!(load_n_ >= 0) || !std::isfinite(load_n_)) {
    throw std::invalid_argument("HeightController: load per leg must be finite and >= 0");
  }
  reset(0.5 * (legs_.height_min() + legs_.height_max()));
}

void HeightController::reset(double height_m) noexcept {
  if (!std::isfinite(height_m)) height_m = 0.5 * (legs_.height_min() + legs_.height_max());
  h_ = std::clamp(height_m, legs_.height_min(), legs_.height_max());
  q_ = legs_.hip_angle_for_height(h_);
}

HipTargets HeightController::update(double h_ref, double dt) noexcept {
  HipTargets t;
  double qdot = 0;
  if (!std::isfinite(h_ref) || !std::isfinite(dt) || !(dt > 0)) {
    t.reference_valid = false;
  } else {
    const double goal = std::clamp(h_ref, legs_.height_min(), legs_.height_max());
    const double max_dh = config_.height_rate_m_s * dt;
    const double h_next = h_ + std::clamp(goal - h_, -max_dh, max_dh);
    // The hip rate limit bounds the step in joint space too: near the retracted end the linkage
    // ratio dh/dq is small, so a height rate alone could ask for a fast hip.
    const double q_goal = legs_.hip_angle_for_height(h_next);
    const double max_dq = config_.hip_rate_rad_s * dt;
    const double q_next = q_ + std::clamp(q_goal - q_, -max_dq, max_dq);
    qdot = (q_next - q_) / dt;
    q_ = q_next;
    h_ = (q_next == q_goal) ? h_next : legs_.height(q_next);
  }
  t.position_rad = {q_, q_};
  t.velocity_rad_s = {qdot, qdot};
  const double ff = legs_.hip_torque_for_vertical_force(q_, load_n_) - legs_.spring_hip_torque(q_);
  t.torque_ff_nm = {ff, ff};
  t.height_m = h_;
  return t;
}

}  // namespace ascento::lqr
