#include "ascento/lqr/height_controller.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "ascento/model/lean.hpp"

namespace ascento::lqr {

HeightController::HeightController(const model::LegKinematics& legs,
                                   const HeightControllerConfig& config, double load_per_leg_n,
                                   const RollConfig& roll)
    : legs_(legs),
      config_(config),
      load_n_(load_per_leg_n),
      roll_(roll),
      // Throws for a non-positive smoothing or rate.
      roll_filter_(ReferenceConfig{roll.smoothing_s, roll.rate_max_rad_s}) {
  if (!(config_.height_rate_m_s > 0) || !(config_.hip_rate_rad_s > 0)) {
    throw std::invalid_argument("HeightController: rate limits must be > 0");
  }
  if (!(load_n_ >= 0) || !std::isfinite(load_n_)) {
    throw std::invalid_argument("HeightController: load per leg must be finite and >= 0");
  }
  if (!(roll_.max_roll_rad >= 0) || !std::isfinite(roll_.max_roll_rad) ||
      !(roll_.track_width_m >= 0) || !std::isfinite(roll_.track_width_m) ||
      (roll_.max_roll_rad > 0 && !(roll_.track_width_m > 0))) {
    throw std::invalid_argument(
        "HeightController: roll limit must be >= 0, and a roll needs a track > 0");
  }
  reset(0.5 * (legs_.height_min() + legs_.height_max()));
}

void HeightController::reset(double height_m) noexcept {
  if (!std::isfinite(height_m)) height_m = 0.5 * (legs_.height_min() + legs_.height_max());
  const double h = std::clamp(height_m, legs_.height_min(), legs_.height_max());
  const double q = legs_.hip_angle_for_height(h);
  h_ = {h, h};
  q_ = {q, q};
  roll_filter_.reset(0.0);
}

HipTargets HeightController::update(double h_ref, double dt) noexcept {
  return update(h_ref, 0.0, dt);
}

HipTargets HeightController::update(double h_ref, double beta_ref, double dt) noexcept {
  HipTargets t;
  std::array<double, 2> qdot{0.0, 0.0};
  if (!std::isfinite(h_ref) || !std::isfinite(beta_ref) || !std::isfinite(dt) || !(dt > 0)) {
    t.reference_valid = false;
  } else {
    const double goal = std::clamp(h_ref, legs_.height_min(), legs_.height_max());
    // The operator's height wins over the roll: the roll is what fits about it (a leg at its end
    // of the range would otherwise stop while the other goes on, moving the mean and the CoM).
    const double limit = std::min(
        roll_.max_roll_rad,
        model::max_roll_rad(goal, legs_.height_min(), legs_.height_max(), roll_.track_width_m));
    const double beta_goal = std::clamp(beta_ref, -limit, limit);
    t.roll_limited = beta_goal != beta_ref;
    t.roll_goal_rad = beta_goal;
    // A step in the legs' relative speed would have to roll the body (about 2 kg m^2 about the
    // axle line) in no time: the retracting leg's wheel lifts instead. The filter starts and stops
    // the roll smoothly. When the limit shrinks under it (the mean heading for an end of the
    // range) its output is held at the limit.
    roll_filter_.update(beta_goal, dt);
    double beta = roll_filter_.velocity();
    if (std::abs(beta) > limit) {
      beta = std::clamp(beta, -limit, limit);
      roll_filter_.reset(beta);
    }
    // beta = 0 throughout leaves the filter at exactly 0 and gives goal +- 0: both legs take the
    // level path bit for bit.
    const double offset = 0.5 * roll_.track_width_m * std::tan(beta);
    const std::array<double, 2> leg_goal = {
        std::clamp(goal + offset, legs_.height_min(), legs_.height_max()),
        std::clamp(goal - offset, legs_.height_min(), legs_.height_max())};
    const double max_dh = config_.height_rate_m_s * dt;
    const double max_dq = config_.hip_rate_rad_s * dt;
    for (std::size_t i = 0; i < 2; ++i) {
      // Each leg at the height rate: a roll alone moves the legs in opposite directions at equal
      // rates (the mean stays); a roll with a height change moves one leg at the rate and the
      // other slower, the mean then lags for the time the roll takes to build.
      const double h_next = h_[i] + std::clamp(leg_goal[i] - h_[i], -max_dh, max_dh);
      // The hip rate limit bounds the step in joint space too: near the retracted end the
      // linkage ratio dh/dq is small, so a height rate alone could ask for a fast hip.
      const double q_goal = legs_.hip_angle_for_height(h_next);
      const double q_next = q_[i] + std::clamp(q_goal - q_[i], -max_dq, max_dq);
      qdot[i] = (q_next - q_[i]) / dt;
      q_[i] = q_next;
      h_[i] = (q_next == q_goal) ? h_next : legs_.height(q_next);
    }
  }
  t.position_rad = q_;
  t.velocity_rad_s = qdot;
  for (std::size_t i = 0; i < 2; ++i) {
    t.torque_ff_nm[i] =
        legs_.hip_torque_for_vertical_force(q_[i], load_n_) - legs_.spring_hip_torque(q_[i]);
  }
  t.roll_rate_rad_s = roll_filter_.acceleration();
  t.leg_height_m = h_;
  t.height_m = commanded_height();
  t.roll_rad = roll_.track_width_m > 0
                   ? model::roll_for_leg_heights(h_[0], h_[1], roll_.track_width_m)
                   : 0.0;
  return t;
}

}  // namespace ascento::lqr
