// Plain C++ mirrors of the messages the simulator consumes and produces (idl/sensors.idl,
// idl/actuator.idl, idl/sim.idl). Field names, units, frames and array order ([0] left, [1]
// right) are those of the IDL, one field for one field, so the DDS node copies them across and
// the core needs no DDS. The integer constants repeat the IDL constants.
#pragma once

#include <array>
#include <cstdint>

namespace ascento::sim {

struct Header {
  std::int64_t stamp_ns = 0;  // sim time of the sample [ns]
  std::uint32_t seq = 0;      // +1 per sample of a topic, from 0
  std::uint32_t source_id = 0;
};

// ---- sensors.idl
inline constexpr std::uint16_t kImuStatusOk = 0;
inline constexpr std::uint16_t kImuStatusGyroSaturated = 1;
inline constexpr std::uint16_t kImuStatusAccelSaturated = 2;
inline constexpr std::uint16_t kImuStatusSampleMissed = 4;

inline constexpr std::uint8_t kDriveStateDisabled = 1;
inline constexpr std::uint8_t kDriveStateEnabled = 3;

struct Imu {
  Header header;
  std::array<double, 3> angular_velocity_rad_s{};    // body frame B
  std::array<double, 3> linear_acceleration_m_s2{};  // specific force, body frame B
  double temperature_c = 0;
  std::uint32_t sample_counter = 0;
  std::uint16_t status = 0;
};

struct WheelState {
  Header header;
  std::array<double, 2> position_rad{};  // encoder angle (wheel relative to its leg), unwrapped
  std::array<double, 2> velocity_rad_s{};
  std::array<double, 2> torque_nm{};  // torque the drive applies
  std::array<double, 2> bus_voltage_v{};
  std::array<std::uint16_t, 2> statusword{};
  std::array<std::uint16_t, 2> error_code{};
  std::array<std::uint8_t, 2> drive_state{};
};

struct HipState {
  Header header;
  std::array<double, 2> position_rad{};  // leg-model hip angle q (leg_kinematics.hpp)
  std::array<double, 2> velocity_rad_s{};
  std::array<double, 2> torque_nm{};  // measured actuator output torque (positive extends)
  std::array<double, 2> temperature_c{};
  std::array<std::uint16_t, 2> error_code{};
  std::array<std::uint8_t, 2> mode{};  // kHipMode* being executed
  std::array<std::uint8_t, 2> drive_state{};
};

inline constexpr int kTofMaxSensors = 8;

struct Tof {
  Header header;
  std::array<float, kTofMaxSensors> distance_m{};  // along each sensor's axis
  std::uint8_t valid_mask = 0;                     // bit i: distance_m[i] is valid
  std::uint8_t num_sensors = 0;
};

// ---- actuator.idl
inline constexpr std::uint8_t kHipModeDisabled = 0;
inline constexpr std::uint8_t kHipModePosition = 1;
inline constexpr std::uint8_t kHipModeTorque = 2;
inline constexpr std::uint8_t kHipModeImpedance = 3;
inline constexpr std::uint8_t kHipModeDamping = 4;

inline constexpr std::uint8_t kWheelModeDisabled = 0;
inline constexpr std::uint8_t kWheelModeTorque = 1;
inline constexpr std::uint8_t kWheelModeDamping = 2;

struct ActuatorTargets {
  std::uint8_t wheel_mode = kWheelModeDisabled;
  std::array<double, 2> wheel_torque_nm{};  // positive drives forward
  double wheel_damping_nm_s_rad = 0;
  std::array<std::uint8_t, 2> hip_mode{};  // default: both disabled
  std::array<double, 2> hip_position_rad{};
  std::array<double, 2> hip_velocity_rad_s{};
  std::array<double, 2> hip_torque_ff_nm{};
  std::array<double, 2> hip_kp_nm_rad{};
  std::array<double, 2> hip_kd_nm_s_rad{};
};

// ---- sim.idl
struct GroundTruth {
  Header header;
  std::array<double, 3> position_m{};              // body reference point (hip axis centre) in W
  std::array<double, 4> orientation_xyzw{};        // body to world
  std::array<double, 3> linear_velocity_m_s{};     // of the body reference point, in W
  std::array<double, 3> angular_velocity_rad_s{};  // in W
  double theta_rad = 0;
  double theta_dot_rad_s = 0;
  double v_m_s = 0;
  double omega_rad_s = 0;
  double h_m = 0;
  double roll_rad = 0;
  double gamma_rad = 0;
  std::array<double, 3> axle_midpoint_m{};
  std::array<double, 2> hip_position_rad{};
  std::array<double, 2> wheel_velocity_rad_s{};
  std::array<bool, 2> wheel_contact{};
  bool body_contact = false;
  double lowest_point_z_m = 0;
  double highest_point_z_m = 0;
  std::array<double, 3> external_force_n{};
  double payload_kg = 0;
  std::uint32_t active_disturbances = 0;  // bit (1 << kind) per active kind
  double linkage_closure_error_m = 0;
};

inline constexpr std::uint8_t kDisturbanceImpulse = 0;
inline constexpr std::uint8_t kDisturbanceForce = 1;
inline constexpr std::uint8_t kDisturbancePayload = 2;
inline constexpr std::uint8_t kDisturbanceSensorDropout = 3;
inline constexpr std::uint8_t kDisturbanceSensorBias = 4;
inline constexpr std::uint8_t kDisturbanceSensorNoise = 5;
inline constexpr std::uint8_t kDisturbanceCommandDrop = 6;
inline constexpr std::uint8_t kDisturbanceCommandDelay = 7;

inline constexpr std::uint8_t kSensorImu = 0;
inline constexpr std::uint8_t kSensorWheel = 1;
inline constexpr std::uint8_t kSensorHip = 2;
inline constexpr std::uint8_t kSensorTof = 3;

struct Disturbance {
  Header header;
  std::uint32_t id = 0;
  std::uint8_t kind = kDisturbanceImpulse;
  std::uint8_t sensor = kSensorImu;
  std::int64_t start_ns = 0;
  std::int64_t duration_ns = 0;
  std::array<double, 3> vector{};
  std::array<double, 3> point_body_m{};
  double magnitude = 0;
};

}  // namespace ascento::sim
