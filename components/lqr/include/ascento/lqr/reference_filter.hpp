// The velocity reference the LQR tracks, from the supervisor's setpoint: a critically damped
// second-order filter with a limited acceleration. The supervisor ramps v at a constant rate;
// the robot is non-minimum phase (to lean into an acceleration it first rolls the other way, and
// to stop accelerating its wheels must overtake the body), so a reference with a jerk-free
// acceleration is one it can follow closely, and its acceleration can be fed forward.
// Pure; update is noexcept and allocation-free.
#pragma once

#include "ascento/lqr/lqr_config.hpp"

namespace ascento::lqr {

class ReferenceFilter {
 public:
  // Throws std::invalid_argument for a smoothing or acceleration limit that is not > 0.
  explicit ReferenceFilter(const ReferenceConfig& config);

  // Starts at v (m/s) with zero acceleration: no transient when a controller takes over.
  void reset(double v_m_s) noexcept;
  // One step of dt_s toward v_ref (semi-implicit Euler, dt clamped to 0.05 s). A non-finite input
  // or a non-positive dt leaves the state as it is.
  void update(double v_ref_m_s, double dt_s) noexcept;

  double velocity() const noexcept { return v_; }      // m/s
  double acceleration() const noexcept { return a_; }  // m/s^2, |a| <= accel_max_m_s2

 private:
  double omega_;  // 1 / smoothing_s
  double a_max_;
  double v_ = 0, a_ = 0;
};

}  // namespace ascento::lqr
