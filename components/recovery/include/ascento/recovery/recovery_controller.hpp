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
#include <optional>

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

  // ---- The stages of update(), in its order; public so that each is tested on its own. ----
  // A phase change that a phase's check decides: the phase entered, its maneuver_status result
  // and detail (a string literal).
  struct Transition {
    std::uint8_t next = data::RecoveryPhase::kIdle;
    data::ManeuverResult result = data::ManeuverResult::kInProgress;
    const char* detail = "";
  };
  using Next = std::optional<Transition>;  // the phase change, if any
  // The mode and safety checks that run before the phase's own: the mode leaving the
  // maneuver's aborts a running phase (then IDLE); from IDLE the mode becoming STANDING_UP or
  // SITTING_DOWN starts that maneuver or refuses it (start_maneuver); a running phase aborts on
  // a non-finite estimate or |roll| > roll_limit_rad.
  void check_mode(const RecoveryInput& in, data::Mode previous_mode, bool finite,
                  RecoveryOutput& out) noexcept;
  // Each phase's check, `since_s` after the phase was entered; nullopt: the phase goes on.
  //   RETRACT        once retract_duration_s has run and the mean hip angle is within tolerance
  //                  of the crouch: CONTROLLED_EXTRACTION from laying, else APPLY_TORQUE;
  //                  aborted retract_timeout_s after the trajectory's end.
  //   CONTROLLED_EXTRACTION  APPLY_TORQUE once out and in again (extraction_duration_s +
  //                  retract_duration_s) and |theta| < sitting_tilt_rad; aborted
  //                  extraction_timeout_s after the extraction's end.
  //   APPLY_TORQUE   HANDOVER (succeeded) at |theta| < handover_tilt_rad; aborted when skidding
  //                  (|v| > apply_max_speed_m_s, the body not rising) or after apply_timeout_s.
  //   SIT_DOWN       DONE (succeeded) in a resting position with |theta_dot| < rest_rate_rad_s;
  //                  aborted after sit_timeout_s.
  Next check_retract(const data::StateEstimate& in, double since_s) const noexcept;
  Next check_extraction(const data::StateEstimate& in, double since_s) const noexcept;
  Next check_apply_torque(const data::StateEstimate& in, double since_s) const noexcept;
  Next check_sit_down(const data::StateEstimate& in, double since_s) const noexcept;
  // Each phase's targets, `since_s` after the phase was entered (hips: impedance along a
  // quintic from where the phase found them; wheel torques not yet clipped to the peak).
  //   RETRACT        hips to the crouch, wheels damped.
  //   CONTROLLED_EXTRACTION  hips out to the extraction height, then in to the crouch; wheels
  //                  damped.
  //   APPLY_TORQUE   hips to the crouch; once they are in, the stand-up torque in the stand-up
  //                  direction, falling off above max_rise_rate_rad_s, none for good once the
  //                  body has the energy to reach upright (coasting) and none below
  //                  coast_tilt_rad.
  //   SIT_DOWN       hips to the crouch; sit_torque_nm toward the chosen side, less the brake
  //                  once the body falls faster than max_fall_rate_rad_s.
  //   HANDOVER, DONE hips held where they are, no wheel torque.
  data::ActuatorTargets retract_targets(double since_s) const noexcept;
  data::ActuatorTargets extraction_targets(double since_s) const noexcept;
  data::ActuatorTargets apply_torque_targets(const data::StateEstimate& in,
                                             double since_s) noexcept;
  data::ActuatorTargets sit_down_targets(const data::StateEstimate& in,
                                         double since_s) const noexcept;
  data::ActuatorTargets hold_targets(const data::StateEstimate& in) const noexcept;
  // The proposal of the current phase: active with OWN_BOTH (request_balance in HANDOVER),
  // wheel torques clipped to the motor's peak; inactive in IDLE and ABORTED. Not yet stamped.
  data::ControlProposal phase_proposal(const data::StateEstimate& in) noexcept;

 private:
  Next check_phase(const data::StateEstimate& in, double since_s) const noexcept;
  void start_maneuver(const data::StateEstimate& in, data::Mode mode, data::Mode previous_mode,
                      bool finite, RecoveryOutput& out) noexcept;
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
