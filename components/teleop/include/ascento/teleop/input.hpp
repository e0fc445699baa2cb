// What an input device hands the teleop core, whatever the device (game controller, SpaceMouse,
// keyboard): two drive axes, the dead-man, and the operator's other actions as press counts.
// No SDL, no libspnav, no DDS: the node's device classes fill it.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <string_view>

namespace ascento::teleop {

// The operator's actions besides driving. Each device maps buttons or keys onto them.
enum class Action : std::uint8_t {
  kJump,        // REQUEST_JUMP
  kStandUp,     // REQUEST_STAND_UP
  kSitDown,     // REQUEST_SIT_DOWN
  kStop,        // v and omega 0, enable false (latched until kTakeOver)
  kHeightUp,    // one height step up
  kHeightDown,  // one height step down
  kTakeOver,    // CONTROL_TAKE_OVER on the next command (and enable again after a stop)
  kRelease,     // CONTROL_RELEASE on the next command, then nothing is sent
};
inline constexpr std::size_t kActionCount = 8;

// The configuration key of each action (`buttons.jump`, ...), in Action order.
inline constexpr std::array<std::string_view, kActionCount> kActionNames{
    "jump", "stand_up", "sit_down", "stop", "height_up", "height_down", "take_over", "release"};

constexpr std::size_t index_of(Action a) { return static_cast<std::size_t>(a); }

struct InputState {
  // The device is present and its state is current. False: nothing is sent.
  bool connected = false;
  // The dead-man is held (keyboard: armed). False: nothing is sent.
  bool deadman = false;
  // Drive axes as the device reports them, before the deadzone: [-1, 1] (values beyond are
  // clamped; a non-finite value counts as a device fault: nothing is sent until the dead-man is
  // pressed again).
  double v_axis = 0;      // + = forward
  double omega_axis = 0;  // + = turn left (counter-clockwise seen from above)
  // Press events of each action since the core's last update: a device counts the presses it
  // saw, so a press shorter than one period still counts. The node clears them after each update.
  std::array<std::uint8_t, kActionCount> presses{};

  void press(Action a) {
    std::uint8_t& n = presses[index_of(a)];
    if (n < UINT8_MAX) ++n;
  }
  int presses_of(Action a) const { return presses[index_of(a)]; }
  void clear_presses() { presses.fill(0); }
};

}  // namespace ascento::teleop
