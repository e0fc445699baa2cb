// The keyboard fallback's keys into an input state. A terminal gives no key releases, so keys
// step or toggle values and one key arms the stream of commands (the keyboard's dead-man). No
// terminal handling here: the node puts the terminal into raw mode and feeds the bytes it reads.
//
//   e            arm: commands are sent (v and omega start at 0)
//   space        stop at once: disarm (nothing is sent until e) and zero v and omega
//   w / s        v one step up / down (arrow keys up / down too)
//   a / d        omega one step left / right (arrow keys left / right too)
//   x            v and omega 0, still armed
//   r / f        height one step up / down
//   j  u  n      jump, stand up, sit down
//   b            stop: v, omega 0 and enable false, until t
//   t            take over control (and enable again after b)
//   g            give control back (release)
//   q, Ctrl-D    quit
// Keys other than e and q do nothing while disarmed.
#pragma once

#include <cstdint>

#include "ascento/teleop/input.hpp"
#include "ascento/teleop/teleop_config.hpp"

namespace ascento::teleop {

class KeyboardInput {
 public:
  explicit KeyboardInput(const TeleopConfig& config);

  // One byte read from the terminal (escape sequences of the arrow keys over several calls).
  void on_byte(unsigned char c) noexcept;
  // The input ended (a closed terminal or pipe): disarm and quit.
  void on_end_of_input() noexcept;

  // The state for the core; the node clears its presses after each update.
  InputState& state() { return state_; }
  const InputState& state() const { return state_; }
  bool quit_requested() const { return quit_; }
  // v and omega as the keys set them (the core's references ramp towards these).
  double v_m_s() const { return v_steps_ * v_step_; }
  double omega_rad_s() const { return omega_steps_ * omega_step_; }

 private:
  void key(unsigned char c) noexcept;
  void step_v(int d) noexcept;
  void step_omega(int d) noexcept;
  void zero() noexcept;
  void update_axes() noexcept;

  double v_step_, omega_step_, v_max_, omega_max_;
  int v_steps_ = 0, omega_steps_ = 0;
  int max_v_steps_, max_omega_steps_;
  InputState state_;
  bool quit_ = false;
  enum class Escape : std::uint8_t { kNone, kEsc, kBracket } escape_ = Escape::kNone;
};

}  // namespace ascento::teleop
