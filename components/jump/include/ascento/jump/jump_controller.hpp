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

 private:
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
