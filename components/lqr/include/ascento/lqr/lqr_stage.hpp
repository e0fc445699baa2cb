// One step of the LQR component: an estimate, the latest setpoint and whether the robot is in
// a mode where this controller holds the height in, one proposal out. Everything the node
// decides per estimate lives here (the gain-scheduled LQR, the height controller's reset and
// dt, the activity decision), so the node and replay tests drive the same code. Pure: no DDS,
// no clock, no allocation after construction, nothing throws in step().
#pragma once

#include <array>
#include <cstdint>
#include <memory>
#include <optional>

#include "ascento/data/control.hpp"
#include "ascento/data/estimate.hpp"
#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/height_controller.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/lqr/lqr_controller.hpp"
#include "ascento/lqr/reference_filter.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::lqr {

// What the integral state does this step (with integral action configured).
enum class IntegralMode : std::uint8_t {
  kReset = 0,      // not under this controller (resting, standing up, safe stop): p = 0, plain
                   // gains
  kHold = 1,       // under it but not balancing on the floor (jumping): p kept, not integrated
                   // and not used: the plain four-state gains (GainPoint::K_plain) run
  kIntegrate = 2,  // balancing: p integrates v - v_ref
};

struct StageProposal {
  std::int64_t stamp_ns = 0;  // the estimate's stamp
  // false: a non-finite estimate (or no height yet): wheels and hips disabled, torque zero.
  bool active = false;
  bool saturated = false;       // a wheel torque was limited
  double position_error_m = 0;  // the integral state p the torques were computed with
  double v_ref_m_s = 0;         // the filtered velocity reference tracked
  double a_ref_m_s2 = 0;        // its acceleration, fed forward
  std::array<double, 2> wheel_torque_nm{0.0, 0.0};  // zero when not active
  HipTargets hips;
};

// Balancing or jumping: the modes in which the LQR's height controller follows the setpoint.
bool lqr_in_charge(data::Mode mode) noexcept;

// Balancing, and a jump's approach on the ground (retract, trigger: the take-off speed has to
// be reached on a short run-up): the integral state integrates; from the extension on it is
// held (wheels in the air say nothing about where the robot is); any other mode: another
// controller or none, so it is cleared. `phase` is RobotMode.phase, the active maneuver's
// (data::JumpPhase while jumping).
IntegralMode lqr_integral_mode(data::Mode mode, std::uint8_t phase) noexcept;

// The proposal as the node publishes it on ctrl/lqr: every field but the header's seq and
// source_id (the publisher's). Active: torque wheels and position hips, asking for both;
// inactive: both disabled.
data::ControlProposal control_proposal(const StageProposal& p) noexcept;

class LqrStage {
 public:
  // Throws std::invalid_argument for a bad height-controller configuration (configure time).
  LqrStage(const model::RobotParams& robot, const LqrConfig& config, const GainSchedule& schedule);

  // The latest setpoint (v_m_s, omega_rad_s, h_m, and beta_rad with lean.mode command, are
  // used). A non-finite one is refused (returns false) and the previous one kept.
  bool set_setpoint(const data::Setpoint& s) noexcept;
  // Balancing or jumping: the height follows the setpoint. Otherwise it follows the measured
  // height, so taking the hips back causes no jump in the targets.
  void set_in_charge(bool in_charge) noexcept { in_charge_ = in_charge; }
  // The integral state's mode (starts in kReset). kReset clears p at once.
  void set_integral_mode(IntegralMode m) noexcept;
  // Both of the above from the supervisor's robot mode (lqr_in_charge, lqr_integral_mode).
  void set_robot_mode(const data::RobotMode& m) noexcept;

  // One proposal for one estimate. dt of the height controller and the integrator = the stamp
  // difference to the previous estimate (at most 0.05 s), else the configured period. The
  // torques use p as it was before this step; p then integrates this step's v - v_ref (kIntegrate
  // only, finite estimate, anti-windup of VelocityIntegrator; held while the reference
  // accelerates faster than integral.hold_above_accel_m_s2 or the commanded height moves faster
  // than 1 mm/s). The velocity reference is the
  // setpoint's v through the ReferenceFilter (its acceleration fed forward); outside kIntegrate
  // the filter sits at the setpoint, so a hand-over starts without a transient.
  // The hips: the setpoint's h (in charge) rolled by the lean reference (lean.mode: off 0;
  // command Setpoint.beta_rad; auto -atan(v_ref omega_ref / g), the filtered velocity reference
  // and the setpoint's yaw rate), limited by lean.max_rad and the legs' range
  // (HeightController::update); level while not in charge.
  // During the jump's extraction (set_robot_mode: jumping, JUMP_PHASE_EXTRACT) each wheel adds
  // takeoff.pitch_damping_nm_s_rad x theta_dot, the sum within the torque limit.
  // Of the estimate, header.stamp_ns, theta, theta_dot, v, omega and h are used.
  const StageProposal& step(const data::StateEstimate& e) noexcept;

 private:
  double lean_reference(const LqrInput& in) const noexcept;

  LqrController controller_;
  HeightController height_;
  VelocityIntegrator integrator_;
  IntegralMode integral_mode_ = IntegralMode::kReset;
  double period_s_;
  ReferenceFilter reference_;
  double hold_above_accel_m_s2_;
  LeanMode lean_mode_;
  double gravity_m_s2_;
  double takeoff_damping_nm_s_rad_, torque_limit_nm_;
  bool extracting_ = false;
  std::optional<data::Setpoint> setpoint_;
  bool in_charge_ = false;
  bool height_started_ = false;
  std::optional<std::int64_t> last_stamp_ns_;
  StageProposal out_;
};

}  // namespace ascento::lqr
