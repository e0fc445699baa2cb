#include "ascento/jump/jump_controller.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace ascento::jump {
namespace {

bool finite_input(const data::StateEstimate& in) {
  bool ok =
      std::isfinite(in.theta_rad) && std::isfinite(in.theta_dot_rad_s) && std::isfinite(in.v_m_s);
  for (int i = 0; i < 2; ++i) {
    ok = ok && std::isfinite(in.hip_position_rad[i]) && std::isfinite(in.hip_velocity_rad_s[i]) &&
         std::isfinite(in.hip_torque_nm[i]);
  }
  return ok;
}

bool finite_targets(const data::ActuatorTargets& t) {
  bool ok = std::isfinite(t.wheel_damping_nm_s_rad);
  for (int i = 0; i < 2; ++i) {
    ok = ok && std::isfinite(t.wheel_torque_nm[i]) && std::isfinite(t.hip_position_rad[i]) &&
         std::isfinite(t.hip_velocity_rad_s[i]) && std::isfinite(t.hip_torque_ff_nm[i]) &&
         std::isfinite(t.hip_kp_nm_rad[i]) && std::isfinite(t.hip_kd_nm_s_rad[i]);
  }
  return ok;
}

// Quintic smooth step: zero velocity and acceleration at both ends, so the retraction does not
// kick the balancing body.
double smooth(double s, double* ds) {
  s = std::clamp(s, 0.0, 1.0);
  *ds = 30 * s * s * (1 - s) * (1 - s);
  return s * s * s * (10 - 15 * s + 6 * s * s);
}

// The phase change of an abort: the proposal inactive in ABORTED, the reason in the status.
JumpController::Transition aborted(const char* detail) {
  return {data::JumpPhase::kAborted, data::ManeuverResult::kAborted, 0, detail};
}

}  // namespace

JumpController::JumpController(const model::RobotParams& robot, const JumpConfig& config)
    : robot_(robot),
      cfg_(config),
      legs_(model::make_leg_kinematics(robot)),
      takeoff_(robot, legs_, config.retract_height_m, config.takeoff_height_m,
               config.flight_height_m, config.predict_dt_s, config.calibration()),
      q_retract_(legs_.hip_angle_for_height(config.retract_height_m)),
      q_takeoff_(legs_.hip_angle_for_height(config.takeoff_height_m)),
      q_flight_(legs_.hip_angle_for_height(config.flight_height_m)),
      q_land_(legs_.hip_angle_for_height(config.land_height_m)) {
  active_ = cfg_.presets[0];
}

JumpController::TofHit JumpController::tof_hit(const JumpInput& step) const noexcept {
  TofHit hit;
  const double r = step.tof_distance_m;
  const data::StateEstimate& in = step.estimate;
  if (!step.tof_valid || !std::isfinite(r) || r < 0 || !std::isfinite(in.theta_rad)) return hit;
  // Body frame (x forward, z up, origin at the hip axis) to a level frame at the hip: pitch
  // theta forward turns +x down. The wheel axle is the mean of the legs' axles.
  const double c = std::cos(in.theta_rad), s = std::sin(in.theta_rad);
  const auto level = [c, s](double x, double z) {
    return Eigen::Vector2d(x * c + z * s, z * c - x * s);
  };
  Eigen::Vector2d axle_b = Eigen::Vector2d::Zero();
  for (int i = 0; i < 2; ++i) {
    const double q =
        std::clamp(in.hip_position_rad[i], legs_.hip_angle_min(), legs_.hip_angle_max());
    axle_b += 0.5 * legs_.pose(q).wheel_w;
  }
  const Eigen::Vector2d axle = level(axle_b.x(), axle_b.y());
  const Eigen::Vector2d sensor = level(cfg_.tof_position_body_m[0], cfg_.tof_position_body_m[2]);
  const Eigen::Vector2d ray = level(cfg_.tof_direction_body[0], cfg_.tof_direction_body[2]);
  const double floor_z = axle.y() - robot_.wheel_radius_m;
  const double above_floor = sensor.y() - floor_z;
  // The flat floor's range along the ray; a ray level or upward never meets it.
  const double floor_range =
      ray.y() < -1e-6 ? above_floor / -ray.y() : std::numeric_limits<double>::infinity();
  hit.obstacle = r < floor_range - cfg_.tof_floor_margin_m;
  hit.ahead_m = sensor.x() + r * ray.x() - (axle.x() + robot_.wheel_radius_m);
  return hit;
}

PresetConfig JumpController::resolve(const data::JumpParams& r) const noexcept {
  PresetConfig p = cfg_.presets[data::to_underlying(r.preset)];
  if (r.height_m > 0) p.height_m = r.height_m;
  if (r.preset != data::JumpPreset::kOnSpot && r.forward_velocity_m_s != 0)
    p.forward_velocity_m_s = r.forward_velocity_m_s;
  if (r.preset == data::JumpPreset::kOntoStep && r.trigger_distance_m > 0)
    p.trigger_distance_m = r.trigger_distance_m;
  return p;
}

bool JumpController::set_request(const data::JumpParams& r) noexcept {
  if (!data::is_known(r.preset) || !std::isfinite(r.height_m) ||
      !std::isfinite(r.forward_velocity_m_s) || !std::isfinite(r.trigger_distance_m) ||
      r.height_m > cfg_.max_height_m || std::abs(r.forward_velocity_m_s) > 2.2 ||
      r.trigger_distance_m > 5.0) {
    return false;
  }
  request_ = r;
  return true;
}

void JumpController::enter(std::uint8_t next, const JumpInput& in, JumpOutput& out,
                           data::ManeuverResult result, double value, const char* detail) noexcept {
  out.has_status = true;
  out.status.header.stamp_ns = in.estimate.header.stamp_ns;
  out.status.maneuver = data::Maneuver::kJump;
  out.status.previous_phase = phase_;
  out.status.phase = next;
  out.status.result = result;
  out.status.value = value;
  out.status.detail = detail ? detail : "";
  phase_ = next;
  phase_start_ns_ = in.estimate.header.stamp_ns;
}

void JumpController::abort(const JumpInput& in, JumpOutput& out, const char* detail) noexcept {
  enter(data::JumpPhase::kAborted, in, out, data::ManeuverResult::kAborted, 0, detail);
}

void JumpController::impedance(data::ActuatorTargets& t, double q_ref, double qd_ref, double kp,
                               double kd) const noexcept {
  const double q = std::clamp(q_ref, legs_.hip_angle_min(), legs_.hip_angle_max());
  for (int i = 0; i < 2; ++i) {
    t.hip_mode[i] = data::HipMode::kImpedance;
    t.hip_position_rad[i] = q;
    t.hip_velocity_rad_s[i] = qd_ref;
    t.hip_torque_ff_nm[i] = 0;
    t.hip_kp_nm_rad[i] = kp;
    t.hip_kd_nm_s_rad[i] = kd;
  }
}

double JumpController::step_dt(std::int64_t stamp_ns) noexcept {
  double dt = cfg_.period_s;
  if (have_last_stamp_ && stamp_ns > last_stamp_ns_) {
    dt = std::min(0.05, 1e-9 * static_cast<double>(stamp_ns - last_stamp_ns_));
  }
  have_last_stamp_ = true;
  last_stamp_ns_ = stamp_ns;
  return dt;
}

JumpOutput JumpController::update(const JumpInput& step) noexcept {
  JumpOutput out;
  const data::StateEstimate& in = step.estimate;
  const std::int64_t stamp_ns = in.header.stamp_ns;
  const double dt = step_dt(stamp_ns);
  const data::Mode previous_mode = last_mode_;
  last_mode_ = step.mode;
  const bool finite = finite_input(in);
  check_mode(step, previous_mode, finite, out);
  watch_step(step, dt);
  // Phase transitions of the step, then the targets of the (possibly new) phase.
  const double since = 1e-9 * static_cast<double>(stamp_ns - phase_start_ns_);
  if (const Next next = check_phase(in, since)) {
    enter(next->next, step, out, next->result, next->value, next->detail);
  }
  out.proposal = phase_proposal(in, dt);
  data::ControlProposal& p = out.proposal;
  if (p.active && !finite_targets(p.targets)) {
    abort(step, out, "non-finite target");
    p = data::ControlProposal{};
    p.phase = phase_;
  }
  p.header.stamp_ns = stamp_ns;
  p.controller = data::Controller::kJump;
  return out;
}

void JumpController::check_mode(const JumpInput& step, data::Mode previous_mode, bool finite,
                                JumpOutput& out) noexcept {
  const data::StateEstimate& in = step.estimate;
  const bool jumping = step.mode == data::Mode::kJumping;
  // A jump ends (DONE or ABORTED) for good; the controller waits for the mode to leave JUMPING
  // before it can start again, so one request never makes two jumps.
  const bool in_jump = phase_ != data::JumpPhase::kIdle && phase_ != data::JumpPhase::kDone &&
                       phase_ != data::JumpPhase::kAborted;
  if (!jumping) {
    // Aborted this step: the proposal shows ABORTED once, then the controller is idle.
    if (in_jump) abort(step, out, "mode left JUMPING");
    if (!out.has_status) phase_ = data::JumpPhase::kIdle;
  } else if (previous_mode != data::Mode::kJumping) {
    // The start of a jump: refused unless the robot was balancing on the ground.
    char why[96] = {0};
    refusal(step, previous_mode, finite, why);
    if (why[0] != 0) {
      enter(data::JumpPhase::kAborted, step, out, data::ManeuverResult::kRefused, 0, why);
    } else {
      start_jump(step, out);
    }
  } else if (in_jump && !finite) {
    abort(step, out, "non-finite estimate");
  } else if (in_jump && phase_ != data::JumpPhase::kFlight &&
             std::abs(in.theta_rad) > cfg_.abort_tilt_rad) {
    abort(step, out, "tilt beyond abort_tilt_rad");
  }
}

void JumpController::refusal(const JumpInput& step, data::Mode previous_mode, bool finite,
                             char (&why)[96]) const noexcept {
  const data::StateEstimate& in = step.estimate;
  if (previous_mode != data::Mode::kBalancing) {
    std::snprintf(why, sizeof why, "not balancing (mode %u before JUMPING)",
                  static_cast<unsigned>(data::to_underlying(previous_mode)));
  } else if (!finite) {
    std::snprintf(why, sizeof why, "non-finite estimate");
  } else if (!in.ground_contact || in.resting_position != data::Resting::kNone) {
    std::snprintf(why, sizeof why, "not balancing: no ground contact or resting");
  } else if (std::abs(in.theta_rad) > cfg_.start_tilt_max_rad) {
    std::snprintf(why, sizeof why, "not balancing: tilt %.3f rad above %.3f", in.theta_rad,
                  cfg_.start_tilt_max_rad);
  } else if (const double asked = resolve(request_).height_m;
             cfg_.calibration_scale == 0 && asked > takeoff_.max_apex_m()) {
    // A lower jump than asked may land on what it was to clear: refused, not shortened.
    std::snprintf(why, sizeof why, "apex %.3f m asked, the hips give at most %.3f m", asked,
                  takeoff_.max_apex_m());
  }
}

void JumpController::start_jump(const JumpInput& step, JumpOutput& out) noexcept {
  const data::StateEstimate& in = step.estimate;
  active_ = resolve(request_);
  // The calibrated take-off model's smallest scale for the apex asked (README "Calibration").
  scale_ = cfg_.calibration_scale > 0
               ? cfg_.calibration_scale
               : std::max(cfg_.min_scale, takeoff_.scale_for_apex(active_.height_m));
  predicted_apex_ = takeoff_.apex_for_scale(scale_);
  retract_from_[0] = in.hip_position_rad[0];
  retract_from_[1] = in.hip_position_rad[1];
  sync_integral_ = 0;
  step_seen_ = false;
  step_distance_m_ = 0;
  enter(data::JumpPhase::kRetract, step, out, data::ManeuverResult::kInProgress, predicted_apex_,
        "");
}

void JumpController::watch_step(const JumpInput& step, double dt) noexcept {
  if (request_.preset != data::JumpPreset::kOntoStep ||
      (phase_ != data::JumpPhase::kRetract && phase_ != data::JumpPhase::kTrigger)) {
    return;
  }
  // The step is watched from the start of the jump: a short run-up reaches it while the legs
  // still retract. The latest reading of the face, carried on by the distance driven once the
  // sensor no longer sees the face (closer than its view reaches, the ray passes over the edge
  // onto the top, a point beyond the face).
  if (step_seen_) step_distance_m_ -= std::max(0.0, step.estimate.v_m_s) * dt;
  const TofHit hit = tof_hit(step);
  if (hit.obstacle) {
    step_distance_m_ = step_seen_ ? std::min(step_distance_m_, hit.ahead_m) : hit.ahead_m;
    step_seen_ = true;
  }
}

JumpController::Next JumpController::check_phase(const data::StateEstimate& in,
                                                 double since) const noexcept {
  switch (phase_) {
    case data::JumpPhase::kRetract:
      return check_retract(in, since);
    case data::JumpPhase::kTrigger:
      return check_trigger(in, since);
    case data::JumpPhase::kExtract:
      return check_extract(in, since);
    case data::JumpPhase::kFlight:
      return check_flight(in, since);
    case data::JumpPhase::kLand:
      return check_land(since);
    default:
      return std::nullopt;
  }
}

JumpController::Next JumpController::check_retract(const data::StateEstimate& in,
                                                   double since) const noexcept {
  const bool there = std::abs(in.hip_position_rad[0] - q_retract_) < cfg_.retract_tolerance_rad &&
                     std::abs(in.hip_position_rad[1] - q_retract_) < cfg_.retract_tolerance_rad;
  if (since >= cfg_.retract_duration_s && there) {
    return Transition{data::JumpPhase::kTrigger, data::ManeuverResult::kInProgress, 0, ""};
  }
  if (since > cfg_.retract_duration_s + cfg_.retract_timeout_s) {
    return aborted("retract: crouch not reached in time");
  }
  return std::nullopt;
}

JumpController::Next JumpController::check_trigger(const data::StateEstimate& in,
                                                   double since) const noexcept {
  const bool speed_ok =
      std::abs(in.v_m_s - active_.forward_velocity_m_s) <= cfg_.velocity_tolerance_m_s;
  const bool needs_step = request_.preset == data::JumpPreset::kOntoStep;
  const bool step_ok =
      !needs_step || (step_seen_ && step_distance_m_ <= active_.trigger_distance_m);
  if (speed_ok && step_ok) {
    return Transition{data::JumpPhase::kExtract, data::ManeuverResult::kInProgress, scale_, ""};
  }
  if (since > cfg_.trigger_timeout_s) {
    return aborted(needs_step ? "trigger: no step within the trigger distance"
                              : "trigger: take-off velocity not reached");
  }
  return std::nullopt;
}

JumpController::Next JumpController::check_extract(const data::StateEstimate& in,
                                                   double since) const noexcept {
  const double q_mean = 0.5 * (in.hip_position_rad[0] + in.hip_position_rad[1]);
  if (q_mean >= q_takeoff_) {
    return Transition{data::JumpPhase::kFlight, data::ManeuverResult::kInProgress, predicted_apex_,
                      ""};
  }
  if (since > cfg_.extract_timeout_s)
    return aborted("extract: take-off height not reached in time");
  return std::nullopt;
}

JumpController::Next JumpController::check_flight(const data::StateEstimate& in,
                                                  double since) const noexcept {
  const double tau = 0.5 * (in.hip_torque_nm[0] + in.hip_torque_nm[1]);
  if (since >= cfg_.contact_min_flight_s && tau > cfg_.contact_torque_nm) {
    return Transition{data::JumpPhase::kLand, data::ManeuverResult::kInProgress, 0, ""};
  }
  if (since > cfg_.flight_timeout_s) return aborted("landing not detected in time");
  return std::nullopt;
}

JumpController::Next JumpController::check_land(double since) const noexcept {
  if (since >= cfg_.land_duration_s) {
    return Transition{data::JumpPhase::kDone, data::ManeuverResult::kSucceeded, 0, ""};
  }
  return std::nullopt;
}

data::ControlProposal JumpController::phase_proposal(const data::StateEstimate& in,
                                                     double dt) noexcept {
  data::ControlProposal p;
  const double since_phase = 1e-9 * static_cast<double>(in.header.stamp_ns - phase_start_ns_);
  p.phase = phase_;
  switch (phase_) {
    case data::JumpPhase::kRetract:
      p.targets = retract_targets(since_phase);
      break;
    case data::JumpPhase::kTrigger:
      p.targets = trigger_targets();
      break;
    case data::JumpPhase::kExtract:
      p.targets = extract_targets(in, dt);
      break;
    case data::JumpPhase::kFlight:
      p.targets = flight_targets();
      break;
    case data::JumpPhase::kLand:
    case data::JumpPhase::kDone:
      p.targets = land_targets();
      break;
    default:  // idle, aborted: inactive, asking nothing
      p.active = false;
      p.ownership = data::Own::kNone;
      p.targets = idle_targets(in);
      return p;
  }
  p.active = true;
  p.ownership = data::Own::kHips;
  // DONE: one step asking for the hand-over; the LQR takes both in this step.
  p.request_balance = phase_ == data::JumpPhase::kDone;
  return p;
}

data::ActuatorTargets JumpController::retract_targets(double since_phase) const noexcept {
  data::ActuatorTargets t;
  double ds = 0;
  const double s = smooth(since_phase / cfg_.retract_duration_s, &ds);
  const double q0 = 0.5 * (retract_from_[0] + retract_from_[1]);
  const double q_ref = q0 + (q_retract_ - q0) * s;
  const double qd_ref = (q_retract_ - q0) * ds / cfg_.retract_duration_s;
  impedance(t, q_ref, since_phase < cfg_.retract_duration_s ? qd_ref : 0.0, cfg_.hold_kp_nm_rad,
            cfg_.hold_kd_nm_s_rad);
  return t;
}

data::ActuatorTargets JumpController::trigger_targets() const noexcept {
  data::ActuatorTargets t;
  impedance(t, q_retract_, 0, cfg_.hold_kp_nm_rad, cfg_.hold_kd_nm_s_rad);
  return t;
}

data::ActuatorTargets JumpController::extract_targets(const data::StateEstimate& in,
                                                      double dt) noexcept {
  data::ActuatorTargets t;
  // Envelope torque for each hip at its own speed, the synchronising PID on the difference.
  const double e = in.hip_position_rad[0] - in.hip_position_rad[1];
  const double ed = in.hip_velocity_rad_s[0] - in.hip_velocity_rad_s[1];
  sync_integral_ = std::clamp(sync_integral_ + e * dt, -0.05, 0.05);
  const double u =
      cfg_.sync_kp_nm_rad * e + cfg_.sync_ki_nm_rad_s * sync_integral_ + cfg_.sync_kd_nm_s_rad * ed;
  const double sign[2] = {-1.0, 1.0};
  for (int i = 0; i < 2; ++i) {
    const double avail = robot_.hip_motor.available_torque(in.hip_velocity_rad_s[i]);
    t.hip_mode[i] = data::HipMode::kTorque;
    t.hip_position_rad[i] =
        std::clamp(in.hip_position_rad[i], legs_.hip_angle_min(), legs_.hip_angle_max());
    t.hip_velocity_rad_s[i] = 0;
    t.hip_torque_ff_nm[i] = std::clamp(scale_ * avail + sign[i] * u, -avail, avail);
    t.hip_kp_nm_rad[i] = 0;
    t.hip_kd_nm_s_rad[i] = 0;
  }
  return t;
}

data::ActuatorTargets JumpController::flight_targets() const noexcept {
  data::ActuatorTargets t;
  impedance(t, q_flight_, 0, cfg_.flight_kp_nm_rad, cfg_.flight_kd_nm_s_rad);
  return t;
}

data::ActuatorTargets JumpController::land_targets() const noexcept {
  data::ActuatorTargets t;
  impedance(t, q_land_, 0, cfg_.land_kp_nm_rad, cfg_.land_kd_nm_s_rad);
  return t;
}

data::ActuatorTargets JumpController::idle_targets(const data::StateEstimate& in) const noexcept {
  data::ActuatorTargets t;
  for (int i = 0; i < 2; ++i) {
    t.hip_mode[i] = data::HipMode::kDisabled;
    t.hip_position_rad[i] =
        std::clamp(std::isfinite(in.hip_position_rad[i]) ? in.hip_position_rad[i] : 0.0,
                   legs_.hip_angle_min(), legs_.hip_angle_max());
  }
  return t;
}

}  // namespace ascento::jump
