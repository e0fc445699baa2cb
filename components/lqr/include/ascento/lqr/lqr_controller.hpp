// The stabilising controller's update (paper IV-A): u = -K(h) (x - x_ref), saturated.
// Pure: time and inputs are passed in; the update is noexcept and allocation-free.
#pragma once

#include <array>
#include <cstdint>

#include "ascento/lqr/gain_schedule.hpp"

namespace ascento::lqr {

// Inputs of one update: the estimate (StateEstimate fields) and the references (Setpoint).
struct LqrInput {
  double theta_rad = 0;  // body pitch, + leaning forward
  double theta_dot_rad_s = 0;
  double v_m_s = 0;        // forward velocity of the axle midpoint
  double omega_rad_s = 0;  // yaw rate, + left
  double h_m = 0;          // estimated leg height (gain interpolation)
  double v_ref_m_s = 0;    // setpoint
  double omega_ref_rad_s = 0;
};

enum class LqrStatus : std::uint8_t {
  kOk = 0,
  kSaturated = 1,        // at least one wheel torque was limited
  kNonFiniteInput = 2,   // an input was NaN/Inf: zero torque out
  kNonFiniteOutput = 3,  // the product was not finite (cannot happen with finite gains): zero out
};

struct LqrOutput {
  std::array<double, 2> wheel_torque_nm{0.0, 0.0};  // [0] left, [1] right; + drives forward
  LqrStatus status = LqrStatus::kOk;
  Vector4 error_state = Vector4::Zero();  // x - x_ref that was fed to K
};

class LqrController {
 public:
  // `torque_limit_nm` > 0 (per wheel). The schedule is copied (configure time).
  LqrController(GainSchedule schedule, double torque_limit_nm);

  // One control step. Error state e = [theta - theta_eq(h), theta_dot, v - v_ref,
  // omega - omega_ref] (the references added to the state, paper IV-A); u = -K(h) e.
  // Saturation keeps balance first: the common (pitch and speed) part is limited to the torque
  // limit, the differential (yaw) part gets what is left. Non-finite input or output gives zero
  // torque and a status, never a NaN.
  LqrOutput update(const LqrInput& in) const noexcept;

  const GainSchedule& schedule() const noexcept { return schedule_; }
  double torque_limit_nm() const noexcept { return limit_; }

 private:
  GainSchedule schedule_;
  double limit_;
};

}  // namespace ascento::lqr
