// The supervisor core: the robot's mode manager and the only source of actuator commands.
//
// Event-driven and pure: the node feeds it every input as it arrives (estimates, proposals,
// operator commands, heartbeats, clock ticks, wall-clock time-outs) and each input returns the
// Output it produced: the answered steps (actuator_command and setpoint), the robot_mode
// reports and the lines to log, in order. No DDS, no threads, no clock of its own: stamps come
// with the inputs. After construction no method throws or allocates.
//
// robot_mode is published on a mode change, on a first-of-its-kind rejection, and every
// mode_publish_period_steps answered steps; a change decided in a step goes out after that
// step's command, one outside a step (a refused input) at once.
//
// Fusion (ARCHITECTURE.md, "Time and the lockstep simulation"): step k is decided from the
// estimate stamped k and the proposals stamped k alone, once the estimate and the proposal of
// every controller waited for have arrived, or a later one of that controller (each writes in
// order: fw::StampRing's rule, shared with the estimator). A controller is waited for from step 0
// if the parameters say so (the LQR), else once it has published; one that misses a step is not
// waited for again until it publishes again. If step k cannot complete (the next estimate or
// clock tick arrives first, or the node reports a wall-clock time-out) it is decided with what is
// there and the missing proposals count as stale. Inputs for a step already answered, duplicates
// and proposals older than their slot's newest are late and ignored: every step gets exactly one
// command.
//
// Ownership (paper IV-B, IV-C), per mode, from the step-k proposals:
//   BALANCING     wheels and hips: LQR (hips held by the supervisor if the LQR asks only wheels)
//   JUMPING       retract, trigger, extract, land: wheels LQR, hips jump; flight: hips jump,
//                 wheels jump if it asks for them, else zero torque; done: LQR both, same step
//   STANDING_UP   recovery both until it asks to hand over (HANDOVER, DONE or request_balance),
//                 then LQR both in that same step
//   SITTING_DOWN  recovery both; done: RESTING
//   others        the supervisor's safe command (wheels damped or zero torque, hips damped)
// A maneuver starts from an operator request (new request_id): the mode changes at once and is
// published; the controller becomes owner in the first step its proposal is active.
//
// Safety: a stale estimate (estimate_stale_steps clock ticks without one, or the wall time-out),
// a stale or invalid proposal of an owner, tilt beyond the limits while balancing or jumping,
// an operator disable, or a non-finite command lead to SAFE_STOP; an estimate from a peer built
// from another IDL leads to FAULT. SAFE_STOP is left by the operator disabling then enabling;
// FAULT only by a restart. Proposals that are non-finite, out of range, from a second writer on
// a topic, or from a peer with another IDL hash are refused and counted.
#pragma once

#include <array>
#include <cstdint>

#include "ascento/data/estimate.hpp"
#include "ascento/data/operator.hpp"
#include "ascento/data/system.hpp"
#include "ascento/framework/stamp_ring.hpp"
#include "ascento/supervisor/supervisor_params.hpp"
#include "ascento/supervisor/types.hpp"

namespace ascento::supervisor {

// Counters of what the core refused or missed, since construction.
struct SupervisorCounters {
  std::uint32_t rejected_proposals = 0;  // invalid, second writer or IDL mismatch
  std::uint32_t stale_proposals = 0;     // a controller waited for missed a step
  std::uint32_t stale_operator = 0;      // fusion.wait_for_operator: the operator missed a step
  std::uint32_t late_inputs = 0;         // estimates or proposals for a step already answered
  std::uint32_t rejected_estimates =
      0;                               // non-finite, an unknown resting code, or a mismatched peer
  std::uint32_t refused_operator = 0;  // non-finite or from a mismatched peer
  std::uint32_t refused_commands = 0;  // valid, from a source not in control
  std::uint32_t control_changes = 0;   // take-overs, releases, losses by silence
  std::uint32_t safety_trips = 0;      // entries into SAFE_STOP or FAULT
  std::uint32_t answered_steps = 0;
};

class Supervisor {
 public:
  // `params` as validated by load_supervisor_params; `idl_hash` this build's IDL hash.
  Supervisor(const SupervisorParams& params, std::uint64_t idl_hash);

  // Every input returns what it produced. The reference is to the core's own buffer: valid
  // until the next input.

  // A heartbeat of header.source_id announcing idl_hash. The latest one per source counts;
  // inputs from a source without a heartbeat yet are accepted (up to 64 sources are remembered).
  // `request` is held while its condition lasts (cleared by a later heartbeat with
  // NodeRequest::kNone), `request_reason` its text: a sit-down request takes a balancing robot
  // to a controlled sit-down (a jump finishes first) and refuses stand-ups; a safe-stop request,
  // or a value the IDL does not name, stops from any mode.
  const Output& on_heartbeat(const data::Heartbeat& hb) noexcept;
  // Refused (counted) if non-finite, with a request or control the IDL does not name, or from a
  // peer with another IDL hash. h_m <= 0 is "no height request".
  // Arbitration (operator.idl, CONTROL_*): `source` identifies the sender as DDS does (the node
  // hashes the writer's participant with header.source_id); one source is in control, set by
  // CONTROL_TAKE_OVER and ended by CONTROL_RELEASE or by operator_stale_steps steps of silence
  // (velocity and yaw rate then ramp to zero: the robot keeps balancing). A command of a source
  // not in control is refused and counted (refused_commands, robot_mode). Every change of the
  // source in control is published at once (robot_mode, REASON_CONTROL).
  const Output& on_operator(const data::OperatorCommand& cmd, std::uint64_t source) noexcept;
  // The source is header.source_id alone: replays (recordings do not keep DDS writers) and
  // tests.
  const Output& on_operator(const data::OperatorCommand& cmd) noexcept;
  // The proposal on `slot`'s topic; header.stamp_ns is the estimate it answers. Refused
  // (counted) if its controller is not the slot's, any enum or phase is one the IDL does not
  // name, or a value is non-finite or out of range.
  const Output& on_proposal(Slot slot, const data::ControlProposal& p) noexcept;
  // Opens the step header.stamp_ns. Read: theta, theta_dot, v, omega, h, roll, hip positions
  // and velocities, resting_position and status (EstimateStatus::kInitializing).
  const Output& on_estimate(const data::StateEstimate& e) noexcept;
  // A clock tick of the simulator (Clock topic): a step has started at `stamp_ns`. `lockstep`:
  // the simulator waits for each step's command (ClockMode::kLockstep); then, with
  // fusion.wait_for_operator, a step waits for the operator's command of that step too.
  const Output& on_clock(std::int64_t stamp_ns, bool lockstep = false) noexcept;
  // The node's wall-clock bound ran out (or the Deadline QoS fired) while waiting for a step or
  // for any estimate; `now_ns` stamps a safe command when no step is open.
  const Output& on_wall_timeout(std::int64_t now_ns) noexcept;

  // True while a step is open: an estimate waits for proposals, or a clock tick for its estimate.
  bool waiting() const noexcept { return has_pending_ || tick_open_; }
  bool has_estimate() const noexcept { return ever_estimate_; }
  data::Mode mode() const noexcept { return report_.mode; }
  const data::RobotMode& report() const noexcept { return report_; }
  const SupervisorCounters& counters() const noexcept { return counters_; }
  std::int64_t last_answered_ns() const noexcept { return last_answered_; }
  // The last word to the drives on shutdown: the safe command in SAFE_STOP, stamped 1 ns after
  // the last answered step.
  data::ActuatorCommand shutdown_command() const noexcept;

 private:
  enum class SlotState : std::uint8_t { kAbsent, kValid, kInvalid, kStale };
  // A proposal as the slot keeps it for its step (fw::StampRing: the estimator's matching rule).
  struct Entry {
    bool valid = false;
    data::ControlProposal p;
  };
  static constexpr int kRing = 8;
  using Ring = fw::StampRing<Entry, kRing>;
  struct SlotData {
    bool waited = false;   // alive: expected for the open step
    bool latched = false;  // writer known
    std::uint32_t source = 0;
    bool idl_refused_open = false;  // refused for IDL mismatch since the last decision
    Ring ring;
  };
  struct StepView {
    std::array<SlotState, kNumSlots> state{};
    std::array<const data::ControlProposal*, kNumSlots> p{};
  };
  struct HashEntry {
    std::uint32_t source = 0;
    std::uint64_t hash = 0;
    data::NodeRequest request = data::NodeRequest::kNone;
    data::BoundedString<63> reason;  // Heartbeat.request_reason as the mode detail quotes it
  };
  // The strongest request held by any node (safe stop over sit-down); its entry or nullptr.
  const HashEntry* node_request() const noexcept;

  bool idl_ok(std::uint32_t source) const noexcept;
  void apply_operator(const data::OperatorCommand& cmd, std::uint64_t source) noexcept;
  // fusion.wait_for_operator in lockstep, and the operator has not spoken for step `stamp_ns`.
  bool operator_due(std::int64_t stamp_ns) const noexcept;
  bool validate(Slot slot, const data::ControlProposal& p, char* why, std::size_t n) const noexcept;
  void try_decide() noexcept;
  void decide() noexcept;
  void answer_without_estimate(std::int64_t stamp, const char* why) noexcept;
  // Modes (supervisor.hpp's diagram): one handler per mode decides step k's command, owners
  // and phase, and changes the mode with set_mode.
  // What every handler reads of step k.
  struct StepContext {
    const data::StateEstimate& e;
    const StepView& v;
    data::Request request;             // the operator's one-shot request (kNone if none)
    bool tilt_ok;                      // tilt and roll within the safety limits
    bool upright;                      // upright enough to balance, not resting, initialised
    const data::ControlProposal* lqr;  // the LQR's step-k proposal, nullptr if none
    bool lqr_ready;                    // valid, active and asking for the wheels
    const HashEntry* node_req;         // the strongest node request held, nullptr if none
    bool valid(int slot) const noexcept { return v.state[slot] == SlotState::kValid; }
  };
  // What a handler decided.
  struct ModeStep {
    data::ActuatorTargets cmd;
    data::Controller wheel_owner = data::Controller::kSupervisor;
    data::Controller hip_owner = data::Controller::kSupervisor;
    std::uint8_t phase = 0;  // of the active maneuver, 0 outside one
    bool chain = false;      // the mode changed: the new mode's handler decides this step
  };
  void run_modes(const data::StateEstimate& e, const StepView& v,
                 data::ActuatorTargets& cmd) noexcept;
  ModeStep run_mode(const StepContext& c) noexcept;
  void finish_step(const data::StateEstimate& e, ModeStep& d) noexcept;
  ModeStep startup_step(const StepContext& c) noexcept;
  ModeStep resting_step(const StepContext& c) noexcept;
  ModeStep standing_up_step(const StepContext& c) noexcept;
  ModeStep balancing_step(const StepContext& c) noexcept;
  ModeStep jumping_step(const StepContext& c) noexcept;
  ModeStep sitting_down_step(const StepContext& c) noexcept;
  ModeStep safe_stop_step() noexcept;
  // Starting or resting: balancing once upright and enabled with the LQR ready, else safe.
  ModeStep settle(const StepContext& c) noexcept;
  // The controller modes' common exits: a disable, or a tilt beyond the limits while balancing
  // or jumping, lead to SAFE_STOP (true).
  bool stopped(const StepContext& c) noexcept;
  // The LQR balancing: its wheels, its hips if it asks for them, else the supervisor's hold.
  // False (and SAFE_STOP) if the LQR is not ready.
  bool balance(const StepContext& c, ModeStep& d) noexcept;
  // The recovery controller's wheels and hips, as far as it asks for them.
  static void take_recovery(ModeStep& d, const data::ControlProposal& r) noexcept;
  void refuse(const char* what) noexcept;
  ModeStep safe_step() const noexcept;
  ModeStep chain() const noexcept;
  void update_setpoint(const data::StateEstimate* e, std::int64_t stamp) noexcept;
  void take_request() noexcept;
  void set_mode(data::Mode m, data::Reason r, const char* fmt, ...) noexcept;
  void emit(std::int64_t stamp, const data::ActuatorTargets& cmd) noexcept;
  void event_once(int kind, const char* fmt, ...) noexcept;
  // A change of the source in control: counted, logged and published.
  void control_event(const char* fmt, ...) noexcept __attribute__((format(printf, 2, 3)));
  // Nobody in control any more: released by the holder, or (silent) lost by its silence.
  void release_control(bool silent) noexcept;
  void lose_silent_holder() noexcept;
  void publish_mode() noexcept;
  // The safe command: wheels as safe_state.wheels (startup, resting) or, in SAFE_STOP and FAULT
  // and for the shutdown command, as safe_state.stop_wheels; hips damped.
  void fill_safe(data::ActuatorTargets& t) const noexcept;
  void fill_stop(data::ActuatorTargets& t) const noexcept;
  // Hips at a latched angle: taken from the estimate when a hold starts, kept while it lasts
  // (every step that calls fill_hold), so the legs do not creep under load.
  void fill_hold(data::ActuatorTargets& t, const data::StateEstimate& e) noexcept;
  static void take_wheels(data::ActuatorTargets& t, const data::ControlProposal& p) noexcept;
  static void take_hips(data::ActuatorTargets& t, const data::ControlProposal& p) noexcept;
  bool slot_fault(const StepView& v, int slot, const char* what) noexcept;

  SupervisorParams p_;
  std::uint64_t idl_hash_;
  SupervisorCounters counters_;
  data::RobotMode report_;

  std::array<SlotData, kNumSlots> slots_{};
  std::array<HashEntry, 64> hashes_{};
  std::array<double, 2> hold_q_{};
  bool holding_ = false;
  bool held_this_step_ = false;
  int num_hashes_ = 0;

  bool has_pending_ = false;
  data::StateEstimate pending_;
  bool ever_estimate_ = false;
  std::int64_t last_estimate_stamp_ = -1;
  std::int64_t last_answered_ = -1;
  bool tick_open_ = false;
  std::int64_t open_tick_ = -1;
  std::int64_t last_tick_ = -1;
  int missed_steps_ = 0;  // consecutive steps whose estimate never came

  // Operator.
  bool enabled_ = false;
  bool need_disable_ = false;  // SAFE_STOP is left after a disable then an enable
  bool have_operator_ = false;
  int steps_since_operator_ = 0;
  data::OperatorCommand op_;
  std::uint32_t last_request_id_ = 0;
  bool request_seen_ = false;
  data::Request request_ = data::Request::kNone;  // pending one-shot request
  bool refused_operator_logged_ = false;
  bool has_holder_ = false;  // a source is in control
  std::uint64_t holder_ = 0;
  bool lockstep_ = false;                  // the latest clock tick was a lockstep one
  bool operator_waited_ = false;           // fusion.wait_for_operator: expected for the open step
  std::int64_t last_operator_stamp_ = -1;  // the latest stamp of any operator_command

  // Maneuver bookkeeping.
  bool maneuver_started_ = false;
  int maneuver_wait_ = 0;

  // Setpoint state (rate-limited references).
  data::Setpoint sp_;
  bool have_h_ref_ = false;

  int steps_since_mode_ = 0;
  bool mode_dirty_ = true;  // publish robot_mode with the next answered step
  bool in_decision_ = false;
  std::array<char, decltype(data::RobotMode::detail)::kCapacity + 1> scratch_{};
  std::uint64_t logged_ = 0;  // event kinds logged since the last mode change
  Output out_;                // of the input being handled
};

}  // namespace ascento::supervisor
