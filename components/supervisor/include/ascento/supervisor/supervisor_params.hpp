// Parameters of the supervisor (section `supervisor:` of config/controllers.yaml) and the robot
// limits it enforces (section `robot:` of config/robot.yaml). SI units; steps are control steps
// (one per state estimate, 1 kHz).
#pragma once

#include <array>
#include <string>

#include "ascento/framework/params.hpp"

namespace ascento::supervisor {

struct SupervisorParams {
  double period_s = 0.001;  // control period, for the rate limits (0 < p <= 0.1)

  // Fusion. Controllers waited for from step 0 ([lqr, jump, recovery] order); the others are
  // waited for once they publish. A controller that misses a step is not waited for again until
  // it publishes again.
  std::array<bool, 3> wait_for{true, false, false};
  // Clock ticks without an estimate before SAFE_STOP (1..10).
  int estimate_stale_steps = 5;
  // Wall-clock bound on waiting for a step's inputs: real time (no lockstep clock) and lockstep.
  double realtime_timeout_s = 0.02;  // (0, 10]
  double lockstep_timeout_s = 2.0;   // (0, 60]

  // Operator and setpoint gating.
  bool enable_on_start = false;       // behave as if an operator had enabled (sim scenarios)
  int operator_stale_steps = 250;     // steps without operator_command before v, omega ramp to 0
  double v_max_m_s = 2.2;             // |v| range (0, 5]; paper: 8 km/h
  double omega_max_rad_s = 1.1;       // |omega| range (0, 5]; paper: 1.1 rad/s
  double accel_max_m_s2 = 1.5;        // v reference rate (0, 20]
  double yaw_accel_max_rad_s2 = 3.0;  // omega reference rate (0, 50]
  double height_rate_m_s = 0.2;       // h reference rate (0, 5]
  double height_default_m = 0.45;     // h reference before an operator sets one, in robot range
  double beta_max_rad = 0.2;          // |beta| range [0, 0.5]
  double beta_rate_rad_s = 0.5;       // (0, 10]

  // Safety.
  double tilt_limit_rad = 0.7;     // |theta| beyond this while balancing or jumping: SAFE_STOP
  double roll_limit_rad = 0.5;     // |roll| likewise
  double upright_tilt_rad = 0.15;  // |theta| within this to start balancing
  int maneuver_start_timeout_steps = 500;  // a requested maneuver not active by then: aborted
  int mode_publish_period_steps = 100;     // robot_mode every this many steps (10 Hz)

  // Proposal limits (defaults from robot.yaml; the supervisor section may only tighten them).
  double wheel_torque_limit_nm = 3.5;
  double wheel_damping_max_nm_s_rad = 5.0;
  double hip_torque_limit_nm = 40.0;
  double hip_speed_limit_rad_s = 12.0;
  double hip_angle_min_rad = -0.30;
  double hip_angle_max_rad = 0.87;
  double hip_kp_max_nm_rad = 500.0;
  double hip_kd_max_nm_s_rad = 20.0;
  double height_min_m = 0.31;  // robot.leg.height_min_m
  double height_max_m = 0.66;

  // The safe state.
  bool safe_wheel_damping = true;  // damping (true) or zero torque (false)
  double safe_wheel_damping_nm_s_rad = 0.3;
  double safe_hip_damping_nm_s_rad = 2.0;
  // Hips while balancing if the LQR asks only for the wheels: impedance at the measured angles.
  double hold_hip_kp_nm_rad = 60.0;
  double hold_hip_kd_nm_s_rad = 2.0;
};

// Reads `robot` (through ascento::model::load_robot_params: limits, height range) and the
// supervisor section `section`. Throws params::ConfigError ("file:line: key: reason") for a
// missing section, an unknown key, a value out of its range, or a limit looser than the robot's.
SupervisorParams load_supervisor_params(const params::Tree& tree,
                                        const std::string& section = "supervisor");

}  // namespace ascento::supervisor
