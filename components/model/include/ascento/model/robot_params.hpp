// The robot's physical parameters (config/robot.yaml, section `robot:`), SI units throughout, and
// their loader. Frames: body frame B (x forward, y left, z up), origin at the hip axis centre
// (midpoint between the two hip axes). Leg geometry: see leg_kinematics.hpp.
#pragma once

#include <Eigen/Core>

#include <optional>
#include <string>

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
  std::optional<params::Invalid> validate() const;
};
inline auto describe(params::Tag<MotorLimits>) {
  using M = MotorLimits;
  using params::field;
  return params::fields(
      field("peak_torque_nm", &M::peak_torque_nm, params::positive(), "Nm", "full torque")
          .required(),
      field("corner_speed_rad_s", &M::corner_speed_rad_s, params::positive(), "rad/s",
            "full torque up to this speed, <= max_speed_rad_s")
          .required(),
      field("max_speed_rad_s", &M::max_speed_rad_s, params::positive(), "rad/s",
            "no-load speed at the battery voltage: zero torque")
          .required(),
      field("viscous_damping_nm_s_rad", &M::viscous_damping_nm_s_rad, params::non_negative(),
            "Nm s/rad", "joint friction torque = -damping * speed"));
}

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
  // Ranges in order, masses adding up, inertias, the linkage closing over the height range.
  std::optional<params::Invalid> validate() const;
};

// The keys of `robot:`: all required but gravity_m_s2, viscous damping and rolling resistance.
inline auto describe(params::Tag<RobotParams>) {
  using R = RobotParams;
  using params::field;
  using params::in_range;
  using params::non_negative;
  using params::positive;
  using L = LinkageParams;
  using K = KneeSpring;
  const auto linkage = params::fields(
      field("thigh_length_m", &L::thigh_length_m, positive(), "m", "\\|AB\\|").required(),
      field("shank_length_m", &L::shank_length_m, positive(), "m", "\\|BW\\|, knee to wheel axle")
          .required(),
      field("shank_extension_m", &L::shank_extension_m, positive(), "m",
            "\\|BC\\|, knee to coupler joint (beyond the knee)")
          .required(),
      field("coupler_length_m", &L::coupler_length_m, positive(), "m", "\\|DC\\|").required(),
      field("coupler_pivot_x_m", &L::coupler_pivot_x_m, "m", "D.x in the sagittal body frame")
          .required(),
      field("coupler_pivot_z_m", &L::coupler_pivot_z_m, "m", "D.z").required(),
      field("branch", &L::branch,
            params::Rule<int>(
                [](const int& b) -> std::optional<std::string> {
                  if (b == 1 || b == -1) return std::nullopt;
                  return "must be +1 or -1 (got " + std::to_string(b) + ")";
                },
                "+1, -1"),
            "", "assembly branch: sign of cross(C - D, B - D)")
          .required());
  const auto spring = params::fields(
      field("stiffness_nm_rad", &K::stiffness_nm_rad, non_negative(), "Nm/rad",
            "knee torque per rad of flexion")
          .required(),
      field("preload_nm", &K::preload_nm, non_negative(), "Nm", "knee torque at full extension")
          .required());
  return params::fields(
      field("gravity_m_s2", &R::gravity_m_s2, in_range(9.7, 9.9), "m/s^2", "gravity"),
      field("total_mass_kg", &R::total_mass_kg, positive(), "kg",
            "the parts must add up to it within 1 %")
          .required(),
      params::group(
          "body",
          field("mass_kg", &R::body_mass_kg, positive(), "kg",
                "everything fixed to the body (housing, electronics, batteries, hip motors)")
              .required(),
          field("com_m", &R::body_com_m, in_range(-0.5, 0.5), "m",
                "centre of mass in B, from the hip axis centre")
              .required(),
          field("inertia_kg_m2", &R::body_inertia_kg_m2, positive(), "kg m^2",
                "principal Ixx, Iyy, Izz at the CoM (triangle inequality)")
              .required())
          .required(),
      params::group(
          "leg",
          field("thigh_mass_kg", &R::thigh_mass_kg, positive(), "kg", "thigh bar A-B").required(),
          field("shank_mass_kg", &R::shank_mass_kg, positive(), "kg",
                "shank bar C-W, the knee spring's mass included")
              .required(),
          field("coupler_mass_kg", &R::coupler_mass_kg, positive(), "kg", "coupler bar D-C")
              .required(),
          params::section("linkage", &R::linkage, linkage).required(),
          field("hip_angle_min_rad", &R::hip_angle_min_rad, in_range(-3.2, 3.2), "rad",
                "mechanical range of the hip angle (leg-model convention)")
              .required(),
          field("hip_angle_max_rad", &R::hip_angle_max_rad, in_range(-3.2, 3.2), "rad",
                "... its upper end, > hip_angle_min_rad")
              .required(),
          field("height_min_m", &R::height_min_m, positive(), "m",
                "working range of the leg height (hip axis above ground)")
              .required(),
          field("height_max_m", &R::height_max_m, positive(), "m",
                "... its upper end, within the linkage's reach")
              .required(),
          params::section("knee_spring", &R::knee_spring, spring).required())
          .required(),
      params::group(
          "wheel",
          field("mass_kg", &R::wheel_mass_kg, positive(), "kg",
                "one wheel assembly moving with the axle")
              .required(),
          field("radius_m", &R::wheel_radius_m, in_range(0.02, 0.3), "m", "rolling radius")
              .required(),
          field("spin_inertia_kg_m2", &R::wheel_spin_inertia_kg_m2, positive(), "kg m^2",
                "rotating parts about the axle, <= mass * radius^2")
              .required(),
          field("tilt_inertia_kg_m2", &R::wheel_tilt_inertia_kg_m2, positive(), "kg m^2",
                "whole assembly about a diameter")
              .required(),
          field("friction_coefficient", &R::wheel_friction_coefficient, in_range(0.05, 2.0), "",
                "Coulomb, rubber tyre on floor")
              .required(),
          field("rolling_resistance_m", &R::wheel_rolling_resistance_m, in_range(0.0, 0.02), "m",
                "rolling resistance lever arm: torque = N * this"))
          .required(),
      field("track_width_m", &R::track_width_m, in_range(0.05, 2.0), "m",
            "distance between the two wheel contact points")
          .required(),
      params::section("wheel_motor", &R::wheel_motor).required(),
      params::section("hip_motor", &R::hip_motor).required());
}

// The leg's working height range, for parameters bounded by it (shown by name in the tables).
inline params::Rule<double> height_range(const RobotParams& robot) {
  return params::in_range(params::ref(robot.height_min_m, "robot.leg.height_min_m"),
                          params::ref(robot.height_max_m, "robot.leg.height_max_m"));
}

// Reads and validates the `robot` section. Throws ascento::params::ConfigError
// ("file:line: robot.key: reason") for a missing or unknown key, a non-positive mass, length or
// inertia, masses that do not add up to total_mass_kg, a linkage that does not close or whose
// height is not monotonic over the hip range, a height range outside the linkage's reach, or
// motor limits out of order.
RobotParams load_robot_params(const ascento::params::Node& robot);

// The leg kinematics of validated parameters (never throws for loaded params).
LegKinematics make_leg_kinematics(const RobotParams& p);

}  // namespace ascento::model
