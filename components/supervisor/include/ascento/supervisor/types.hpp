// What is the supervisor's own beside the messages it reads and writes (ascento/data/*.hpp,
// generated from the IDL): the proposal slots and the bundle one answered step produces.
#pragma once

#include "ascento/data/actuator.hpp"
#include "ascento/data/control.hpp"

namespace ascento::supervisor {

// The three proposal topics, in this order: ctrl/lqr, ctrl/jump, ctrl/recovery.
enum class Slot : std::uint8_t { kLqr = 0, kJump = 1, kRecovery = 2 };
inline constexpr int kNumSlots = 3;

// One answered step: exactly one command per step stamp. Both messages carry the step's stamp
// in header.stamp_ns; header.seq and header.source_id are left to the publisher.
struct StepOutput {
  data::ActuatorCommand command;  // mode: the supervisor's data::Mode when decided
  data::Setpoint setpoint;        // the gated references for the LQR's next step
};

}  // namespace ascento::supervisor
