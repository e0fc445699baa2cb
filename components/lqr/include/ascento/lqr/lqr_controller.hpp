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
  // Integral state p = integral of (v - v_ref) dt (m), from a VelocityIntegrator; ignored (gain
  // zero) when the schedule has no integral action.
  double position_error_m = 0;
  // Acceleration of the velocity reference (m/s^2), already limited by the caller: the
  // schedule's feed-forward turns it into a reference lean and torque.
  double a_ref_m_s2 = 0;
  // true: the schedule's plain four-state gains (K_plain), p ignored: while the integral does
  // not run. false: K and K_position (the same as K_plain without integral action).
  bool plain_gains = false;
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

  // One control step. Error state e = [theta - theta_eq(h) - dtheta_ff, theta_dot, v - v_ref,
  // omega - omega_ref] (the references added to the state, paper IV-A); u = u_ff - K(h) e
  // - K_position(h) p with the integral state p of the input, where [dtheta_ff; u_ff] =
  // accel_feedforward(h) a_ref (zero without a reference acceleration).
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

// The integral state of the LQR with integral action: p = integral of (v - v_ref) dt (m, + ahead
// of the position the reference implies), rectangle rule as in the design. Anti-windup: |p| is
// clamped to `limit_m`, and while the output is saturated p only moves toward zero (conditional
// integration), so a long saturation or a reference the robot cannot follow does not charge it.
// noexcept, no allocation.
class VelocityIntegrator {
 public:
  // `limit_m` > 0; throws std::invalid_argument otherwise (configure time).
  explicit VelocityIntegrator(double limit_m);

  // p += dt v_error unless that moves p away from zero while `saturated`; then clamped. A
  // non-finite or non-positive dt or error leaves p as it is.
  void update(double v_error_m_s, double dt_s, bool saturated) noexcept;
  void reset() noexcept { p_ = 0; }
  double value() const noexcept { return p_; }
  double limit() const noexcept { return limit_; }

 private:
  double limit_;
  double p_ = 0;
};

}  // namespace ascento::lqr
