// The timeline of `ascento teleop --virtual-gamepad FILE`, the test mode that drives an SDL
// virtual game controller (which SDL then reports through its normal GameController API and
// mapping), so a test exercises the whole SDL path. Times are seconds of the node's clock: sim
// time with --sim-time, else seconds since the node started. No SDL here: the node applies the
// events it returns.
//
//   virtual_gamepad:
//     name: ascento virtual gamepad        # optional: the controller's name
//     timeline:                            # sorted by t
//       - {t: 1.0, buttons: {leftshoulder: true, start: true}, axes: {lefty: -1.0}}
//       - {t: 1.2, buttons: {start: false}}
//       - {t: 3.0, detach: true}           # unplugged
//       - {t: 3.5, attach: true}           # plugged in again: released and centred
//       - {t: 5.0, quit: true}             # ascento teleop ends (exit status 0)
//
// Buttons take SDL's button names (teleop_config.hpp, kPadButtonNames) and true/false; axes
// SDL's axis names and [-1, 1] (triggers [0, 1]). In one entry the buttons and axes apply first,
// then detach or attach, then quit.
#pragma once

#include <cstddef>
#include <span>
#include <string>
#include <utility>
#include <vector>

#include "ascento/teleop/teleop_config.hpp"

namespace ascento::teleop {

struct PadEvent {
  double t_s = 0;
  std::vector<std::pair<PadAxis, double>> axes;
  std::vector<std::pair<std::string, bool>> buttons;  // SDL button name, pressed
  bool detach = false;
  bool attach = false;
  bool quit = false;
};

struct PadTimeline {
  std::string name = "ascento virtual gamepad";
  std::vector<PadEvent> events;
};

// Reads the section `virtual_gamepad` of `file`. Throws params::ConfigError ("file:line: key:
// reason") for a file that cannot be read or parsed, an unknown key, button or axis name, a
// value out of range, an unsorted timeline, or an entry that both detaches and attaches.
PadTimeline load_pad_timeline(const std::string& file);

// Hands out a timeline's events as their time comes.
class PadTimelinePlayer {
 public:
  explicit PadTimelinePlayer(PadTimeline timeline) : timeline_(std::move(timeline)) {}
  // The events with t_s <= `t_s` not handed out before, in order.
  std::span<const PadEvent> due(double t_s);
  const std::string& name() const { return timeline_.name; }

 private:
  PadTimeline timeline_;
  std::size_t next_ = 0;
};

}  // namespace ascento::teleop
