#include <algorithm>
#include <cmath>

#include "ascento/model/pendulum.hpp"
#include "ascento/recovery/recovery_controller.hpp"

namespace ascento::recovery {
namespace {

bool finite_input(const data::StateEstimate& in) {
  bool ok = std::isfinite(in.theta_rad) && std::isfinite(in.theta_dot_rad_s) &&
            std::isfinite(in.v_m_s) && std::isfinite(in.roll_rad);
  for (int i = 0; i < 2; ++i) {
    ok = ok && std::isfinite(in.hip_position_rad[i]) && std::isfinite(in.hip_velocity_rad_s[i]);
  }
  return ok;
}

bool finite_targets(const data::ActuatorTargets& t) {
  bool ok = true;
  for (int i = 0; i < 2; ++i) {
    ok = ok && std::isfinite(t.wheel_torque_nm[i]) && std::isfinite(t.hip_position_rad[i]) &&
         std::isfinite(t.hip_velocity_rad_s[i]) && std::isfinite(t.hip_kp_nm_rad[i]) &&
         std::isfinite(t.hip_kd_nm_s_rad[i]);
  }
  return ok;
}

// Unknown codes are taken as no resting position (refused unless upright).
data::Resting resting_of(const data::StateEstimate& in) {
  return data::is_known(in.resting_position) ? in.resting_position : data::Resting::kNone;
}

// The phase change of an abort: the proposal inactive in ABORTED, the reason in the status.
RecoveryController::Transition aborted(const char* detail) {
  return {data::RecoveryPhase::kAborted, data::ManeuverResult::kAborted, detail};
}

}  // namespace

RecoveryController::RecoveryController(const model::RobotParams& robot, const RecoveryConfig& c)
    : cfg_(c),
      legs_(model::make_leg_kinematics(robot)),
      wheel_peak_nm_(robot.wheel_motor.peak_torque_nm),
      q_crouch_(legs_.hip_angle_for_height(c.crouch_height_m)),
      q_extract_(legs_.hip_angle_for_height(c.extraction_height_m)) {
  const model::PendulumParams p = model::make_pendulum(robot, legs_, c.crouch_height_m);
  crouch_inertia_kg_m2_ = p.inertia_kg_m2(1, 1) + p.mass_kg * p.com_distance_m * p.com_distance_m;
  crouch_weight_moment_nm_ = p.mass_kg * p.gravity_m_s2 * p.com_distance_m;
  crouch_theta_eq_rad_ = p.theta_eq();
}

double RecoveryController::energy_ratio(double theta_rad, double theta_dot_rad_s) const noexcept {
  const double kinetic = 0.5 * crouch_inertia_kg_m2_ * theta_dot_rad_s * theta_dot_rad_s;
  const double climb =
      crouch_weight_moment_nm_ * (1.0 - std::cos(theta_rad - crouch_theta_eq_rad_));
  return climb > 1e-9 ? kinetic / climb : 1e9;
}

void RecoveryController::enter(std::uint8_t next, const data::StateEstimate& in,
                               RecoveryOutput& out, data::ManeuverResult result,
                               const char* detail) noexcept {
  out.has_status = true;
  out.status.header.stamp_ns = in.header.stamp_ns;
  out.status.maneuver = maneuver_;
  out.status.previous_phase = phase_;
  out.status.phase = next;
  out.status.result = result;
  out.status.value = static_cast<double>(data::to_underlying(resting_of(in)));
  out.status.detail = detail ? detail : "";
  phase_ = next;
  phase_start_ns_ = in.header.stamp_ns;
  coasting_ = false;
  q_from_ = 0.5 * (in.hip_position_rad[0] + in.hip_position_rad[1]);
}

void RecoveryController::start_stand_up(const data::StateEstimate& in,
                                        RecoveryOutput& out) noexcept {
  maneuver_ = data::Maneuver::kStandUp;
  switch (resting_of(in)) {
    case data::Resting::kSideways:
      enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kRefused,
            "sideways: not recoverable");
      return;
    // Every stand-up retracts the legs first (paper IV-C, Fig. 6): a low centre of mass needs
    // the least energy to swing up.
    case data::Resting::kLaying:
      direction_ = -1;  // ends sitting, then as from sitting
      from_laying_ = true;
      enter(data::RecoveryPhase::kRetract, in, out, data::ManeuverResult::kInProgress, "");
      return;
    case data::Resting::kSitting:
      direction_ = -1;
      from_laying_ = false;
      enter(data::RecoveryPhase::kRetract, in, out, data::ManeuverResult::kInProgress, "");
      return;
    case data::Resting::kPlanking:
      direction_ = 1;
      from_laying_ = false;
      enter(data::RecoveryPhase::kRetract, in, out, data::ManeuverResult::kInProgress, "");
      return;
    default:
      if (std::abs(in.theta_rad) < cfg_.handover_tilt_rad) {
        enter(data::RecoveryPhase::kHandover, in, out, data::ManeuverResult::kSucceeded,
              "already upright");
      } else {
        enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kRefused,
              "no resting position detected");
      }
  }
}

void RecoveryController::hips_along(data::ActuatorTargets& t, double q0, double q1,
                                    double duration_s, double since_s) const noexcept {
  // Quintic smooth step: no jerk when the legs start or stop moving the body.
  const double s = std::clamp(since_s / duration_s, 0.0, 1.0);
  const double pos = s * s * s * (10 - 15 * s + 6 * s * s);
  const double vel = since_s < duration_s ? 30 * s * s * (1 - s) * (1 - s) / duration_s : 0.0;
  const double q = std::clamp(q0 + (q1 - q0) * pos, legs_.hip_angle_min(), legs_.hip_angle_max());
  for (int i = 0; i < 2; ++i) {
    t.hip_mode[i] = data::HipMode::kImpedance;
    t.hip_position_rad[i] = q;
    t.hip_velocity_rad_s[i] = (q1 - q0) * vel;
    t.hip_torque_ff_nm[i] = 0;
    t.hip_kp_nm_rad[i] = cfg_.hip_kp_nm_rad;
    t.hip_kd_nm_s_rad[i] = cfg_.hip_kd_nm_s_rad;
  }
}

RecoveryOutput RecoveryController::update(const RecoveryInput& step) noexcept {
  RecoveryOutput out;
  const data::StateEstimate& in = step.estimate;
  const data::Mode previous_mode = last_mode_;
  last_mode_ = step.mode;
  const bool finite = finite_input(in);
  check_mode(step, previous_mode, finite, out);
  // Transitions of the running phase.
  const double since = 1e-9 * static_cast<double>(in.header.stamp_ns - phase_start_ns_);
  if (!out.has_status) {
    if (const Next next = check_phase(in, since)) {
      enter(next->next, in, out, next->result, next->detail);
    }
  }
  out.proposal = phase_proposal(in);
  data::ControlProposal& p = out.proposal;
  if (p.active && !finite_targets(p.targets)) {
    enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
          "non-finite target");
    p = data::ControlProposal{};
    p.phase = phase_;
  }
  p.header.stamp_ns = in.header.stamp_ns;
  p.controller = data::Controller::kRecovery;
  return out;
}

void RecoveryController::check_mode(const RecoveryInput& step, data::Mode previous_mode,
                                    bool finite, RecoveryOutput& out) noexcept {
  const data::StateEstimate& in = step.estimate;
  const bool standing_mode = step.mode == data::Mode::kStandingUp;
  const bool sitting_mode = step.mode == data::Mode::kSittingDown;
  const bool running =
      phase_ != data::RecoveryPhase::kIdle && phase_ != data::RecoveryPhase::kDone &&
      phase_ != data::RecoveryPhase::kAborted && phase_ != data::RecoveryPhase::kHandover;
  const bool mode_ours = maneuver_ == data::Maneuver::kStandUp ? standing_mode : sitting_mode;

  if (phase_ != data::RecoveryPhase::kIdle && !mode_ours) {
    if (running)
      enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
            "mode left the maneuver's");
    if (!out.has_status) {
      phase_ = data::RecoveryPhase::kIdle;
      maneuver_ = data::Maneuver{};
    }
  }
  if (phase_ == data::RecoveryPhase::kIdle && !out.has_status) {
    start_maneuver(in, step.mode, previous_mode, finite, out);
  } else if (running && !out.has_status) {
    if (!finite) {
      enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
            "non-finite estimate");
    } else if (std::abs(in.roll_rad) > cfg_.roll_limit_rad) {
      enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
            "tipping sideways: roll beyond the limit");
    }
  }
}

void RecoveryController::start_maneuver(const data::StateEstimate& in, data::Mode mode,
                                        data::Mode previous_mode, bool finite,
                                        RecoveryOutput& out) noexcept {
  if (mode == data::Mode::kStandingUp && previous_mode != data::Mode::kStandingUp) {
    maneuver_ = data::Maneuver::kStandUp;
    if (!finite) {
      enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kRefused,
            "non-finite estimate");
    } else {
      start_stand_up(in, out);
    }
  } else if (mode == data::Mode::kSittingDown && previous_mode != data::Mode::kSittingDown) {
    maneuver_ = data::Maneuver::kSitDown;
    if (previous_mode != data::Mode::kBalancing) {
      enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kRefused,
            "sit-down only from balancing");
    } else if (!finite) {
      enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kRefused,
            "non-finite estimate");
    } else {
      direction_ = cfg_.sit_backward ? 1 : -1;  // + wheel torque pitches the body back
      enter(data::RecoveryPhase::kSitDown, in, out, data::ManeuverResult::kInProgress, "");
    }
  }
}

RecoveryController::Next RecoveryController::check_phase(const data::StateEstimate& in,
                                                         double since) const noexcept {
  switch (phase_) {
    case data::RecoveryPhase::kRetract:
      return check_retract(in, since);
    case data::RecoveryPhase::kControlledExtraction:
      return check_extraction(in, since);
    case data::RecoveryPhase::kApplyTorque:
      return check_apply_torque(in, since);
    case data::RecoveryPhase::kSitDown:
      return check_sit_down(in, since);
    default:
      return std::nullopt;
  }
}

RecoveryController::Next RecoveryController::check_retract(const data::StateEstimate& in,
                                                           double since) const noexcept {
  const double q_mean = 0.5 * (in.hip_position_rad[0] + in.hip_position_rad[1]);
  if (since >= cfg_.retract_duration_s &&
      std::abs(q_mean - q_crouch_) < cfg_.retract_tolerance_rad) {
    return Transition{from_laying_ ? data::RecoveryPhase::kControlledExtraction
                                   : data::RecoveryPhase::kApplyTorque,
                      data::ManeuverResult::kInProgress, ""};
  }
  if (since > cfg_.retract_duration_s + cfg_.retract_timeout_s) {
    return aborted("retract: crouch not reached in time");
  }
  return std::nullopt;
}

RecoveryController::Next RecoveryController::check_extraction(const data::StateEstimate& in,
                                                              double since) const noexcept {
  // Extending moves the centre of mass over the edge the robot lies on, onto the wheels;
  // retracting again brings it to the crouched sitting posture (paper IV-C). Judged by the
  // tilt alone: with the legs out the estimator calls a robot on its back sitting.
  if (since >= cfg_.extraction_duration_s + cfg_.retract_duration_s &&
      std::abs(in.theta_rad) < cfg_.sitting_tilt_rad) {
    return Transition{data::RecoveryPhase::kApplyTorque, data::ManeuverResult::kInProgress, ""};
  }
  if (since > cfg_.extraction_duration_s + cfg_.extraction_timeout_s) {
    return aborted("extraction: not sitting in time");
  }
  return std::nullopt;
}

RecoveryController::Next RecoveryController::check_apply_torque(const data::StateEstimate& in,
                                                                double since) const noexcept {
  if (std::abs(in.theta_rad) < cfg_.handover_tilt_rad) {
    return Transition{data::RecoveryPhase::kHandover, data::ManeuverResult::kSucceeded, ""};
  }
  if (std::abs(in.v_m_s) > cfg_.apply_max_speed_m_s && direction_ * in.theta_dot_rad_s >= 0) {
    // The torque drives the robot along the floor instead of rotating the body up.
    return aborted("stand-up: skidding, not rising");
  }
  if (since > cfg_.apply_timeout_s) return aborted("stand-up: not upright in time");
  return std::nullopt;
}

RecoveryController::Next RecoveryController::check_sit_down(const data::StateEstimate& in,
                                                            double since) const noexcept {
  if (resting_of(in) != data::Resting::kNone &&
      std::abs(in.theta_dot_rad_s) < cfg_.rest_rate_rad_s) {
    return Transition{data::RecoveryPhase::kDone, data::ManeuverResult::kSucceeded, ""};
  }
  if (since > cfg_.sit_timeout_s) return aborted("sit-down: no resting position in time");
  return std::nullopt;
}

data::ControlProposal RecoveryController::phase_proposal(const data::StateEstimate& in) noexcept {
  data::ControlProposal p;
  const double since_phase = 1e-9 * static_cast<double>(in.header.stamp_ns - phase_start_ns_);
  p.phase = phase_;
  p.active = true;
  p.ownership = data::Own::kBoth;
  switch (phase_) {
    case data::RecoveryPhase::kRetract:
      p.targets = retract_targets(since_phase);
      break;
    case data::RecoveryPhase::kControlledExtraction:
      p.targets = extraction_targets(since_phase);
      break;
    case data::RecoveryPhase::kApplyTorque:
      p.targets = apply_torque_targets(in, since_phase);
      break;
    case data::RecoveryPhase::kHandover:
      // The LQR takes both in this step; these targets only fill the slot.
      p.targets = hold_targets(in);
      p.request_balance = true;
      break;
    case data::RecoveryPhase::kSitDown:
      p.targets = sit_down_targets(in, since_phase);
      break;
    case data::RecoveryPhase::kDone:
      p.targets = hold_targets(in);
      break;
    default:  // idle, aborted: inactive, asking nothing
      p = data::ControlProposal{};
      p.phase = phase_;
      break;
  }
  data::ActuatorTargets& t = p.targets;
  for (int i = 0; i < 2; ++i) {
    t.wheel_torque_nm[i] = std::clamp(t.wheel_torque_nm[i], -wheel_peak_nm_, wheel_peak_nm_);
  }
  return p;
}

data::ActuatorTargets RecoveryController::retract_targets(double since_phase) const noexcept {
  // Wheels damped: the body rests, the legs come in.
  data::ActuatorTargets t;
  hips_along(t, q_from_, q_crouch_, cfg_.retract_duration_s, since_phase);
  t.wheel_mode = data::WheelMode::kDamping;
  t.wheel_damping_nm_s_rad = cfg_.retract_wheel_damping_nm_s_rad;
  return t;
}

data::ActuatorTargets RecoveryController::extraction_targets(double since_phase) const noexcept {
  data::ActuatorTargets t;
  t.wheel_mode = data::WheelMode::kDamping;
  t.wheel_damping_nm_s_rad = cfg_.retract_wheel_damping_nm_s_rad;
  if (since_phase < cfg_.extraction_duration_s) {
    hips_along(t, q_from_, q_extract_, cfg_.extraction_duration_s, since_phase);
  } else {
    hips_along(t, q_extract_, q_crouch_, cfg_.retract_duration_s,
               since_phase - cfg_.extraction_duration_s);
  }
  return t;
}

data::ActuatorTargets RecoveryController::apply_torque_targets(const data::StateEstimate& in,
                                                               double since_phase) noexcept {
  data::ActuatorTargets t;
  t.wheel_mode = data::WheelMode::kTorque;
  hips_along(t, q_from_, q_crouch_, cfg_.retract_duration_s, since_phase);
  // Torque once the legs are in, until the body carries enough energy to reach upright
  // (then it coasts; the LQR catches it at the handover tilt).
  const double q_mean = 0.5 * (in.hip_position_rad[0] + in.hip_position_rad[1]);
  const bool legs_in = std::abs(q_mean - q_crouch_) < cfg_.retract_tolerance_rad ||
                       since_phase >= cfg_.retract_duration_s;
  const double rise_rate = -direction_ * in.theta_dot_rad_s;  // > 0: toward upright
  if (rise_rate > 0 && energy_ratio(in.theta_rad, in.theta_dot_rad_s) >= cfg_.energy_margin) {
    coasting_ = true;
  }
  const bool push = legs_in && !coasting_ && std::abs(in.theta_rad) > cfg_.coast_tilt_rad;
  // Full torque to break away; once the body rises near the rate limit, only what keeps it
  // there.
  const double magnitude = std::clamp(
      cfg_.rate_gain_nm_s_rad * (cfg_.max_rise_rate_rad_s - rise_rate), 0.0, cfg_.stand_torque_nm);
  const double u = push ? direction_ * magnitude : 0.0;
  t.wheel_torque_nm = {u, u};
  return t;
}

data::ActuatorTargets RecoveryController::sit_down_targets(const data::StateEstimate& in,
                                                           double since_phase) const noexcept {
  data::ActuatorTargets t;
  t.wheel_mode = data::WheelMode::kTorque;
  hips_along(t, q_from_, q_crouch_, cfg_.retract_duration_s, since_phase);
  // A small torque tips the body the chosen way; once it falls faster than the limit the
  // wheels run under it (the opposite torque) and brake the fall.
  const double fall_rate = -direction_ * in.theta_dot_rad_s;
  const double brake =
      cfg_.rate_gain_nm_s_rad * std::max(0.0, fall_rate - cfg_.max_fall_rate_rad_s);
  const double u = direction_ * (cfg_.sit_torque_nm - brake);
  t.wheel_torque_nm = {u, u};
  return t;
}

data::ActuatorTargets RecoveryController::hold_targets(
    const data::StateEstimate& in) const noexcept {
  data::ActuatorTargets t;
  t.wheel_mode = data::WheelMode::kTorque;
  const double q_mean = 0.5 * (in.hip_position_rad[0] + in.hip_position_rad[1]);
  hips_along(t, q_mean, q_mean, 1.0, 1.0);
  return t;
}

}  // namespace ascento::recovery
