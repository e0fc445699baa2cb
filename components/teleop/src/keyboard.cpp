#include "ascento/teleop/keyboard.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::teleop {
namespace {

constexpr unsigned char kEsc = 0x1b;
constexpr unsigned char kCtrlD = 0x04;

int steps_within(double max, double step) {
  // The small margin keeps 2.2 / 0.1 at 22 steps despite rounding.
  return static_cast<int>(std::floor(max / step + 1e-9));
}

}  // namespace

KeyboardInput::KeyboardInput(const TeleopConfig& config)
    : v_step_(config.keyboard.v_step_m_s),
      omega_step_(config.keyboard.omega_step_rad_s),
      v_max_(config.v_max_m_s),
      omega_max_(config.omega_max_rad_s),
      max_v_steps_(steps_within(config.v_max_m_s, config.keyboard.v_step_m_s)),
      max_omega_steps_(steps_within(config.omega_max_rad_s, config.keyboard.omega_step_rad_s)) {
  state_.connected = true;
}

void KeyboardInput::on_byte(unsigned char c) noexcept {
  // Arrow keys arrive as ESC [ A..D.
  switch (escape_) {
    case Escape::kEsc:
      escape_ = c == '[' ? Escape::kBracket : Escape::kNone;
      if (escape_ == Escape::kBracket) return;
      break;
    case Escape::kBracket:
      escape_ = Escape::kNone;
      if (c == 'A') key('w');
      if (c == 'B') key('s');
      if (c == 'C') key('d');
      if (c == 'D') key('a');
      return;
    case Escape::kNone:
      break;
  }
  if (c == kEsc) {
    escape_ = Escape::kEsc;
    return;
  }
  key(c);
}

void KeyboardInput::on_end_of_input() noexcept {
  state_.deadman = false;
  state_.connected = false;
  zero();
  quit_ = true;
}

void KeyboardInput::key(unsigned char c) noexcept {
  if (c == 'q' || c == kCtrlD) {
    on_end_of_input();
    return;
  }
  if (c == 'e') {
    if (!state_.deadman) zero();
    state_.deadman = true;
    return;
  }
  if (c == ' ') {
    state_.deadman = false;
    zero();
    return;
  }
  if (!state_.deadman) return;
  switch (c) {
    case 'w':
      step_v(1);
      break;
    case 's':
      step_v(-1);
      break;
    case 'a':
      step_omega(1);
      break;
    case 'd':
      step_omega(-1);
      break;
    case 'x':
      zero();
      break;
    case 'r':
      state_.press(Action::kHeightUp);
      break;
    case 'f':
      state_.press(Action::kHeightDown);
      break;
    case 'j':
      state_.press(Action::kJump);
      break;
    case 'u':
      state_.press(Action::kStandUp);
      break;
    case 'n':
      state_.press(Action::kSitDown);
      break;
    case 'b':
      zero();
      state_.press(Action::kStop);
      break;
    case 't':
      state_.press(Action::kTakeOver);
      break;
    case 'g':
      zero();
      state_.press(Action::kRelease);
      break;
    default:
      break;
  }
}

void KeyboardInput::step_v(int d) noexcept {
  v_steps_ = std::clamp(v_steps_ + d, -max_v_steps_, max_v_steps_);
  update_axes();
}

void KeyboardInput::step_omega(int d) noexcept {
  omega_steps_ = std::clamp(omega_steps_ + d, -max_omega_steps_, max_omega_steps_);
  update_axes();
}

void KeyboardInput::zero() noexcept {
  v_steps_ = 0;
  omega_steps_ = 0;
  update_axes();
}

void KeyboardInput::update_axes() noexcept {
  state_.v_axis = std::clamp(v_steps_ * v_step_ / v_max_, -1.0, 1.0);
  state_.omega_axis = std::clamp(omega_steps_ * omega_step_ / omega_max_, -1.0, 1.0);
}

}  // namespace ascento::teleop
