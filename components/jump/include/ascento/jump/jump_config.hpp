// Parameters of the jump controller (section `jump:` of config/jump.yaml). SI units; hip angles
// follow from heights through the leg kinematics (config/robot.yaml).
#pragma once

#include <array>

#include "ascento/framework/params.hpp"
#include "ascento/jump/types.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::jump {

struct PresetConfig {
  double height_m = 0.1;            // wheel apex (m), (0, max_height_m]
  double forward_velocity_m_s = 0;  // |v| <= 2.2 m/s
  double trigger_distance_m = 0;    // step's face ahead of the wheels' front (ONTO_STEP), >= 0
};

struct JumpConfig {
  double period_s = 0.001;              // nominal step, used for the first step and after gaps
  double max_height_m = 0.5;            // largest wheel apex accepted (m)
  std::array<PresetConfig, 3> presets;  // indexed by Preset

  // Balancing check before a jump starts.
  double start_tilt_max_rad = 0.15;
  double abort_tilt_rad = 0.6;  // |theta| beyond this in a ground phase aborts

  // Retract: the hips follow a smooth trajectory to the crouch height while the LQR balances.
  double retract_height_m = 0.31;
  double retract_duration_s = 0.6;
  double retract_tolerance_rad = 0.05;
  double retract_timeout_s = 1.5;                     // after the trajectory ends
  double hold_kp_nm_rad = 150, hold_kd_nm_s_rad = 4;  // hip impedance in retract and trigger

  // Trigger.
  double velocity_tolerance_m_s = 0.15;
  double trigger_timeout_s = 6.0;  // velocity or step not reached: aborted
  double tof_max_age_s = 0.1;
  // Onto a step: where the ToF sensors sit on the body and where they look (body frame B: x
  // forward, z up, origin at the hip axis; both sensors share x and z). A reading shorter than
  // the flat floor's range from that pose (theta, leg height) by more than the margin hit an
  // obstacle; its point's horizontal distance ahead of the wheels' front is the step's distance.
  // Closer than the sensor can see the face from, the ray passes over the edge onto the top
  // (a point beyond the face), and the distance is carried on with the distance driven.
  std::array<double, 3> tof_position_body_m{0.12, 0.0, -0.07};
  std::array<double, 3> tof_direction_body{0.940, 0.0, -0.342};  // unit vector
  double tof_floor_margin_m = 0.06;

  // Extract: envelope torque scaled by the profile, plus a PID keeping the hips together.
  double takeoff_height_m = 0.65;  // extraction ends when the mean hip angle reaches this height's
  double sync_kp_nm_rad = 200, sync_ki_nm_rad_s = 400, sync_kd_nm_s_rad = 5;
  double extract_timeout_s = 0.5;
  double apex_margin_m = 0.10;  // added to the requested apex when choosing the profile
  // Smallest extraction torque scale, [0, 1]: a short extraction keeps the ground phase, in which
  // the hips' reaction pitches the body and the accelerometer's tilt is disturbed, brief. A low
  // jump is then higher than asked for (the predicted apex says by how much).
  double min_scale = 0.0;
  double predict_dt_s = 1e-4;  // integration step of the take-off prediction

  // Flight: spring-damper toward the tucked posture.
  double flight_height_m = 0.35;
  double flight_kp_nm_rad = 60, flight_kd_nm_s_rad = 2.5;
  double contact_min_flight_s = 0.05;  // contact is not looked for right after take-off
  double contact_torque_nm = 8.0;      // mean measured hip torque toward extension = touchdown
  double flight_timeout_s = 1.2;       // no touchdown by then: aborted (safe state)

  // Land: spring-damper absorbing the impact, then balancing resumes.
  double land_height_m = 0.40;
  double land_kp_nm_rad = 80, land_kd_nm_s_rad = 4;
  double land_duration_s = 0.25;
};

// Reads `jump:` and checks ranges against the robot (heights inside its 0.31..0.66 m range,
// gains non-negative, torques within the hip motor's). Throws params::ConfigError.
JumpConfig load_jump_config(const params::Node& node, const model::RobotParams& robot);

}  // namespace ascento::jump
