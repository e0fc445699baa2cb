#include "ascento/lqr/reference_filter.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace ascento::lqr {

ReferenceFilter::ReferenceFilter(const ReferenceConfig& config)
    : omega_(1.0 / config.smoothing_s), a_max_(config.accel_max_m_s2) {
  if (!(config.smoothing_s > 0) || !(a_max_ > 0) || !std::isfinite(omega_) ||
      !std::isfinite(a_max_)) {
    throw std::invalid_argument("ReferenceFilter: smoothing and acceleration limit must be > 0");
  }
}

void ReferenceFilter::reset(double v) noexcept {
  if (!std::isfinite(v)) return;
  v_ = v;
  a_ = 0;
}

void ReferenceFilter::update(double v_ref, double dt) noexcept {
  if (!std::isfinite(v_ref) || !std::isfinite(dt) || !(dt > 0)) return;
  dt = std::min(dt, 0.05);
  // v'' = omega^2 (v_ref - v) - 2 omega v': both poles at -omega, no overshoot of a ramp's end.
  // The acceleration is limited before it is integrated, so v' = a holds exactly and the
  // feed-forward matches the reference it is tracked against.
  const double jerk = omega_ * omega_ * (v_ref - v_) - 2 * omega_ * a_;
  a_ = std::clamp(a_ + dt * jerk, -a_max_, a_max_);
  v_ += dt * a_;
}

}  // namespace ascento::lqr
