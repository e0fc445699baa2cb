// Replay of a closed-loop recording into the component cores, straight from the MCAP file (no
// DDS), fed exactly as their nodes feed them (each sample through the generated msg::from_wire
// into the core, each output through msg::to_wire, as the framework does for the nodes), and
// every output compared bit for bit with the recorded one (test/replay/README.md).
//
// Estimator: per step (sample stamp), the recorded wheel_state, hip_state and imu samples in the
// simulator's publishing order go through the Synchronizer; each fused input updates the
// Estimator; each valid estimate is the next state_estimate the node published.
// The order of a node's inputs is the order they were published (publish time, the DDS source
// timestamp the recorder keeps: one host, one clock).
// LQR: each recorded state_estimate (what the LQR node received) goes through LqrStage after
// every recorded setpoint and robot_mode published before it (in lockstep the supervisor
// answers step k-1, setpoint and mode included, before step k's sensors exist); each proposal
// is the next ctrl/lqr the node published.
// Jump and recovery: likewise each recorded state_estimate after every robot_mode (the jump
// also every tof and jump_params) published before it; each proposal is the next ctrl/jump
// (ctrl/recovery), each status the next maneuver_status of that maneuver.
// Supervisor: every recorded input (operator_command, state_estimate, ctrl/lqr, ctrl/jump,
// ctrl/recovery, and the simulator's clock tick of each step, which the recording does not hold:
// its stamp is the step's, published just before the step's sensors) in the order it was
// published, over the steps whose inputs all arrived; its setpoints, actuator_commands and
// robot_modes are the recorded ones.
// Comparison: the replayed message (header seq and source_id taken from the recorded one: they
// are the publisher's) serialized as DDS does (CDR, Fast CDR) must equal the recorded payload
// byte for byte. The first difference is named: topic, index, stamp, field, both values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ascento/estimator/estimator_params.hpp"
#include "ascento/framework/params.hpp"
#include "ascento/idl/parser.hpp"
#include "ascento/jump/jump_config.hpp"
#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/mcap/reader.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/msg/actuator.h"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"
#include "ascento/msg/operator.h"
#include "ascento/msg/sensors.h"
#include "ascento/recovery/recovery_controller.hpp"
#include "ascento/supervisor/supervisor_params.hpp"
#include "ascento/topics.hpp"

namespace ascento::replay {

// The parameters the nodes load, from the same sections (`robot`, `estimator`, `lqr`, `jump`,
// `recovery`, `supervisor`) of the same files; the last three only when a file holds them
// (config/jump.yaml, config/recovery.yaml, config/controllers.yaml). Throws params::ConfigError
// (file:line: key: reason).
struct StackConfig {
  model::RobotParams robot;
  estimator::EstimatorParams estimator;
  lqr::LqrConfig lqr;
  std::shared_ptr<const lqr::GainSchedule> schedule;
  std::optional<jump::JumpConfig> jump;
  std::optional<recovery::RecoveryConfig> recovery;
  std::optional<supervisor::SupervisorParams> supervisor;
};
StackConfig load_stack_config(const params::Tree& tree);
StackConfig load_stack_config(const std::vector<std::string>& files,
                              const std::vector<std::string>& overrides = {});
// What config/deployments/sim-recorded-maneuvers.yaml gives the nodes (the maneuvers reference):
// each node's files from `config_dir` (their sections do not overlap), the supervisor's two
// overrides, then `overrides`.
StackConfig load_maneuvers_config(const std::string& config_dir,
                                  std::vector<std::string> overrides = {});

template <class T>
struct Recorded {
  T msg;
  std::vector<std::byte> payload;  // as recorded: CDR with its encapsulation header
  std::uint64_t log_time_ns = 0;
  std::uint64_t publish_time_ns = 0;  // the DDS source timestamp (wall clock of the writer)
};

// A recording's inputs and outputs of the cores, decoded, each topic in log-time order (ties in
// file order). Channel topics are the DDS names.
struct Recording {
  // Every recording (the estimator and LQR replays).
  std::vector<Recorded<msg::Imu>> imu;
  std::vector<Recorded<msg::WheelState>> wheel;
  std::vector<Recorded<msg::HipState>> hip;
  std::vector<Recorded<msg::StateEstimate>> estimate;
  std::vector<Recorded<msg::Setpoint>> setpoint;
  std::vector<Recorded<msg::RobotMode>> mode;
  std::vector<Recorded<msg::ControlProposal>> lqr;
  // Recordings of the maneuvers (the jump, recovery and supervisor replays); empty if absent.
  std::vector<Recorded<msg::Tof>> tof;
  std::vector<Recorded<msg::JumpParams>> jump_params;
  std::vector<Recorded<msg::ControlProposal>> jump;
  std::vector<Recorded<msg::ControlProposal>> recovery;
  std::vector<Recorded<msg::ManeuverStatus>> status;
  std::vector<Recorded<msg::OperatorCommand>> operator_command;
  std::vector<Recorded<msg::ActuatorCommand>> command;
  // The file's schema records parsed, by IDL type name ("ascento::msg::StateEstimate"), for the
  // types the replays compare.
  std::map<std::string, std::shared_ptr<const idl::Schema>> schemas;
};

inline constexpr std::string_view kImuTopic = topics::kImu.dds_name;
inline constexpr std::string_view kWheelTopic = topics::kWheelState.dds_name;
inline constexpr std::string_view kHipTopic = topics::kHipState.dds_name;
inline constexpr std::string_view kEstimateTopic = topics::kStateEstimate.dds_name;
inline constexpr std::string_view kSetpointTopic = topics::kSetpoint.dds_name;
inline constexpr std::string_view kModeTopic = topics::kRobotMode.dds_name;
inline constexpr std::string_view kLqrTopic = topics::kCtrlLqr.dds_name;
inline constexpr std::string_view kTofTopic = topics::kTof.dds_name;
inline constexpr std::string_view kJumpParamsTopic = topics::kJumpParams.dds_name;
inline constexpr std::string_view kJumpTopic = topics::kCtrlJump.dds_name;
inline constexpr std::string_view kRecoveryTopic = topics::kCtrlRecovery.dds_name;
inline constexpr std::string_view kStatusTopic = topics::kManeuverStatus.dds_name;
inline constexpr std::string_view kOperatorTopic = topics::kOperatorCommand.dds_name;
inline constexpr std::string_view kCommandTopic = topics::kActuatorCommand.dds_name;

// The stamps of a recorded topic, in recording order.
template <class T>
std::vector<std::int64_t> stamps(const std::vector<Recorded<T>>& v) {
  std::vector<std::int64_t> out;
  out.reserve(v.size());
  for (const auto& x : v) out.push_back(x.msg.header().stamp_ns());
  return out;
}

// Reads every message of the topics above. Throws std::runtime_error naming the file and what is
// wrong: a damaged file (the reader's problems), one of the first seven topics missing, a
// payload that does not deserialise, a message without a publish time (the replays order a
// node's inputs by it), a schema that does not parse.
Recording load_recording(const mcap::Reader& reader, const std::string& what);
Recording load_recording(const std::string& path);

struct Difference {
  std::string topic;      // "rt/state_estimate"
  std::size_t index = 0;  // among that topic's recorded messages, from 0
  std::int64_t stamp_ns = 0;
  std::string field;     // "theta_rad", "targets.wheel_torque_nm[1]", or what is missing
  std::string recorded;  // values as text (doubles to 17 digits: bit-exact)
  std::string replayed;
};
std::string to_string(const Difference& d);

// One output topic of a core: its outputs, the recorded messages compared with them (a
// maneuver's own on maneuver_status; the supervisor's over the covered steps) and how many were
// equal, from the first on.
struct TopicReport {
  std::string topic;  // "rt/ctrl/jump"
  std::size_t outputs = 0, recorded = 0, matched = 0;
};

struct CoreReport {
  std::string core;                 // "estimator" | "lqr" | "jump" | "recovery" | "supervisor"
  std::size_t inputs = 0;           // messages fed to the core
  std::size_t outputs = 0;          // outputs the core produced (all topics)
  std::size_t recorded = 0;         // outputs recorded (all topics)
  std::size_t matched = 0;          // outputs equal to the recorded one (all topics)
  std::vector<TopicReport> topics;  // per output topic, in the core's order
  // Supervisor: the recording's steps (sensor stamps) and how many of them, from step 0 on, had
  // every input arrive (replayed and compared); 0 for the other cores.
  std::size_t steps = 0, covered_steps = 0;
  std::optional<Difference> first_difference;
  bool ok() const { return !first_difference && outputs == recorded && matched == recorded; }
};

// One line: per topic what was reproduced, the supervisor's covered steps, the first difference.
// "jump: rt/ctrl/jump 3670 of 3670 reproduced (3670 replayed), rt/maneuver_status 6 of 6 ..."
std::string summary(const CoreReport& r);

CoreReport replay_estimator(const Recording& r, const StackConfig& c);
CoreReport replay_lqr(const Recording& r, const StackConfig& c);
// These three throw std::invalid_argument if `c` lacks the core's section or `r` the topics of
// the core's outputs (a recording without maneuvers).
CoreReport replay_jump(const Recording& r, const StackConfig& c);
CoreReport replay_recovery(const Recording& r, const StackConfig& c);
// Covered steps: from step 0 on, while the recording holds the step's estimate and the proposal
// of every recorded controller topic for it (so the live supervisor decided the step on its
// inputs, not on a wall-clock time-out, which a replay cannot reproduce). Outputs stamped after
// the last covered step are not compared; the final shutdown command (stamped 1 ns after the
// last answered step) is, when every step is covered. Heartbeats are not fed: they reach the
// core only through an IDL hash or a node request, and a run of one build without requests has
// neither to act on.
CoreReport replay_supervisor(const Recording& r, const StackConfig& c);

// The first differing field of two payloads of `type` (decoded with the IDL schema), nullopt
// when they are byte-identical. Bytes that differ without a differing decoded value (a NaN's
// payload bits) are named by offset.
std::optional<Difference> compare_payloads(const idl::Schema& schema, const std::string& type,
                                           const std::vector<std::byte>& recorded,
                                           const std::vector<std::byte>& replayed);

}  // namespace ascento::replay
