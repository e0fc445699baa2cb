// Parameters of the jump controller (section `jump:` of config/jump.yaml). SI units; hip angles
// follow from heights through the leg kinematics (config/robot.yaml).
#pragma once

#include <array>
#include <optional>
#include <tuple>

#include "ascento/framework/params.hpp"
#include "ascento/jump/takeoff_model.hpp"
#include "ascento/jump/types.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::jump {

struct PresetConfig {
  double height_m = 0.1;            // wheel apex (m), (0, max_height_m]
  double forward_velocity_m_s = 0;  // |v| <= 2.2 m/s
  double trigger_distance_m = 0;    // step's face ahead of the wheels' front (ONTO_STEP), >= 0
};

struct JumpConfig {
  double period_s = 0.001;    // nominal step, used for the first step and after gaps
  double max_height_m = 0.5;  // largest wheel apex accepted (m)
  // Indexed by Preset: on the spot, while driving, onto a step.
  std::array<PresetConfig, 3> presets{{{0.10, 0.0, 0.0}, {0.10, 1.0, 0.0}, {0.15, 0.8, 0.35}}};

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
  int tof_sensors = 2;  // the first sensors of the `tof` sample that look ahead at the floor
  // Onto a step: where the ToF sensors sit on the body and where they look (body frame B: x
  // forward, z up, origin at the hip axis; both sensors share x and z). A reading shorter than
  // the flat floor's range from that pose (theta, leg height) by more than the margin hit an
  // obstacle; its point's horizontal distance ahead of the wheels' front is the step's distance.
  // Closer than the sensor can see the face from, the ray passes over the edge onto the top
  // (a point beyond the face), and the distance is carried on with the distance driven.
  std::array<double, 3> tof_position_body_m{0.12, 0.0, -0.07};
  std::array<double, 3> tof_direction_body{0.940, 0.0, -0.342};  // unit vector (normalised)
  double tof_floor_margin_m = 0.06;

  // Extract: envelope torque scaled by the profile, plus a PID keeping the hips together.
  double takeoff_height_m = 0.65;  // extraction ends when the mean hip angle reaches this height's
  double sync_kp_nm_rad = 200, sync_ki_nm_rad_s = 400, sync_kd_nm_s_rad = 5;
  double extract_timeout_s = 0.5;
  // Smallest extraction torque scale, [0, 1]: a short extraction keeps the ground phase, in which
  // the hips' reaction pitches the body and the accelerometer's tilt is disturbed, brief. A low
  // jump is then higher than asked for (the predicted apex says by how much).
  double min_scale = 0.0;
  // In (0, 1]: every jump extends at this torque scale whatever height it asks for (the
  // calibration's runs); 0: the scale comes from the request through the take-off model.
  double calibration_scale = 0.0;
  double predict_dt_s = 1e-4;  // integration step of the take-off prediction
  // The take-off model's calibration (TakeoffCalibration, README "Calibration"): measured in
  // the simulator by components/jump/calibration/calibrate.sh.
  double torque_efficiency = 1.0, torque_offset_nm = 0.0, liftoff_ratio = 0.0;
  double tuck_share = 1.0, tuck_time_s = 0.0;
  TakeoffCalibration calibration() const noexcept {
    return {torque_efficiency, torque_offset_nm, liftoff_ratio, tuck_share, tuck_time_s};
  }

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

  std::optional<params::Invalid> validate() const;
};

// The keys of the phases after take-off: flight and land.
inline auto after_takeoff_keys(const model::RobotParams& robot) {
  using J = JumpConfig;
  using params::field;
  using params::group;
  using params::in_range;
  const auto gain = [](double hi) { return in_range(0.0, hi); };
  return params::fields(
      group("flight",
            field("height_m", &J::flight_height_m, model::height_range(robot), "m",
                  "tucked posture in flight"),
            field("kp_nm_rad", &J::flight_kp_nm_rad, gain(1000.0), "Nm/rad",
                  "hip stiffness in flight"),
            field("kd_nm_s_rad", &J::flight_kd_nm_s_rad, gain(50.0), "Nm s/rad",
                  "hip damping in flight"),
            field("contact_min_flight_s", &J::contact_min_flight_s, in_range(0.0, 1.0), "s",
                  "contact is not looked for this long after take-off"),
            field("contact_torque_nm", &J::contact_torque_nm,
                  in_range(0.1, params::ref(robot.hip_motor.peak_torque_nm,
                                            "robot.hip_motor.peak_torque_nm")),
                  "Nm", "mean measured hip torque toward extension: touchdown"),
            field("timeout_s", &J::flight_timeout_s, in_range(0.05, 5.0), "s",
                  "no touchdown by then: aborted (safe state), > contact_min_flight_s"),
            field("tuck_share", &J::tuck_share, in_range(0.0, 1.0), "",
                  "calibration: share of the tuck's geometric wheel lift reached in flight"),
            field("tuck_time_s", &J::tuck_time_s, in_range(0.0, 1.0), "s",
                  "calibration: time the tuck takes to reach it; 0: from the hips' speed")),
      group("land",
            field("height_m", &J::land_height_m, model::height_range(robot), "m",
                  "leg height absorbing the impact"),
            field("kp_nm_rad", &J::land_kp_nm_rad, gain(1000.0), "Nm/rad", "hip stiffness"),
            field("kd_nm_s_rad", &J::land_kd_nm_s_rad, gain(50.0), "Nm s/rad", "hip damping"),
            field("duration_s", &J::land_duration_s, in_range(0.001, 5.0), "s",
                  "then balancing resumes")));
}

// The keys of `jump:`; heights within the robot's range, torques within its hip motor's.
inline auto describe(params::Tag<JumpConfig>, const JumpConfig& self,
                     const model::RobotParams& robot) {
  using J = JumpConfig;
  using params::field;
  using params::group;
  using params::in_range;
  const auto preset = [&] {
    using P = PresetConfig;
    return params::fields(
        field("height_m", &P::height_m,
              in_range(0.01, params::ref(self.max_height_m, "max_height_m")), "m", "wheel apex"),
        field("forward_velocity_m_s", &P::forward_velocity_m_s, in_range(-2.2, 2.2), "m/s",
              "forward velocity at take-off"),
        field("trigger_distance_m", &P::trigger_distance_m, in_range(0.0, 5.0), "m",
              "onto a step: the step's face ahead of the wheels' front at the trigger"));
  };
  const auto gain = [](double hi) { return in_range(0.0, hi); };
  return std::tuple_cat(
      params::fields(
          field("period_s", &J::period_s, in_range(1e-4, 0.1), "s",
                "nominal step, used for the first step and after gaps"),
          field("max_height_m", &J::max_height_m, in_range(0.01, 1.5), "m",
                "largest wheel apex accepted"),
          group("presets", params::section("on_spot", params::at(&J::presets, 0), preset()),
                params::section("while_driving", params::at(&J::presets, 1), preset()),
                params::section("onto_step", params::at(&J::presets, 2), preset())),
          field("start_tilt_max_rad", &J::start_tilt_max_rad, in_range(0.0, 0.5), "rad",
                "\\|theta\\| at most this for a jump to start"),
          field("abort_tilt_rad", &J::abort_tilt_rad, in_range(0.05, 1.5), "rad",
                "\\|theta\\| beyond this in a ground phase aborts"),
          group("retract",
                field("height_m", &J::retract_height_m, model::height_range(robot), "m",
                      "crouch height"),
                field("duration_s", &J::retract_duration_s, in_range(0.01, 5.0), "s",
                      "duration of the hip trajectory to the crouch"),
                field("tolerance_rad", &J::retract_tolerance_rad, in_range(0.001, 0.5), "rad",
                      "hip angles within this of the crouch: retracted"),
                field("timeout_s", &J::retract_timeout_s, in_range(0.01, 10.0), "s",
                      "not retracted this long after the trajectory: aborted"),
                field("kp_nm_rad", &J::hold_kp_nm_rad, gain(1000.0), "Nm/rad",
                      "hip stiffness in retract and trigger"),
                field("kd_nm_s_rad", &J::hold_kd_nm_s_rad, gain(50.0), "Nm s/rad",
                      "hip damping in retract and trigger")),
          group("trigger",
                field("velocity_tolerance_m_s", &J::velocity_tolerance_m_s, params::positive(),
                      "m/s", "velocity within this of the preset's: triggered"),
                field("timeout_s", &J::trigger_timeout_s, in_range(0.01, 60.0), "s",
                      "velocity or step not reached by then: aborted"),
                field("tof_max_age_s", &J::tof_max_age_s, in_range(0.001, 1.0), "s",
                      "oldest ToF reading used"),
                field("tof_sensors", &J::tof_sensors, params::int_in_range(1, 8), "",
                      "the first sensors of a tof sample the trigger reads"),
                field("tof_position_body_m", &J::tof_position_body_m, in_range(-1.0, 1.0), "m",
                      "the ToF sensors in the body frame")
                    .required(),
                field("tof_direction_body", &J::tof_direction_body, in_range(-1.0, 1.0), "",
                      "where they look: a unit vector in the body frame, x > 0.1")
                    .required(),
                field("tof_floor_margin_m", &J::tof_floor_margin_m, in_range(0.005, 1.0), "m",
                      "a reading this much shorter than the floor's: an obstacle")),
          group("extract",
                field("takeoff_height_m", &J::takeoff_height_m, model::height_range(robot), "m",
                      "extraction ends at this height's hip angle, > retract.height_m + 0.05"),
                field("sync_kp_nm_rad", &J::sync_kp_nm_rad, gain(2000.0), "Nm/rad",
                      "PID keeping the hips together: P"),
                field("sync_ki_nm_rad_s", &J::sync_ki_nm_rad_s, gain(20000.0), "Nm/(rad s)", "I"),
                field("sync_kd_nm_s_rad", &J::sync_kd_nm_s_rad, gain(50.0), "Nm s/rad", "D"),
                field("timeout_s", &J::extract_timeout_s, in_range(0.01, 5.0), "s",
                      "extraction not done by then: aborted"),
                field("predict_dt_s", &J::predict_dt_s, in_range(1e-6, 1e-3), "s",
                      "integration step of the take-off prediction"),
                field("min_scale", &J::min_scale, in_range(0.0, 1.0), "",
                      "smallest extraction torque scale (keeps the ground phase brief)"),
                field("calibration_scale", &J::calibration_scale, in_range(0.0, 1.0), "",
                      "in (0, 1]: every jump at this torque scale, whatever it asks (calibration "
                      "runs); 0: from the request"),
                field("torque_efficiency", &J::torque_efficiency, in_range(0.3, 1.5), "",
                      "calibration: share of the commanded hip torque that extends the legs"),
                field("torque_offset_nm", &J::torque_offset_nm, in_range(-5.0, 5.0), "Nm",
                      "calibration: constant hip torque the take-off model misses"),
                field("liftoff_ratio", &J::liftoff_ratio, in_range(0.0, 1.0), "",
                      "calibration: CoM speed after the wheels' pick-up per take-off speed; 0: "
                      "the mass ratio"))),
      after_takeoff_keys(robot));
}

// Reads `jump:` and checks ranges against the robot (heights inside its 0.31..0.66 m range,
// gains non-negative, torques within the hip motor's). Throws params::ConfigError.
JumpConfig load_jump_config(const params::Node& node, const model::RobotParams& robot);

}  // namespace ascento::jump
