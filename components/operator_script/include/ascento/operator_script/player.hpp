// Plays an operator script on sim time: which operator_command is due at each step of the
// `clock`, given the robot modes seen so far. No DDS, no clock of its own: the node feeds it the
// clock's and robot_mode's samples and publishes what it returns.
#pragma once

#include <cstddef>
#include <cstdint>
#include <map>

#include "ascento/data/operator.hpp"
#include "ascento/operator_script/script.hpp"

namespace ascento::operator_script {

class ScriptPlayer {
 public:
  explicit ScriptPlayer(Script script);

  // A robot_mode sample: a change of mode (after the first sample) is remembered with its stamp,
  // for the entries that wait for one (`on_mode`).
  void on_mode(const data::RobotMode& m);

  // The time `t_ns` (ns of sim time). Applies, in order, every entry whose time has come and
  // whose mode wait is met (the first one not ready holds the ones after it). Returns the
  // command to send now, stamped `t_ns`: when an entry made a new request (request_id + 1), or
  // when at least one period (1 / rate_hz) has passed since the last one sent, or at every call
  // with `every_step` (a lockstep clock: the supervisor may wait for each step's command);
  // nullptr when nothing is due, or after end_s (> 0). The pointer stays valid until the next
  // call.
  const data::OperatorCommand* on_time(std::int64_t t_ns, bool every_step = false);
  // The goal an entry applied by the last on_time() sends (stamped with that time), once;
  // nullptr if none.
  const data::Goal* due_goal() const { return goal_due_ ? &goal_ : nullptr; }

 private:
  Script p_;
  data::OperatorCommand cmd_;
  std::size_t next_ = 0;
  bool have_mode_ = false;
  data::Mode mode_ = data::Mode::kStartup;
  std::map<data::Mode, std::int64_t> entered_ns_;  // stamp of the latest change into each mode
  std::int64_t last_sent_ns_ = -1;
  data::Goal goal_;
  bool goal_due_ = false;
};

}  // namespace ascento::operator_script
