#include "ascento/lqr/lqr_stage.hpp"

#include <algorithm>
#include <cmath>

#include "ascento/model/lean.hpp"
#include "ascento/model/leg_kinematics.hpp"

namespace ascento::lqr {

bool lqr_in_charge(data::Mode mode) noexcept {
  return mode == data::Mode::kBalancing || mode == data::Mode::kJumping;
}

IntegralMode lqr_integral_mode(data::Mode mode, std::uint8_t phase) noexcept {
  if (mode == data::Mode::kBalancing) return IntegralMode::kIntegrate;
  if (mode == data::Mode::kJumping) {
    const bool approach = phase == data::JumpPhase::kRetract || phase == data::JumpPhase::kTrigger;
    return approach ? IntegralMode::kIntegrate : IntegralMode::kHold;
  }
  return IntegralMode::kReset;
}

data::ControlProposal control_proposal(const StageProposal& p) noexcept {
  data::ControlProposal out;
  out.header.stamp_ns = p.stamp_ns;
  out.controller = data::Controller::kLqr;
  out.active = p.active;
  out.ownership = data::Own::kBoth;
  out.phase = p.saturated ? data::LqrPhase::kSaturated : data::LqrPhase::kBalancing;
  out.request_balance = false;
  auto& t = out.targets;
  t.wheel_mode = p.active ? data::WheelMode::kTorque : data::WheelMode::kDisabled;
  t.wheel_torque_nm = p.wheel_torque_nm;
  t.wheel_damping_nm_s_rad = 0.0;
  const data::HipMode hip_mode = p.active ? data::HipMode::kPosition : data::HipMode::kDisabled;
  t.hip_mode = {hip_mode, hip_mode};
  t.hip_position_rad = p.hips.position_rad;
  t.hip_velocity_rad_s = p.hips.velocity_rad_s;
  t.hip_torque_ff_nm = p.hips.torque_ff_nm;
  t.hip_kp_nm_rad = {0.0, 0.0};
  t.hip_kd_nm_s_rad = {0.0, 0.0};
  return out;
}

LqrStage::LqrStage(const model::RobotParams& robot, const LqrConfig& config,
                   const GainSchedule& schedule)
    : controller_(schedule, config.torque_limit_nm),
      // Each leg carries half of body and legs standing: the hip feed-forward holds that.
      height_(model::make_leg_kinematics(robot), config.height,
              0.5 * (robot.total_mass_kg - 2 * robot.wheel_mass_kg) * robot.gravity_m_s2,
              RollConfig{robot.track_width_m, config.lean.max_rad, config.lean.smoothing_s,
                         config.lean.rate_max_rad_s}),
      integrator_(config.integral.limit_m),
      period_s_(config.period_s),
      reference_(config.reference),
      hold_above_accel_m_s2_(config.integral.hold_above_accel_m_s2),
      lean_mode_(config.lean.mode),
      gravity_m_s2_(robot.gravity_m_s2),
      takeoff_damping_nm_s_rad_(config.takeoff.pitch_damping_nm_s_rad),
      torque_limit_nm_(config.torque_limit_nm) {}

void LqrStage::set_integral_mode(IntegralMode m) noexcept {
  integral_mode_ = m;
  if (m == IntegralMode::kReset) integrator_.reset();
}

void LqrStage::set_robot_mode(const data::RobotMode& m) noexcept {
  set_in_charge(lqr_in_charge(m.mode));
  set_integral_mode(lqr_integral_mode(m.mode, m.phase));
  extracting_ = m.mode == data::Mode::kJumping && m.phase == data::JumpPhase::kExtract;
}

bool LqrStage::set_setpoint(const data::Setpoint& s) noexcept {
  if (!std::isfinite(s.v_m_s) || !std::isfinite(s.omega_rad_s) || !std::isfinite(s.h_m) ||
      !std::isfinite(s.beta_rad)) {
    return false;
  }
  setpoint_ = s;
  return true;
}

double LqrStage::lean_reference(const LqrInput& in) const noexcept {
  // Level until this controller holds the height (the supervisor zeroes Setpoint.beta_rad then
  // too): the hand-over starts from the measured, level legs.
  if (!in_charge_ || !setpoint_) return 0.0;
  switch (lean_mode_) {
    case LeanMode::kCommand:
      return setpoint_->beta_rad;
    case LeanMode::kAuto:
      // From the references the LQR tracks, not the estimate: they are smooth (the estimate's
      // v and omega carry sensor noise, which the legs would turn into a roll jitter), they lead
      // the motion by the tracking lag, which the legs' rate limit needs to build the lean in
      // time, and they do not feed the roll back into itself (the gyro's yaw rate in a rolled
      // body). What they miss is a turn the robot does not follow (slip, saturation): then the
      // lean is the one the asked-for turn would need.
      return model::lean_for_lateral_accel(in.v_ref_m_s * in.omega_ref_rad_s, gravity_m_s2_);
    case LeanMode::kOff:
    default:
      return 0.0;
  }
}

const StageProposal& LqrStage::step(const data::StateEstimate& e) noexcept {
  const std::int64_t stamp_ns = e.header.stamp_ns;
  double dt = period_s_;
  if (last_stamp_ns_ && stamp_ns > *last_stamp_ns_) {
    dt = std::min(0.05, 1e-9 * static_cast<double>(stamp_ns - *last_stamp_ns_));
  }
  last_stamp_ns_ = stamp_ns;

  LqrInput in;
  in.theta_rad = e.theta_rad;
  in.theta_dot_rad_s = e.theta_dot_rad_s;
  in.v_m_s = e.v_m_s;
  in.omega_rad_s = e.omega_rad_s;
  in.h_m = e.h_m;
  const double v_set = setpoint_ ? setpoint_->v_m_s : 0.0;
  if (integral_mode_ == IntegralMode::kIntegrate) {
    reference_.update(v_set, dt);
  } else {
    reference_.reset(v_set);
  }
  in.v_ref_m_s = reference_.velocity();
  in.a_ref_m_s2 = reference_.acceleration();
  in.omega_ref_rad_s = setpoint_ ? setpoint_->omega_rad_s : 0.0;
  in.position_error_m = integrator_.value();
  in.plain_gains = integral_mode_ != IntegralMode::kIntegrate;
  const LqrOutput u = controller_.update(in);

  // Until balancing (or jumping) is under way the targets follow the measured height: the hand
  // over to this controller then starts where the legs are.
  const bool finite_h = std::isfinite(e.h_m);
  if (finite_h && (!height_started_ || !in_charge_)) {
    height_.reset(e.h_m);
    height_started_ = true;
  }
  const double h_ref = setpoint_ && in_charge_ ? setpoint_->h_m : height_.commanded_height();
  const double h_before = height_.commanded_height();
  const HipTargets hips = height_.update(h_ref, lean_reference(in), dt);
  // The wheel line is straight only to a few mm (the linkage), so a height change moves the
  // body's CoM over the wheels and the robot has to roll to follow it: a commanded motion the
  // integral must not fight, so it is held meanwhile (faster than 1 mm/s).
  const bool height_moving = std::abs(hips.height_m - h_before) > 1e-3 * dt;

  const bool ok = u.status != LqrStatus::kNonFiniteInput &&
                  u.status != LqrStatus::kNonFiniteOutput && finite_h && height_started_;
  if (ok && integral_mode_ == IntegralMode::kIntegrate && !height_moving &&
      std::abs(in.a_ref_m_s2) <= hold_above_accel_m_s2_) {
    integrator_.update(in.v_m_s - in.v_ref_m_s, dt, u.status == LqrStatus::kSaturated);
  }
  out_.stamp_ns = stamp_ns;
  out_.active = ok;
  out_.saturated = u.status == LqrStatus::kSaturated;
  out_.position_error_m = in.position_error_m;
  out_.v_ref_m_s = in.v_ref_m_s;
  out_.a_ref_m_s2 = in.a_ref_m_s2;
  // The extraction's pitch-up damped by the wheels (their torque's reaction on the body).
  const double damping = extracting_ && std::isfinite(e.theta_dot_rad_s)
                             ? takeoff_damping_nm_s_rad_ * e.theta_dot_rad_s
                             : 0.0;
  for (std::size_t i = 0; i < 2; ++i) {
    out_.wheel_torque_nm[i] =
        ok ? std::clamp(u.wheel_torque_nm[i] + damping, -torque_limit_nm_, torque_limit_nm_) : 0.0;
  }
  out_.hips = hips;
  return out_;
}

}  // namespace ascento::lqr
