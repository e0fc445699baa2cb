// Parameters of the supervisor (section `supervisor:` of config/controllers.yaml) and the robot
// limits it enforces (section `robot:` of config/robot.yaml). SI units; steps are control steps
// (one per state estimate, 1 kHz).
#pragma once

#include <array>
#include <optional>
#include <string>

#include "ascento/framework/params.hpp"

namespace ascento::supervisor {

struct SupervisorParams {
  double period_s = 0.001;

  // Fusion. Controllers waited for from step 0 ([lqr, jump, recovery] order); the others are
  // waited for once they publish. A controller that misses a step is not waited for again until
  // it publishes again.
  std::array<bool, 3> wait_for{true, false, false};
  // Lockstep only: each step also waits for an operator_command stamped at or after it (a
  // scripted operator publishes on every clock tick), so the step a command acts in is the one it
  // was sent for, whatever the machine's load. Like a slot, an operator that misses a step is
  // waited for again once it publishes.
  bool wait_for_operator = false;
  int estimate_stale_steps = 5;
  // Wall-clock bound on waiting for a step's inputs: real time (no lockstep clock) and lockstep.
  double realtime_timeout_s = 0.02;
  double lockstep_timeout_s = 2.0;

  // Operator and setpoint gating.
  bool enable_on_start = false;
  int operator_stale_steps = 250;
  double v_max_m_s = 2.2;  // paper: 8 km/h
  double omega_max_rad_s = 1.1;
  double accel_max_m_s2 = 1.5;
  double yaw_accel_max_rad_s2 = 3.0;
  double height_rate_m_s = 0.2;
  double height_default_m = 0.45;
  double beta_max_rad = 0.2;
  double beta_rate_rad_s = 0.5;

  // Safety.
  double tilt_limit_rad = 0.7;
  double roll_limit_rad = 0.5;
  double upright_tilt_rad = 0.15;
  int maneuver_start_timeout_steps = 500;
  int mode_publish_period_steps = 100;

  // Proposal limits (defaults from robot.yaml; the supervisor section may only tighten them).
  double wheel_torque_limit_nm = 3.5;
  double wheel_damping_max_nm_s_rad = 5.0;
  double hip_torque_limit_nm = 40.0;
  double hip_speed_limit_rad_s = 12.0;
  double hip_angle_min_rad = -0.30;  // robot.leg, not read from this section
  double hip_angle_max_rad = 0.87;
  double hip_kp_max_nm_rad = 500.0;
  double hip_kd_max_nm_s_rad = 20.0;
  double height_min_m = 0.31;  // robot.leg.height_min_m, not read from this section
  double height_max_m = 0.66;

  // The safe state.
  bool safe_wheel_damping = true;
  double safe_wheel_damping_nm_s_rad = 0.3;
  // The wheels in SAFE_STOP and FAULT (a robot that falls): zero torque, as the drivers'
  // command watchdog leaves them, unless `stop_wheels: damping`.
  bool stop_wheel_damping = false;
  double stop_wheel_damping_nm_s_rad = 0.0;
  double safe_hip_damping_nm_s_rad = 2.0;
  // Hips while balancing if the LQR asks only for the wheels: impedance at the measured angles.
  double hold_hip_kp_nm_rad = 60.0;
  double hold_hip_kd_nm_s_rad = 2.0;

  std::optional<params::Invalid> validate() const {
    if (upright_tilt_rad > tilt_limit_rad) {
      return params::Invalid{"safety.upright_tilt_rad", "must not exceed tilt_limit_rad"};
    }
    return std::nullopt;
  }
};

// The keys of the supervisor section. Limits bounded by the robot's are read against the values
// `self` holds when they are read: the robot's (load_supervisor_params sets them first).
inline auto describe(params::Tag<SupervisorParams>, const SupervisorParams& self) {
  using S = SupervisorParams;
  using params::field;
  using params::in_range;
  using params::int_in_range;
  using params::ref;
  using params::up_to;
  return params::fields(
      field("period_s", &S::period_s, up_to(0.1), "s", "control period, for the rate limits"),
      params::group(
          "fusion",
          field("wait_for_lqr", params::at(&S::wait_for, 0), "", "wait for the LQR from step 0"),
          field("wait_for_jump", params::at(&S::wait_for, 1), "", "wait for jump from step 0"),
          field("wait_for_recovery", params::at(&S::wait_for, 2), "",
                "wait for recovery from step 0"),
          field("wait_for_operator", &S::wait_for_operator, "",
                "lockstep: wait for the operator's command of every step from step 0"),
          field("estimate_stale_steps", &S::estimate_stale_steps, int_in_range(1, 9), "steps",
                "clock ticks without an estimate before SAFE_STOP"),
          field("realtime_timeout_s", &S::realtime_timeout_s, up_to(10), "s",
                "wall-clock wait for a step's inputs, real time"),
          field("lockstep_timeout_s", &S::lockstep_timeout_s, up_to(60), "s",
                "wall-clock wait for a step's inputs, lockstep")),
      params::group(
          "setpoint",
          field("enable_on_start", &S::enable_on_start, "",
                "behave as if an operator had enabled (sim scenarios)"),
          field("operator_stale_steps", &S::operator_stale_steps, int_in_range(1, 100000), "steps",
                "without operator_command for this long, v and omega ramp to 0"),
          field("v_max_m_s", &S::v_max_m_s, up_to(5), "m/s", "\\|v\\| range"),
          field("omega_max_rad_s", &S::omega_max_rad_s, up_to(5), "rad/s", "\\|omega\\| range"),
          field("accel_max_m_s2", &S::accel_max_m_s2, up_to(20), "m/s^2", "v reference rate"),
          field("yaw_accel_max_rad_s2", &S::yaw_accel_max_rad_s2, up_to(50), "rad/s^2",
                "omega reference rate"),
          field("height_rate_m_s", &S::height_rate_m_s, up_to(5), "m/s", "h reference rate"),
          field("height_default_m", &S::height_default_m,
                in_range(ref(self.height_min_m, "robot.leg.height_min_m"),
                         ref(self.height_max_m, "robot.leg.height_max_m")),
                "m", "h reference before an operator sets one"),
          field("beta_max_rad", &S::beta_max_rad, in_range(0, 0.5), "rad", "\\|beta\\| range"),
          field("beta_rate_rad_s", &S::beta_rate_rad_s, up_to(10), "rad/s", "beta reference rate")),
      params::group(
          "safety",
          field("tilt_limit_rad", &S::tilt_limit_rad, up_to(1.5), "rad",
                "\\|theta\\| beyond this while balancing or jumping: SAFE_STOP"),
          field("roll_limit_rad", &S::roll_limit_rad, up_to(1.5), "rad",
                "\\|roll\\| beyond this while balancing or jumping: SAFE_STOP"),
          field("upright_tilt_rad", &S::upright_tilt_rad, up_to(1.5), "rad",
                "\\|theta\\| within this to start balancing, <= tilt_limit_rad"),
          field("maneuver_start_timeout_steps", &S::maneuver_start_timeout_steps,
                int_in_range(1, 100000), "steps",
                "a requested maneuver not active by then: aborted"),
          field("mode_publish_period_steps", &S::mode_publish_period_steps, int_in_range(1, 100000),
                "steps", "robot_mode every this many steps"),
          field("wheel_torque_limit_nm", &S::wheel_torque_limit_nm,
                up_to(ref(self.wheel_torque_limit_nm, "robot.wheel_motor.peak_torque_nm")), "Nm",
                "largest wheel torque passed on"),
          field("hip_torque_limit_nm", &S::hip_torque_limit_nm,
                up_to(ref(self.hip_torque_limit_nm, "robot.hip_motor.peak_torque_nm")), "Nm",
                "largest hip torque passed on"),
          field("hip_speed_limit_rad_s", &S::hip_speed_limit_rad_s,
                up_to(ref(self.hip_speed_limit_rad_s, "robot.hip_motor.max_speed_rad_s")), "rad/s",
                "largest hip speed passed on"),
          field("wheel_damping_max_nm_s_rad", &S::wheel_damping_max_nm_s_rad, up_to(50), "Nm s/rad",
                "largest wheel damping passed on"),
          field("hip_kp_max_nm_rad", &S::hip_kp_max_nm_rad, up_to(5000), "Nm/rad",
                "largest hip stiffness passed on"),
          field("hip_kd_max_nm_s_rad", &S::hip_kd_max_nm_s_rad, up_to(200), "Nm s/rad",
                "largest hip damping passed on")),
      params::group(
          "safe_state",
          params::choice("wheels", &S::safe_wheel_damping,
                         {{"damping", true}, {"zero_torque", false}},
                         "wheels in the safe state: damped or zero torque"),
          field("wheel_damping_nm_s_rad", &S::safe_wheel_damping_nm_s_rad,
                in_range(0,
                         ref(self.wheel_damping_max_nm_s_rad, "safety.wheel_damping_max_nm_s_rad")),
                "Nm s/rad", "wheel damping in the safe state"),
          params::choice("stop_wheels", &S::stop_wheel_damping,
                         {{"damping", true}, {"zero_torque", false}},
                         "wheels in SAFE_STOP and FAULT (the robot falls): damped or zero torque"),
          field("stop_wheel_damping_nm_s_rad", &S::stop_wheel_damping_nm_s_rad,
                in_range(0,
                         ref(self.wheel_damping_max_nm_s_rad, "safety.wheel_damping_max_nm_s_rad")),
                "Nm s/rad", "wheel damping then, with stop_wheels: damping"),
          field("hip_damping_nm_s_rad", &S::safe_hip_damping_nm_s_rad,
                in_range(0, ref(self.hip_kd_max_nm_s_rad, "safety.hip_kd_max_nm_s_rad")),
                "Nm s/rad", "hip damping in the safe state"),
          field("hold_hip_kp_nm_rad", &S::hold_hip_kp_nm_rad,
                in_range(0, ref(self.hip_kp_max_nm_rad, "safety.hip_kp_max_nm_rad")), "Nm/rad",
                "hip stiffness at the measured angles while the LQR has only the wheels"),
          field("hold_hip_kd_nm_s_rad", &S::hold_hip_kd_nm_s_rad,
                in_range(0, ref(self.hip_kd_max_nm_s_rad, "safety.hip_kd_max_nm_s_rad")),
                "Nm s/rad", "hip damping then")));
}

// Reads `robot` (through ascento::model::load_robot_params: limits, height range) and the
// supervisor section `section`. Throws params::ConfigError ("file:line: key: reason") for a
// missing section, an unknown key, a value out of its range, or a limit looser than the robot's.
SupervisorParams load_supervisor_params(const params::Tree& tree,
                                        const std::string& section = "supervisor");

}  // namespace ascento::supervisor
