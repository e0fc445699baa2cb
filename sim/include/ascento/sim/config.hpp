// Simulator parameters: the `sim` section (config/sim.yaml: physics rate, sensor and noise
// figures, the geometry the collision model needs beyond config/robot.yaml), the `world` section
// of a world file (sim/worlds/*.yaml: ground and obstacles) and initial states
// (sim/initial_states.yaml). Loaders throw ascento::params::ConfigError "file:line: key: reason".
// SI units; body frame B (x forward, y left, z up, origin at the hip axis centre); world frame W
// (z up, x the robot's initial forward direction, origin on the ground).
#pragma once

#include <Eigen/Core>

#include <array>
#include <string>
#include <vector>

#include "ascento/framework/params.hpp"

namespace ascento::sim {

struct ImuConfig {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();
  double gyro_noise_std_rad_s = 0;         // white noise per sample
  double gyro_bias_std_rad_s = 0;          // initial bias left after calibration, per axis
  double gyro_bias_walk_rad_s_sqrt_s = 0;  // bias random walk
  double accel_noise_std_m_s2 = 0;
  double accel_bias_std_m_s2 = 0;
  double accel_bias_walk_m_s2_sqrt_s = 0;
  double gyro_range_rad_s = 0;  // saturation (> 0)
  double accel_range_m_s2 = 0;
  double temperature_c = 25;
};

struct WheelEncoderConfig {
  int counts_per_rev = 0;         // after quadrature decoding (> 0)
  int velocity_window_steps = 1;  // velocity = quantised position difference over this window
  double torque_noise_std_nm = 0;
  double bus_voltage_v = 0;
};

struct HipSensorConfig {
  int counts_per_rev = 0;
  double velocity_noise_std_rad_s = 0;
  double torque_noise_std_nm = 0;
  double temperature_c = 35;
};

struct TofSensorConfig {
  Eigen::Vector3d position_body_m = Eigen::Vector3d::Zero();
  Eigen::Vector3d direction_body = Eigen::Vector3d::UnitX();  // normalised on load
};

struct TofConfig {
  double rate_hz = 0;      // must divide the control rate
  double min_range_m = 0;  // readings outside [min, max] are invalid
  double max_range_m = 0;
  double noise_std_m = 0;
  std::vector<TofSensorConfig> sensors;  // at most 8; [0] left, [1] right
};

// Collision geometry and drive figures that config/robot.yaml does not hold: assumptions of the
// simulator, named as such in config/sim.yaml.
struct SimGeometry {
  Eigen::Vector3d body_box_size_m{0.25, 0.32, 0.18};
  Eigen::Vector3d body_box_center_m{-0.019, 0.0, 0.02};  // in B
  double leg_plane_y_m = 0.17;                           // |y| of the leg linkage planes
  double wheel_width_m = 0.03;        // tyre width (wheel centre at +-track_width/2)
  double tyre_edge_radius_m = 0.012;  // rounding of the tyre's profile
  double link_thickness_m = 0.025;    // collision cross-section of the leg bars
  double body_friction = 0.6;         // body and leg bars on the floor
  // Bumpers: boxes fixed to the body (part of its collider, massless), in B. They decide which
  // tilt the robot rests at when it falls forward or back (sim/README.md, "Resting positions").
  struct Box {
    Eigen::Vector3d center_m = Eigen::Vector3d::Zero();
    Eigen::Vector3d size_m = Eigen::Vector3d::Zero();
  };
  std::vector<Box> bumpers;
};

struct HipDriveConfig {
  double position_kp_nm_rad = 0;  // the drive's own gains in HIP_MODE_POSITION
  double position_kd_nm_s_rad = 0;
  // First-order lag of the delivered torque behind the demand (s), the drive's torque
  // bandwidth; 0 = instantaneous. Limits apply to the lagged torque too.
  double torque_time_constant_s = 0;
};

struct WheelDriveConfig {
  double torque_time_constant_s = 0;  // as HipDriveConfig's
};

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

  int substeps() const { return static_cast<int>(physics_rate_hz / control_rate_hz + 0.5); }
  double control_dt() const { return 1.0 / control_rate_hz; }
  double physics_dt() const { return 1.0 / physics_rate_hz; }
};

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
