// The jump controller (paper IV-B): a phase machine driving the hips through
//   IDLE -> RETRACT -> TRIGGER -> EXTRACT -> FLIGHT -> LAND -> DONE -> IDLE
// with ABORTED on any failure. It starts when the supervisor's mode becomes JUMPING (the
// supervisor switches on the operator's REQUEST_JUMP) and works with the latest JumpParams.
//   RETRACT  hips follow a smooth trajectory to the crouch height (impedance); the LQR balances.
//   TRIGGER  hold the crouch; on the spot at once, while driving when |v - v_jump| is within the
//            tolerance, onto a step when also the step's face (watched by the ToF from the
//            start of the jump) is within the trigger distance ahead of the wheels.
//   EXTRACT  hip torque = scale x the torque-speed envelope (scale chosen from the take-off model
//            for the requested apex), with a PID on the left-right hip difference keeping the
//            legs synchronous; ends at the take-off height (status value = predicted apex, m).
//   FLIGHT   impedance (virtual spring-damper) toward the tucked height; ownership hips only, so
//            the supervisor gives the wheels zero torque. Touchdown = mean measured hip torque
//            toward extension above the threshold, after a minimum flight time.
//   LAND     spring-damper toward the landing height for land_duration_s.
//   DONE     one step, request_balance set: the supervisor hands both back to the LQR.
// Aborts (status ABORTED with the reason; the proposal inactive in phase ABORTED, which the
// supervisor treats as the end of the jump): non-finite input, tilt beyond abort_tilt_rad in a
// ground phase, a phase time-out (retract, trigger, extract), no touchdown within
// flight_timeout_s, the mode leaving JUMPING mid-jump. A jump whose mode starts while the robot is
// not balancing (previous mode not BALANCING, tilted, no ground contact, or resting) is REFUSED
// with the reason and never moves.
//
// update() does not allocate or throw; targets are checked finite before they leave (a
// non-finite one turns the step into an abort).
#pragma once

#include <optional>

#include "ascento/jump/jump_config.hpp"
#include "ascento/jump/takeoff_model.hpp"
#include "ascento/jump/types.hpp"

namespace ascento::jump {

class JumpController {
 public:
  JumpController(const model::RobotParams& robot, const JumpConfig& config);

  // The latest operator parameters (topic `jump_params`; validated here: an unknown preset,
  // non-finite or out of range values keep the previous request and return false). height_m <= 0
  // and trigger_distance_m <= 0 take the preset's; forward_velocity_m_s = 0 too, and on the spot
  // always. The header is not read.
  bool set_request(const data::JumpParams& request) noexcept;

  JumpOutput update(const JumpInput& in) noexcept;

  std::uint8_t phase() const noexcept { return phase_; }       // data::JumpPhase::k*
  double extraction_scale() const noexcept { return scale_; }  // of the jump under way
  double predicted_apex_m() const noexcept { return predicted_apex_; }
  const TakeoffModel& takeoff_model() const noexcept { return takeoff_; }
  const JumpConfig& config() const noexcept { return cfg_; }
  // The effective parameters of a request (preset defaults filled in).
  PresetConfig resolve(const data::JumpParams& r) const noexcept;
  // What a ToF reading (in.tof_*) hit, from the pose in `in` (theta, hip angles): an obstacle
  // when shorter than the flat floor's range by more than trigger.tof_floor_margin_m; ahead_m
  // is the hit point's horizontal distance ahead of the wheels' front.
  struct TofHit {
    bool obstacle = false;
    double ahead_m = 0;
  };
  TofHit tof_hit(const JumpInput& in) const noexcept;

  // ---- The stages of update(), in its order; public so that each is tested on its own. ----
  // A phase change that a phase's check decides: the phase entered and its maneuver_status
  // (result, value, detail; detail is a string literal).
  struct Transition {
    std::uint8_t next = data::JumpPhase::kIdle;
    data::ManeuverResult result = data::ManeuverResult::kInProgress;
    double value = 0;
    const char* detail = "";
  };
  using Next = std::optional<Transition>;  // the phase change, if any
  // The mode and safety checks that run before the phase's own: the mode leaving JUMPING
  // aborts (then IDLE), the mode entering it starts a jump or refuses it (start_jump), a
  // non-finite estimate or |theta| > abort_tilt_rad outside FLIGHT aborts.
  void check_mode(const JumpInput& in, data::Mode previous_mode, bool finite,
                  JumpOutput& out) noexcept;
  // Why a jump may not start from this step ("" if it may): the previous mode not BALANCING, a
  // non-finite estimate, no ground contact or resting, |theta| > start_tilt_max_rad.
  void refusal(const JumpInput& in, data::Mode previous_mode, bool finite,
               char (&why)[96]) const noexcept;
  // Onto a step, in RETRACT and TRIGGER: the step's distance, from a ToF reading that hit the
  // face (the nearest so far) or carried on by the distance driven (v >= 0 over dt_s).
  void watch_step(const JumpInput& in, double dt_s) noexcept;
  // Each phase's check, `since_s` after the phase was entered; nullopt: the phase goes on.
  //   RETRACT  TRIGGER once retract_duration_s has run and both hips are within tolerance of the
  //            crouch; aborted retract_timeout_s after the trajectory's end.
  //   TRIGGER  EXTRACT (value = extraction scale) once v is within the tolerance of the preset's
  //            and, onto a step, the step is within the trigger distance; trigger_timeout_s
  //            aborts.
  //   EXTRACT  FLIGHT (value = predicted apex) once the mean hip angle reaches the take-off
  //            height's; extract_timeout_s aborts.
  //   FLIGHT   LAND once the mean hip torque exceeds contact_torque_nm, not before
  //            contact_min_flight_s; flight_timeout_s aborts.
  //   LAND     DONE (succeeded) after land_duration_s.
  Next check_retract(const data::StateEstimate& in, double since_s) const noexcept;
  Next check_trigger(const data::StateEstimate& in, double since_s) const noexcept;
  Next check_extract(const data::StateEstimate& in, double since_s) const noexcept;
  Next check_flight(const data::StateEstimate& in, double since_s) const noexcept;
  Next check_land(double since_s) const noexcept;
  // Each phase's hip targets, `since_s` after the phase was entered (impedance unless said).
  //   RETRACT  the quintic from the hips' mean at the start to the crouch, held there after
  //            retract_duration_s (velocity 0); hold gains.
  //   TRIGGER  the crouch, hold gains.
  //   EXTRACT  torque mode: scale x the envelope at each hip's speed +- the synchronising PID on
  //            the left-right difference (integrated over dt_s), clipped to the envelope.
  //   FLIGHT   the tucked flight angle, flight gains.  LAND, DONE: the landing angle, land gains.
  //   IDLE, ABORTED: hips disabled, positions the measured ones (0 if non-finite) in range.
  data::ActuatorTargets retract_targets(double since_s) const noexcept;
  data::ActuatorTargets trigger_targets() const noexcept;
  data::ActuatorTargets extract_targets(const data::StateEstimate& in, double dt_s) noexcept;
  data::ActuatorTargets flight_targets() const noexcept;
  data::ActuatorTargets land_targets() const noexcept;
  data::ActuatorTargets idle_targets(const data::StateEstimate& in) const noexcept;
  // The proposal of the current phase: its targets, active with OWN_HIPS in RETRACT..DONE
  // (request_balance in DONE), inactive with OWN_NONE in IDLE and ABORTED. Not yet stamped.
  data::ControlProposal phase_proposal(const data::StateEstimate& in, double dt_s) noexcept;

 private:
  Next check_phase(const data::StateEstimate& in, double since_s) const noexcept;
  void start_jump(const JumpInput& in, JumpOutput& out) noexcept;
  double step_dt(std::int64_t stamp_ns) noexcept;
  void enter(std::uint8_t next, const JumpInput& in, JumpOutput& out, data::ManeuverResult result,
             double value, const char* detail) noexcept;
  void abort(const JumpInput& in, JumpOutput& out, const char* detail) noexcept;
  void impedance(data::ActuatorTargets& t, double q_ref, double qd_ref, double kp,
                 double kd) const noexcept;

  model::RobotParams robot_;
  JumpConfig cfg_;
  model::LegKinematics legs_;
  TakeoffModel takeoff_;
  double q_retract_, q_takeoff_, q_flight_, q_land_;

  data::JumpParams request_;
  PresetConfig active_;  // parameters of the jump under way
  std::uint8_t phase_ = data::JumpPhase::kIdle;
  data::Mode last_mode_ = data::Mode::kStartup;
  bool have_last_stamp_ = false;
  std::int64_t last_stamp_ns_ = 0;
  std::int64_t phase_start_ns_ = 0;
  double retract_from_[2] = {0, 0};
  double scale_ = 1, predicted_apex_ = 0;
  double sync_integral_ = 0;
  bool step_seen_ = false;      // onto a step: the ToF has seen the step's face
  double step_distance_m_ = 0;  // its distance now, from the readings and the distance driven
};

}  // namespace ascento::jump
