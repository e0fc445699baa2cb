// What is the supervisor's own beside the messages it reads and writes (ascento/data/*.hpp,
// generated from the IDL): the proposal slots, the bundle one answered step produces, and the
// output of one input (what to publish and log, in order).
#pragma once

#include <array>
#include <cstdint>
#include <span>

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

// One thing to publish: an answered step (setpoint, then actuator_command) or a robot_mode.
struct Publication {
  enum class Kind : std::uint8_t { kStep, kMode };
  Kind kind = Kind::kStep;
  StepOutput step;       // kStep
  data::RobotMode mode;  // kMode; header.stamp_ns: the last answered step's
};

// What one input to the core produced, in the order it happened. An input answers at most two
// steps (it closes the open one and may answer its own) and publishes at most a few mode
// reports, so the capacities below are never reached; were one reached, further entries are
// dropped and counted, never written out of bounds.
class Output {
 public:
  static constexpr std::size_t kMaxPublications = 8;
  static constexpr std::size_t kMaxLines = 32;
  static constexpr std::size_t kLineSize = 160;  // characters per log line, with the '\0'
  using Line = std::array<char, kLineSize>;

  // In publication order; a step's mode report (if any) follows its command.
  std::span<const Publication> publications() const noexcept {
    return {publications_.data(), num_publications_};
  }
  // Lines to log (mode changes and first rejections, never every cycle), '\0'-terminated.
  std::span<const Line> lines() const noexcept { return {lines_.data(), num_lines_}; }
  std::uint32_t dropped() const noexcept { return dropped_; }

 private:
  friend class Supervisor;
  void clear() noexcept { num_publications_ = num_lines_ = 0, dropped_ = 0; }
  Publication* add(Publication::Kind kind) noexcept {
    if (num_publications_ == publications_.size()) return ++dropped_, nullptr;
    Publication& p = publications_[num_publications_++];
    p.kind = kind;
    return &p;
  }
  Line* add_line() noexcept {
    if (num_lines_ == lines_.size()) return ++dropped_, nullptr;
    return &lines_[num_lines_++];
  }

  std::array<Publication, kMaxPublications> publications_{};
  std::array<Line, kMaxLines> lines_{};
  std::size_t num_publications_ = 0;
  std::size_t num_lines_ = 0;
  std::uint32_t dropped_ = 0;
};

}  // namespace ascento::supervisor
