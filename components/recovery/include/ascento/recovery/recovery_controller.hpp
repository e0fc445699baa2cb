// The fall-recovery controller (paper IV-C): stand-up from a resting position and sit-down.
// Inputs and outputs are the IDL's plain structs (ascento/data, no DDS), so the node publishes
// what the core returns. Arrays of two: [0] left, [1] right. SI units throughout.
//
// Stand-up, when the supervisor's mode becomes STANDING_UP, from the resting position of the
// estimate at that step:
//   LAYING   RETRACT (hips to the crouch, wheels free) -> CONTROLLED_EXTRACTION (hips extend
//            slowly along a trajectory, tilting the robot onto its wheels until sitting) ->
//            APPLY_TORQUE as from sitting.
//   SITTING  APPLY_TORQUE backward (negative) wheel torque: the reaction pitches the body forward.
//   PLANKING APPLY_TORQUE forward (positive) wheel torque: the reaction pitches the body back.
//            Torque is applied while |theta| > coast_tilt_rad, none below (the body coasts up).
//   -> HANDOVER once |theta| < handover_tilt_rad: request_balance set, the LQR takes both in that
//      step and brakes to idle.
//   SIDEWAYS is REFUSED (not recoverable); so is an unknown position away from upright. Upright
//   already (NONE, small tilt): HANDOVER at once.
// Sit-down, when the mode becomes SITTING_DOWN (from BALANCING): SIT_DOWN: hips to the crouch,
// a small wheel torque picks the direction (back: sitting, front: planking) -> DONE when the
// estimate reports a resting position and the body has stopped; the supervisor goes RESTING.
// Aborts (ABORTED, proposal inactive): non-finite input, a phase time-out, |roll| beyond the
// limit (tipping sideways), the mode leaving mid-maneuver.
//
// update() does not allocate or throw; targets are checked finite before they leave.
#pragma once

#include <cstdint>

#include "ascento/data/control.hpp"
#include "ascento/data/estimate.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/recovery/recovery_config.hpp"

namespace ascento::recovery {

// One step's inputs: the state estimate (its header.stamp_ns stamps the step and everything the
// step outputs; a resting position the IDL does not name is taken as none, so refused unless
// upright) and the supervisor's mode.
struct RecoveryInput {
  data::StateEstimate estimate;
  data::Mode mode = data::Mode::kStartup;  // RobotMode.mode last received
};

struct RecoveryOutput {
  // `ctrl/recovery`: controller RECOVERY, phase = data::RecoveryPhase::k*, stamped with the
  // estimate.
  data::ControlProposal proposal;
  bool has_status = false;  // a phase changed in this step
  // `maneuver_status` of that change, stamped with the step: value = the resting position stood
  // up from (RESTING_* as a number), else 0; detail = reason of a refusal or abort.
  data::ManeuverStatus status;
};

class RecoveryController {
 public:
  RecoveryController(const model::RobotParams& robot, const RecoveryConfig& config);
  RecoveryOutput update(const RecoveryInput& in) noexcept;
  std::uint8_t phase() const noexcept { return phase_; }  // data::RecoveryPhase::k*
  // The maneuver under way; data::Maneuver{} (0, no IDL name) while idle.
  data::Maneuver maneuver() const noexcept { return maneuver_; }
  // Rotational energy of the body about the axle over the potential energy it still has to
  // climb to upright, for the crouched robot at tilt theta and rate theta_dot (>= 0).
  double energy_ratio(double theta_rad, double theta_dot_rad_s) const noexcept;

 private:
  void enter(std::uint8_t next, const data::StateEstimate& in, RecoveryOutput& out,
             data::ManeuverResult result, const char* detail) noexcept;
  void start_stand_up(const data::StateEstimate& in, RecoveryOutput& out) noexcept;
  void hips_along(data::ActuatorTargets& t, double q0, double q1, double duration_s,
                  double since_s) const noexcept;

  RecoveryConfig cfg_;
  model::LegKinematics legs_;
  double wheel_peak_nm_;
  double q_crouch_, q_extract_;
  // The crouched robot as a pendulum about the axle: inertia J and weight moment M g l, for the
  // energy the stand-up needs.
  double crouch_inertia_kg_m2_ = 0, crouch_weight_moment_nm_ = 0, crouch_theta_eq_rad_ = 0;
  bool from_laying_ = false;  // the stand-up began laying: retract, extract, retract again
  bool coasting_ = false;     // the torque phase has handed the rise to the body's momentum
  std::uint8_t phase_ = data::RecoveryPhase::kIdle;
  data::Maneuver maneuver_{};
  data::Mode last_mode_ = data::Mode::kStartup;
  std::int64_t phase_start_ns_ = 0;
  double q_from_ = 0;     // mean hip angle where the current trajectory started
  double direction_ = 0;  // sign of the stand-up wheel torque
};

}  // namespace ascento::recovery
