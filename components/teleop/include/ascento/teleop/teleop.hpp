// The teleop core: from a device-independent input state and the time to the operator_command to
// publish, or nothing. No DDS, no clock, no device: the node reads the device and the clock,
// calls update() once per period and publishes what it returns.
//
// The rules (README.md, "Dead-man"):
//  - Nothing is sent unless the device is connected and the dead-man is held, with finite axes.
//    Releasing it (or losing the device) ends the armed stretch at once: no more commands; the
//    supervisor's staleness rule then ramps the robot to rest while it keeps balancing.
//  - A stretch starts with a press of the dead-man: one held since before the device was read,
//    or through a device loss or a non-finite axis, counts only once released and pressed again.
//  - A stretch sends only once it holds a claim to control: from its start if the device's
//    take_over_on_arm is set, else from a take_over (or stop) press. The first command of a claim
//    carries CONTROL_TAKE_OVER, the next ones CONTROL_KEEP. A release press sends one
//    CONTROL_RELEASE (v, omega 0) and ends the claim. The claim ends with the stretch.
//  - stop: v and omega 0 at once and enable false, latched (across stretches) until take_over,
//    which enables again. A stop press also claims control: a stop is a take-over with enable
//    false.
//  - v = shaped(v_axis) v_max, omega = shaped(omega_axis) omega_max, each approached at its
//    acceleration limit on the time passed in; a stretch starts from 0.
//  - Height steps clamp to [height.min_m, height.max_m]; until the first step h is 0 (no height
//    request: the supervisor keeps its reference), the first starts from height.start_m.
//  - A jump, stand-up or sit-down press sends that request once, with a new request_id (one per
//    press; a later command carries REQUEST_NONE with the same id). Presses of several in one
//    period: sit-down before stand-up before jump.
//  - Presses other than take_over and stop count only while a claim is held.
#pragma once

#include <cstdint>

#include "ascento/data/operator.hpp"
#include "ascento/teleop/input.hpp"
#include "ascento/teleop/teleop_config.hpp"

namespace ascento::teleop {

// An axis after the deadzone and the expo curve: in [-1, 1], 0 within the deadzone, continuous
// at its edge; 0 for a non-finite input.
double shape_axis(double x, const Shaping& s) noexcept;

struct TeleopStatus {
  bool armed = false;    // connected, dead-man held, axes finite
  bool claimed = false;  // the stretch sends (holds or asks for control)
  bool stopped = false;  // the stop latch: enable false
  // The dead-man is held but was not seen released since the device came (or since a fault):
  // not armed until it is released and pressed again.
  bool held_too_early = false;
  double v_m_s = 0;  // the references of the last command (or the ramp's state)
  double omega_rad_s = 0;
  double h_m = 0;
  std::uint32_t request_id = 0;
  std::uint64_t commands = 0;  // commands returned so far
};

class Teleop {
 public:
  // `request_id_base`: request ids count up from it (the first request carries base + 1). The
  // supervisor acts on a request whose id differs from the last one it saw, from any source, so
  // a client restarted with the same ids could have its first request ignored: the node passes a
  // random base.
  explicit Teleop(const TeleopConfig& config, std::uint32_t request_id_base = 0);

  // The input at `t_ns` (ns of the node's clock: sim time under the simulator). Returns the
  // command to publish, stamped `t_ns`, or nullptr for "send nothing". The pointer stays valid
  // until the next call. Does not allocate or throw.
  const data::OperatorCommand* update(const InputState& in, std::int64_t t_ns) noexcept;

  // At shutdown: one CONTROL_RELEASE (v, omega 0) stamped `t_ns` if a claim is held, so the
  // supervisor hands control back at once instead of after its staleness time; nullptr
  // otherwise. Ends the stretch.
  const data::OperatorCommand* shutdown(std::int64_t t_ns) noexcept;

  const TeleopStatus& status() const { return status_; }

 private:
  void disarm() noexcept;
  void arm(std::int64_t t_ns) noexcept;
  void apply_height_steps(int steps) noexcept;
  const data::OperatorCommand* emit(std::int64_t t_ns, data::Control control) noexcept;

  TeleopConfig c_;
  DeviceProfile profile_;
  TeleopStatus status_;
  bool take_over_pending_ = false;
  bool may_arm_ = false;  // the dead-man was seen released on a connected device
  std::int64_t last_t_ns_ = 0;
  data::OperatorCommand cmd_;
};

}  // namespace ascento::teleop
