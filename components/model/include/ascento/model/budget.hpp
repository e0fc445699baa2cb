// Energy and torque budgets of the robot from its parameters: what a jump and the balancing
// controller can get out of the actuators (components/model/README.md quotes the figures).
#pragma once

#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::model {

// A vertical jump on the spot: both hips at their torque-speed envelope, plus the knee springs,
// extend the legs from height_min to height_max with the wheels on the ground; the body (with
// the legs) is the moving mass. At full extension the legs stop and pull the wheels up
// (inelastic pick-up, momentum conserved); the robot then flies ballistically.
struct JumpBudget {
  double start_height_m = 0, takeoff_height_m = 0;
  double moving_mass_kg = 0;     // body + legs
  double hip_work_j = 0;         // both hips, over the extension
  double spring_energy_j = 0;    // both knee springs, released over the extension
  double damping_loss_j = 0;     // hip joint friction over the extension
  double potential_gain_j = 0;   // of the moving mass
  double takeoff_kinetic_j = 0;  // of the moving mass at full extension
  double takeoff_speed_m_s = 0;  // of the moving mass at full extension
  double liftoff_speed_m_s = 0;  // of the whole robot's CoM after the wheels are picked up
  double com_apex_rise_m = 0;    // ballistic rise of the CoM after lift-off
  double extension_time_s = 0;
  double peak_hip_speed_rad_s = 0;
  double time_speed_limited_s = 0;  // time the hip ran above its corner speed
  double flight_time_to_apex_s = 0;
  double retraction_time_s = 0;  // full retraction at the hip speed limit
  double wheel_clearance_m = 0;  // wheel bottom above the ground at apex, legs retracted
};

// Integrates the extension with step dt_s (s). Throws std::invalid_argument if the legs cannot
// lift the robot at all (hip plus spring force below the weight at the start).
JumpBudget jump_budget(const RobotParams& robot, const LegKinematics& legs, double dt_s = 1e-5);

// Wheel torque needs of balancing and driving at leg height h.
struct TorqueBudget {
  double height_m = 0;
  double com_height_m = 0;           // substitute CoM above the axle
  double static_tilt_limit_rad = 0;  // largest tilt the total wheel torque can hold statically
  double max_acceleration_m_s2 = 0;  // steady acceleration at the total torque limit
  double tilt_at_max_acceleration_rad = 0;
  double hold_torque_per_hip_nm = 0;  // hip torque to stand at h without the spring
  double spring_hip_torque_nm = 0;    // what the spring gives at h
  double top_speed_m_s = 0;           // wheel motor no-load speed at the rim
};

TorqueBudget torque_budget(const RobotParams& robot, const LegKinematics& legs, double height_m);

}  // namespace ascento::model
