#include "ascento/operator_script/player.hpp"

#include <utility>

namespace ascento::operator_script {

ScriptPlayer::ScriptPlayer(Script script) : p_(std::move(script)) {
  cmd_.h_m = p_.initial_h_m;
  cmd_.control = p_.control;
}

void ScriptPlayer::on_mode(const data::RobotMode& m) {
  if (have_mode_ && m.mode != mode_) entered_ns_[m.mode] = m.header.stamp_ns;
  mode_ = m.mode;
  have_mode_ = true;
}

const data::OperatorCommand* ScriptPlayer::on_time(std::int64_t t_ns, bool every_step) {
  goal_due_ = false;
  if (p_.end_s > 0 && t_ns > static_cast<std::int64_t>(p_.end_s * 1e9)) return nullptr;
  bool new_request = false;
  while (next_ < p_.timeline.size()) {
    const Entry& e = p_.timeline[next_];
    const auto t_e = static_cast<std::int64_t>(e.t_s * 1e9);
    if (t_ns < t_e) break;
    if (e.on_mode && !(entered_ns_.count(*e.on_mode) && entered_ns_.at(*e.on_mode) >= t_e)) break;
    ++next_;
    if (e.enable) cmd_.enable = *e.enable;
    if (e.v) cmd_.v_m_s = *e.v;
    if (e.omega) cmd_.omega_rad_s = *e.omega;
    if (e.h) cmd_.h_m = *e.h;
    if (e.beta) cmd_.beta_rad = *e.beta;
    if (e.control) cmd_.control = *e.control;
    if (e.goal) {
      goal_ = *e.goal;
      goal_.header.stamp_ns = t_ns;
      goal_due_ = true;
    }
    if (e.request != data::Request::kNone) {
      cmd_.request = e.request;
      cmd_.request_id = cmd_.request_id + 1;
      new_request = true;
    }
  }
  const auto period = static_cast<std::int64_t>(1e9 / p_.rate_hz);
  if (!every_step && !new_request && last_sent_ns_ >= 0 && t_ns - last_sent_ns_ < period)
    return nullptr;
  cmd_.header.stamp_ns = t_ns;
  last_sent_ns_ = t_ns;
  return &cmd_;
}

}  // namespace ascento::operator_script
