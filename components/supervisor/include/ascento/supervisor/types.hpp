// Plain data of the supervisor core: the inputs (estimate, proposals, operator commands) and the
// outputs (actuator targets, setpoint, mode report), with the message constants they use.
//
// These mirror idl/control.idl, idl/actuator.idl, idl/estimate.idl and idl/operator.idl field by
// field; the node copies between them and the generated types and checks at compile time that
// every constant below equals its IDL counterpart. The core includes no generated header (those
// pull in Fast DDS). Arrays of two are [0] left, [1] right.
#pragma once

#include <array>
#include <cstdint>

namespace ascento::supervisor {

// Supervisor modes (MODE_*).
enum class Mode : std::uint8_t {
  kStartup = 0,
  kResting = 1,
  kStandingUp = 2,
  kBalancing = 3,
  kJumping = 4,
  kSittingDown = 5,
  kSafeStop = 6,  // wheels damped (or zero torque), hips damped
  kFault = 7,     // like kSafeStop, latched until restart
};

// Reasons of a mode change (REASON_*).
enum class Reason : std::uint16_t {
  kNone = 0,
  kStartup = 1,
  kOperator = 2,
  kRestingDetected = 3,
  kUpright = 4,
  kManeuverDone = 5,
  kManeuverAborted = 6,
  kEstimateStale = 10,
  kProposalStale = 11,
  kTiltLimit = 12,
  kProposalInvalid = 13,
  kIdlMismatch = 14,
  kDisabled = 15,
  kNodeRequest = 17,  // a node's heartbeat asked for a sit-down or a safe stop
};

// Controller ids (CONTROLLER_*): owners in the mode report, ControlProposal.controller.
enum class Controller : std::uint8_t {
  kNone = 0,
  kSupervisor = 1,
  kLqr = 2,
  kJump = 3,
  kRecovery = 4,
};

// The three proposal topics, in this order: ctrl/lqr, ctrl/jump, ctrl/recovery.
enum class Slot : std::uint8_t { kLqr = 0, kJump = 1, kRecovery = 2 };
inline constexpr int kNumSlots = 3;

// OWN_*
inline constexpr std::uint8_t kOwnNone = 0;
inline constexpr std::uint8_t kOwnWheels = 1;
inline constexpr std::uint8_t kOwnHips = 2;
inline constexpr std::uint8_t kOwnBoth = 3;

// HIP_MODE_*, WHEEL_MODE_*
inline constexpr std::uint8_t kHipDisabled = 0;
inline constexpr std::uint8_t kHipPosition = 1;
inline constexpr std::uint8_t kHipTorque = 2;
inline constexpr std::uint8_t kHipImpedance = 3;
inline constexpr std::uint8_t kHipDamping = 4;
inline constexpr std::uint8_t kWheelDisabled = 0;
inline constexpr std::uint8_t kWheelTorque = 1;
inline constexpr std::uint8_t kWheelDamping = 2;

// JUMP_PHASE_*
inline constexpr std::uint8_t kJumpIdle = 0;
inline constexpr std::uint8_t kJumpRetract = 1;
inline constexpr std::uint8_t kJumpTrigger = 2;
inline constexpr std::uint8_t kJumpExtract = 3;
inline constexpr std::uint8_t kJumpFlight = 4;
inline constexpr std::uint8_t kJumpLand = 5;
inline constexpr std::uint8_t kJumpDone = 6;
inline constexpr std::uint8_t kJumpAborted = 7;

// RECOVERY_PHASE_*
inline constexpr std::uint8_t kRecoveryIdle = 0;
inline constexpr std::uint8_t kRecoveryRetract = 1;
inline constexpr std::uint8_t kRecoveryControlledExtraction = 2;
inline constexpr std::uint8_t kRecoveryApplyTorque = 3;
inline constexpr std::uint8_t kRecoveryHandover = 4;
inline constexpr std::uint8_t kRecoverySitDown = 5;
inline constexpr std::uint8_t kRecoveryDone = 6;
inline constexpr std::uint8_t kRecoveryAborted = 7;

// LQR_PHASE_* (highest value)
inline constexpr std::uint8_t kLqrPhaseMax = 1;

// RESTING_*
inline constexpr std::uint8_t kRestingNone = 0;
inline constexpr std::uint8_t kRestingLaying = 1;
inline constexpr std::uint8_t kRestingSitting = 2;
inline constexpr std::uint8_t kRestingPlanking = 3;
inline constexpr std::uint8_t kRestingSideways = 4;

// ESTIMATE_STATUS_INITIALIZING
inline constexpr std::uint16_t kEstimateInitializing = 1;

// REQUEST_*
inline constexpr std::uint8_t kRequestNone = 0;
inline constexpr std::uint8_t kRequestJump = 1;
inline constexpr std::uint8_t kRequestStandUp = 2;
inline constexpr std::uint8_t kRequestSitDown = 3;

// NODE_REQUEST_* (Heartbeat.request)
inline constexpr std::uint8_t kNodeRequestNone = 0;
inline constexpr std::uint8_t kNodeRequestSitDown = 1;
inline constexpr std::uint8_t kNodeRequestSafeStop = 2;

// SETPOINT_SOURCE_*
inline constexpr std::uint8_t kSourceNone = 0;
inline constexpr std::uint8_t kSourceOperator = 1;

// What goes to the four motors (ActuatorTargets).
struct Targets {
  std::uint8_t wheel_mode = kWheelDisabled;
  std::array<double, 2> wheel_torque_nm{0.0, 0.0};  // + drives forward
  double wheel_damping_nm_s_rad = 0;                // for kWheelDamping
  std::array<std::uint8_t, 2> hip_mode{kHipDisabled, kHipDisabled};
  std::array<double, 2> hip_position_rad{0.0, 0.0};  // leg-model convention (config/robot.yaml)
  std::array<double, 2> hip_velocity_rad_s{0.0, 0.0};
  std::array<double, 2> hip_torque_ff_nm{0.0, 0.0};
  std::array<double, 2> hip_kp_nm_rad{0.0, 0.0};
  std::array<double, 2> hip_kd_nm_s_rad{0.0, 0.0};
};

// One controller's proposal for one step (ControlProposal); raw values, validated by the core.
struct Proposal {
  std::int64_t stamp_ns = 0;    // stamp of the estimate it answers
  std::uint32_t source_id = 0;  // header.source_id of the writer
  std::uint8_t controller = 0;  // CONTROLLER_*
  bool active = false;
  std::uint8_t ownership = kOwnNone;  // OWN_* asked for
  std::uint8_t phase = 0;
  bool request_balance = false;  // the maneuver asks to hand over to balancing
  Targets targets;
};

// What the supervisor reads of a StateEstimate.
struct Estimate {
  std::int64_t stamp_ns = 0;
  std::uint32_t source_id = 0;
  double theta_rad = 0;  // forward tilt, full circle, 0 upright
  double theta_dot_rad_s = 0;
  double v_m_s = 0;
  double omega_rad_s = 0;
  double h_m = 0;
  double roll_rad = 0;  // sideways tilt, full circle
  std::array<double, 2> hip_position_rad{0.0, 0.0};
  std::array<double, 2> hip_velocity_rad_s{0.0, 0.0};
  bool ground_contact = true;
  std::uint8_t resting_position = kRestingNone;  // RESTING_*
  std::uint16_t status = 0;                      // ESTIMATE_STATUS_* bits
};

// An OperatorCommand.
struct OperatorInput {
  std::int64_t stamp_ns = 0;
  std::uint32_t source_id = 0;
  double v_m_s = 0;
  double omega_rad_s = 0;
  double h_m = 0;
  double beta_rad = 0;
  bool enable = false;
  std::uint8_t request = kRequestNone;
  std::uint32_t request_id = 0;  // a new id makes a new request
};

// The gated references (Setpoint).
struct SetpointOut {
  std::int64_t stamp_ns = 0;
  double v_m_s = 0;
  double omega_rad_s = 0;
  double h_m = 0;
  double beta_rad = 0;
  bool enabled = false;
  std::uint8_t source = kSourceNone;
};

inline constexpr std::size_t kDetailSize = 96;  // RobotMode.detail is string<96>

// The mode report (RobotMode).
struct ModeReport {
  std::int64_t stamp_ns = 0;
  Mode mode = Mode::kStartup;
  std::uint8_t phase = 0;  // phase of the active maneuver (0 outside one)
  Controller wheel_owner = Controller::kSupervisor;
  Controller hip_owner = Controller::kSupervisor;
  std::uint8_t resting_position = kRestingNone;
  Reason reason = Reason::kStartup;  // of the last mode change
  std::uint32_t rejected_proposals = 0;
  std::uint32_t safety_trips = 0;
  std::array<char, kDetailSize + 1> detail{};  // the last event: mode change or first rejection
};

// One answered step: exactly one command per step stamp.
struct StepOutput {
  std::int64_t stamp_ns = 0;  // the step this answers (estimate or clock stamp)
  Targets command;
  Mode mode = Mode::kStartup;
  SetpointOut setpoint;
};

}  // namespace ascento::supervisor
