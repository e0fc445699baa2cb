// Replay of a closed-loop recording into the estimator core and the LQR core, straight from the
// MCAP file (no DDS), fed exactly as their nodes feed them (each sample through the generated
// msg::from_wire into the core, each output through msg::to_wire, as the framework does for the
// nodes), and every output compared bit for bit with the recorded one.
//
// Estimator: per step (sample stamp), the recorded wheel_state, hip_state and imu samples in the
// simulator's publishing order go through the Synchronizer; each fused input updates the
// Estimator; each valid estimate is the next state_estimate the node published.
// LQR: each recorded state_estimate (what the LQR node received) goes through LqrStage after
// every recorded setpoint and robot_mode stamped before it (in lockstep the supervisor answers
// step k-1, setpoint and mode included, before step k's sensors exist); each proposal is the
// next ctrl/lqr the node published.
// Comparison: the replayed message (header seq and source_id taken from the recorded one: they
// are the publisher's) serialized as DDS does (CDR, Fast CDR) must equal the recorded payload
// byte for byte. The first difference is named: topic, index, stamp, field, both values.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "ascento/estimator/estimator_params.hpp"
#include "ascento/framework/params.hpp"
#include "ascento/idl/parser.hpp"
#include "ascento/lqr/gain_schedule.hpp"
#include "ascento/lqr/lqr_config.hpp"
#include "ascento/mcap/reader.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/msg/control.h"
#include "ascento/msg/estimate.h"
#include "ascento/msg/sensors.h"
#include "ascento/topics.hpp"

namespace ascento::replay {

// The parameters the estimator and LQR nodes load, from the same sections (`robot`,
// `estimator`, `lqr`) of the same files. Throws params::ConfigError (file:line: key: reason).
struct StackConfig {
  model::RobotParams robot;
  estimator::EstimatorParams estimator;
  lqr::LqrConfig lqr;
  std::shared_ptr<const lqr::GainSchedule> schedule;
};
StackConfig load_stack_config(const params::Tree& tree);
StackConfig load_stack_config(const std::vector<std::string>& files,
                              const std::vector<std::string>& overrides = {});

template <class T>
struct Recorded {
  T msg;
  std::vector<std::byte> payload;  // as recorded: CDR with its encapsulation header
  std::uint64_t log_time_ns = 0;
};

// A recording's inputs and outputs of the two cores, decoded. Channel topics are the DDS names.
struct Recording {
  std::vector<Recorded<msg::Imu>> imu;
  std::vector<Recorded<msg::WheelState>> wheel;
  std::vector<Recorded<msg::HipState>> hip;
  std::vector<Recorded<msg::StateEstimate>> estimate;
  std::vector<Recorded<msg::Setpoint>> setpoint;
  std::vector<Recorded<msg::RobotMode>> mode;
  std::vector<Recorded<msg::ControlProposal>> lqr;
  std::shared_ptr<const idl::Schema> estimate_schema;  // from the file's schema records
  std::shared_ptr<const idl::Schema> proposal_schema;
};

inline constexpr std::string_view kImuTopic = topics::kImu.dds_name;
inline constexpr std::string_view kWheelTopic = topics::kWheelState.dds_name;
inline constexpr std::string_view kHipTopic = topics::kHipState.dds_name;
inline constexpr std::string_view kEstimateTopic = topics::kStateEstimate.dds_name;
inline constexpr std::string_view kSetpointTopic = topics::kSetpoint.dds_name;
inline constexpr std::string_view kModeTopic = topics::kRobotMode.dds_name;
inline constexpr std::string_view kLqrTopic = topics::kCtrlLqr.dds_name;

// Reads every message of the topics above. Throws std::runtime_error naming the file and what is
// wrong: a damaged file (the reader's problems), a topic missing, a payload that does not
// deserialise, a schema that does not parse.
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

struct CoreReport {
  std::string core;          // "estimator" | "lqr"
  std::size_t inputs = 0;    // messages fed to the core
  std::size_t outputs = 0;   // outputs the core produced
  std::size_t recorded = 0;  // outputs recorded
  std::size_t matched = 0;   // outputs equal to the recorded one, from the first on
  std::optional<Difference> first_difference;
  bool ok() const { return !first_difference && outputs == recorded && matched == recorded; }
};

CoreReport replay_estimator(const Recording& r, const StackConfig& c);
CoreReport replay_lqr(const Recording& r, const StackConfig& c);

// The first differing field of two payloads of `type` (decoded with the IDL schema), nullopt
// when they are byte-identical. Bytes that differ without a differing decoded value (a NaN's
// payload bits) are named by offset.
std::optional<Difference> compare_payloads(const idl::Schema& schema, const std::string& type,
                                           const std::vector<std::byte>& recorded,
                                           const std::vector<std::byte>& replayed);

}  // namespace ascento::replay
