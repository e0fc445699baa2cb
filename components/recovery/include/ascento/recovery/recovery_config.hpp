// Parameters of the recovery controller (section `recovery:` of config/recovery.yaml), declared
// once: the loader and the table in components/recovery/README.md come from `describe`.
#pragma once

#include <optional>

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::recovery {

struct RecoveryConfig {
  double period_s = 0.001;
  double hip_kp_nm_rad = 120, hip_kd_nm_s_rad = 4;  // impedance of every hip target
  double crouch_height_m = 0.31;                    // legs in, low CoM
  double retract_duration_s = 0.5;
  double retract_timeout_s = 2.0;  // after the trajectory ends
  double retract_tolerance_rad = 0.08;
  // Wheels damped while the legs move (retract, extraction): the robot stays where it lay
  // instead of rolling as the wheels are pulled in (0.24 m from sitting, measured).
  double retract_wheel_damping_nm_s_rad = 2.0;
  double extraction_height_m = 0.60;  // controlled extraction target
  double extraction_duration_s = 1.5;
  double extraction_timeout_s = 3.0;  // after the trajectory ends
  double sitting_tilt_rad = 1.1;      // |theta| below this after extraction = sitting
  double stand_torque_nm = 3.0;       // per wheel, <= the motor's peak
  double coast_tilt_rad = 0.45;       // no torque below this tilt
  // The torque stops once the body's rotational energy about the axle reaches this multiple of
  // the potential energy still to climb to upright (paper IV-C: "until the robot has enough
  // rotational energy to reach zero tilt angle").
  double energy_margin = 1.0;
  // The body rises at most this fast: the wheel torque falls off above it by rate_gain per
  // wheel (the paper's IMU, an ADIS16460, saturates at 100 deg/s = 1.75 rad/s, and the tilt
  // estimate with it).
  double max_rise_rate_rad_s = 1.2;
  double rate_gain_nm_s_rad = 10.0;
  double handover_tilt_rad = 0.2;
  double apply_timeout_s = 4.0;
  double apply_max_speed_m_s = 1.5;  // faster while the torque is on: skidding, not rising (abort)
  double roll_limit_rad = 0.6;
  double sit_torque_nm = 0.6;  // per wheel
  bool sit_backward = true;    // sit (lean back) rather than plank
  double sit_timeout_s = 5.0;
  // Falling faster than this, the wheels move under the body to brake it (rate_gain_nm_s_rad
  // per rad/s above it): the fall ends on the bumper, not with a slam.
  double max_fall_rate_rad_s = 2.0;
  double rest_rate_rad_s = 0.2;  // |theta_dot| below this = at rest

  std::optional<params::Invalid> validate() const {
    if (coast_tilt_rad < handover_tilt_rad) {
      return params::Invalid{"apply_torque.coast_tilt_rad", "must be >= handover_tilt_rad"};
    }
    return std::nullopt;
  }
};

// The keys of `recovery:`; heights within the robot's range, torques within its wheel motor's.
inline auto describe(params::Tag<RecoveryConfig>, const model::RobotParams& robot) {
  using C = RecoveryConfig;
  using params::field;
  using params::group;
  using params::in_range;
  const auto wheel_torque = [&](double lo) {
    return in_range(
        lo, params::ref(robot.wheel_motor.peak_torque_nm, "robot.wheel_motor.peak_torque_nm"));
  };
  return params::fields(
      field("period_s", &C::period_s, in_range(1e-4, 0.1), "s", "nominal step"),
      field("hip_kp_nm_rad", &C::hip_kp_nm_rad, in_range(0.0, 1000.0), "Nm/rad",
            "stiffness of every hip target"),
      field("hip_kd_nm_s_rad", &C::hip_kd_nm_s_rad, in_range(0.0, 50.0), "Nm s/rad",
            "damping of every hip target"),
      field("crouch_height_m", &C::crouch_height_m, model::height_range(robot), "m",
            "legs in, low CoM"),
      field("roll_limit_rad", &C::roll_limit_rad, in_range(0.05, 1.5), "rad",
            "\\|roll\\| beyond this: aborted"),
      group("retract",
            field("duration_s", &C::retract_duration_s, in_range(0.01, 5.0), "s",
                  "duration of the hip trajectory to the crouch"),
            field("timeout_s", &C::retract_timeout_s, in_range(0.01, 10.0), "s",
                  "not retracted this long after the trajectory: aborted"),
            field("tolerance_rad", &C::retract_tolerance_rad, in_range(0.001, 0.5), "rad",
                  "hip angles within this of the crouch: retracted"),
            field("wheel_damping_nm_s_rad", &C::retract_wheel_damping_nm_s_rad, in_range(0.0, 5.0),
                  "Nm s/rad", "wheels damped while the legs move")),
      group("controlled_extraction",
            field("height_m", &C::extraction_height_m, model::height_range(robot), "m",
                  "extraction target"),
            field("duration_s", &C::extraction_duration_s, in_range(0.05, 10.0), "s",
                  "duration of the hip trajectory"),
            field("timeout_s", &C::extraction_timeout_s, in_range(0.01, 10.0), "s",
                  "not extracted this long after the trajectory: aborted"),
            field("sitting_tilt_rad", &C::sitting_tilt_rad, in_range(0.3, 3.0), "rad",
                  "\\|theta\\| below this after extraction: sitting")),
      group("apply_torque",
            field("wheel_torque_nm", &C::stand_torque_nm, wheel_torque(0.1), "Nm",
                  "stand-up torque per wheel"),
            field("coast_tilt_rad", &C::coast_tilt_rad, in_range(0.0, 1.5), "rad",
                  "no torque below this tilt, >= handover_tilt_rad"),
            field("energy_margin", &C::energy_margin, in_range(0.5, 3.0), "",
                  "torque off once the rotational energy is this multiple of the climb's"),
            field("max_rise_rate_rad_s", &C::max_rise_rate_rad_s, in_range(0.1, 10.0), "rad/s",
                  "the body rises at most this fast"),
            field("rate_gain_nm_s_rad", &C::rate_gain_nm_s_rad, in_range(0.0, 1000.0), "Nm s/rad",
                  "wheel torque taken off per rad/s above it"),
            field("handover_tilt_rad", &C::handover_tilt_rad, in_range(0.01, 0.5), "rad",
                  "\\|theta\\| below this: handed over to balancing"),
            field("timeout_s", &C::apply_timeout_s, in_range(0.1, 20.0), "s",
                  "not up by then: aborted"),
            field("max_speed_m_s", &C::apply_max_speed_m_s, in_range(0.1, 5.0), "m/s",
                  "faster while the torque is on: skidding, aborted")),
      group(
          "sit_down",
          field("wheel_torque_nm", &C::sit_torque_nm, wheel_torque(0.0), "Nm", "torque per wheel"),
          params::choice("direction", &C::sit_backward, {{"back", true}, {"front", false}},
                         "sit (lean back) or plank"),
          field("timeout_s", &C::sit_timeout_s, in_range(0.1, 20.0), "s",
                "not at rest by then: aborted"),
          field("rest_rate_rad_s", &C::rest_rate_rad_s, in_range(0.01, 5.0), "rad/s",
                "\\|theta_dot\\| below this: at rest"),
          field("max_fall_rate_rad_s", &C::max_fall_rate_rad_s, in_range(0.1, 10.0), "rad/s",
                "falling faster, the wheels brake the fall")));
}

// Reads `recovery:` as declared above. Throws params::ConfigError "file:line: key: reason".
RecoveryConfig load_recovery_config(const params::Node& node, const model::RobotParams& robot);

}  // namespace ascento::recovery
