#include "ascento/teleop/teleop.hpp"

#include <algorithm>
#include <cmath>

namespace ascento::teleop {
namespace {

double toward(double from, double to, double max_step) {
  return to > from ? std::min(to, from + max_step) : std::max(to, from - max_step);
}

}  // namespace

double shape_axis(double x, const Shaping& s) noexcept {
  if (!std::isfinite(x)) return 0;
  const double a = std::min(std::abs(x), 1.0);
  if (a <= s.deadzone) return 0;
  // The travel beyond the deadzone spans 0..1, so the output does not jump at its edge.
  const double u = (a - s.deadzone) / (1 - s.deadzone);
  const double y = (1 - s.expo) * u + s.expo * u * u * u;
  return std::copysign(std::clamp(y, 0.0, 1.0), x);
}

Teleop::Teleop(const TeleopConfig& config, std::uint32_t request_id_base)
    : c_(config), profile_(profile_of(config)) {
  status_.request_id = request_id_base;
  cmd_.request_id = request_id_base;
}

void Teleop::disarm() noexcept {
  status_.armed = false;
  status_.claimed = false;
  take_over_pending_ = false;
  status_.v_m_s = 0;
  status_.omega_rad_s = 0;
}

void Teleop::arm(std::int64_t t_ns) noexcept {
  status_.armed = true;
  status_.claimed = profile_.take_over_on_arm;
  take_over_pending_ = status_.claimed;
  status_.v_m_s = 0;
  status_.omega_rad_s = 0;
  last_t_ns_ = t_ns;
}

void Teleop::apply_height_steps(int steps) noexcept {
  if (steps == 0) return;
  const double base = status_.h_m > 0 ? status_.h_m : c_.height_start_m;
  status_.h_m = std::clamp(base + steps * c_.height_step_m, c_.height_min_m, c_.height_max_m);
}

const data::OperatorCommand* Teleop::emit(std::int64_t t_ns, data::Control control) noexcept {
  cmd_.header.stamp_ns = t_ns;
  cmd_.v_m_s = status_.v_m_s;
  cmd_.omega_rad_s = status_.omega_rad_s;
  cmd_.h_m = status_.h_m;
  cmd_.beta_rad = 0;
  cmd_.enable = !status_.stopped;
  cmd_.control = control;
  if (!std::isfinite(cmd_.v_m_s) || !std::isfinite(cmd_.omega_rad_s) || !std::isfinite(cmd_.h_m)) {
    // Cannot happen with validated parameters and shaped axes; if it does, nothing leaves.
    disarm();
    return nullptr;
  }
  ++status_.commands;
  return &cmd_;
}

const data::OperatorCommand* Teleop::update(const InputState& in, std::int64_t t_ns) noexcept {
  // Arming takes a press of the dead-man: one held through a device loss, a fault or since
  // before the device was first read does not count until it has been released.
  const bool finite = std::isfinite(in.v_axis) && std::isfinite(in.omega_axis);
  if (!in.connected || !in.deadman || !finite) {
    disarm();
    may_arm_ = in.connected && !in.deadman;
    status_.held_too_early = false;
    return nullptr;
  }
  if (!status_.armed) {
    status_.held_too_early = !may_arm_;
    if (!may_arm_) return nullptr;
    arm(t_ns);
  }
  // The ramp runs while a claim is held, from 0 at its first command. Time that went backwards
  // (a restarted simulation) resynchronises without a ramp step.
  const bool was_claimed = status_.claimed;
  const double dt =
      was_claimed && t_ns > last_t_ns_ ? static_cast<double>(t_ns - last_t_ns_) * 1e-9 : 0.0;
  last_t_ns_ = t_ns;

  if (in.presses_of(Action::kTakeOver) > 0) {
    status_.claimed = true;
    take_over_pending_ = true;
    status_.stopped = false;
  }
  // After take_over: both in one period stop.
  if (in.presses_of(Action::kStop) > 0) {
    status_.claimed = true;
    take_over_pending_ = true;
    status_.stopped = true;
  }
  if (!status_.claimed) return nullptr;

  apply_height_steps(in.presses_of(Action::kHeightUp) - in.presses_of(Action::kHeightDown));
  data::Request request = data::Request::kNone;
  if (in.presses_of(Action::kSitDown) > 0) {
    request = data::Request::kSitDown;
  } else if (in.presses_of(Action::kStandUp) > 0) {
    request = data::Request::kStandUp;
  } else if (in.presses_of(Action::kJump) > 0) {
    request = data::Request::kJump;
  }
  if (request != data::Request::kNone) ++status_.request_id;
  cmd_.request = request;
  cmd_.request_id = status_.request_id;

  if (in.presses_of(Action::kRelease) > 0) {
    status_.v_m_s = 0;
    status_.omega_rad_s = 0;
    const data::OperatorCommand* out = emit(t_ns, data::Control::kRelease);
    status_.claimed = false;
    take_over_pending_ = false;
    return out;
  }

  if (status_.stopped) {
    status_.v_m_s = 0;
    status_.omega_rad_s = 0;
  } else {
    const double v = shape_axis(in.v_axis, profile_.shaping) * c_.v_max_m_s;
    const double omega = shape_axis(in.omega_axis, profile_.shaping) * c_.omega_max_rad_s;
    status_.v_m_s = toward(status_.v_m_s, v, c_.accel_max_m_s2 * dt);
    status_.omega_rad_s = toward(status_.omega_rad_s, omega, c_.yaw_accel_max_rad_s2 * dt);
  }
  const data::Control control =
      take_over_pending_ ? data::Control::kTakeOver : data::Control::kKeep;
  take_over_pending_ = false;
  return emit(t_ns, control);
}

const data::OperatorCommand* Teleop::shutdown(std::int64_t t_ns) noexcept {
  const data::OperatorCommand* out = nullptr;
  if (status_.armed && status_.claimed) {
    status_.v_m_s = 0;
    status_.omega_rad_s = 0;
    cmd_.request = data::Request::kNone;
    out = emit(t_ns, data::Control::kRelease);
  }
  disarm();
  return out;
}

}  // namespace ascento::teleop
