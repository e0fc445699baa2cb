// The input devices of `ascento teleop`, behind one interface: each reads its device (SDL, the
// spacenavd socket, the terminal) into the core's InputState. Constructed when the node
// activates; a device that cannot be opened throws std::runtime_error saying what is missing.
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "ascento/teleop/input.hpp"
#include "ascento/teleop/pad_timeline.hpp"
#include "ascento/teleop/teleop_config.hpp"

namespace ascento::teleop {

class InputDevice {
 public:
  virtual ~InputDevice() = default;
  // What the device did since the last call: `in.connected`, `in.deadman` and the axes as they
  // are now, presses added to `in.presses`. A lost device reports connected = false at once and
  // says so once on stderr. `t_s` is the node clock's time in seconds (the virtual game
  // controller's timeline runs on it). Device errors are reported as a lost device, not thrown;
  // what does escape (an allocation) the node treats as one.
  virtual void poll(double t_s, InputState& in) = 0;
  // The device asked the process to end (keyboard q, a timeline's quit).
  virtual bool quit_requested() const { return false; }
  // What is read, for the start-up line ("game controller 'Xbox Wireless Controller'").
  virtual std::string description() const = 0;
  // How control is taken within an armed stretch, for the messages ("press start").
  virtual std::string take_over_hint() const = 0;
  // How control is taken at all, for the start-up line ("start takes over control").
  virtual std::string control_note() const = 0;
};

// The configured device. Throws std::runtime_error naming what is missing (no controller, no
// spacenavd, no terminal) or what SDL refused.
std::unique_ptr<InputDevice> make_gamepad(const TeleopConfig& config,
                                          std::optional<PadTimeline> virtual_timeline);
std::unique_ptr<InputDevice> make_spacemouse(const TeleopConfig& config);
std::unique_ptr<InputDevice> make_keyboard(const TeleopConfig& config);

// A line on stderr, prefixed "[teleop] " (printf format).
void say(const char* format, ...) __attribute__((format(printf, 1, 2)));

}  // namespace ascento::teleop
