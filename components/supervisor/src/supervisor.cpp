#include "ascento/supervisor/supervisor.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdarg>
#include <cstdio>

#include "ascento/topics.hpp"

namespace ascento::supervisor {
namespace {

// The slots' topic names for log lines (the manifest's string literals, so '\0'-terminated).
constexpr const char* kSlotName[kNumSlots] = {
    topics::kCtrlLqr.name.data(), topics::kCtrlJump.name.data(), topics::kCtrlRecovery.name.data()};

using data::Controller;
using data::HipMode;
using data::JumpPhase;
using data::Mode;
using data::Own;
using data::Reason;
using data::RecoveryPhase;
using data::Request;
using data::Resting;
using data::WheelMode;

constexpr Controller kSlotController[kNumSlots] = {Controller::kLqr, Controller::kJump,
                                                   Controller::kRecovery};
// The highest phase each controller's IDL group names.
constexpr std::uint8_t kSlotPhaseMax[kNumSlots] = {data::LqrPhase::kSaturated, JumpPhase::kAborted,
                                                   RecoveryPhase::kAborted};

constexpr int kLqrSlot = static_cast<int>(Slot::kLqr);
constexpr int kJumpSlot = static_cast<int>(Slot::kJump);
constexpr int kRecoverySlot = static_cast<int>(Slot::kRecovery);

// Event kinds for log-once: per slot (slot * 8 + kind), then the others.
enum : int {
  kEvInvalid = 0,
  kEvForeign = 1,
  kEvIdl = 2,
  kEvStale = 3,
  kEvLate = 4,
  kEvEstimateIdl = 32,
  kEvEstimateInvalid,
  kEvEstimateLate,
  kEvOperatorIdl,
  kEvOperatorInvalid,
  kEvOperatorNotInControl,
  kEvRequestRefused,
  kEvHashTableFull,
  kEvOperatorStale,
};

// The IDL's name of `m` in capitals, as the log lines write modes ("SAFE_STOP").
struct ModeName {
  explicit ModeName(Mode m) {
    const std::string_view n = data::to_string(m);
    std::size_t i = 0;
    for (; i < n.size() && i + 1 < text.size(); ++i) {
      text[i] = static_cast<char>(std::toupper(static_cast<unsigned char>(n[i])));
    }
    if (n.empty()) text[i++] = '?';
    text[i] = '\0';
  }
  std::array<char, 16> text{};
};

template <data::IdlEnum E>
unsigned u(E e) {
  return static_cast<unsigned>(data::to_underlying(e));
}

bool finite2(const std::array<double, 2>& a) { return std::isfinite(a[0]) && std::isfinite(a[1]); }

bool targets_finite(const data::ActuatorTargets& t) {
  return finite2(t.wheel_torque_nm) && std::isfinite(t.wheel_damping_nm_s_rad) &&
         finite2(t.hip_position_rad) && finite2(t.hip_velocity_rad_s) &&
         finite2(t.hip_torque_ff_nm) && finite2(t.hip_kp_nm_rad) && finite2(t.hip_kd_nm_s_rad);
}

double clamp_abs(double x, double limit) { return std::clamp(x, -limit, limit); }

// One rate-limited step of `ref` towards `target`.
double toward(double ref, double target, double max_step) {
  return ref + std::clamp(target - ref, -max_step, max_step);
}

bool owns_wheels(Own own) { return own == Own::kWheels || own == Own::kBoth; }
bool owns_hips(Own own) { return own == Own::kHips || own == Own::kBoth; }

}  // namespace

Supervisor::Supervisor(const SupervisorParams& params, std::uint64_t idl_hash)
    : p_(params), idl_hash_(idl_hash) {
  for (int s = 0; s < kNumSlots; ++s) slots_[s].waited = p_.wait_for[s];
  operator_waited_ = p_.wait_for_operator;
  enabled_ = p_.enable_on_start;
  report_.mode = Mode::kStartup;
  report_.reason = Reason::kStartup;
  report_.wheel_owner = Controller::kSupervisor;
  report_.hip_owner = Controller::kSupervisor;
  report_.resting_position = data::to_underlying(Resting::kNone);
  report_.detail = "starting: waiting for estimates";
  sp_.h_m = p_.height_default_m;
}

// ---- inputs ----

const Output& Supervisor::on_heartbeat(const data::Heartbeat& hb) noexcept {
  out_.clear();
  const std::uint32_t source_id = hb.header.source_id;
  HashEntry* entry = nullptr;
  for (int i = 0; i < num_hashes_; ++i) {
    if (hashes_[i].source == source_id) entry = &hashes_[i];
  }
  if (entry == nullptr) {
    if (num_hashes_ >= static_cast<int>(hashes_.size())) {
      event_once(kEvHashTableFull, "more than %zu heartbeat sources: 0x%08x not checked",
                 hashes_.size(), source_id);
      return out_;
    }
    entry = &hashes_[num_hashes_++];
    entry->source = source_id;
  }
  entry->hash = hb.idl_hash;
  // A request this build does not know is taken as the strongest: stopping is the safe reading.
  const bool known = data::is_known(hb.request);
  entry->request = known ? hb.request : data::NodeRequest::kSafeStop;
  entry->reason = known ? hb.request_reason.view() : std::string_view("unknown node request");
  return out_;
}

const Supervisor::HashEntry* Supervisor::node_request() const noexcept {
  const HashEntry* best = nullptr;
  for (int i = 0; i < num_hashes_; ++i) {
    if (hashes_[i].request != data::NodeRequest::kNone &&
        (best == nullptr ||
         data::to_underlying(hashes_[i].request) > data::to_underlying(best->request))) {
      best = &hashes_[i];
    }
  }
  return best;
}

bool Supervisor::idl_ok(std::uint32_t source) const noexcept {
  for (int i = 0; i < num_hashes_; ++i) {
    if (hashes_[i].source == source) return hashes_[i].hash == idl_hash_;
  }
  // No heartbeat yet: heartbeats come at 10 Hz, the first proposals sooner. Content checks still
  // apply; a mismatching peer is refused from its first heartbeat on.
  return true;
}

const Output& Supervisor::on_operator(const data::OperatorCommand& cmd) noexcept {
  return on_operator(cmd, cmd.header.source_id);
}

const Output& Supervisor::on_operator(const data::OperatorCommand& cmd,
                                      std::uint64_t source) noexcept {
  out_.clear();
  apply_operator(cmd, source);
  // Whatever became of it, the operator has spoken for its step: a step waiting for it is
  // settled (and waits for the operator again from now on, after a miss).
  const std::int64_t stamp_ns = cmd.header.stamp_ns;
  if (stamp_ns > last_operator_stamp_) last_operator_stamp_ = stamp_ns;
  operator_waited_ = p_.wait_for_operator;
  if (has_pending_ && stamp_ns >= pending_.header.stamp_ns) try_decide();
  return out_;
}

void Supervisor::apply_operator(const data::OperatorCommand& cmd, std::uint64_t source) noexcept {
  const std::uint32_t source_id = cmd.header.source_id;
  if (!idl_ok(source_id)) {
    ++counters_.refused_operator;
    event_once(kEvOperatorIdl, "operator_command from 0x%08x built from another IDL: refused",
               source_id);
    return;
  }
  const char* bad = nullptr;
  if (!std::isfinite(cmd.v_m_s))
    bad = "v_m_s";
  else if (!std::isfinite(cmd.omega_rad_s))
    bad = "omega_rad_s";
  else if (!std::isfinite(cmd.h_m))
    bad = "h_m";
  else if (!std::isfinite(cmd.beta_rad))
    bad = "beta_rad";
  else if (!data::is_known(cmd.request))
    bad = "request";
  else if (!data::is_known(cmd.control))
    bad = "control";
  if (bad) {
    ++counters_.refused_operator;
    event_once(kEvOperatorInvalid, "operator_command from 0x%08x refused: %s invalid", source_id,
               bad);
    return;
  }
  // One source in control (operator.idl, CONTROL_*): a take-over always succeeds; anything else
  // from a source not in control is refused.
  const bool holds = has_holder_ && holder_ == source;
  if (cmd.control == data::Control::kTakeOver && !holds) {
    const std::uint32_t previous = report_.control_source;
    has_holder_ = true;
    holder_ = source;
    report_.control_source = source_id;
    if (previous != 0) {
      control_event("control taken over by 0x%08x from 0x%08x", source_id, previous);
    } else {
      control_event("control taken by 0x%08x", source_id);
    }
  } else if (!holds) {
    ++counters_.refused_commands;
    report_.refused_commands = counters_.refused_commands;
    if (has_holder_) {
      event_once(kEvOperatorNotInControl,
                 "operator_command from 0x%08x refused: 0x%08x is in control", source_id,
                 report_.control_source);
    } else {
      event_once(kEvOperatorNotInControl,
                 "operator_command from 0x%08x refused: nobody in control (take over first)",
                 source_id);
    }
    return;
  } else if (cmd.control == data::Control::kRelease) {
    release_control(false);
    return;
  }
  have_operator_ = true;
  steps_since_operator_ = 0;
  // h <= 0 is "no height request": the reference keeps its value.
  if (cmd.h_m > 0) have_h_ref_ = true;
  const double keep_h = op_.h_m;
  op_ = cmd;
  if (cmd.h_m <= 0) op_.h_m = keep_h;
  if (cmd.enable) {
    enabled_ = true;
  } else {
    enabled_ = false;
    need_disable_ = false;
  }
  if (cmd.request != Request::kNone && (!request_seen_ || cmd.request_id != last_request_id_)) {
    request_ = cmd.request;
    request_seen_ = true;
    last_request_id_ = cmd.request_id;
  }
}

bool Supervisor::validate(Slot slot, const data::ControlProposal& p, char* why,
                          std::size_t n) const noexcept {
  const int s = static_cast<int>(slot);
  const data::ActuatorTargets& t = p.targets;
  // A tiny tolerance so a controller saturating exactly at the limit is never refused.
  auto over = [](double x, double limit) { return std::abs(x) > limit * (1 + 1e-9); };
  if (p.controller != kSlotController[s]) {
    std::snprintf(why, n, "controller %u on %s", u(p.controller), kSlotName[s]);
    return false;
  }
  if (!data::is_known(p.ownership)) {
    return std::snprintf(why, n, "ownership %u", u(p.ownership)), false;
  }
  if (p.phase > kSlotPhaseMax[s]) return std::snprintf(why, n, "phase %u", p.phase), false;
  if (p.header.stamp_ns < 0) return std::snprintf(why, n, "negative stamp"), false;
  if (!data::is_known(t.wheel_mode)) {
    return std::snprintf(why, n, "wheel_mode %u", u(t.wheel_mode)), false;
  }
  if (!std::isfinite(t.wheel_damping_nm_s_rad) || t.wheel_damping_nm_s_rad < 0 ||
      t.wheel_damping_nm_s_rad > p_.wheel_damping_max_nm_s_rad) {
    return std::snprintf(why, n, "wheel_damping %g", t.wheel_damping_nm_s_rad), false;
  }
  for (int i = 0; i < 2; ++i) {
    const double tau = t.wheel_torque_nm[i];
    if (!std::isfinite(tau) || over(tau, p_.wheel_torque_limit_nm)) {
      return std::snprintf(why, n, "wheel_torque_nm[%d] = %g", i, tau), false;
    }
    if (!data::is_known(t.hip_mode[i])) {
      return std::snprintf(why, n, "hip_mode[%d] = %u", i, u(t.hip_mode[i])), false;
    }
    const double q = t.hip_position_rad[i];
    if (!std::isfinite(q) ||
        ((t.hip_mode[i] == HipMode::kPosition || t.hip_mode[i] == HipMode::kImpedance) &&
         (q < p_.hip_angle_min_rad || q > p_.hip_angle_max_rad))) {
      return std::snprintf(why, n, "hip_position_rad[%d] = %g", i, q), false;
    }
    const double qd = t.hip_velocity_rad_s[i];
    if (!std::isfinite(qd) || over(qd, p_.hip_speed_limit_rad_s)) {
      return std::snprintf(why, n, "hip_velocity_rad_s[%d] = %g", i, qd), false;
    }
    const double ff = t.hip_torque_ff_nm[i];
    if (!std::isfinite(ff) || over(ff, p_.hip_torque_limit_nm)) {
      return std::snprintf(why, n, "hip_torque_ff_nm[%d] = %g", i, ff), false;
    }
    const double kp = t.hip_kp_nm_rad[i];
    if (!std::isfinite(kp) || kp < 0 || kp > p_.hip_kp_max_nm_rad) {
      return std::snprintf(why, n, "hip_kp_nm_rad[%d] = %g", i, kp), false;
    }
    const double kd = t.hip_kd_nm_s_rad[i];
    if (!std::isfinite(kd) || kd < 0 || kd > p_.hip_kd_max_nm_s_rad) {
      return std::snprintf(why, n, "hip_kd_nm_s_rad[%d] = %g", i, kd), false;
    }
  }
  return true;
}

const Output& Supervisor::on_proposal(Slot slot, const data::ControlProposal& p) noexcept {
  out_.clear();
  const int s = static_cast<int>(slot);
  SlotData& sd = slots_[s];
  const std::uint32_t source_id = p.header.source_id;
  const std::int64_t stamp_ns = p.header.stamp_ns;
  if (!idl_ok(source_id)) {
    ++counters_.rejected_proposals;
    if (!sd.latched || sd.source == source_id) sd.idl_refused_open = true;
    event_once(s * 8 + kEvIdl, "%s from 0x%08x built from another IDL: refused", kSlotName[s],
               source_id);
    return out_;
  }
  if (sd.latched && source_id != sd.source) {
    ++counters_.rejected_proposals;
    event_once(s * 8 + kEvForeign, "%s: second writer 0x%08x refused (writer 0x%08x)", kSlotName[s],
               source_id, sd.source);
    return out_;
  }
  char why[64];
  const bool valid = validate(slot, p, why, sizeof why);
  if (!valid) {
    ++counters_.rejected_proposals;
    event_once(s * 8 + kEvInvalid, "%s from 0x%08x refused: %s", kSlotName[s], source_id, why);
    // Only the topic's known writer answers a step with an invalid proposal; an unknown writer's
    // garbage must not take the step's slot.
    if (!sd.latched) return out_;
  }
  sd.latched = true;
  sd.source = source_id;
  sd.waited = true;
  if (stamp_ns <= last_answered_) {
    ++counters_.late_inputs;
    event_once(s * 8 + kEvLate, "%s: proposal for step %lld came after it was answered",
               kSlotName[s], static_cast<long long>(stamp_ns));
    return out_;
  }
  if (sd.ring.push(stamp_ns, Entry{valid, p}) != Ring::Push::kStored) {
    ++counters_.late_inputs;  // a duplicate (the first one stands) or out of order
    return out_;
  }
  // A later stamp settles the waiting step as well (the slot's proposal for it will not come).
  if (has_pending_ && stamp_ns >= pending_.header.stamp_ns) try_decide();
  return out_;
}

const Output& Supervisor::on_estimate(const data::StateEstimate& e) noexcept {
  out_.clear();
  const std::uint32_t source_id = e.header.source_id;
  const std::int64_t stamp_ns = e.header.stamp_ns;
  if (!idl_ok(source_id)) {
    ++counters_.rejected_estimates;
    event_once(kEvEstimateIdl, "state_estimate from 0x%08x built from another IDL", source_id);
    if (stamp_ns > last_answered_) {
      if (report_.mode != Mode::kFault) {
        set_mode(Mode::kFault, Reason::kIdlMismatch,
                 "state_estimate from 0x%08x built from another IDL", source_id);
      }
      answer_without_estimate(stamp_ns, "estimate refused");
    }
    return out_;
  }
  missed_steps_ = 0;  // the estimator is alive, whatever this sample's fate
  if (stamp_ns <= last_answered_ || (has_pending_ && stamp_ns <= pending_.header.stamp_ns)) {
    ++counters_.late_inputs;
    event_once(kEvEstimateLate, "state_estimate for step %lld came after it was answered",
               static_cast<long long>(stamp_ns));
    return out_;
  }
  if (has_pending_) decide();  // the newer step closes the older one's window
  const bool finite = std::isfinite(e.theta_rad) && std::isfinite(e.theta_dot_rad_s) &&
                      std::isfinite(e.v_m_s) && std::isfinite(e.omega_rad_s) &&
                      std::isfinite(e.h_m) && std::isfinite(e.roll_rad) &&
                      finite2(e.hip_position_rad) && finite2(e.hip_velocity_rad_s);
  // A resting code the IDL does not name would read as "resting": an upright robot taken for one
  // lying down, and a stand-up started from there. Refused like a non-finite estimate.
  const bool known = data::is_known(e.resting_position);
  if (!finite || !known) {
    ++counters_.rejected_estimates;
    event_once(kEvEstimateInvalid, "state_estimate %lld %s", static_cast<long long>(stamp_ns),
               finite ? "with an unknown resting_position" : "non-finite");
    answer_without_estimate(
        stamp_ns, finite ? "state_estimate resting_position unknown" : "state_estimate non-finite");
    return out_;
  }
  pending_ = e;
  has_pending_ = true;
  ever_estimate_ = true;
  last_estimate_stamp_ = stamp_ns;
  if (tick_open_ && open_tick_ <= stamp_ns) tick_open_ = false;
  try_decide();
  return out_;
}

const Output& Supervisor::on_clock(std::int64_t stamp_ns, bool lockstep) noexcept {
  out_.clear();
  if (stamp_ns <= last_tick_) return out_;
  last_tick_ = stamp_ns;
  lockstep_ = lockstep;
  if (has_pending_ && stamp_ns > pending_.header.stamp_ns) decide();
  // The previous tick's step never got an estimate before this one started.
  if (tick_open_) ++missed_steps_;
  tick_open_ = false;
  if (stamp_ns <= last_answered_ || stamp_ns <= last_estimate_stamp_) return out_;
  tick_open_ = true;
  open_tick_ = stamp_ns;
  if (missed_steps_ >= p_.estimate_stale_steps) {
    answer_without_estimate(stamp_ns, "no state_estimate for the last steps");
  }
  return out_;
}

const Output& Supervisor::on_wall_timeout(std::int64_t now_ns) noexcept {
  out_.clear();
  if (has_pending_) {
    decide();
  } else if (tick_open_) {
    // The estimate of this tick never came within the generous wall bound: the estimator is gone
    // (or hung). Later ticks without an estimate are answered with the safe command at once, not
    // after another wall wait each.
    missed_steps_ = std::max(missed_steps_ + 1, p_.estimate_stale_steps);
    answer_without_estimate(open_tick_, "no state_estimate within the wall-clock bound");
  } else if (ever_estimate_) {
    answer_without_estimate(std::max(now_ns, last_answered_ + 1),
                            "no state_estimate within the wall-clock bound");
  }
  return out_;
}

// ---- decisions ----

bool Supervisor::operator_due(std::int64_t stamp_ns) const noexcept {
  return lockstep_ && operator_waited_ && last_operator_stamp_ < stamp_ns;
}

void Supervisor::try_decide() noexcept {
  if (!has_pending_) return;
  for (int s = 0; s < kNumSlots; ++s) {
    if (slots_[s].waited && !slots_[s].ring.settled(pending_.header.stamp_ns)) return;
  }
  if (operator_due(pending_.header.stamp_ns)) return;
  decide();
}

void Supervisor::decide() noexcept {
  in_decision_ = true;
  has_pending_ = false;
  const data::StateEstimate e = pending_;
  const std::int64_t stamp_ns = e.header.stamp_ns;
  StepView v;
  for (int s = 0; s < kNumSlots; ++s) {
    SlotData& sd = slots_[s];
    if (const Entry* en = sd.ring.find(stamp_ns)) {
      v.state[s] = en->valid ? SlotState::kValid : SlotState::kInvalid;
      v.p[s] = &en->p;
      sd.idl_refused_open = false;
    } else if (sd.waited) {
      v.state[s] = SlotState::kStale;
      ++counters_.stale_proposals;
      sd.waited = false;  // waited for again once it publishes
      event_once(s * 8 + kEvStale, "%s: no proposal for step %lld", kSlotName[s],
                 static_cast<long long>(stamp_ns));
    } else {
      v.state[s] = sd.idl_refused_open ? SlotState::kStale : SlotState::kAbsent;
    }
  }
  if (operator_due(stamp_ns)) {
    operator_waited_ = false;  // waited for again once it publishes
    ++counters_.stale_operator;
    event_once(kEvOperatorStale, "operator: no operator_command for step %lld",
               static_cast<long long>(stamp_ns));
  }
  ++steps_since_operator_;
  lose_silent_holder();
  data::ActuatorTargets cmd;
  held_this_step_ = false;
  run_modes(e, v, cmd);
  holding_ = held_this_step_;  // a hold not renewed this step latches anew next time
  update_setpoint(&e, stamp_ns);
  emit(stamp_ns, cmd);
  for (int s = 0; s < kNumSlots; ++s) slots_[s].idl_refused_open = false;
  in_decision_ = false;
}

void Supervisor::answer_without_estimate(std::int64_t stamp, const char* why) noexcept {
  in_decision_ = true;
  if (report_.mode != Mode::kSafeStop && report_.mode != Mode::kFault) {
    set_mode(Mode::kSafeStop, Reason::kEstimateStale, "%s", why);
  }
  data::ActuatorTargets cmd;
  fill_safe(cmd);
  holding_ = false;
  report_.wheel_owner = Controller::kSupervisor;
  report_.hip_owner = Controller::kSupervisor;
  report_.phase = 0;
  ++steps_since_operator_;
  lose_silent_holder();
  update_setpoint(nullptr, stamp);
  tick_open_ = false;
  emit(stamp, cmd);
  in_decision_ = false;
}

bool Supervisor::slot_fault(const StepView& v, int slot, const char* what) noexcept {
  const SlotState st = v.state[slot];
  if (st == SlotState::kValid) return false;
  if (st == SlotState::kInvalid) {
    set_mode(Mode::kSafeStop, Reason::kProposalInvalid, "%s: invalid proposal (%s)",
             kSlotName[slot], what);
  } else if (slots_[slot].idl_refused_open) {
    set_mode(Mode::kSafeStop, Reason::kIdlMismatch, "%s: writer built from another IDL (%s)",
             kSlotName[slot], what);
  } else {
    set_mode(Mode::kSafeStop, Reason::kProposalStale, "%s: proposal missing (%s)", kSlotName[slot],
             what);
  }
  return true;
}

// ---- modes: one handler per mode (the state diagram of supervisor.hpp) ----

Supervisor::ModeStep Supervisor::safe_step() const noexcept {
  ModeStep d;
  fill_safe(d.cmd);
  return d;
}

Supervisor::ModeStep Supervisor::chain() const noexcept {
  ModeStep d = safe_step();
  d.chain = true;
  return d;
}

void Supervisor::run_modes(const data::StateEstimate& e, const StepView& v,
                           data::ActuatorTargets& cmd) noexcept {
  report_.resting_position = data::to_underlying(e.resting_position);
  const Request request = request_;
  request_ = Request::kNone;  // one-shot: acted on (or refused) in this step
  const bool tilt_ok =
      std::abs(e.theta_rad) <= p_.tilt_limit_rad && std::abs(e.roll_rad) <= p_.roll_limit_rad;
  const bool upright =
      std::abs(e.theta_rad) <= p_.upright_tilt_rad && std::abs(e.roll_rad) <= p_.roll_limit_rad &&
      e.resting_position == Resting::kNone && (e.status & data::EstimateStatus::kInitializing) == 0;
  const data::ControlProposal* lqr = v.p[kLqrSlot];
  const bool lqr_ready =
      v.state[kLqrSlot] == SlotState::kValid && lqr->active && owns_wheels(lqr->ownership);
  const StepContext c{e, v, request, tilt_ok, upright, lqr, lqr_ready, node_request()};

  ModeStep d = safe_step();
  if (report_.mode == Mode::kFault) {
    // Latched: the safe command until a restart.
  } else if (c.node_req != nullptr && c.node_req->request == data::NodeRequest::kSafeStop) {
    if (report_.mode != Mode::kSafeStop) {
      set_mode(Mode::kSafeStop, Reason::kNodeRequest, "safe stop asked by 0x%08x: %s",
               c.node_req->source, c.node_req->reason.c_str());
    }
  } else {
    // A handler that changes the mode may hand the step to the new mode's handler (a request
    // acted on in the step it arrives); the chains are short and end (the modes' diagram has no
    // cycle of them), the bound is a guard.
    d = run_mode(c);
    for (int i = 0; d.chain && i < static_cast<int>(data::EnumTraits<Mode>::kValues.size()); ++i) {
      d = run_mode(c);
    }
  }
  finish_step(e, d);
  cmd = d.cmd;
}

Supervisor::ModeStep Supervisor::run_mode(const StepContext& c) noexcept {
  switch (report_.mode) {
    case Mode::kStartup:
      return startup_step(c);
    case Mode::kResting:
      return resting_step(c);
    case Mode::kStandingUp:
      return standing_up_step(c);
    case Mode::kBalancing:
      return balancing_step(c);
    case Mode::kJumping:
      return jumping_step(c);
    case Mode::kSittingDown:
      return sitting_down_step(c);
    case Mode::kSafeStop:
      return safe_stop_step();
    case Mode::kFault:
      break;
  }
  return safe_step();
}

void Supervisor::finish_step(const data::StateEstimate& e, ModeStep& d) noexcept {
  const Mode m = report_.mode;
  if (m == Mode::kSafeStop || m == Mode::kFault || m == Mode::kStartup || m == Mode::kResting) {
    // Whatever led here, these modes command the safe state. Resting (or starting) and enabled,
    // the hips hold the posture the robot lies in: damped hips let the legs fold under the
    // body's weight, and a sitting robot would sink onto its back.
    fill_safe(d.cmd);
    if (enabled_ && !need_disable_ && (m == Mode::kStartup || m == Mode::kResting)) {
      fill_hold(d.cmd, e);
    }
    d.wheel_owner = d.hip_owner = Controller::kSupervisor;
    d.phase = 0;
  }
  if (d.wheel_owner != report_.wheel_owner || d.hip_owner != report_.hip_owner ||
      d.phase != report_.phase) {
    mode_dirty_ = true;
  }
  report_.wheel_owner = d.wheel_owner;
  report_.hip_owner = d.hip_owner;
  report_.phase = d.phase;
}

bool Supervisor::balance(const StepContext& c, ModeStep& d) noexcept {
  if (!c.lqr_ready) {
    if (!slot_fault(c.v, kLqrSlot, "balancing")) {
      set_mode(Mode::kSafeStop, Reason::kProposalStale, "%s inactive or not asking wheels",
               kSlotName[kLqrSlot]);
    }
    fill_safe(d.cmd);
    d.wheel_owner = d.hip_owner = Controller::kSupervisor;
    return false;
  }
  take_wheels(d.cmd, *c.lqr);
  d.wheel_owner = Controller::kLqr;
  if (owns_hips(c.lqr->ownership)) {
    take_hips(d.cmd, *c.lqr);
    d.hip_owner = Controller::kLqr;
  } else {
    fill_hold(d.cmd, c.e);
    d.hip_owner = Controller::kSupervisor;
  }
  return true;
}

void Supervisor::take_recovery(ModeStep& d, const data::ControlProposal& r) noexcept {
  if (owns_wheels(r.ownership)) {
    take_wheels(d.cmd, r);
    d.wheel_owner = Controller::kRecovery;
  }
  if (owns_hips(r.ownership)) {
    take_hips(d.cmd, r);
    d.hip_owner = Controller::kRecovery;
  }
}

void Supervisor::refuse(const char* what) noexcept {
  event_once(kEvRequestRefused, "request refused: %s", what);
}

bool Supervisor::stopped(const StepContext& c) noexcept {
  if (!enabled_) {
    set_mode(Mode::kSafeStop, Reason::kDisabled, "disabled by the operator");
    return true;
  }
  const Mode m = report_.mode;
  if ((m == Mode::kBalancing || m == Mode::kJumping) && !c.tilt_ok) {
    set_mode(Mode::kSafeStop, Reason::kTiltLimit, "tilt %.3f rad, roll %.3f rad beyond limits",
             c.e.theta_rad, c.e.roll_rad);
    return true;
  }
  return false;
}

Supervisor::ModeStep Supervisor::safe_stop_step() noexcept {
  if (need_disable_ || !enabled_) return safe_step();
  set_mode(Mode::kStartup, Reason::kOperator, "re-enabled by the operator");
  return chain();
}

Supervisor::ModeStep Supervisor::startup_step(const StepContext& c) noexcept {
  if (c.e.resting_position != Resting::kNone) {
    set_mode(Mode::kResting, Reason::kRestingDetected, "resting position %u detected",
             u(c.e.resting_position));
    return chain();
  }
  if (c.request != Request::kNone) refuse("maneuver not possible in this mode");
  return settle(c);
}

Supervisor::ModeStep Supervisor::resting_step(const StepContext& c) noexcept {
  if (c.request == Request::kStandUp) {
    if (!enabled_) {
      refuse("stand-up while disabled");
    } else if (c.node_req != nullptr) {
      refuse("stand-up while a node asks for a sit-down");
    } else if (c.e.resting_position == Resting::kSideways) {
      refuse("stand-up from sideways: not recoverable");
    } else if (c.e.resting_position == Resting::kNone) {
      refuse("stand-up: not resting");
    } else if (!c.valid(kRecoverySlot)) {
      refuse("stand-up: no recovery controller");
    } else {
      set_mode(Mode::kStandingUp, Reason::kOperator, "stand-up requested from resting %u",
               u(c.e.resting_position));
      return chain();
    }
  } else if (c.request != Request::kNone) {
    refuse("maneuver not possible in this mode");
  }
  return settle(c);
}

Supervisor::ModeStep Supervisor::settle(const StepContext& c) noexcept {
  ModeStep d = safe_step();
  if (enabled_ && c.upright && c.lqr_ready) {
    set_mode(Mode::kBalancing, Reason::kUpright, "upright and enabled: balancing");
    balance(c, d);
    d.phase = c.lqr->phase;
  }
  return d;
}

Supervisor::ModeStep Supervisor::balancing_step(const StepContext& c) noexcept {
  if (stopped(c)) return safe_step();
  if (c.node_req != nullptr) {
    if (c.valid(kRecoverySlot)) {
      set_mode(Mode::kSittingDown, Reason::kNodeRequest, "sit-down asked by 0x%08x: %s",
               c.node_req->source, c.node_req->reason.c_str());
      return chain();
    }
    event_once(kEvRequestRefused, "sit-down asked by 0x%08x (%s): no recovery controller",
               c.node_req->source, c.node_req->reason.c_str());
  }
  if (c.request == Request::kJump) {
    if (c.valid(kJumpSlot)) {
      set_mode(Mode::kJumping, Reason::kOperator, "jump requested");
      return chain();
    }
    refuse("jump: no jump controller");
  } else if (c.request == Request::kSitDown) {
    if (c.valid(kRecoverySlot)) {
      set_mode(Mode::kSittingDown, Reason::kOperator, "sit-down requested");
      return chain();
    }
    refuse("sit-down: no recovery controller");
  } else if (c.request == Request::kStandUp) {
    refuse("stand-up while balancing");
  }
  ModeStep d = safe_step();
  if (balance(c, d)) d.phase = c.lqr->phase;
  return d;
}

Supervisor::ModeStep Supervisor::jumping_step(const StepContext& c) noexcept {
  if (stopped(c)) return safe_step();
  ModeStep d = safe_step();
  if (slot_fault(c.v, kJumpSlot, "jumping")) return d;
  const data::ControlProposal& j = *c.v.p[kJumpSlot];
  const bool going = j.active && j.phase != JumpPhase::kIdle;
  // ABORTED first: the jump controller publishes it inactive, both for a refusal at the start
  // and for an abort mid-jump, and it must neither read as "done" nor wait for a start.
  if (j.phase == JumpPhase::kAborted) {
    set_mode(Mode::kBalancing, Reason::kManeuverAborted,
             maneuver_started_ ? "jump aborted by the jump controller"
                               : "jump refused by the jump controller");
    if (balance(c, d)) d.phase = c.lqr->phase;
    return d;
  }
  if (!going && !maneuver_started_) {
    if (++maneuver_wait_ > p_.maneuver_start_timeout_steps) {
      set_mode(Mode::kBalancing, Reason::kManeuverAborted, "jump did not start within %d steps",
               p_.maneuver_start_timeout_steps);
    }
    if (balance(c, d)) d.phase = j.phase;
    return d;
  }
  if (!going || j.request_balance || j.phase == JumpPhase::kDone) {
    set_mode(Mode::kBalancing, Reason::kManeuverDone, "jump done");
    if (balance(c, d)) d.phase = c.lqr->phase;
    return d;
  }
  maneuver_started_ = true;
  d.phase = j.phase;
  if (j.phase == JumpPhase::kFlight) {
    // In flight the stabiliser is off: the jump controller's wheels if it asks, else zero.
    if (owns_wheels(j.ownership)) {
      take_wheels(d.cmd, j);
      d.wheel_owner = Controller::kJump;
    } else {
      d.cmd.wheel_mode = WheelMode::kTorque;
      d.cmd.wheel_torque_nm = {0.0, 0.0};
      d.cmd.wheel_damping_nm_s_rad = 0;
      d.wheel_owner = Controller::kSupervisor;
    }
  } else if (c.lqr_ready) {
    // Retract, trigger, extract, land: the LQR keeps the wheels.
    take_wheels(d.cmd, *c.lqr);
    d.wheel_owner = Controller::kLqr;
  } else {
    if (!slot_fault(c.v, kLqrSlot, "jump ground phase")) {
      set_mode(Mode::kSafeStop, Reason::kProposalStale, "%s inactive during a jump",
               kSlotName[kLqrSlot]);
    }
    fill_safe(d.cmd);
    return d;
  }
  if (owns_hips(j.ownership)) {
    take_hips(d.cmd, j);
    d.hip_owner = Controller::kJump;
  } else {
    fill_hold(d.cmd, c.e);
    d.hip_owner = Controller::kSupervisor;
  }
  return d;
}

Supervisor::ModeStep Supervisor::standing_up_step(const StepContext& c) noexcept {
  if (stopped(c)) return safe_step();
  ModeStep d = safe_step();
  if (slot_fault(c.v, kRecoverySlot, "standing up")) return d;
  // A stand-up ends by handing the robot to the LQR: without one (gone stale: its process died
  // or hangs) it would end in a fall from upright. Stopped now, the body falls back from where
  // it is, lower (the fault suite: the LQR killed halfway up). A single refused proposal of the
  // LQR changes nothing here: the hand-over checks it again.
  if (c.v.state[kLqrSlot] == SlotState::kStale) {
    slot_fault(c.v, kLqrSlot, "standing up, no LQR to hand over to");
    return d;
  }
  const data::ControlProposal& r = *c.v.p[kRecoverySlot];
  const bool going = r.active && r.phase != RecoveryPhase::kIdle;
  const bool handover =
      (going || maneuver_started_) &&
      (r.request_balance || r.phase == RecoveryPhase::kHandover || r.phase == RecoveryPhase::kDone);
  if (handover) {
    // Upright: the LQR takes both in this very step.
    if (c.lqr_ready) {
      set_mode(Mode::kBalancing, Reason::kUpright, "stand-up handed over to balancing");
      balance(c, d);
      d.phase = c.lqr->phase;
    } else if (!slot_fault(c.v, kLqrSlot, "stand-up hand-over")) {
      set_mode(Mode::kSafeStop, Reason::kProposalStale, "%s not ready at hand-over",
               kSlotName[kLqrSlot]);
    }
    return d;
  }
  if (r.phase == RecoveryPhase::kAborted) {
    set_mode(Mode::kResting, Reason::kManeuverAborted,
             maneuver_started_ ? "stand-up aborted by the recovery controller"
                               : "stand-up refused by the recovery controller");
    return d;
  }
  if (!going) {
    if (maneuver_started_) {
      set_mode(Mode::kResting, Reason::kManeuverAborted, "recovery stopped before upright");
    } else if (++maneuver_wait_ > p_.maneuver_start_timeout_steps) {
      set_mode(Mode::kResting, Reason::kManeuverAborted, "stand-up did not start within %d steps",
               p_.maneuver_start_timeout_steps);
    }
    return d;
  }
  if (r.phase == RecoveryPhase::kSitDown) {
    set_mode(Mode::kResting, Reason::kManeuverAborted, "stand-up aborted (phase %u)", r.phase);
    return d;
  }
  maneuver_started_ = true;
  d.phase = r.phase;
  take_recovery(d, r);
  return d;
}

Supervisor::ModeStep Supervisor::sitting_down_step(const StepContext& c) noexcept {
  if (stopped(c)) return safe_step();
  ModeStep d = safe_step();
  if (slot_fault(c.v, kRecoverySlot, "sitting down")) return d;
  const data::ControlProposal& r = *c.v.p[kRecoverySlot];
  const bool going = r.active && r.phase != RecoveryPhase::kIdle;
  if (r.phase == RecoveryPhase::kAborted) {
    // Published inactive by the recovery controller: not a completed sit-down.
    if (c.tilt_ok && c.lqr_ready && c.e.resting_position == Resting::kNone) {
      set_mode(Mode::kBalancing, Reason::kManeuverAborted, "sit-down aborted: balancing");
      balance(c, d);
      d.phase = c.lqr->phase;
    } else {
      set_mode(Mode::kResting, Reason::kManeuverAborted, "sit-down aborted");
    }
    return d;
  }
  if (!going && !maneuver_started_) {
    // The LQR balances until the recovery controller starts.
    if (!c.tilt_ok) {
      set_mode(Mode::kSafeStop, Reason::kTiltLimit, "tilt %.3f rad beyond limits", c.e.theta_rad);
      return d;
    }
    if (++maneuver_wait_ > p_.maneuver_start_timeout_steps) {
      set_mode(Mode::kBalancing, Reason::kManeuverAborted, "sit-down did not start within %d steps",
               p_.maneuver_start_timeout_steps);
    }
    if (balance(c, d)) d.phase = r.phase;
    return d;
  }
  if (!going || r.phase == RecoveryPhase::kDone) {
    set_mode(Mode::kResting, Reason::kManeuverDone, "sat down");
    return d;
  }
  maneuver_started_ = true;
  d.phase = r.phase;
  take_recovery(d, r);
  return d;
}

void Supervisor::update_setpoint(const data::StateEstimate* e, std::int64_t stamp) noexcept {
  const Mode m = report_.mode;
  const bool moving = m == Mode::kBalancing || m == Mode::kJumping;
  const bool fresh = have_operator_ && steps_since_operator_ <= p_.operator_stale_steps;
  const double dt = p_.period_s;
  sp_.header.stamp_ns = stamp;
  sp_.enabled = enabled_;
  sp_.source = fresh ? data::SetpointSource::kOperator : data::SetpointSource::kNone;
  const double h_target =
      have_h_ref_ ? std::clamp(op_.h_m, p_.height_min_m, p_.height_max_m) : p_.height_default_m;
  if (!moving) {
    // No motion references outside balancing: the velocity and height references follow the
    // robot, so a hand-over to balancing starts from where it is (a stand-up hands over a robot
    // rolling at 1-2 m/s) and the reference then ramps to the operator's at accel_max_m_s2.
    sp_.v_m_s = e != nullptr ? clamp_abs(e->v_m_s, p_.v_max_m_s) : 0.0;
    sp_.omega_rad_s = 0;
    sp_.beta_rad = 0;
    if (e != nullptr) sp_.h_m = std::clamp(e->h_m, p_.height_min_m, p_.height_max_m);
    return;
  }
  double v_t = 0, w_t = 0, b_t = 0;
  if (enabled_ && fresh) {
    v_t = clamp_abs(op_.v_m_s, p_.v_max_m_s);
    w_t = clamp_abs(op_.omega_rad_s, p_.omega_max_rad_s);
    b_t = clamp_abs(op_.beta_rad, p_.beta_max_rad);
  }
  sp_.v_m_s = toward(sp_.v_m_s, v_t, p_.accel_max_m_s2 * dt);
  sp_.omega_rad_s = toward(sp_.omega_rad_s, w_t, p_.yaw_accel_max_rad_s2 * dt);
  sp_.beta_rad = toward(sp_.beta_rad, b_t, p_.beta_rate_rad_s * dt);
  sp_.h_m = toward(sp_.h_m, h_target, p_.height_rate_m_s * dt);
}

// ---- outputs ----

void Supervisor::emit(std::int64_t stamp, const data::ActuatorTargets& cmd_in) noexcept {
  StepOutput step;
  step.command.targets = cmd_in;
  if (!targets_finite(step.command.targets)) {
    // Cannot happen with validated proposals and parameters; if it does, the command is not sent.
    set_mode(Mode::kFault, Reason::kProposalInvalid, "non-finite command at step %lld",
             static_cast<long long>(stamp));
    fill_safe(step.command.targets);
    report_.wheel_owner = report_.hip_owner = Controller::kSupervisor;
  }
  step.command.header.stamp_ns = stamp;
  step.command.mode = data::to_underlying(report_.mode);
  step.setpoint = sp_;
  last_answered_ = stamp;
  ++counters_.answered_steps;
  // The mode before the command: a lockstep simulator starts step k+1 on the command, and the
  // controllers' step k+1 acts on this mode (a jump controller arming, the LQR's hand-over), so
  // it must be on its way first. Published after it, a loaded machine could deliver it after
  // step k+1's estimate and move the run by a step.
  if (mode_dirty_ || ++steps_since_mode_ >= p_.mode_publish_period_steps) {
    report_.header.stamp_ns = stamp;
    publish_mode();
    steps_since_mode_ = 0;
    mode_dirty_ = false;
  }
  if (Publication* p = out_.add(Publication::Kind::kStep)) p->step = step;
}

void Supervisor::publish_mode() noexcept {
  report_.rejected_proposals = counters_.rejected_proposals;
  report_.safety_trips = counters_.safety_trips;
  report_.refused_commands = counters_.refused_commands;
  report_.control_changes = counters_.control_changes;
  if (Publication* p = out_.add(Publication::Kind::kMode)) p->mode = report_;
}

void Supervisor::set_mode(Mode m, Reason r, const char* fmt, ...) noexcept {
  if (report_.mode == Mode::kFault || report_.mode == m) return;
  if (m == Mode::kSafeStop || m == Mode::kFault) {
    ++counters_.safety_trips;
    need_disable_ = enabled_;  // leaving SAFE_STOP takes a disable, then an enable
  }
  std::va_list args;
  va_start(args, fmt);
  std::vsnprintf(scratch_.data(), scratch_.size(), fmt, args);
  va_end(args);
  if (Output::Line* line = out_.add_line()) {
    std::snprintf(line->data(), line->size(), "mode %s -> %s: %s",
                  ModeName(report_.mode).text.data(), ModeName(m).text.data(), scratch_.data());
  }
  report_.detail = std::string_view(scratch_.data());
  report_.mode = m;
  report_.reason = r;
  maneuver_started_ = false;
  maneuver_wait_ = 0;
  logged_ = 0;
  mode_dirty_ = true;
  if (!in_decision_) publish_mode();
}

void Supervisor::event_once(int kind, const char* fmt, ...) noexcept {
  const std::uint64_t bit = std::uint64_t{1} << kind;
  if (logged_ & bit) return;
  logged_ |= bit;
  std::va_list args;
  va_start(args, fmt);
  std::vsnprintf(scratch_.data(), scratch_.size(), fmt, args);
  va_end(args);
  report_.detail = std::string_view(scratch_.data());
  if (Output::Line* line = out_.add_line()) {
    std::snprintf(line->data(), line->size(), "%s", scratch_.data());
  }
  report_.rejected_proposals = counters_.rejected_proposals;
  report_.safety_trips = counters_.safety_trips;
  if (in_decision_) {
    mode_dirty_ = true;
  } else {
    publish_mode();
  }
}

void Supervisor::control_event(const char* fmt, ...) noexcept {
  ++counters_.control_changes;
  report_.control_changes = counters_.control_changes;
  std::va_list args;
  va_start(args, fmt);
  std::vsnprintf(scratch_.data(), scratch_.size(), fmt, args);
  va_end(args);
  report_.detail = std::string_view(scratch_.data());
  report_.reason = Reason::kControl;
  if (Output::Line* line = out_.add_line()) {
    std::snprintf(line->data(), line->size(), "%s", scratch_.data());
  }
  if (in_decision_) {
    mode_dirty_ = true;
  } else {
    publish_mode();
  }
}

void Supervisor::release_control(bool silent) noexcept {
  const std::uint32_t was = report_.control_source;
  has_holder_ = false;
  holder_ = 0;
  report_.control_source = 0;
  have_operator_ = false;  // nothing fresh: the references ramp to zero
  if (silent) {
    control_event("control lost: 0x%08x silent for %d steps; velocity ramps to zero, balancing",
                  was, steps_since_operator_);
  } else {
    control_event("control released by 0x%08x: velocity ramps to zero, balancing", was);
  }
}

void Supervisor::lose_silent_holder() noexcept {
  if (has_holder_ && steps_since_operator_ > p_.operator_stale_steps) {
    release_control(true);
  }
}

namespace {
// Nothing driven: the wheels damped (`damping` > 0 asked) or at zero torque, both hips damped.
void safe_targets(data::ActuatorTargets& t, bool wheels_damped, double wheel_damping,
                  double hip_damping) noexcept {
  t = data::ActuatorTargets{};
  if (wheels_damped) {
    t.wheel_mode = WheelMode::kDamping;
    t.wheel_damping_nm_s_rad = wheel_damping;
  } else {
    t.wheel_mode = WheelMode::kTorque;
  }
  for (int i = 0; i < 2; ++i) {
    t.hip_mode[i] = HipMode::kDamping;
    t.hip_kd_nm_s_rad[i] = hip_damping;
  }
}
}  // namespace

void Supervisor::fill_safe(data::ActuatorTargets& t) const noexcept {
  if (report_.mode == Mode::kSafeStop || report_.mode == Mode::kFault) {
    fill_stop(t);
    return;
  }
  safe_targets(t, p_.safe_wheel_damping, p_.safe_wheel_damping_nm_s_rad,
               p_.safe_hip_damping_nm_s_rad);
}

// A robot that falls: wheels damped against the leg couple the wheel to the body, and a body
// tipping over then carries the wheels with it (measured in the fault suite: a balancing robot
// whose estimator died rolled over its head, |theta| 180 deg and 1.25 m of travel, with
// 0.3 Nm s/rad; 75 deg and 0.42 m with zero torque). Zero torque is also what the drivers'
// command watchdog leaves, so the robot falls the same way whoever detects the fault.
void Supervisor::fill_stop(data::ActuatorTargets& t) const noexcept {
  safe_targets(t, p_.stop_wheel_damping, p_.stop_wheel_damping_nm_s_rad,
               p_.safe_hip_damping_nm_s_rad);
}

void Supervisor::fill_hold(data::ActuatorTargets& t, const data::StateEstimate& e) noexcept {
  if (!holding_) {
    for (int i = 0; i < 2; ++i) {
      hold_q_[i] = std::clamp(e.hip_position_rad[i], p_.hip_angle_min_rad, p_.hip_angle_max_rad);
    }
    holding_ = true;
  }
  held_this_step_ = true;
  for (int i = 0; i < 2; ++i) {
    t.hip_mode[i] = HipMode::kImpedance;
    t.hip_position_rad[i] = hold_q_[i];
    t.hip_velocity_rad_s[i] = 0;
    t.hip_torque_ff_nm[i] = 0;
    t.hip_kp_nm_rad[i] = p_.hold_hip_kp_nm_rad;
    t.hip_kd_nm_s_rad[i] = p_.hold_hip_kd_nm_s_rad;
  }
}

void Supervisor::take_wheels(data::ActuatorTargets& t, const data::ControlProposal& p) noexcept {
  t.wheel_mode = p.targets.wheel_mode;
  t.wheel_torque_nm = p.targets.wheel_torque_nm;
  t.wheel_damping_nm_s_rad = p.targets.wheel_damping_nm_s_rad;
}

void Supervisor::take_hips(data::ActuatorTargets& t, const data::ControlProposal& p) noexcept {
  t.hip_mode = p.targets.hip_mode;
  t.hip_position_rad = p.targets.hip_position_rad;
  t.hip_velocity_rad_s = p.targets.hip_velocity_rad_s;
  t.hip_torque_ff_nm = p.targets.hip_torque_ff_nm;
  t.hip_kp_nm_rad = p.targets.hip_kp_nm_rad;
  t.hip_kd_nm_s_rad = p.targets.hip_kd_nm_s_rad;
}

data::ActuatorCommand Supervisor::shutdown_command() const noexcept {
  data::ActuatorCommand c;
  c.header.stamp_ns = last_answered_ + 1;
  fill_stop(c.targets);
  c.mode = data::to_underlying(Mode::kSafeStop);
  return c;
}

}  // namespace ascento::supervisor
