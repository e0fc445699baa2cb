// Simulator parameters: the `sim` section (config/sim.yaml: physics rate, sensor and noise
// figures, the geometry the collision model needs beyond config/robot.yaml), the `world` section
// of a world file (sim/worlds/*.yaml: ground and obstacles) and initial states
// (sim/initial_states.yaml). Loaders throw ascento::params::ConfigError "file:line: key: reason".
// SI units; body frame B (x forward, y left, z up, origin at the hip axis centre); world frame W
// (z up, x the robot's initial forward direction, origin on the ground).
#pragma once

#include <Eigen/Core>

#include <array>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/model/tof_mount.hpp"

namespace ascento::sim {

struct ImuConfig {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();
  double gyro_noise_std_rad_s = 0;
  double gyro_bias_std_rad_s = 0;
  double gyro_bias_walk_rad_s_sqrt_s = 0;
  double accel_noise_std_m_s2 = 0;
  double accel_bias_std_m_s2 = 0;
  double accel_bias_walk_m_s2_sqrt_s = 0;
  double gyro_range_rad_s = 0;
  double accel_range_m_s2 = 0;
  double temperature_c = 25;
};
inline auto describe(params::Tag<ImuConfig>) {
  using I = ImuConfig;
  using params::field;
  using params::non_negative;
  return params::fields(field("position_body_m", &I::position_body_m, "m", "the IMU in B"),
                        field("gyro_noise_std_rad_s", &I::gyro_noise_std_rad_s, non_negative(),
                              "rad/s", "gyro white noise per sample")
                            .required(),
                        field("gyro_bias_std_rad_s", &I::gyro_bias_std_rad_s, non_negative(),
                              "rad/s", "initial gyro bias left after calibration, per axis")
                            .required(),
                        field("gyro_bias_walk_rad_s_sqrt_s", &I::gyro_bias_walk_rad_s_sqrt_s,
                              non_negative(), "rad/s/sqrt(s)", "gyro bias random walk")
                            .required(),
                        field("accel_noise_std_m_s2", &I::accel_noise_std_m_s2, non_negative(),
                              "m/s^2", "accelerometer white noise per sample")
                            .required(),
                        field("accel_bias_std_m_s2", &I::accel_bias_std_m_s2, non_negative(),
                              "m/s^2", "initial accelerometer bias, per axis")
                            .required(),
                        field("accel_bias_walk_m_s2_sqrt_s", &I::accel_bias_walk_m_s2_sqrt_s,
                              non_negative(), "m/s^2/sqrt(s)", "accelerometer bias random walk")
                            .required(),
                        field("gyro_range_rad_s", &I::gyro_range_rad_s, params::positive(), "rad/s",
                              "gyro saturation")
                            .required(),
                        field("accel_range_m_s2", &I::accel_range_m_s2, params::positive(), "m/s^2",
                              "accelerometer saturation")
                            .required(),
                        field("temperature_c", &I::temperature_c, "degC", "reported temperature"));
}

struct WheelEncoderConfig {
  int counts_per_rev = 0;         // after quadrature decoding
  int velocity_window_steps = 1;  // velocity = quantised position difference over this window
  double torque_noise_std_nm = 0;
  double bus_voltage_v = 44.4;
};
inline params::Rule<int> positive_int() {
  return {[](const int& v) -> std::optional<std::string> {
            if (v > 0) return std::nullopt;
            return "must be > 0 (got " + std::to_string(v) + ")";
          },
          "> 0"};
}
inline auto describe(params::Tag<WheelEncoderConfig>) {
  using W = WheelEncoderConfig;
  using params::field;
  return params::fields(
      field("counts_per_rev", &W::counts_per_rev, positive_int(), "",
            "encoder counts per wheel turn, after quadrature decoding")
          .required(),
      field("velocity_window_steps", &W::velocity_window_steps, params::int_in_range(1, 64),
            "steps", "velocity = quantised position difference over this window"),
      field("torque_noise_std_nm", &W::torque_noise_std_nm, params::non_negative(), "Nm",
            "noise of the reported torque"),
      field("bus_voltage_v", &W::bus_voltage_v, params::positive(), "V",
            "reported supply voltage"));
}

struct HipSensorConfig {
  int counts_per_rev = 0;
  double velocity_noise_std_rad_s = 0;
  double torque_noise_std_nm = 0;
  double temperature_c = 35;
};
inline auto describe(params::Tag<HipSensorConfig>) {
  using H = HipSensorConfig;
  using params::field;
  return params::fields(
      field("counts_per_rev", &H::counts_per_rev, positive_int(), "", "encoder counts per hip turn")
          .required(),
      field("velocity_noise_std_rad_s", &H::velocity_noise_std_rad_s, params::non_negative(),
            "rad/s", "noise of the reported velocity"),
      field("torque_noise_std_nm", &H::torque_noise_std_nm, params::non_negative(), "Nm",
            "noise of the reported torque"),
      field("temperature_c", &H::temperature_c, "degC", "reported temperature"));
}

// A ToF sensor's mount (ascento/model/tof_mount.hpp), shared with the planner.
using TofSensorConfig = model::TofMount;

struct TofConfig {
  double rate_hz = 0;
  double min_range_m = 0;
  double max_range_m = 0;
  double noise_std_m = 0;
  std::vector<TofSensorConfig> sensors;  // [0] left, [1] right

  std::optional<params::Invalid> validate() const {
    if (max_range_m <= min_range_m) return params::Invalid{"max_range_m", "must be > min_range_m"};
    if (sensors.size() > 8) return params::Invalid{"sensors", "at most 8 sensors"};
    return std::nullopt;
  }
};
inline auto describe(params::Tag<TofConfig>) {
  using T = TofConfig;
  using params::field;
  return params::fields(
      field("rate_hz", &T::rate_hz, params::positive(), "Hz", "must divide the control rate")
          .required(),
      field("min_range_m", &T::min_range_m, params::non_negative(), "m",
            "readings outside [min, max] are invalid")
          .required(),
      field("max_range_m", &T::max_range_m, params::positive(), "m", "> min_range_m").required(),
      field("noise_std_m", &T::noise_std_m, params::non_negative(), "m", "range noise"),
      params::list("sensors", &T::sensors).required());
}

// Collision geometry and drive figures that config/robot.yaml does not hold: assumptions of the
// simulator, named as such in config/sim.yaml.
struct SimGeometry {
  Eigen::Vector3d body_box_size_m{0.25, 0.32, 0.18};
  Eigen::Vector3d body_box_center_m{-0.019, 0.0, 0.02};  // in B
  double leg_plane_y_m = 0.17;
  double wheel_width_m = 0.03;  // wheel centre at +-track_width/2
  double tyre_edge_radius_m = 0.012;
  double link_thickness_m = 0.025;
  double body_friction = 0.6;
  // Bumpers: boxes fixed to the body (part of its collider, massless), in B. They decide which
  // tilt the robot rests at when it falls forward or back (sim/README.md, "Resting positions").
  struct Box {
    Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d size_m = Eigen::Vector3d::Zero();

    std::optional<params::Invalid> validate() const {
      if (!(size_m.minCoeff() > 0)) return params::Invalid{"size_m", "every edge must be > 0"};
      return std::nullopt;
    }
  };
  std::vector<Box> bumpers;

  std::optional<params::Invalid> validate() const {
    if (tyre_edge_radius_m > 0.5 * wheel_width_m) {
      return params::Invalid{"tyre_edge_radius_m", "must be <= wheel_width_m / 2"};
    }
    if (bumpers.size() > 8) return params::Invalid{"bumpers", "at most 8 bumpers"};
    return std::nullopt;
  }
};
inline auto describe(params::Tag<SimGeometry::Box>) {
  using B = SimGeometry::Box;
  return params::fields(params::field("center_m", &B::center_m, "m", "box centre in B"),
                        params::field("size_m", &B::size_m, "m", "full extents, each > 0"));
}
inline auto describe(params::Tag<SimGeometry>) {
  using G = SimGeometry;
  using params::field;
  using params::positive;
  return params::fields(
      field("body_box_size_m", &G::body_box_size_m, "m", "collision box of the body"),
      field("body_box_center_m", &G::body_box_center_m, "m", "its centre in B"),
      field("leg_plane_y_m", &G::leg_plane_y_m, positive(), "m",
            "\\|y\\| of the leg linkage planes"),
      field("wheel_width_m", &G::wheel_width_m, positive(), "m", "tyre width"),
      field("tyre_edge_radius_m", &G::tyre_edge_radius_m, positive(), "m",
            "rounding of the tyre's profile, <= wheel_width_m / 2"),
      field("link_thickness_m", &G::link_thickness_m, positive(), "m",
            "collision cross-section of the leg bars"),
      field("body_friction", &G::body_friction, params::non_negative(), "",
            "body and leg bars on the floor"),
      params::list("bumpers", &G::bumpers));
}

struct HipDriveConfig {
  double position_kp_nm_rad = 150;  // the drive's own gains in HIP_MODE_POSITION
  double position_kd_nm_s_rad = 3;
  // First-order lag of the delivered torque behind the demand (s), the drive's torque
  // bandwidth; 0 = instantaneous. Limits apply to the lagged torque too.
  double torque_time_constant_s = 0;
};
inline auto describe(params::Tag<HipDriveConfig>) {
  using H = HipDriveConfig;
  using params::field;
  return params::fields(
      field("position_kp_nm_rad", &H::position_kp_nm_rad, params::positive(), "Nm/rad",
            "the drive's own stiffness in HIP_MODE_POSITION"),
      field("position_kd_nm_s_rad", &H::position_kd_nm_s_rad, params::non_negative(), "Nm s/rad",
            "its damping"),
      field("torque_time_constant_s", &H::torque_time_constant_s, params::in_range(0.0, 0.05), "s",
            "lag of the delivered torque behind the demand; 0: none"));
}

struct WheelDriveConfig {
  double torque_time_constant_s = 0;  // as HipDriveConfig's
};
inline auto describe(params::Tag<WheelDriveConfig>) {
  return params::fields(params::field(
      "torque_time_constant_s", &WheelDriveConfig::torque_time_constant_s,
      params::in_range(0.0, 0.05), "s", "lag of the delivered torque behind the demand; 0: none"));
}

// The simulated robot made different from robot.yaml, the model every controller keeps: a
// robustness draw (ascento scenario robustness) or a hand-made "what if". Neutral by default
// (scales 1, offsets 0), and then bit-identical to a run without it.
struct ModelErrorConfig {
  double body_mass_scale = 1.0;                      // the body's mass
  double body_inertia_scale = 1.0;                   // its principal inertias
  std::array<double, 3> body_com_offset_m{0, 0, 0};  // added to its centre of mass (B)
  double friction_scale = 1.0;                       // tyre and body friction
  double sensor_noise_scale = 1.0;                   // every sensor noise figure
  int actuator_delay_steps = 0;                      // commands executed this many steps late
  std::array<double, 3> gyro_bias_rad_s{0, 0, 0};    // added to the drawn gyro bias
  std::array<double, 3> accel_bias_m_s2{0, 0, 0};    // added to the drawn accelerometer bias
  bool neutral() const noexcept;
};
inline auto describe(params::Tag<ModelErrorConfig>) {
  using M = ModelErrorConfig;
  using params::field;
  using params::in_range;
  return params::fields(
      field("body_mass_scale", &M::body_mass_scale, in_range(0.5, 2.0), "",
            "the simulated body's mass over robot.yaml's"),
      field("body_inertia_scale", &M::body_inertia_scale, in_range(0.5, 2.0), "",
            "its inertias over robot.yaml's"),
      field("body_com_offset_m", &M::body_com_offset_m, in_range(-0.1, 0.1), "m",
            "added to its centre of mass (body frame)"),
      field("friction_scale", &M::friction_scale, in_range(0.1, 3.0), "",
            "tyre and body friction over the configured"),
      field("sensor_noise_scale", &M::sensor_noise_scale, in_range(0.0, 10.0), "",
            "every sensor noise figure over the configured"),
      field("actuator_delay_steps", &M::actuator_delay_steps, params::int_in_range(0, 20), "steps",
            "commands executed this many control steps late"),
      field("gyro_bias_rad_s", &M::gyro_bias_rad_s, in_range(-0.1, 0.1), "rad/s",
            "added to the drawn gyro bias"),
      field("accel_bias_m_s2", &M::accel_bias_m_s2, in_range(-1.0, 1.0), "m/s^2",
            "added to the drawn accelerometer bias"));
}

// The robot and the simulator's configuration the model error makes of them.
model::RobotParams with_model_error(model::RobotParams robot, const ModelErrorConfig& e);

struct SimConfig {
  double control_rate_hz = 1000;  // SimCore::step period
  double physics_rate_hz = 4000;  // integer multiple of control_rate_hz
  int solver_iterations = 50;
  double linkage_erp = 0.2;  // closure error correction per physics step (0, 1]
  bool fixed_base = false;   // test rigs only: the body is fixed in the world
  // Rolling resistance (robot.yaml) ramps from zero over this rolling speed (tanh), like a
  // tyre's hysteresis loss; a Coulomb-like step would hold the wheels at standstill.
  double rolling_resistance_smooth_m_s = 0.02;
  SimGeometry geometry;
  HipDriveConfig hip_drive;
  WheelDriveConfig wheel_drive;
  ImuConfig imu;
  WheelEncoderConfig wheel_encoder;
  HipSensorConfig hip_sensor;
  TofConfig tof;
  ModelErrorConfig model_error;

  // This configuration with the model error's sensor noise and friction applied.
  SimConfig with_model_error() const;
  int substeps() const { return static_cast<int>(std::lround(physics_rate_hz / control_rate_hz)); }
  double control_dt() const { return 1.0 / control_rate_hz; }
  double physics_dt() const { return 1.0 / physics_rate_hz; }
  std::optional<params::Invalid> validate() const;
};
inline auto describe(params::Tag<SimConfig>) {
  using S = SimConfig;
  using params::field;
  using params::section;
  return params::fields(
      field("control_rate_hz", &S::control_rate_hz, params::positive(), "Hz", "SimCore::step rate"),
      field("physics_rate_hz", &S::physics_rate_hz, params::positive(), "Hz",
            "physics steps, an integer multiple of control_rate_hz"),
      field("solver_iterations", &S::solver_iterations, params::int_in_range(1, 1000), "",
            "constraint solver iterations per physics step"),
      field("linkage_erp", &S::linkage_erp, params::in_range(0.01, 1.0), "",
            "linkage closure error corrected per physics step"),
      field("fixed_base", &S::fixed_base, "", "test rigs only: the body is fixed in the world"),
      field("rolling_resistance_smooth_m_s", &S::rolling_resistance_smooth_m_s, params::positive(),
            "m/s", "rolling resistance ramps in over this speed (tanh)"),
      section("geometry", &S::geometry), section("hip_drive", &S::hip_drive),
      section("wheel_drive", &S::wheel_drive), section("imu", &S::imu).required(),
      section("wheel_encoder", &S::wheel_encoder).required(),
      section("hip_sensor", &S::hip_sensor).required(), section("tof", &S::tof).required(),
      section("model_error", &S::model_error));
}

enum class ObstacleKind { kBox, kStep, kWall, kSlope };

// Every obstacle becomes one static box; the kinds only differ in how the box is specified.
struct Obstacle {
  ObstacleKind kind = ObstacleKind::kBox;
  Eigen::Vector3d center_m = Eigen::Vector3d::Zero();  // box centre in W
  Eigen::Vector3d size_m = Eigen::Vector3d::Ones();    // full extents along the box's axes
  double yaw_rad = 0;                                  // about W z
  double pitch_rad = 0;                                // about the box's y (slopes)
  double friction = 1.0;                               // surface factor (see WorldConfig)
};

struct WorldConfig {
  std::string name = "flat";
  // Contact friction = wheel_friction_coefficient (robot.yaml) x surface factor for the tyres,
  // body_friction (sim.yaml) x surface factor for every other part.
  double ground_friction = 1.0;
  std::vector<Obstacle> obstacles;
};

enum class InitialKind { kStanding, kResting, kFree };

struct InitialState {
  std::string name = "standing";
  InitialKind kind = InitialKind::kStanding;
  double height_m = 0.45;    // leg height h; used unless hip_angle_rad is given
  double hip_angle_rad = 0;  // leg-model hip angle, if has_hip_angle
  bool has_hip_angle = false;
  Eigen::Vector2d position_xy_m = Eigen::Vector2d::Zero();
  double yaw_rad = 0;
  double pitch_rad = 0;      // body pitch about its y axis (+ leans forward)
  double roll_rad = 0;       // body roll about its x axis
  double velocity_m_s = 0;   // forward velocity (standing)
  double drop_height_m = 0;  // lowest point above the ground at placement
  double settle_s = 0;       // resting: settling time before t = 0 (hips hold)
};

SimConfig load_sim_config(const ascento::params::Node& sim);
WorldConfig load_world_config(const ascento::params::Node& world);
// One named state of a section `initial_states:` (a mapping name -> state).
InitialState load_initial_state(const ascento::params::Node& states, const std::string& name);
InitialState parse_initial_state(const ascento::params::Node& state, const std::string& name);

}  // namespace ascento::sim
