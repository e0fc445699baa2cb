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
    if (standing_mode && previous_mode != data::Mode::kStandingUp) {
      maneuver_ = data::Maneuver::kStandUp;
      if (!finite) {
        enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kRefused,
              "non-finite estimate");
      } else {
        start_stand_up(in, out);
      }
    } else if (sitting_mode && previous_mode != data::Mode::kSittingDown) {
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
  } else if (running && !out.has_status) {
    if (!finite) {
      enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
            "non-finite estimate");
    } else if (std::abs(in.roll_rad) > cfg_.roll_limit_rad) {
      enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
            "tipping sideways: roll beyond the limit");
    }
  }

  // Transitions of the running phase.
  const double since = 1e-9 * static_cast<double>(in.header.stamp_ns - phase_start_ns_);
  const double q_mean = 0.5 * (in.hip_position_rad[0] + in.hip_position_rad[1]);
  if (!out.has_status) {
    switch (phase_) {
      case data::RecoveryPhase::kRetract:
        if (since >= cfg_.retract_duration_s &&
            std::abs(q_mean - q_crouch_) < cfg_.retract_tolerance_rad) {
          enter(from_laying_ ? data::RecoveryPhase::kControlledExtraction
                             : data::RecoveryPhase::kApplyTorque,
                in, out, data::ManeuverResult::kInProgress, "");
        } else if (since > cfg_.retract_duration_s + cfg_.retract_timeout_s) {
          enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
                "retract: crouch not reached in time");
        }
        break;
      case data::RecoveryPhase::kControlledExtraction:
        // Extending moves the centre of mass over the edge the robot lies on, onto the wheels;
        // retracting again brings it to the crouched sitting posture (paper IV-C). Judged by the
        // tilt alone: with the legs out the estimator calls a robot on its back sitting.
        if (since >= cfg_.extraction_duration_s + cfg_.retract_duration_s &&
            std::abs(in.theta_rad) < cfg_.sitting_tilt_rad) {
          enter(data::RecoveryPhase::kApplyTorque, in, out, data::ManeuverResult::kInProgress, "");
        } else if (since > cfg_.extraction_duration_s + cfg_.extraction_timeout_s) {
          enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
                "extraction: not sitting in time");
        }
        break;
      case data::RecoveryPhase::kApplyTorque:
        if (std::abs(in.theta_rad) < cfg_.handover_tilt_rad) {
          enter(data::RecoveryPhase::kHandover, in, out, data::ManeuverResult::kSucceeded, "");
        } else if (std::abs(in.v_m_s) > cfg_.apply_max_speed_m_s &&
                   direction_ * in.theta_dot_rad_s >= 0) {
          // The torque drives the robot along the floor instead of rotating the body up.
          enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
                "stand-up: skidding, not rising");
        } else if (since > cfg_.apply_timeout_s) {
          enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
                "stand-up: not upright in time");
        }
        break;
      case data::RecoveryPhase::kSitDown:
        if (resting_of(in) != data::Resting::kNone &&
            std::abs(in.theta_dot_rad_s) < cfg_.rest_rate_rad_s) {
          enter(data::RecoveryPhase::kDone, in, out, data::ManeuverResult::kSucceeded, "");
        } else if (since > cfg_.sit_timeout_s) {
          enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
                "sit-down: no resting position in time");
        }
        break;
      default:
        break;
    }
  }

  data::ControlProposal& p = out.proposal;
  data::ActuatorTargets& t = p.targets;
  const double since_phase = 1e-9 * static_cast<double>(in.header.stamp_ns - phase_start_ns_);
  p.phase = phase_;
  p.active = true;
  p.ownership = data::Own::kBoth;
  t.wheel_mode = data::WheelMode::kTorque;
  switch (phase_) {
    case data::RecoveryPhase::kRetract:  // wheels damped: the body rests, the legs come in
      hips_along(t, q_from_, q_crouch_, cfg_.retract_duration_s, since_phase);
      t.wheel_mode = data::WheelMode::kDamping;
      t.wheel_damping_nm_s_rad = cfg_.retract_wheel_damping_nm_s_rad;
      break;
    case data::RecoveryPhase::kControlledExtraction:
      t.wheel_mode = data::WheelMode::kDamping;
      t.wheel_damping_nm_s_rad = cfg_.retract_wheel_damping_nm_s_rad;
      if (since_phase < cfg_.extraction_duration_s) {
        hips_along(t, q_from_, q_extract_, cfg_.extraction_duration_s, since_phase);
      } else {
        hips_along(t, q_extract_, q_crouch_, cfg_.retract_duration_s,
                   since_phase - cfg_.extraction_duration_s);
      }
      break;
    case data::RecoveryPhase::kApplyTorque: {
      hips_along(t, q_from_, q_crouch_, cfg_.retract_duration_s, since_phase);
      // Torque once the legs are in, until the body carries enough energy to reach upright
      // (then it coasts; the LQR catches it at the handover tilt).
      const bool legs_in = std::abs(q_mean - q_crouch_) < cfg_.retract_tolerance_rad ||
                           since_phase >= cfg_.retract_duration_s;
      const double rise_rate = -direction_ * in.theta_dot_rad_s;  // > 0: toward upright
      if (rise_rate > 0 && energy_ratio(in.theta_rad, in.theta_dot_rad_s) >= cfg_.energy_margin) {
        coasting_ = true;
      }
      const bool push = legs_in && !coasting_ && std::abs(in.theta_rad) > cfg_.coast_tilt_rad;
      // Full torque to break away; once the body rises near the rate limit, only what keeps it
      // there.
      const double magnitude =
          std::clamp(cfg_.rate_gain_nm_s_rad * (cfg_.max_rise_rate_rad_s - rise_rate), 0.0,
                     cfg_.stand_torque_nm);
      const double u = push ? direction_ * magnitude : 0.0;
      t.wheel_torque_nm = {u, u};
      break;
    }
    case data::RecoveryPhase::kHandover:
      // The LQR takes both in this step; these targets only fill the slot.
      hips_along(t, q_mean, q_mean, 1.0, 1.0);
      p.request_balance = true;
      break;
    case data::RecoveryPhase::kSitDown: {
      hips_along(t, q_from_, q_crouch_, cfg_.retract_duration_s, since_phase);
      // A small torque tips the body the chosen way; once it falls faster than the limit the
      // wheels run under it (the opposite torque) and brake the fall.
      const double fall_rate = -direction_ * in.theta_dot_rad_s;
      const double brake =
          cfg_.rate_gain_nm_s_rad * std::max(0.0, fall_rate - cfg_.max_fall_rate_rad_s);
      const double u = direction_ * (cfg_.sit_torque_nm - brake);
      t.wheel_torque_nm = {u, u};
      break;
    }
    case data::RecoveryPhase::kDone:
      hips_along(t, q_mean, q_mean, 1.0, 1.0);
      break;
    default:  // idle, aborted: inactive, asking nothing
      p = data::ControlProposal{};
      p.phase = phase_;
      break;
  }
  for (int i = 0; i < 2; ++i) {
    t.wheel_torque_nm[i] = std::clamp(t.wheel_torque_nm[i], -wheel_peak_nm_, wheel_peak_nm_);
  }
  if (p.active && !finite_targets(t)) {
    enter(data::RecoveryPhase::kAborted, in, out, data::ManeuverResult::kAborted,
          "non-finite target");
    p = data::ControlProposal{};
    p.phase = phase_;
  }
  p.header.stamp_ns = in.header.stamp_ns;
  p.controller = data::Controller::kRecovery;
  return out;
}

}  // namespace ascento::recovery
