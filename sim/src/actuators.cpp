#include "ascento/sim/actuators.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::sim {

double limit_motor_torque(double requested, double speed,
                          const model::MotorLimits& limits) noexcept {
  if (!std::isfinite(requested) || !std::isfinite(speed)) return 0.0;
  double tau = std::clamp(requested, -limits.peak_torque_nm, limits.peak_torque_nm);
  // Back-EMF limits the torque only while the motor drives the motion; regenerative braking is
  // current-limited, i.e. keeps the peak. Driven past its no-load speed by a load, a
  // voltage-saturated motor generates: the linear envelope continues below zero into a braking
  // torque, which is what holds a real joint near its speed limit.
  if (tau * speed > 0) {
    const double w = std::abs(speed);
    if (w <= limits.max_speed_rad_s) {
      const double avail = limits.available_torque(speed);
      tau = std::clamp(tau, -avail, avail);
    } else {
      const double slope = limits.peak_torque_nm /
                           std::max(1e-9, limits.max_speed_rad_s - limits.corner_speed_rad_s);
      const double brake = std::min(limits.peak_torque_nm, slope * (w - limits.max_speed_rad_s));
      tau = -std::copysign(brake, speed);
    }
  }
  return tau;
}

double wheel_drive_torque(const data::ActuatorTargets& cmd, int side, double speed,
                          const model::MotorLimits& limits) noexcept {
  double tau = 0;
  switch (cmd.wheel_mode) {
    case data::WheelMode::kTorque:
      tau = cmd.wheel_torque_nm[side];
      break;
    case data::WheelMode::kDamping:
      tau = -cmd.wheel_damping_nm_s_rad * speed;
      break;
    default:
      tau = 0;
  }
  return limit_motor_torque(tau, speed, limits);
}

double hip_drive_torque(const data::ActuatorTargets& cmd, int side, double q, double qd,
                        const HipDriveConfig& drive, const model::MotorLimits& limits) noexcept {
  double tau = 0;
  switch (cmd.hip_mode[side]) {
    case data::HipMode::kPosition:
      tau = drive.position_kp_nm_rad * (cmd.hip_position_rad[side] - q) +
            drive.position_kd_nm_s_rad * (cmd.hip_velocity_rad_s[side] - qd);
      break;
    case data::HipMode::kTorque:
      tau = cmd.hip_torque_ff_nm[side];
      break;
    case data::HipMode::kImpedance:
      tau = cmd.hip_kp_nm_rad[side] * (cmd.hip_position_rad[side] - q) +
            cmd.hip_kd_nm_s_rad[side] * (cmd.hip_velocity_rad_s[side] - qd) +
            cmd.hip_torque_ff_nm[side];
      break;
    case data::HipMode::kDamping:
      tau = -cmd.hip_kd_nm_s_rad[side] * qd;
      break;
    default:
      tau = 0;
  }
  return limit_motor_torque(tau, qd, limits);
}

}  // namespace ascento::sim
