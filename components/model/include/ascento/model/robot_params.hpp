// The robot's physical parameters (config/robot.yaml, section `robot:`), SI units throughout, and
// their loader. Frames: body frame B (x forward, y left, z up), origin at the hip axis centre
// (midpoint between the two hip axes). Leg geometry: see leg_kinematics.hpp.
#pragma once

#include <Eigen/Core>

#include "ascento/framework/params.hpp"
#include "ascento/model/leg_kinematics.hpp"

namespace ascento::model {

// A motor's torque-speed envelope: full `peak_torque_nm` up to `corner_speed_rad_s`, then falling
// linearly to zero at `max_speed_rad_s` (the no-load speed at the battery voltage), zero beyond.
struct MotorLimits {
  double peak_torque_nm = 0;            // > 0
  double corner_speed_rad_s = 0;        // 0 < corner <= max
  double max_speed_rad_s = 0;           // > 0
  double viscous_damping_nm_s_rad = 0;  // >= 0, joint friction torque = -damping * speed
  // The torque magnitude (Nm, >= 0) available at joint speed `speed_rad_s` (either sign).
  // NaN speed gives 0.
  double available_torque(double speed_rad_s) const noexcept;
};

struct RobotParams {
  double gravity_m_s2 = 9.81;
  double total_mass_kg = 0;  // checked against the sum of the parts (tolerance 1 %)

  // Body (everything rigidly fixed to the body: housing, electronics, batteries, hip motors).
  double body_mass_kg = 0;
  Eigen::Vector3d body_com_m = Eigen::Vector3d::Zero();          // in B, from the hip axis centre
  Eigen::Vector3d body_inertia_kg_m2 = Eigen::Vector3d::Zero();  // principal Ixx, Iyy, Izz at CoM

  // One leg's links (each leg identical). Mass of each bar, modelled as a slender rod between its
  // joints (thigh A-B, shank C-W, coupler D-C); the knee spring's mass is in the shank.
  double thigh_mass_kg = 0;
  double shank_mass_kg = 0;
  double coupler_mass_kg = 0;

  // One wheel assembly: hub motor, rim and tyre, centred on the axle W.
  double wheel_mass_kg = 0;             // moving with the axle (rotor and stator)
  double wheel_radius_m = 0;            // rolling radius
  double wheel_spin_inertia_kg_m2 = 0;  // rotating parts about the axle
  double wheel_tilt_inertia_kg_m2 = 0;  // whole assembly about a diameter
  double track_width_m = 0;             // distance between the two wheel contact points

  LinkageParams linkage;
  double hip_angle_min_rad = 0;  // mechanical range of the hip angle (leg-model convention)
  double hip_angle_max_rad = 0;
  double height_min_m = 0;  // working range of the leg height h (hip axis above ground)
  double height_max_m = 0;
  KneeSpring knee_spring;

  MotorLimits wheel_motor;  // torque at the wheel (direct drive)
  MotorLimits hip_motor;    // torque at the hip joint (ANYdrive output)

  double wheel_friction_coefficient = 0;  // Coulomb, rubber tyre on floor
  double wheel_rolling_resistance_m = 0;  // rolling resistance lever arm (m); torque = N * this

  // Derived: the total of the parts.
  double sum_of_masses_kg() const noexcept {
    return body_mass_kg + 2 * (thigh_mass_kg + shank_mass_kg + coupler_mass_kg + wheel_mass_kg);
  }
};

// Reads and validates the `robot` section. Throws ascento::params::ConfigError
// ("file:line: robot.key: reason") for a missing or unknown key, a non-positive mass, length or
// inertia, masses that do not add up to total_mass_kg, a linkage that does not close or whose
// height is not monotonic over the hip range, a height range outside the linkage's reach, or
// motor limits out of order.
RobotParams load_robot_params(const ascento::params::Node& robot);

// The leg kinematics of validated parameters (never throws for loaded params).
LegKinematics make_leg_kinematics(const RobotParams& p);

}  // namespace ascento::model
