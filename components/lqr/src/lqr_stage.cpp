#include "ascento/lqr/lqr_stage.hpp"

#include <algorithm>
#include <cmath>

#include "ascento/model/leg_kinematics.hpp"

namespace ascento::lqr {

LqrStage::LqrStage(const model::RobotParams& robot, const LqrConfig& config,
                   const GainSchedule& schedule)
    : controller_(schedule, config.torque_limit_nm),
      // Each leg carries half of body and legs standing: the hip feed-forward holds that.
      height_(model::make_leg_kinematics(robot), config.height,
              0.5 * (robot.total_mass_kg - 2 * robot.wheel_mass_kg) * robot.gravity_m_s2),
      period_s_(config.period_s) {}

bool LqrStage::set_setpoint(const StageSetpoint& s) noexcept {
  if (!std::isfinite(s.v_m_s) || !std::isfinite(s.omega_rad_s) || !std::isfinite(s.h_m)) {
    return false;
  }
  setpoint_ = s;
  return true;
}

const StageProposal& LqrStage::step(const StageEstimate& e) noexcept {
  LqrInput in;
  in.theta_rad = e.theta_rad;
  in.theta_dot_rad_s = e.theta_dot_rad_s;
  in.v_m_s = e.v_m_s;
  in.omega_rad_s = e.omega_rad_s;
  in.h_m = e.h_m;
  in.v_ref_m_s = setpoint_ ? setpoint_->v_m_s : 0.0;
  in.omega_ref_rad_s = setpoint_ ? setpoint_->omega_rad_s : 0.0;
  const LqrOutput u = controller_.update(in);

  // Until balancing (or jumping) is under way the targets follow the measured height: the hand
  // over to this controller then starts where the legs are.
  const bool finite_h = std::isfinite(e.h_m);
  if (finite_h && (!height_started_ || !in_charge_)) {
    height_.reset(e.h_m);
    height_started_ = true;
  }
  double dt = period_s_;
  if (last_stamp_ns_ && e.stamp_ns > *last_stamp_ns_) {
    dt = std::min(0.05, 1e-9 * static_cast<double>(e.stamp_ns - *last_stamp_ns_));
  }
  last_stamp_ns_ = e.stamp_ns;
  const double h_ref = setpoint_ && in_charge_ ? setpoint_->h_m : height_.commanded_height();
  const HipTargets hips = height_.update(h_ref, dt);

  const bool ok = u.status != LqrStatus::kNonFiniteInput &&
                  u.status != LqrStatus::kNonFiniteOutput && finite_h && height_started_;
  out_.stamp_ns = e.stamp_ns;
  out_.active = ok;
  out_.saturated = u.status == LqrStatus::kSaturated;
  out_.wheel_torque_nm = {ok ? u.wheel_torque_nm[0] : 0.0, ok ? u.wheel_torque_nm[1] : 0.0};
  out_.hips = hips;
  return out_;
}

}  // namespace ascento::lqr
