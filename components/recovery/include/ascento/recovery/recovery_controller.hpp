// The fall-recovery controller (paper IV-C): stand-up from a resting position and sit-down.
// Constants equal the IDL's (idl/control.idl, estimate.idl; checked in the node), so the core
// needs no generated header. Arrays of two: [0] left, [1] right. SI units throughout.
//
// Stand-up, when the supervisor's mode becomes STANDING_UP, from the resting position of the
// estimate at that step:
//   LAYING   RETRACT (hips to the crouch, wheels free) -> CONTROLLED_EXTRACTION (hips extend
//            slowly along a trajectory, tilting the robot onto its wheels until sitting) ->
//            APPLY_TORQUE as from sitting.
//   SITTING  APPLY_TORQUE backward (negative) wheel torque: the reaction pitches the body forward.
//   PLANKING APPLY_TORQUE forward (positive) wheel torque: the reaction pitches the body back.
//            Torque is applied while |theta| > coast_tilt_rad, none below (the body coasts up).
//   -> HANDOVER once |theta| < handover_tilt_rad: request_balance set, the LQR takes both in that
//      step and brakes to idle.
//   SIDEWAYS is REFUSED (not recoverable); so is an unknown position away from upright. Upright
//   already (NONE, small tilt): HANDOVER at once.
// Sit-down, when the mode becomes SITTING_DOWN (from BALANCING): SIT_DOWN: hips to the crouch,
// a small wheel torque picks the direction (back: sitting, front: planking) -> DONE when the
// estimate reports a resting position and the body has stopped; the supervisor goes RESTING.
// Aborts (ABORTED, proposal inactive): non-finite input, a phase time-out, |roll| beyond the
// limit (tipping sideways), the mode leaving mid-maneuver.
//
// update() does not allocate or throw; targets are checked finite before they leave.
#pragma once

#include <array>
#include <cstdint>

#include "ascento/framework/params.hpp"
#include "ascento/model/robot_params.hpp"

namespace ascento::recovery {

enum class Phase : std::uint8_t {
  kIdle = 0,
  kRetract = 1,
  kControlledExtraction = 2,
  kApplyTorque = 3,
  kHandover = 4,
  kSitDown = 5,
  kDone = 6,
  kAborted = 7
};
enum class Resting : std::uint8_t {
  kNone = 0,
  kLaying = 1,
  kSitting = 2,
  kPlanking = 3,
  kSideways = 4
};
enum class Maneuver : std::uint8_t { kNone = 0, kStandUp = 2, kSitDown = 3 };  // MANEUVER_*
enum class Result : std::uint8_t { kInProgress = 0, kSucceeded = 1, kAborted = 2, kRefused = 3 };

inline constexpr std::uint8_t kModeBalancing = 3, kModeStandingUp = 2, kModeSittingDown = 5;
inline constexpr std::uint8_t kOwnNone = 0, kOwnBoth = 3;
inline constexpr std::uint8_t kWheelDisabled = 0, kWheelTorque = 1, kWheelDamping = 2;
inline constexpr std::uint8_t kHipDisabled = 0, kHipImpedance = 3;

struct RecoveryConfig {
  double period_s = 0.001;
  double hip_kp_nm_rad = 120, hip_kd_nm_s_rad = 4;  // impedance of every hip target
  double crouch_height_m = 0.31;                    // legs in, low CoM
  double retract_duration_s = 0.5;
  double retract_timeout_s = 2.0;  // after the trajectory ends
  double retract_tolerance_rad = 0.08;
  // Wheels damped while the legs move (retract, extraction): the robot stays where it lay
  // instead of rolling as the wheels are pulled in (0.24 m from sitting, measured).
  double retract_wheel_damping_nm_s_rad = 2.0;
  double extraction_height_m = 0.60;  // controlled extraction target
  double extraction_duration_s = 1.5;
  double extraction_timeout_s = 3.0;  // after the trajectory ends
  double sitting_tilt_rad = 1.1;      // |theta| below this after extraction = sitting
  double stand_torque_nm = 3.0;       // per wheel, <= the motor's peak
  double coast_tilt_rad = 0.45;       // no torque below this tilt
  // The torque stops once the body's rotational energy about the axle reaches this multiple of
  // the potential energy still to climb to upright (paper IV-C: "until the robot has enough
  // rotational energy to reach zero tilt angle").
  double energy_margin = 1.0;
  // The body rises at most this fast: the wheel torque falls off above it by rate_gain per
  // wheel (the paper's IMU, an ADIS16460, saturates at 100 deg/s = 1.75 rad/s, and the tilt
  // estimate with it).
  double max_rise_rate_rad_s = 1.2;
  double rate_gain_nm_s_rad = 10.0;
  double handover_tilt_rad = 0.2;
  double apply_timeout_s = 4.0;
  double apply_max_speed_m_s = 1.5;  // faster while the torque is on: skidding, not rising (abort)
  double roll_limit_rad = 0.6;
  double sit_torque_nm = 0.6;  // per wheel
  bool sit_backward = true;    // sit (lean back) rather than plank
  double sit_timeout_s = 5.0;
  // Falling faster than this, the wheels move under the body to brake it (rate_gain_nm_s_rad
  // per rad/s above it): the fall ends on the bumper, not with a slam.
  double max_fall_rate_rad_s = 2.0;
  double rest_rate_rad_s = 0.2;  // |theta_dot| below this = at rest
};

// Reads `recovery:`; heights inside the robot's range, torques within the wheel motor's.
RecoveryConfig load_recovery_config(const params::Node& node, const model::RobotParams& robot);

struct RecoveryInput {
  std::int64_t stamp_ns = 0;
  std::uint8_t mode = 0;  // RobotMode.mode last received
  double theta_rad = 0;   // full circle (-pi, pi], 0 upright, + forward
  double theta_dot_rad_s = 0;
  double v_m_s = 0;  // forward velocity of the axle midpoint
  double roll_rad = 0;
  std::array<double, 2> hip_position_rad{};
  std::array<double, 2> hip_velocity_rad_s{};
  Resting resting = Resting::kNone;
};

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

struct StatusEvent {
  std::int64_t stamp_ns = 0;
  Maneuver maneuver = Maneuver::kNone;
  Phase phase = Phase::kIdle;
  Phase previous_phase = Phase::kIdle;
  Result result = Result::kInProgress;
  double value = 0;  // the resting position stood up from (as a number), else 0
  std::array<char, 96> detail{};
};

struct RecoveryOutput {
  Proposal proposal;
  bool has_status = false;
  StatusEvent status;
};

class RecoveryController {
 public:
  RecoveryController(const model::RobotParams& robot, const RecoveryConfig& config);
  RecoveryOutput update(const RecoveryInput& in) noexcept;
  Phase phase() const noexcept { return phase_; }
  Maneuver maneuver() const noexcept { return maneuver_; }
  // Rotational energy of the body about the axle over the potential energy it still has to
  // climb to upright, for the crouched robot at tilt theta and rate theta_dot (>= 0).
  double energy_ratio(double theta_rad, double theta_dot_rad_s) const noexcept;

 private:
  void enter(Phase next, const RecoveryInput& in, RecoveryOutput& out, Result result,
             const char* detail) noexcept;
  void start_stand_up(const RecoveryInput& in, RecoveryOutput& out) noexcept;
  void hips_along(Targets& t, double q0, double q1, double duration_s,
                  double since_s) const noexcept;

  RecoveryConfig cfg_;
  model::LegKinematics legs_;
  double wheel_peak_nm_;
  double q_crouch_, q_extract_;
  // The crouched robot as a pendulum about the axle: inertia J and weight moment M g l, for the
  // energy the stand-up needs.
  double crouch_inertia_kg_m2_ = 0, crouch_weight_moment_nm_ = 0, crouch_theta_eq_rad_ = 0;
  bool from_laying_ = false;  // the stand-up began laying: retract, extract, retract again
  bool coasting_ = false;     // the torque phase has handed the rise to the body's momentum
  Phase phase_ = Phase::kIdle;
  Maneuver maneuver_ = Maneuver::kNone;
  std::uint8_t last_mode_ = 0;
  std::int64_t phase_start_ns_ = 0;
  double q_from_ = 0;     // mean hip angle where the current trajectory started
  double direction_ = 0;  // sign of the stand-up wheel torque
};

}  // namespace ascento::recovery
