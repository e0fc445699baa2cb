// Inputs and outputs of the jump core: the IDL's plain structs (ascento/data, no DDS), so the
// node publishes what the core returns. Arrays of two: [0] left, [1] right.
#pragma once

#include <cstdint>

#include "ascento/data/control.hpp"
#include "ascento/data/estimate.hpp"
#include "ascento/data/operator.hpp"

namespace ascento::jump {

// One step's inputs: the state estimate (its header.stamp_ns stamps the step and everything the
// step outputs), the supervisor's mode, and the latest ToF distance.
struct JumpInput {
  data::StateEstimate estimate;
  data::Mode mode = data::Mode::kStartup;  // RobotMode.mode last received
  bool tof_valid = false;                  // a valid ToF reading no older than tof_max_age_s
  double tof_distance_m = 0;               // nearest valid forward distance
};

struct JumpOutput {
  // `ctrl/jump`: controller JUMP, phase = data::JumpPhase::k*, stamped with the estimate.
  data::ControlProposal proposal;
  bool has_status = false;  // a phase changed in this step
  // `maneuver_status` of that change: maneuver JUMP, stamped with the step; value = predicted
  // wheel apex (m) when the jump starts and at take-off, the extraction scale entering EXTRACT,
  // else 0; detail = reason of a refusal or abort.
  data::ManeuverStatus status;
};

}  // namespace ascento::jump
