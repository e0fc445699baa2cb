// Plain inputs and outputs of the jump core. Constants equal the IDL's (idl/control.idl,
// operator.idl, estimate.idl); the node checks that with static_asserts, so the core needs no
// generated (Fast DDS) header. Arrays of two: [0] left, [1] right.
#pragma once

#include <array>
#include <cstdint>

namespace ascento::jump {

// ControlProposal.phase of `ctrl/jump` (JUMP_PHASE_*).
enum class Phase : std::uint8_t {
  kIdle = 0,
  kRetract = 1,
  kTrigger = 2,
  kExtract = 3,
  kFlight = 4,
  kLand = 5,
  kDone = 6,
  kAborted = 7
};

inline constexpr std::uint8_t kModeBalancing = 3;  // MODE_BALANCING
inline constexpr std::uint8_t kModeJumping = 4;    // MODE_JUMPING

inline constexpr std::uint8_t kOwnNone = 0, kOwnHips = 2;                           // OWN_*
inline constexpr std::uint8_t kWheelDisabled = 0;                                   // WHEEL_MODE_*
inline constexpr std::uint8_t kHipDisabled = 0, kHipTorque = 2, kHipImpedance = 3;  // HIP_MODE_*

inline constexpr std::uint8_t kManeuverJump = 1;  // MANEUVER_JUMP
enum class Result : std::uint8_t { kInProgress = 0, kSucceeded = 1, kAborted = 2, kRefused = 3 };

// JumpParams.preset
enum class Preset : std::uint8_t { kOnSpot = 0, kWhileDriving = 1, kOntoStep = 2 };

// The operator's jump request (topic `jump_params`, latest sample).
struct JumpRequest {
  Preset preset = Preset::kOnSpot;
  double height_m = 0;              // wheel apex above the take-off floor; <= 0: the preset's
  double forward_velocity_m_s = 0;  // velocity at take-off (WHILE_DRIVING, ONTO_STEP)
  double trigger_distance_m =
      0;  // ToF distance to the step that triggers (ONTO_STEP); <= 0: preset's
};

// One step's inputs: the state estimate (units as in idl/estimate.idl), the supervisor's mode,
// and the latest ToF distance.
struct JumpInput {
  std::int64_t stamp_ns = 0;
  std::uint8_t mode = 0;  // RobotMode.mode last received
  double theta_rad = 0;   // forward tilt, 0 upright
  double theta_dot_rad_s = 0;
  double v_m_s = 0;                          // forward velocity of the axle midpoint
  std::array<double, 2> hip_position_rad{};  // leg-model convention: increasing extends
  std::array<double, 2> hip_velocity_rad_s{};
  std::array<double, 2> hip_torque_nm{};  // measured, + extends
  bool ground_contact = true;
  std::uint8_t resting_position = 0;  // RESTING_NONE = 0
  bool tof_valid = false;             // a valid ToF reading no older than tof_max_age_s
  double tof_distance_m = 0;          // nearest valid forward distance
};

// ActuatorTargets of the proposal (idl/actuator.idl).
struct Targets {
  std::uint8_t wheel_mode = kWheelDisabled;
  std::array<double, 2> wheel_torque_nm{};
  double wheel_damping_nm_s_rad = 0;
  std::array<std::uint8_t, 2> hip_mode{};
  std::array<double, 2> hip_position_rad{};
  std::array<double, 2> hip_velocity_rad_s{};
  std::array<double, 2> hip_torque_ff_nm{};
  std::array<double, 2> hip_kp_nm_rad{};
  std::array<double, 2> hip_kd_nm_s_rad{};
};

struct Proposal {
  bool active = false;
  std::uint8_t ownership = kOwnNone;
  Phase phase = Phase::kIdle;
  bool request_balance = false;
  Targets targets;
};

// A phase change (topic `maneuver_status`), stamped with the step it happened in.
struct StatusEvent {
  std::int64_t stamp_ns = 0;
  Phase phase = Phase::kIdle;
  Phase previous_phase = Phase::kIdle;
  Result result = Result::kInProgress;
  double value = 0;               // predicted wheel apex (m) at take-off, else 0
  std::array<char, 96> detail{};  // reason of a refusal or abort, NUL-terminated
};

struct JumpOutput {
  Proposal proposal;
  bool has_status = false;  // a phase changed in this step
  StatusEvent status;
};

}  // namespace ascento::jump
