// Unit tests of the supervisor core: fusion per step, every mode transition, every ownership
// rule and hand-over (step-exact), setpoint gating, every safety trigger, rejection counting.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "ascento/supervisor/supervisor.hpp"

namespace sv = ascento::supervisor;
namespace data = ascento::data;
using namespace ascento::data;  // the messages and their constant groups, unqualified
using sv::Slot;

namespace {

constexpr std::uint64_t kHash = 0xabcdef0123456789ULL;
constexpr std::uint32_t kEstSrc = 0x11, kLqrSrc = 0x22, kJumpSrc = 0x33, kRecSrc = 0x44,
                        kOpSrc = 0x55, kRogueSrc = 0x66;
constexpr double kNan = std::numeric_limits<double>::quiet_NaN();

std::int64_t stamp(int k) { return 1'000'000'000LL + k * 1'000'000LL; }

// Every output of the core, input after input.
struct Recorder {
  std::vector<sv::StepOutput> steps;
  std::vector<data::RobotMode> modes;
  std::vector<sv::Publication::Kind> order;  // of steps and modes together
  std::vector<std::string> logs;
  void take(const sv::Output& out) {
    EXPECT_EQ(out.dropped(), 0u);
    for (const sv::Publication& p : out.publications()) {
      order.push_back(p.kind);
      if (p.kind == sv::Publication::Kind::kStep) {
        steps.push_back(p.step);
      } else {
        modes.push_back(p.mode);
      }
    }
    for (const auto& l : out.lines()) logs.emplace_back(l.data());
  }
  int logs_containing(const std::string& s) const {
    int n = 0;
    for (const auto& l : logs) n += l.find(s) != std::string::npos;
    return n;
  }
};

data::StateEstimate est(int k, double theta = 0.0, Resting resting = Resting::kNone) {
  data::StateEstimate e;
  e.header.stamp_ns = stamp(k);
  e.header.source_id = kEstSrc;
  e.theta_rad = theta;
  e.h_m = 0.45;
  e.hip_position_rad = {0.3, 0.3};
  e.ground_contact = true;
  e.resting_position = resting;
  return e;
}

// A proposal for step k: wheel torques, and the hips in `hip_mode` at `hip_rad`.
data::ControlProposal proposal(int k, std::uint32_t source, Controller controller, bool active,
                               std::uint8_t phase, Own own, std::array<double, 2> tau,
                               HipMode hip_mode, std::array<double, 2> hip_rad) {
  data::ControlProposal p;
  p.header.stamp_ns = stamp(k);
  p.header.source_id = source;
  p.controller = controller;
  p.active = active;
  p.phase = phase;
  p.ownership = own;
  p.targets.wheel_mode = WheelMode::kTorque;
  p.targets.wheel_torque_nm = tau;
  p.targets.hip_mode = {hip_mode, hip_mode};
  p.targets.hip_position_rad = hip_rad;
  return p;
}

data::ControlProposal lqr(int k, double tau = 1.25, Own own = Own::kBoth) {
  return proposal(k, kLqrSrc, Controller::kLqr, true, 0, own, {tau, tau + 0.5}, HipMode::kPosition,
                  {0.31, 0.32});
}

data::ControlProposal jump(int k, bool active, std::uint8_t phase, Own own = Own::kHips) {
  data::ControlProposal p = proposal(k, kJumpSrc, Controller::kJump, active, phase, own,
                                     {-0.7, -0.7}, HipMode::kImpedance, {0.8, 0.8});
  p.targets.hip_kp_nm_rad = {200, 200};
  p.targets.hip_kd_nm_s_rad = {5, 5};
  p.targets.hip_torque_ff_nm = {30, 30};
  return p;
}

data::ControlProposal rec(int k, bool active, std::uint8_t phase, Own own = Own::kBoth) {
  return proposal(k, kRecSrc, Controller::kRecovery, active, phase, own, {-2.0, -2.0},
                  HipMode::kPosition, {-0.2, -0.2});
}

data::OperatorCommand op(bool enable, double v = 0, double omega = 0, double h = 0.45,
                         Request request = Request::kNone, std::uint32_t id = 0) {
  data::OperatorCommand o;
  o.header.source_id = kOpSrc;
  o.enable = enable;
  o.v_m_s = v;
  o.omega_rad_s = omega;
  o.h_m = h;
  o.request = request;
  o.request_id = id;
  o.control = data::Control::kTakeOver;  // the one source of most tests insists on control
  return o;
}

data::Heartbeat hb(std::uint32_t source_id, std::uint64_t idl_hash,
                   data::NodeRequest request = data::NodeRequest::kNone, const char* reason = "") {
  data::Heartbeat h;
  h.header.source_id = source_id;
  h.idl_hash = idl_hash;
  h.request = request;
  h.request_reason = reason;
  return h;
}

// The mode a step was decided in (ActuatorCommand.mode carries it as an integer).
Mode mode_of(const sv::StepOutput& o) { return static_cast<Mode>(o.command.mode); }

class SupervisorTest : public ::testing::Test {
 protected:
  void make(const sv::SupervisorParams& p = {}) {
    params_ = p;
    rec_ = Recorder{};
    sup_ = std::make_unique<sv::Supervisor>(p, kHash);
  }
  void SetUp() override { make(); }

  // One lockstep step: clock tick, estimate, then the proposals given. Returns the outputs the
  // step produced (expected: exactly one).
  std::size_t step(const data::StateEstimate& e,
                   std::initializer_list<std::pair<Slot, data::ControlProposal>> ps) {
    const std::size_t before = rec_.steps.size();
    rec_.take(sup_->on_clock(e.header.stamp_ns));
    rec_.take(sup_->on_estimate(e));
    for (const auto& [s, p] : ps) rec_.take(sup_->on_proposal(s, p));
    return rec_.steps.size() - before;
  }
  const sv::StepOutput& last() const { return rec_.steps.back(); }
  // Balancing at step 0 with an enabled operator.
  void start_balancing() {
    rec_.take(sup_->on_operator(op(true)));
    ASSERT_EQ(step(est(0), {{Slot::kLqr, lqr(0)}}), 1u);
    ASSERT_EQ(sup_->mode(), Mode::kBalancing);
  }
  // The safe command: nothing driven, the hips damped; the wheels at zero torque in a safe stop
  // or a fault (a robot that falls, as the drivers' watchdog leaves them; safe_state.stop_wheels),
  // damped while starting or resting (safe_state.wheels).
  void expect_safe(const sv::StepOutput& o) {
    const Mode m = mode_of(o);
    if (m == Mode::kSafeStop || m == Mode::kFault) {
      EXPECT_EQ(o.command.targets.wheel_mode, WheelMode::kTorque);
      EXPECT_EQ(o.command.targets.wheel_damping_nm_s_rad, 0.0);
    } else {
      EXPECT_EQ(o.command.targets.wheel_mode, WheelMode::kDamping);
      EXPECT_DOUBLE_EQ(o.command.targets.wheel_damping_nm_s_rad,
                       params_.safe_wheel_damping_nm_s_rad);
    }
    EXPECT_EQ(o.command.targets.wheel_torque_nm[0], 0.0);
    EXPECT_EQ(o.command.targets.wheel_torque_nm[1], 0.0);
    EXPECT_EQ(o.command.targets.hip_mode[0], HipMode::kDamping);
    EXPECT_EQ(o.command.targets.hip_mode[1], HipMode::kDamping);
    EXPECT_DOUBLE_EQ(o.command.targets.hip_kd_nm_s_rad[0], params_.safe_hip_damping_nm_s_rad);
    EXPECT_EQ(sup_->report().wheel_owner, Controller::kSupervisor);
    EXPECT_EQ(sup_->report().hip_owner, Controller::kSupervisor);
  }

  // Resting and enabled: wheels as in the safe state, hips held at the angle latched when the
  // hold began (not re-read from every estimate, or the legs would creep under the load).
  void expect_rest_hold(const sv::StepOutput& o, double q = 0.3) {
    EXPECT_EQ(o.command.targets.wheel_mode, WheelMode::kDamping);
    EXPECT_DOUBLE_EQ(o.command.targets.wheel_damping_nm_s_rad, params_.safe_wheel_damping_nm_s_rad);
    for (int i = 0; i < 2; ++i) {
      EXPECT_EQ(o.command.targets.hip_mode[i], HipMode::kImpedance);
      EXPECT_DOUBLE_EQ(o.command.targets.hip_position_rad[i], q);
      EXPECT_DOUBLE_EQ(o.command.targets.hip_kp_nm_rad[i], params_.hold_hip_kp_nm_rad);
    }
    EXPECT_EQ(sup_->report().wheel_owner, Controller::kSupervisor);
    EXPECT_EQ(sup_->report().hip_owner, Controller::kSupervisor);
  }

  Recorder rec_;
  sv::SupervisorParams params_;
  std::unique_ptr<sv::Supervisor> sup_;
};

// ---- start-up and resting ----

TEST_F(SupervisorTest, StartupWithoutOperatorCommandsTheSafeState) {
  ASSERT_EQ(step(est(0), {{Slot::kLqr, lqr(0)}}), 1u);
  EXPECT_EQ(sup_->mode(), Mode::kStartup);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(0));
  expect_safe(last());
  EXPECT_FALSE(last().setpoint.enabled);
}

TEST_F(SupervisorTest, EnabledAndUprightBalancesInTheSameStepWithTheLqrTorques) {
  rec_.take(sup_->on_operator(op(true)));
  ASSERT_EQ(step(est(0), {{Slot::kLqr, lqr(0, 1.25)}}), 1u);
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kUpright);
  EXPECT_EQ(mode_of(last()), Mode::kBalancing);
  EXPECT_EQ(last().command.targets.wheel_mode, WheelMode::kTorque);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 1.25);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[1], 1.75);
  EXPECT_EQ(last().command.targets.hip_position_rad[1], 0.32);
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kLqr);
  ASSERT_FALSE(rec_.modes.empty());
  EXPECT_EQ(rec_.modes.back().mode, Mode::kBalancing);
}

TEST_F(SupervisorTest, LqrAskingOnlyWheelsGetsTheSupervisorsHipHold) {
  rec_.take(sup_->on_operator(op(true)));
  step(est(0), {{Slot::kLqr, lqr(0, 1.0, Own::kWheels)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kSupervisor);
  EXPECT_EQ(last().command.targets.hip_mode[0], HipMode::kImpedance);
  EXPECT_DOUBLE_EQ(last().command.targets.hip_position_rad[0], 0.3);  // the measured angle
  EXPECT_DOUBLE_EQ(last().command.targets.hip_kp_nm_rad[0], params_.hold_hip_kp_nm_rad);
}

TEST_F(SupervisorTest, TiltedOrInitializingDoesNotStartBalancing) {
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, 0.3), {{Slot::kLqr, lqr(0)}});
  EXPECT_EQ(sup_->mode(), Mode::kStartup);
  auto e = est(1);
  e.status = data::EstimateStatus::kInitializing;
  step(e, {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kStartup);
  step(est(2), {{Slot::kLqr, lqr(2)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
}

TEST_F(SupervisorTest, RestingPositionIsDetectedAndPublished) {
  step(est(0, -1.2, Resting::kSitting), {{Slot::kLqr, lqr(0)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  EXPECT_EQ(sup_->report().reason, Reason::kRestingDetected);
  EXPECT_EQ(sup_->report().resting_position, data::to_underlying(Resting::kSitting));
  expect_safe(last());
  // Enabled while resting: still resting (the stand-up is a request); the hips hold the
  // posture at the angle of the first enabled step, whatever the later estimates say.
  rec_.take(sup_->on_operator(op(true)));
  step(est(1, -1.2, Resting::kSitting), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  expect_rest_hold(last(), 0.3);
  auto sagging = est(2, -1.2, Resting::kSitting);
  sagging.hip_position_rad = {0.27, 0.26};
  step(sagging, {{Slot::kLqr, lqr(2)}});
  expect_rest_hold(last(), 0.3);
  // Disabled again: damping only.
  rec_.take(sup_->on_operator(op(false)));
  step(est(3, -1.2, Resting::kSitting), {{Slot::kLqr, lqr(3)}});
  expect_safe(last());
}

TEST_F(SupervisorTest, StartingRefusesEveryManeuverRequest) {
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 1)));
  step(est(0, 0.3), {{Slot::kLqr, lqr(0)}, {Slot::kJump, jump(0, false, JumpPhase::kIdle)}});
  EXPECT_EQ(sup_->mode(), Mode::kStartup);
  EXPECT_EQ(rec_.logs_containing("maneuver not possible in this mode"), 1);
  expect_rest_hold(last());
}

TEST_F(SupervisorTest, OneStepGoesFromSafeStopThroughStartingAndRestingToStandingUp) {
  // Each mode that is left in a step hands that step to the next mode's rules: re-enabled out
  // of SAFE_STOP, the robot is found resting and the pending stand-up is taken, all in step 2.
  rec_.take(sup_->on_operator(op(true)));
  const auto lying = [](int k) { return est(k, -1.3, Resting::kLaying); };
  step(lying(0), {{Slot::kLqr, lqr(0)}, {Slot::kRecovery, rec(0, false, RecoveryPhase::kIdle)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  rec_.take(sup_->on_heartbeat(hb(0x79, kHash, data::NodeRequest::kSafeStop, "hip hot")));
  step(lying(1), {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, false, RecoveryPhase::kIdle)}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  rec_.take(sup_->on_heartbeat(hb(0x79, kHash)));
  rec_.take(sup_->on_operator(op(false)));
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 1)));
  const std::size_t logs_before = rec_.logs.size();
  ASSERT_EQ(step(lying(2),
                 {{Slot::kLqr, lqr(2)}, {Slot::kRecovery, rec(2, false, RecoveryPhase::kIdle)}}),
            1u);
  EXPECT_EQ(sup_->mode(), Mode::kStandingUp);
  EXPECT_EQ(sup_->report().reason, Reason::kOperator);
  EXPECT_EQ(mode_of(last()), Mode::kStandingUp);
  ASSERT_EQ(rec_.logs.size() - logs_before, 3u);
  EXPECT_NE(rec_.logs[logs_before].find("SAFE_STOP -> STARTUP"), std::string::npos);
  EXPECT_NE(rec_.logs[logs_before + 1].find("STARTUP -> RESTING"), std::string::npos);
  EXPECT_NE(rec_.logs[logs_before + 2].find("RESTING -> STANDING_UP"), std::string::npos);
  expect_safe(last());  // the recovery controller has not started yet: damped, not held
  step(lying(3), {{Slot::kLqr, lqr(3)}, {Slot::kRecovery, rec(3, true, RecoveryPhase::kRetract)}});
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kRecovery);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kRecovery);
  EXPECT_EQ(last().command.targets.hip_position_rad[0], -0.2);
}

// ---- fusion ----

TEST_F(SupervisorTest, WaitsForTheLqrProposalOfTheSameStep) {
  rec_.take(sup_->on_operator(op(true)));
  rec_.take(sup_->on_clock(stamp(0)));
  rec_.take(sup_->on_estimate(est(0)));
  EXPECT_TRUE(rec_.steps.empty());
  EXPECT_TRUE(sup_->waiting());
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(0, 0.5)));
  ASSERT_EQ(rec_.steps.size(), 1u);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(0));
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 0.5);
}

TEST_F(SupervisorTest, ProposalArrivingBeforeItsEstimateIsKeptForThatStep) {
  rec_.take(sup_->on_operator(op(true)));
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(0, 0.7)));
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(1, 0.9)));  // even a step ahead
  EXPECT_TRUE(rec_.steps.empty());
  rec_.take(sup_->on_estimate(est(0)));
  ASSERT_EQ(rec_.steps.size(), 1u);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 0.7);
  rec_.take(sup_->on_estimate(est(1)));
  ASSERT_EQ(rec_.steps.size(), 2u);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 0.9);
}

TEST_F(SupervisorTest, NextEstimateClosesTheStepAndAMissingOwnerLeadsToSafeStop) {
  start_balancing();
  rec_.take(sup_->on_estimate(est(1)));  // no LQR for step 1
  EXPECT_EQ(rec_.steps.size(), 1u);
  rec_.take(sup_->on_estimate(est(2)));  // step 2's estimate closes step 1
  ASSERT_EQ(rec_.steps.size(), 3u);      // step 1 (stale) and step 2 (LQR no longer waited for)
  EXPECT_EQ(rec_.steps[1].command.header.stamp_ns, stamp(1));
  EXPECT_EQ(mode_of(rec_.steps[1]), Mode::kSafeStop);
  expect_safe(rec_.steps[1]);
  EXPECT_EQ(sup_->report().reason, Reason::kProposalStale);
  EXPECT_EQ(sup_->counters().stale_proposals, 1u);
  EXPECT_EQ(sup_->counters().safety_trips, 1u);
  EXPECT_EQ(rec_.steps[2].command.header.stamp_ns, stamp(2));
}

TEST_F(SupervisorTest, ALaterProposalOfTheWaitedControllerClosesTheStepAtOnce) {
  start_balancing();
  rec_.take(sup_->on_estimate(est(1)));
  EXPECT_TRUE(sup_->waiting());
  // The LQR writes in order: its proposal for step 2 says step 1's will not come.
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(2, 0.4)));
  ASSERT_EQ(rec_.steps.size(), 2u);
  EXPECT_EQ(rec_.steps[1].command.header.stamp_ns, stamp(1));
  expect_safe(rec_.steps[1]);
  EXPECT_EQ(sup_->report().reason, Reason::kProposalStale);
  EXPECT_EQ(sup_->counters().stale_proposals, 1u);
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(1, 0.9)));  // too late: answered
  EXPECT_EQ(rec_.steps.size(), 2u);
  EXPECT_EQ(sup_->counters().late_inputs, 1u);
}

TEST_F(SupervisorTest, ProposalOlderThanItsSlotsNewestIsRefusedAsLate) {
  rec_.take(sup_->on_operator(op(true)));
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(2, 0.7)));
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(1, 0.9)));  // out of order: refused
  EXPECT_EQ(sup_->counters().late_inputs, 1u);
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(2, 0.1)));  // a duplicate: the first stands
  EXPECT_EQ(sup_->counters().late_inputs, 2u);
  rec_.take(sup_->on_estimate(est(2)));
  ASSERT_EQ(rec_.steps.size(), 1u);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 0.7);
}

TEST_F(SupervisorTest, ClockTickOrWallTimeoutClosesAStepLikewise) {
  start_balancing();
  rec_.take(sup_->on_estimate(est(1)));
  rec_.take(sup_->on_clock(stamp(2)));
  ASSERT_EQ(rec_.steps.size(), 2u);
  EXPECT_EQ(rec_.steps[1].command.header.stamp_ns, stamp(1));
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);

  make();
  start_balancing();
  rec_.take(sup_->on_estimate(est(1)));
  rec_.take(sup_->on_wall_timeout(0));
  ASSERT_EQ(rec_.steps.size(), 2u);
  EXPECT_EQ(rec_.steps[1].command.header.stamp_ns, stamp(1));
  EXPECT_EQ(sup_->report().reason, Reason::kProposalStale);
}

TEST_F(SupervisorTest, LateInputsNeverGiveASecondCommandForAStep) {
  start_balancing();
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(0, 3.0)));  // again for step 0
  rec_.take(sup_->on_estimate(est(0)));
  EXPECT_EQ(rec_.steps.size(), 1u);
  EXPECT_EQ(sup_->counters().late_inputs, 2u);
  EXPECT_EQ(step(est(1), {{Slot::kLqr, lqr(1, 0.2)}}), 1u);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 0.2);
}

TEST_F(SupervisorTest, AbsentControllersAreNotWaitedForUntilTheyPublish) {
  start_balancing();
  // The jump controller appears: its first proposal (for step 1) arrives after step 1 was
  // decided, so it is late; from step 2 on it is waited for.
  EXPECT_EQ(step(est(1), {{Slot::kLqr, lqr(1)}}), 1u);
  rec_.take(sup_->on_proposal(Slot::kJump, jump(1, false, JumpPhase::kIdle)));
  EXPECT_EQ(step(est(2), {{Slot::kLqr, lqr(2)}}), 0u);
  rec_.take(sup_->on_proposal(Slot::kJump, jump(2, false, JumpPhase::kIdle)));
  EXPECT_EQ(rec_.steps.size(), 3u);
  // It goes silent: step 3 closes with it stale (it owned nothing: no trip), then it is not
  // waited for any more.
  EXPECT_EQ(step(est(3), {{Slot::kLqr, lqr(3)}}), 0u);
  EXPECT_EQ(step(est(4), {{Slot::kLqr, lqr(4)}}), 2u);
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->counters().stale_proposals, 1u);
  EXPECT_EQ(sup_->counters().safety_trips, 0u);
}

TEST_F(SupervisorTest, ConfiguredControllersAreWaitedForFromStepZero) {
  sv::SupervisorParams p;
  p.wait_for = {true, true, false};
  make(p);
  rec_.take(sup_->on_operator(op(true)));
  EXPECT_EQ(step(est(0), {{Slot::kLqr, lqr(0)}}), 0u);
  rec_.take(sup_->on_proposal(Slot::kJump, jump(0, false, JumpPhase::kIdle)));
  EXPECT_EQ(rec_.steps.size(), 1u);
}

TEST_F(SupervisorTest, InLockstepAStepWaitsForTheOperatorsCommandOfThatStep) {
  sv::SupervisorParams p;
  p.wait_for_operator = true;
  make(p);
  auto op_at = [](int k, bool enable, double v = 0) {
    data::OperatorCommand o = op(enable, v);
    o.header.stamp_ns = stamp(k);
    return o;
  };
  // Step 0: the estimate and the LQR are in, the operator's enable is not yet: no answer. When
  // it comes, it acts in step 0 (balancing at once), not in whichever step was open.
  rec_.take(sup_->on_clock(stamp(0), true));
  rec_.take(sup_->on_estimate(est(0)));
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(0)));
  EXPECT_TRUE(rec_.steps.empty());
  EXPECT_TRUE(sup_->waiting());
  rec_.take(sup_->on_operator(op_at(0, true)));
  ASSERT_EQ(rec_.steps.size(), 1u);
  EXPECT_EQ(mode_of(last()), Mode::kBalancing);
  // A command for the step that came before its estimate settles it too.
  rec_.take(sup_->on_operator(op_at(1, true, 0.5)));
  rec_.take(sup_->on_clock(stamp(1), true));
  EXPECT_EQ(step(est(1), {{Slot::kLqr, lqr(1)}}), 1u);
  EXPECT_GT(last().setpoint.v_m_s, 0.0);  // the v step acted in step 1
  // An operator that misses a step: the wall bound closes it, counted; not waited for again
  // until it publishes.
  rec_.take(sup_->on_clock(stamp(2), true));
  rec_.take(sup_->on_estimate(est(2)));
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(2)));
  EXPECT_EQ(rec_.steps.size(), 2u);
  rec_.take(sup_->on_wall_timeout(0));
  ASSERT_EQ(rec_.steps.size(), 3u);
  EXPECT_EQ(sup_->counters().stale_operator, 1u);
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);  // a late operator is no fault of the robot
  rec_.take(sup_->on_clock(stamp(3), true));
  EXPECT_EQ(step(est(3), {{Slot::kLqr, lqr(3)}}), 1u);
  rec_.take(sup_->on_operator(op_at(4, true)));  // back: waited for from now on
  rec_.take(sup_->on_clock(stamp(5), true));
  EXPECT_EQ(step(est(5), {{Slot::kLqr, lqr(5)}}), 0u);
  rec_.take(sup_->on_operator(op_at(5, true)));
  EXPECT_EQ(rec_.steps.size(), 5u);
}

TEST_F(SupervisorTest, OutsideLockstepTheOperatorIsNeverWaitedFor) {
  sv::SupervisorParams p;
  p.wait_for_operator = true;
  make(p);
  rec_.take(sup_->on_operator(op(true)));
  rec_.take(sup_->on_clock(stamp(0), false));  // a real-time clock (or none)
  EXPECT_EQ(step(est(0), {{Slot::kLqr, lqr(0)}}), 1u);
  EXPECT_EQ(step(est(1), {{Slot::kLqr, lqr(1)}}), 1u);  // the operator spoke for step 0 only
  EXPECT_EQ(sup_->counters().stale_operator, 0u);
}

// ---- jump (paper IV-B) ----

TEST_F(SupervisorTest, JumpPhasesGrantOwnershipStepExactly) {
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kJump, jump(1, false, JumpPhase::kIdle)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 7)));
  // The request switches the mode at once; until the jump controller is active the LQR keeps both.
  ASSERT_EQ(step(est(2), {{Slot::kLqr, lqr(2)}, {Slot::kJump, jump(2, false, JumpPhase::kIdle)}}),
            1u);
  EXPECT_EQ(sup_->mode(), Mode::kJumping);
  EXPECT_EQ(sup_->report().reason, Reason::kOperator);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kLqr);
  EXPECT_EQ(last().command.targets.hip_mode[0], HipMode::kPosition);

  int k = 3;
  for (std::uint8_t ph : {JumpPhase::kRetract, JumpPhase::kTrigger, JumpPhase::kExtract}) {
    ASSERT_EQ(step(est(k), {{Slot::kLqr, lqr(k, 1.0)}, {Slot::kJump, jump(k, true, ph)}}), 1u);
    EXPECT_EQ(sup_->report().phase, ph);
    EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr) << int(ph);
    EXPECT_EQ(sup_->report().hip_owner, Controller::kJump) << int(ph);
    EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 1.0);
    EXPECT_EQ(last().command.targets.hip_mode[0], HipMode::kImpedance);
    EXPECT_EQ(last().command.targets.hip_torque_ff_nm[1], 30.0);
    ++k;
  }
  // Flight, jump asking only hips: the stabiliser is off, wheels zero torque.
  step(est(k), {{Slot::kLqr, lqr(k, 1.0)}, {Slot::kJump, jump(k, true, JumpPhase::kFlight)}});
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kSupervisor);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kJump);
  EXPECT_EQ(last().command.targets.wheel_mode, WheelMode::kTorque);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 0.0);
  ++k;
  // Flight, jump asking both: it gets the wheels too.
  step(est(k),
       {{Slot::kLqr, lqr(k, 1.0)}, {Slot::kJump, jump(k, true, JumpPhase::kFlight, Own::kBoth)}});
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kJump);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], -0.7);
  ++k;
  // Flight without an LQR proposal: not needed, no trip.
  rec_.take(sup_->on_clock(stamp(k)));
  rec_.take(sup_->on_estimate(est(k)));
  rec_.take(sup_->on_proposal(Slot::kJump, jump(k, true, JumpPhase::kFlight)));
  rec_.take(sup_->on_clock(stamp(k + 1)));
  EXPECT_EQ(sup_->mode(), Mode::kJumping);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(k));
  ++k;
  // Land: balancing resumes on the wheels, hips stay with the jump controller.
  step(est(k), {{Slot::kLqr, lqr(k, 2.0)}, {Slot::kJump, jump(k, true, JumpPhase::kLand)}});
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kJump);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 2.0);
  ++k;
  // Done: the LQR takes both in that very step.
  step(est(k), {{Slot::kLqr, lqr(k, 2.5)}, {Slot::kJump, jump(k, true, JumpPhase::kDone)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverDone);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kLqr);
  EXPECT_EQ(last().command.targets.hip_mode[0], HipMode::kPosition);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 2.5);
  EXPECT_EQ(sup_->counters().safety_trips, 0u);
  // One command per step throughout.
  for (std::size_t i = 1; i < rec_.steps.size(); ++i) {
    EXPECT_EQ(rec_.steps[i].command.header.stamp_ns,
              rec_.steps[i - 1].command.header.stamp_ns + 1'000'000);
  }
}

TEST_F(SupervisorTest, JumpAbortedOrRequestBalanceReturnsToBalancing) {
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kJump, jump(1, false, JumpPhase::kIdle)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 1)));
  step(est(2), {{Slot::kLqr, lqr(2)}, {Slot::kJump, jump(2, true, JumpPhase::kRetract)}});
  EXPECT_EQ(sup_->report().hip_owner, Controller::kJump);
  step(est(3), {{Slot::kLqr, lqr(3)}, {Slot::kJump, jump(3, true, JumpPhase::kAborted)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverAborted);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kLqr);

  // Same request id again: not a new request.
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 1)));
  step(est(4), {{Slot::kLqr, lqr(4)}, {Slot::kJump, jump(4, false, JumpPhase::kIdle)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 2)));
  step(est(5), {{Slot::kLqr, lqr(5)}, {Slot::kJump, jump(5, true, JumpPhase::kExtract)}});
  EXPECT_EQ(sup_->mode(), Mode::kJumping);
  auto j = jump(6, true, JumpPhase::kLand);
  j.request_balance = true;
  step(est(6), {{Slot::kLqr, lqr(6)}, {Slot::kJump, j}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverDone);
}

TEST_F(SupervisorTest, JumpRefusedByTheJumpControllerReturnsToBalancingAtOnce) {
  // The jump controller refuses (robot not balancing for it): inactive, phase ABORTED. The
  // supervisor goes back to balancing in that step, not after maneuver_start_timeout_steps, and
  // does not call it a finished jump.
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kJump, jump(1, false, JumpPhase::kIdle)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 1)));
  step(est(2), {{Slot::kLqr, lqr(2)}, {Slot::kJump, jump(2, false, JumpPhase::kIdle)}});
  ASSERT_EQ(sup_->mode(), Mode::kJumping);
  step(est(3),
       {{Slot::kLqr, lqr(3)}, {Slot::kJump, jump(3, false, JumpPhase::kAborted, Own::kNone)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverAborted);
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kLqr);
  EXPECT_NE(std::string(sup_->report().detail.view()).find("refused"), std::string::npos)
      << sup_->report().detail.c_str();
}

TEST_F(SupervisorTest, JumpAbortedInactiveMidJumpIsAnAbortNotADoneJump) {
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kJump, jump(1, false, JumpPhase::kIdle)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 1)));
  step(est(2), {{Slot::kLqr, lqr(2)}, {Slot::kJump, jump(2, true, JumpPhase::kRetract)}});
  step(est(3), {{Slot::kLqr, lqr(3)}, {Slot::kJump, jump(3, true, JumpPhase::kFlight)}});
  ASSERT_EQ(sup_->mode(), Mode::kJumping);
  step(est(4),
       {{Slot::kLqr, lqr(4)}, {Slot::kJump, jump(4, false, JumpPhase::kAborted, Own::kNone)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverAborted);
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr);
  EXPECT_NE(std::string(sup_->report().detail.view()).find("aborted"), std::string::npos);
}

TEST_F(SupervisorTest, JumpRequestWithoutJumpControllerIsRefused) {
  start_balancing();
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 1)));
  step(est(1), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(rec_.logs_containing("jump: no jump controller"), 1);
}

TEST_F(SupervisorTest, JumpThatDoesNotStartIsAbortedAfterTheTimeout) {
  sv::SupervisorParams p;
  p.maneuver_start_timeout_steps = 3;
  make(p);
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kJump, jump(1, false, JumpPhase::kIdle)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 1)));
  for (int k = 2; k <= 4; ++k) {
    step(est(k), {{Slot::kLqr, lqr(k)}, {Slot::kJump, jump(k, false, JumpPhase::kIdle)}});
    EXPECT_EQ(sup_->mode(), Mode::kJumping) << k;
  }
  step(est(5), {{Slot::kLqr, lqr(5)}, {Slot::kJump, jump(5, false, JumpPhase::kIdle)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverAborted);
}

TEST_F(SupervisorTest, ActiveJumpWithoutARequestIsNotGranted) {
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kJump, jump(1, true, JumpPhase::kExtract)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kLqr);
  EXPECT_EQ(last().command.targets.hip_mode[0], HipMode::kPosition);
}

TEST_F(SupervisorTest, JumpControllerMissingDuringAJumpLeadsToSafeStop) {
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kJump, jump(1, false, JumpPhase::kIdle)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kJump, 1)));
  step(est(2), {{Slot::kLqr, lqr(2)}, {Slot::kJump, jump(2, true, JumpPhase::kRetract)}});
  step(est(3), {{Slot::kLqr, lqr(3)}});
  rec_.take(sup_->on_clock(stamp(4)));
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(sup_->report().reason, Reason::kProposalStale);
  expect_safe(last());
}

// ---- stand-up and sit-down (paper IV-C) ----

TEST_F(SupervisorTest, StandUpOwnsBothUntilUprightThenHandsOverInTheSameStep) {
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, -1.3, Resting::kLaying),
       {{Slot::kLqr, lqr(0)}, {Slot::kRecovery, rec(0, false, RecoveryPhase::kIdle)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 1)));
  step(est(1, -1.3, Resting::kLaying),
       {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, false, RecoveryPhase::kIdle)}});
  EXPECT_EQ(sup_->mode(), Mode::kStandingUp);
  expect_safe(last());  // the supervisor holds until the recovery is active
  int k = 2;
  for (std::uint8_t ph : {RecoveryPhase::kRetract, RecoveryPhase::kControlledExtraction,
                          RecoveryPhase::kApplyTorque}) {
    step(est(k, -0.8, Resting::kNone), {{Slot::kLqr, lqr(k)}, {Slot::kRecovery, rec(k, true, ph)}});
    EXPECT_EQ(sup_->mode(), Mode::kStandingUp);
    EXPECT_EQ(sup_->report().wheel_owner, Controller::kRecovery);
    EXPECT_EQ(sup_->report().hip_owner, Controller::kRecovery);
    EXPECT_EQ(sup_->report().phase, ph);
    EXPECT_EQ(last().command.targets.wheel_torque_nm[0], -2.0);
    EXPECT_EQ(last().command.targets.hip_position_rad[0], -0.2);
    ++k;
  }
  // Upright: hand-over; the LQR's step-k proposal drives step k.
  step(est(k, 0.05),
       {{Slot::kLqr, lqr(k, 0.4)}, {Slot::kRecovery, rec(k, true, RecoveryPhase::kHandover)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kUpright);
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kLqr);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 0.4);
  EXPECT_EQ(rec_.steps.size(), static_cast<std::size_t>(k + 1));
}

TEST_F(SupervisorTest, StandUpRefusedFromSidewaysOrWithoutRecoveryController) {
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, 0, Resting::kSideways), {{Slot::kLqr, lqr(0)}, {Slot::kRecovery, rec(0, false, 0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 1)));
  step(est(1, 0, Resting::kSideways), {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, false, 0)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  EXPECT_EQ(rec_.logs_containing("sideways"), 1);

  make();
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, -1.3, Resting::kLaying), {{Slot::kLqr, lqr(0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 1)));
  step(est(1, -1.3, Resting::kLaying), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  EXPECT_EQ(rec_.logs_containing("no recovery controller"), 1);
}

TEST_F(SupervisorTest, StandUpHandOverWithoutLqrLeadsToSafeStop) {
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, -1.3, Resting::kPlanking),
       {{Slot::kLqr, lqr(0)}, {Slot::kRecovery, rec(0, false, 0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 1)));
  step(est(1, -1.3, Resting::kPlanking),
       {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, true, RecoveryPhase::kApplyTorque)}});
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kRecovery);
  auto bad = lqr(2);
  bad.active = false;
  step(est(2, 0.02),
       {{Slot::kLqr, bad}, {Slot::kRecovery, rec(2, true, RecoveryPhase::kHandover)}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  expect_safe(last());
}

// Halfway up, the LQR that the stand-up would hand the robot to goes missing: the stand-up stops
// at once rather than ending in a fall from upright.
TEST_F(SupervisorTest, StandUpWithoutAnLqrToHandOverToStopsAtOnce) {
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, -1.3, Resting::kSitting),
       {{Slot::kLqr, lqr(0)}, {Slot::kRecovery, rec(0, false, 0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 1)));
  step(est(1, -1.3, Resting::kSitting),
       {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, true, RecoveryPhase::kApplyTorque)}});
  ASSERT_EQ(sup_->mode(), Mode::kStandingUp);
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kRecovery);
  // Step 2: the recovery controller proposes, the LQR does not (dead); step 3's estimate closes
  // step 2 with the LQR stale.
  rec_.take(sup_->on_clock(stamp(2)));
  rec_.take(sup_->on_estimate(est(2, -0.7)));
  rec_.take(sup_->on_proposal(Slot::kRecovery, rec(2, true, RecoveryPhase::kApplyTorque)));
  rec_.take(sup_->on_estimate(est(3, -0.7)));
  ASSERT_GE(rec_.steps.size(), 3u);
  const auto& s2 = rec_.steps[2];
  EXPECT_EQ(s2.command.header.stamp_ns, stamp(2));
  EXPECT_EQ(mode_of(s2), Mode::kSafeStop);
  expect_safe(s2);
  EXPECT_EQ(sup_->report().reason, Reason::kProposalStale);
}

// Startup and resting keep the wheels damped (safe_state.wheels): a robot lying or held does not
// roll away; only a safe stop, a robot that falls, leaves them at zero torque.
TEST_F(SupervisorTest, RestingKeepsTheWheelsDampedASafeStopLeavesThemFree) {
  step(est(0, -1.3, Resting::kLaying), {{Slot::kLqr, lqr(0)}});
  ASSERT_NE(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(last().command.targets.wheel_mode, WheelMode::kDamping);
  EXPECT_DOUBLE_EQ(last().command.targets.wheel_damping_nm_s_rad,
                   params_.safe_wheel_damping_nm_s_rad);
}

TEST_F(SupervisorTest, StandUpAbortedOrRecoveryStoppingReturnsToResting) {
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, -1.3, Resting::kLaying), {{Slot::kLqr, lqr(0)}, {Slot::kRecovery, rec(0, false, 0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 1)));
  step(est(1, -1.3, Resting::kLaying),
       {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, true, RecoveryPhase::kRetract)}});
  step(est(2, -1.3, Resting::kLaying),
       {{Slot::kLqr, lqr(2)}, {Slot::kRecovery, rec(2, true, RecoveryPhase::kAborted)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverAborted);
  expect_rest_hold(last());
}

TEST_F(SupervisorTest, StandUpRefusedByTheRecoveryControllerReturnsToRestingAtOnce) {
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, -1.2, Resting::kSitting),
       {{Slot::kLqr, lqr(0)}, {Slot::kRecovery, rec(0, false, 0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 1)));
  step(est(1, -1.2, Resting::kSitting),
       {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, false, 0)}});
  ASSERT_EQ(sup_->mode(), Mode::kStandingUp);
  step(est(2, -1.2, Resting::kSitting),
       {{Slot::kLqr, lqr(2)},
        {Slot::kRecovery, rec(2, false, RecoveryPhase::kAborted, Own::kNone)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverAborted);
  expect_rest_hold(last());
}

TEST_F(SupervisorTest, SitDownAbortedInactiveIsNotReportedAsSatDown) {
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, false, 0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kSitDown, 3)));
  step(est(2), {{Slot::kLqr, lqr(2)}, {Slot::kRecovery, rec(2, false, 0)}});
  step(est(3, 0.1),
       {{Slot::kLqr, lqr(3)}, {Slot::kRecovery, rec(3, true, RecoveryPhase::kSitDown)}});
  ASSERT_EQ(sup_->mode(), Mode::kSittingDown);
  // Aborted while still near upright: balancing again, the LQR owns both.
  step(est(4, 0.1), {{Slot::kLqr, lqr(4)},
                     {Slot::kRecovery, rec(4, false, RecoveryPhase::kAborted, Own::kNone)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverAborted);
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr);
}

TEST_F(SupervisorTest, SitDownHandsTheRobotToRecoveryAndEndsResting) {
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, false, 0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kSitDown, 3)));
  step(est(2), {{Slot::kLqr, lqr(2)}, {Slot::kRecovery, rec(2, false, 0)}});
  EXPECT_EQ(sup_->mode(), Mode::kSittingDown);
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr);  // balancing until it starts
  step(est(3, 0.2),
       {{Slot::kLqr, lqr(3)}, {Slot::kRecovery, rec(3, true, RecoveryPhase::kSitDown)}});
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kRecovery);
  EXPECT_EQ(sup_->report().hip_owner, Controller::kRecovery);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], -2.0);
  // Far beyond the tilt limit: no trip while sitting down, it is the controlled fall.
  step(est(4, -1.1),
       {{Slot::kLqr, lqr(4)}, {Slot::kRecovery, rec(4, true, RecoveryPhase::kSitDown)}});
  EXPECT_EQ(sup_->mode(), Mode::kSittingDown);
  step(est(5, -1.2, Resting::kSitting),
       {{Slot::kLqr, lqr(5)}, {Slot::kRecovery, rec(5, true, RecoveryPhase::kDone)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverDone);
  expect_rest_hold(last());
  EXPECT_EQ(sup_->counters().safety_trips, 0u);
}

TEST_F(SupervisorTest, NodeAskingForASitDownSitsTheRobotDownAndBlocksStandUpsUntilCleared) {
  constexpr std::uint32_t kWheelsSrc = 0x77;
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, false, 0)}});  // recovery seen
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  rec_.take(sup_->on_heartbeat(
      hb(kWheelsSrc, kHash, data::NodeRequest::kSitDown, "bus voltage 19.1 V < 20.0 V")));
  step(est(2), {{Slot::kLqr, lqr(2)}, {Slot::kRecovery, rec(2, false, 0)}});
  EXPECT_EQ(sup_->mode(), Mode::kSittingDown);
  EXPECT_EQ(sup_->report().reason, Reason::kNodeRequest);
  EXPECT_NE(std::string(sup_->report().detail.view()).find("bus voltage 19.1 V"),
            std::string::npos);
  step(est(3, 0.2),
       {{Slot::kLqr, lqr(3)}, {Slot::kRecovery, rec(3, true, RecoveryPhase::kSitDown)}});
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kRecovery);
  step(est(4, -1.2, Resting::kSitting),
       {{Slot::kLqr, lqr(4)}, {Slot::kRecovery, rec(4, true, RecoveryPhase::kDone)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  // Still low: a stand-up is refused with the reason.
  rec_.take(sup_->on_heartbeat(
      hb(kWheelsSrc, kHash, data::NodeRequest::kSitDown, "bus voltage 19.1 V < 20.0 V")));
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 7)));
  step(est(5, -1.2, Resting::kSitting),
       {{Slot::kLqr, lqr(5)}, {Slot::kRecovery, rec(5, false, 0)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  EXPECT_EQ(rec_.logs_containing("node asks for a sit-down"), 1);
  // Cleared (battery swapped): the next stand-up is taken.
  rec_.take(sup_->on_heartbeat(hb(kWheelsSrc, kHash, data::NodeRequest::kNone, "")));
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 8)));
  step(est(6, -1.2, Resting::kSitting),
       {{Slot::kLqr, lqr(6)}, {Slot::kRecovery, rec(6, false, 0)}});
  EXPECT_EQ(sup_->mode(), Mode::kStandingUp);
}

TEST_F(SupervisorTest, NodeSitDownRequestWithoutRecoveryKeepsBalancingAndSaysSo) {
  start_balancing();
  rec_.take(sup_->on_heartbeat(hb(0x78, kHash, data::NodeRequest::kSitDown, "low battery")));
  step(est(1), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(rec_.logs_containing("no recovery controller"), 1);
}

TEST_F(SupervisorTest, NodeAskingForASafeStopStopsFromAnyModeAndHoldsIt) {
  start_balancing();
  rec_.take(
      sup_->on_heartbeat(hb(0x79, kHash, data::NodeRequest::kSafeStop, "hip over temperature")));
  step(est(1), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(sup_->report().reason, Reason::kNodeRequest);
  expect_safe(last());
  // Re-enabling does not leave the safe stop while the request is held.
  rec_.take(sup_->on_operator(op(false)));
  step(est(2), {{Slot::kLqr, lqr(2)}});
  rec_.take(sup_->on_operator(op(true)));
  step(est(3), {{Slot::kLqr, lqr(3)}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  // An unknown request value is taken as the strongest one, not ignored.
  make();
  start_balancing();
  rec_.take(sup_->on_heartbeat(hb(0x79, kHash, static_cast<data::NodeRequest>(200), "")));
  step(est(1), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_NE(std::string(sup_->report().detail.view()).find("unknown node request"),
            std::string::npos);
}

// ---- safety ----

TEST_F(SupervisorTest, TiltBeyondTheLimitTripsInThatStep) {
  start_balancing();
  step(est(1, params_.tilt_limit_rad * 0.99), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  step(est(2, -params_.tilt_limit_rad * 1.01), {{Slot::kLqr, lqr(2)}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(sup_->report().reason, Reason::kTiltLimit);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(2));
  expect_safe(last());
  EXPECT_EQ(sup_->counters().safety_trips, 1u);
  ASSERT_FALSE(rec_.modes.empty());
  EXPECT_EQ(rec_.modes.back().safety_trips, 1u);
  auto e = est(3);
  e.roll_rad = params_.roll_limit_rad * 1.01;
  make();
  start_balancing();
  step(e, {{Slot::kLqr, lqr(3)}});
  EXPECT_EQ(sup_->report().reason, Reason::kTiltLimit);
}

TEST_F(SupervisorTest, InvalidProposalOfTheOwnerTripsAndIsCounted) {
  for (double tau : {kNan, 3.6, -1e9, std::numeric_limits<double>::infinity()}) {
    make();
    start_balancing();
    ASSERT_EQ(step(est(1), {{Slot::kLqr, lqr(1, tau)}}), 1u) << tau;
    EXPECT_EQ(sup_->mode(), Mode::kSafeStop) << tau;
    EXPECT_EQ(sup_->report().reason, Reason::kProposalInvalid) << tau;
    EXPECT_EQ(sup_->counters().rejected_proposals, 1u);
    expect_safe(last());
  }
}

TEST_F(SupervisorTest, EveryOutOfRangeFieldIsRefused) {
  std::vector<data::ControlProposal> bad;
  auto p = lqr(1);
  p.targets.hip_position_rad[0] = 1.2;  // beyond hip_angle_max_rad in position mode
  bad.push_back(p);
  p = lqr(1);
  p.targets.hip_velocity_rad_s[1] = 13;
  bad.push_back(p);
  p = lqr(1);
  p.targets.hip_torque_ff_nm[0] = -41;
  bad.push_back(p);
  p = lqr(1);
  p.targets.hip_kp_nm_rad[0] = -1;
  bad.push_back(p);
  p = lqr(1);
  p.targets.hip_kd_nm_s_rad[1] = kNan;
  bad.push_back(p);
  p = lqr(1);
  p.targets.wheel_damping_nm_s_rad = 99;
  bad.push_back(p);
  p = lqr(1);
  p.targets.wheel_mode = static_cast<WheelMode>(9);
  bad.push_back(p);
  p = lqr(1);
  p.targets.hip_mode[1] = static_cast<HipMode>(5);
  bad.push_back(p);
  p = lqr(1);
  p.ownership = static_cast<Own>(4);
  bad.push_back(p);
  p = lqr(1);
  p.phase = 2;
  bad.push_back(p);
  p = lqr(1);
  p.controller = Controller::kJump;
  bad.push_back(p);
  for (std::size_t i = 0; i < bad.size(); ++i) {
    make();
    start_balancing();
    step(est(1), {{Slot::kLqr, bad[i]}});
    EXPECT_EQ(sup_->report().reason, Reason::kProposalInvalid) << i;
    EXPECT_EQ(sup_->counters().rejected_proposals, 1u) << i;
  }
  // At exactly the limit: accepted.
  make();
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1, -3.5)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], -3.5);
}

TEST_F(SupervisorTest, RogueWriterIsRefusedCountedLoggedOnceAndChangesNothing) {
  // Reference run without the rogue.
  std::vector<sv::StepOutput> reference;
  {
    start_balancing();
    for (int k = 1; k <= 100; ++k) step(est(k, 0.001 * k), {{Slot::kLqr, lqr(k, 0.01 * k)}});
    reference = rec_.steps;
  }
  rec_ = Recorder{};
  make();
  rec_.take(sup_->on_operator(op(true)));
  // Before the writer is known the rogue's garbage does not take the step's slot.
  auto r0 = lqr(0, kNan);
  r0.header.source_id = kRogueSrc;
  rec_.take(sup_->on_clock(stamp(0)));
  rec_.take(sup_->on_estimate(est(0)));
  rec_.take(sup_->on_proposal(Slot::kLqr, r0));
  EXPECT_TRUE(rec_.steps.empty());
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(0)));
  for (int k = 1; k <= 100; ++k) {
    auto r = lqr(k, k % 2 ? kNan : 40.0);
    r.header.source_id = kRogueSrc;
    rec_.take(sup_->on_proposal(Slot::kLqr, r));  // before the genuine one
    step(est(k, 0.001 * k), {{Slot::kLqr, lqr(k, 0.01 * k)}});
    auto valid_looking = lqr(k, 0.0);
    valid_looking.header.source_id = kRogueSrc;
    rec_.take(sup_->on_proposal(Slot::kLqr, valid_looking));  // a second writer: refused too
  }
  ASSERT_EQ(rec_.steps.size(), reference.size());
  for (std::size_t i = 0; i < reference.size(); ++i) {
    EXPECT_EQ(rec_.steps[i].command.header.stamp_ns, reference[i].command.header.stamp_ns);
    EXPECT_EQ(rec_.steps[i].command.targets.wheel_torque_nm,
              reference[i].command.targets.wheel_torque_nm);
    EXPECT_EQ(mode_of(rec_.steps[i]), mode_of(reference[i]));
  }
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->counters().rejected_proposals, 1u + 2u * 100u);
  EXPECT_EQ(sup_->counters().safety_trips, 0u);
  EXPECT_EQ(rec_.logs_containing("refused"), 2);  // one line per kind, not per sample
  // The 10 Hz report after step 100 carries the count so far (step 100's second writer follows).
  EXPECT_EQ(rec_.modes.back().header.stamp_ns, stamp(100));
  EXPECT_EQ(rec_.modes.back().rejected_proposals, 200u);
}

TEST_F(SupervisorTest, PeerWithAnotherIdlHashIsRefused) {
  // The LQR's writer announces another IDL: its proposals are refused; balancing cannot start.
  rec_.take(sup_->on_heartbeat(hb(kLqrSrc, kHash ^ 1)));
  rec_.take(sup_->on_heartbeat(hb(kOpSrc, kHash)));
  rec_.take(sup_->on_operator(op(true)));
  rec_.take(sup_->on_estimate(est(0)));
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(0)));
  EXPECT_TRUE(rec_.steps.empty());
  rec_.take(sup_->on_clock(stamp(1)));
  ASSERT_EQ(rec_.steps.size(), 1u);
  EXPECT_EQ(sup_->mode(), Mode::kStartup);
  expect_rest_hold(last());
  EXPECT_EQ(sup_->counters().rejected_proposals, 1u);
  EXPECT_EQ(rec_.logs_containing("another IDL"), 1);

  // While balancing: the trip names the mismatch.
  make();
  start_balancing();
  rec_.take(sup_->on_heartbeat(hb(kLqrSrc, kHash ^ 1)));
  rec_.take(sup_->on_estimate(est(1)));
  rec_.take(sup_->on_proposal(Slot::kLqr, lqr(1)));
  rec_.take(sup_->on_clock(stamp(2)));
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(sup_->report().reason, Reason::kIdlMismatch);

  // An operator built from another IDL is not listened to.
  make();
  rec_.take(sup_->on_heartbeat(hb(kOpSrc, kHash + 1)));
  rec_.take(sup_->on_operator(op(true)));
  step(est(0), {{Slot::kLqr, lqr(0)}});
  EXPECT_EQ(sup_->mode(), Mode::kStartup);
  EXPECT_FALSE(last().setpoint.enabled);
  EXPECT_EQ(sup_->counters().refused_operator, 1u);
  rec_.take(sup_->on_heartbeat(hb(kOpSrc, kHash)));  // rebuilt: its latest heartbeat counts
  rec_.take(sup_->on_operator(op(true)));
  step(est(1), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);

  // An estimator built from another IDL: FAULT, answered with the safe command, latched.
  make();
  start_balancing();
  rec_.take(sup_->on_heartbeat(hb(kEstSrc, 0)));
  rec_.take(sup_->on_estimate(est(1)));
  EXPECT_EQ(sup_->mode(), Mode::kFault);
  EXPECT_EQ(sup_->report().reason, Reason::kIdlMismatch);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(1));
  expect_safe(last());
  rec_.take(sup_->on_heartbeat(hb(kEstSrc, kHash)));
  rec_.take(sup_->on_operator(op(false)));
  rec_.take(sup_->on_operator(op(true)));
  step(est(2), {{Slot::kLqr, lqr(2)}});
  EXPECT_EQ(sup_->mode(), Mode::kFault);
}

TEST_F(SupervisorTest, EstimateStaleCountedInClockStepsAnswersWithTheSafeState) {
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}});
  // The estimator dies: the simulator keeps ticking (it steps on without an answer).
  const int n = params_.estimate_stale_steps;
  for (int k = 2; k < 2 + n; ++k) {
    rec_.take(sup_->on_clock(stamp(k)));
    EXPECT_EQ(rec_.steps.size(), 2u) << k;  // steps 2.. not answered yet
  }
  rec_.take(sup_->on_clock(stamp(2 + n)));  // the n-th missed step is known now
  ASSERT_EQ(rec_.steps.size(), 3u);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(2 + n));
  EXPECT_LE(n, 9);  // within 10 steps of the estimator's death
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(sup_->report().reason, Reason::kEstimateStale);
  expect_safe(last());
  // From then on every tick is answered at once.
  rec_.take(sup_->on_clock(stamp(3 + n)));
  EXPECT_EQ(rec_.steps.size(), 4u);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(3 + n));
  // The estimator is back: answered per estimate again, still in SAFE_STOP until re-enabled.
  step(est(4 + n), {{Slot::kLqr, lqr(4 + n)}});
  EXPECT_EQ(last().command.header.stamp_ns, stamp(4 + n));
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(rec_.steps.size(), 5u);
}

TEST_F(SupervisorTest, WallTimeoutAnswersAnOpenTickOrAQuietRealTimeLoop) {
  start_balancing();
  rec_.take(sup_->on_clock(stamp(1)));  // lockstep: the sim waits for this answer
  EXPECT_TRUE(sup_->waiting());
  rec_.take(sup_->on_wall_timeout(stamp(1) + 123));
  ASSERT_EQ(rec_.steps.size(), 2u);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(1));
  EXPECT_EQ(sup_->report().reason, Reason::kEstimateStale);
  EXPECT_FALSE(sup_->waiting());
  // A lockstep simulator that waits for each answer: after one tick missed the wall bound, the
  // later ticks without an estimate are answered at once, not after a wall wait each.
  for (int k = 2; k < 6; ++k) {
    rec_.take(sup_->on_clock(stamp(k)));
    ASSERT_EQ(rec_.steps.size(), static_cast<std::size_t>(k + 1))
        << "tick " << k << " not answered at once";
    EXPECT_EQ(last().command.header.stamp_ns, stamp(k));
    expect_safe(last());
  }

  make();
  start_balancing();  // real time, no clock topic
  rec_.take(sup_->on_wall_timeout(stamp(0) + 20'000'000));
  ASSERT_EQ(rec_.steps.size(), 2u);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(0) + 20'000'000);
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  expect_safe(last());

  make();  // before any estimate there is nothing to time out
  rec_.take(sup_->on_wall_timeout(5));
  EXPECT_TRUE(rec_.steps.empty());
}

TEST_F(SupervisorTest, NonFiniteEstimateAnswersWithTheSafeState) {
  start_balancing();
  auto e = est(1);
  e.theta_dot_rad_s = kNan;
  rec_.take(sup_->on_estimate(e));
  ASSERT_EQ(rec_.steps.size(), 2u);
  EXPECT_EQ(last().command.header.stamp_ns, stamp(1));
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(sup_->counters().rejected_estimates, 1u);
  expect_safe(last());
}

TEST_F(SupervisorTest, DisableStopsAndSafeStopNeedsADisableThenAnEnable) {
  start_balancing();
  rec_.take(sup_->on_operator(op(false)));
  step(est(1), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(sup_->report().reason, Reason::kDisabled);
  expect_safe(last());
  rec_.take(sup_->on_operator(op(true)));
  step(est(2), {{Slot::kLqr, lqr(2)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);

  // A tilt trip is not left by an enable that was never withdrawn.
  step(est(3, 1.0), {{Slot::kLqr, lqr(3)}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  rec_.take(sup_->on_operator(op(true)));
  step(est(4), {{Slot::kLqr, lqr(4)}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  rec_.take(sup_->on_operator(op(false)));
  rec_.take(sup_->on_operator(op(true)));
  step(est(5), {{Slot::kLqr, lqr(5)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->counters().safety_trips, 2u);
}

// ---- setpoint gating ----

TEST_F(SupervisorTest, SetpointIsRangeAndRateLimited) {
  start_balancing();
  rec_.take(sup_->on_operator(op(true, 5.0, -3.0, 0.9)));
  const double dv = params_.accel_max_m_s2 * params_.period_s;
  const double dw = params_.yaw_accel_max_rad_s2 * params_.period_s;
  double prev_v = last().setpoint.v_m_s;
  for (int k = 1; k < 3000; ++k) {
    step(est(k), {{Slot::kLqr, lqr(k)}});
    if (k % 200 == 0) rec_.take(sup_->on_operator(op(true, 5.0, -3.0, 0.9)));  // keep it fresh
    const auto& s = last().setpoint;
    EXPECT_EQ(s.header.stamp_ns, stamp(k));
    EXPECT_LE(s.v_m_s - prev_v, dv * (1 + 1e-9));
    prev_v = s.v_m_s;
    EXPECT_LE(s.v_m_s, params_.v_max_m_s);
    EXPECT_GE(s.omega_rad_s, -params_.omega_max_rad_s);
    EXPECT_LE(s.h_m, params_.height_max_m);
  }
  const auto& s = last().setpoint;
  EXPECT_DOUBLE_EQ(s.v_m_s, params_.v_max_m_s);
  EXPECT_DOUBLE_EQ(s.omega_rad_s, -params_.omega_max_rad_s);
  EXPECT_DOUBLE_EQ(s.h_m, params_.height_max_m);
  EXPECT_TRUE(s.enabled);
  EXPECT_EQ(s.source, data::SetpointSource::kOperator);
  // The first step after the command moved by exactly one rate step.
  EXPECT_NEAR(rec_.steps[1].setpoint.v_m_s, dv, 1e-12);
  EXPECT_NEAR(rec_.steps[1].setpoint.omega_rad_s, -dw, 1e-12);
  // Height below the range is clamped to the minimum.
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.1)));
  for (int k = 3000; k < 5000; ++k) step(est(k), {{Slot::kLqr, lqr(k)}});
  EXPECT_DOUBLE_EQ(last().setpoint.h_m, params_.height_min_m);
}

TEST_F(SupervisorTest, SilentOperatorRampsVelocityReferencesToZero) {
  start_balancing();
  rec_.take(sup_->on_operator(op(true, 1.0, 0.5)));
  int k = 1;
  for (; k <= params_.operator_stale_steps; ++k) step(est(k), {{Slot::kLqr, lqr(k)}});
  const double v_at_stale = last().setpoint.v_m_s;
  EXPECT_GT(v_at_stale, 0.3);
  EXPECT_EQ(last().setpoint.source, data::SetpointSource::kOperator);
  step(est(k), {{Slot::kLqr, lqr(k)}});
  ++k;
  EXPECT_EQ(last().setpoint.source, data::SetpointSource::kNone);
  EXPECT_LT(last().setpoint.v_m_s, v_at_stale);  // ramping down, not a jump
  EXPECT_NEAR(last().setpoint.v_m_s, v_at_stale - params_.accel_max_m_s2 * params_.period_s, 1e-12);
  for (int i = 0; i < 1000; ++i, ++k) step(est(k), {{Slot::kLqr, lqr(k)}});
  EXPECT_EQ(last().setpoint.v_m_s, 0.0);
  EXPECT_EQ(last().setpoint.omega_rad_s, 0.0);
  EXPECT_TRUE(last().setpoint.enabled);  // silence is zero velocity, not a disable
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
}

// ---- one source in control (operator.idl, CONTROL_*) ----

// Two sources: the second is refused (counted, logged once, published) until it takes over; a
// take-over hands control at once and the former holder is refused in turn.
TEST_F(SupervisorTest, OneSourceInControlOthersRefusedUntilATakeOver) {
  constexpr std::uint64_t kConsole = 0xC0, kTeleop = 0x7E;
  auto from = [](std::uint32_t source_id, bool enable, double v, data::Control c) {
    auto o = op(enable, v);
    o.header.source_id = source_id;
    o.control = c;
    return o;
  };
  // Nobody in control: a plain command is refused, it must take over.
  rec_.take(sup_->on_operator(from(0x11, true, 0.5, data::Control::kKeep), kConsole));
  EXPECT_EQ(sup_->counters().refused_commands, 1u);
  EXPECT_EQ(rec_.logs_containing("nobody in control"), 1);
  step(est(0), {{Slot::kLqr, lqr(0)}});
  EXPECT_EQ(sup_->mode(), Mode::kStartup);  // its enable did not count
  // The console takes over: in control, published at once with the reason.
  const std::size_t modes_before = rec_.modes.size();
  rec_.take(sup_->on_operator(from(0x11, true, 0.5, data::Control::kTakeOver), kConsole));
  ASSERT_EQ(rec_.modes.size(), modes_before + 1);
  EXPECT_EQ(rec_.modes.back().control_source, 0x11u);
  EXPECT_EQ(rec_.modes.back().reason, Reason::kControl);
  EXPECT_EQ(rec_.modes.back().control_changes, 1u);
  int k = 1;
  for (; k < 200; ++k) step(est(k), {{Slot::kLqr, lqr(k)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_GT(last().setpoint.v_m_s, 0.1);
  // The teleop sends without taking over: refused, counted, changes nothing.
  for (int i = 0; i < 5; ++i) {
    rec_.take(sup_->on_operator(from(0x22, false, -1.0, data::Control::kKeep), kTeleop));
  }
  EXPECT_EQ(sup_->counters().refused_commands, 6u);
  EXPECT_EQ(rec_.logs_containing("0x00000022 refused: 0x00000011 is in control"), 1);
  step(est(k), {{Slot::kLqr, lqr(k)}});
  ++k;
  EXPECT_TRUE(last().setpoint.enabled);
  EXPECT_GT(last().setpoint.v_m_s, 0.1);
  // A forged header (the console's source_id from the teleop's participant) is another source.
  rec_.take(sup_->on_operator(from(0x11, false, 0, data::Control::kKeep), kTeleop ^ 0x11));
  EXPECT_EQ(sup_->counters().refused_commands, 7u);
  step(est(k), {{Slot::kLqr, lqr(k)}});
  ++k;
  EXPECT_TRUE(last().setpoint.enabled);
  // The teleop takes over: its command applies; the console is refused from now on.
  rec_.take(sup_->on_operator(from(0x22, true, -0.5, data::Control::kTakeOver), kTeleop));
  EXPECT_EQ(sup_->report().control_source, 0x22u);
  EXPECT_EQ(sup_->counters().control_changes, 2u);
  EXPECT_EQ(rec_.logs_containing("control taken over by 0x00000022 from 0x00000011"), 1);
  rec_.take(sup_->on_operator(from(0x11, true, 1.0, data::Control::kKeep), kConsole));
  EXPECT_EQ(sup_->counters().refused_commands, 8u);
  for (int i = 0; i < 300; ++i, ++k) {
    if (i % 20 == 0) {
      rec_.take(sup_->on_operator(from(0x22, true, -0.5, data::Control::kKeep), kTeleop));
    }
    step(est(k), {{Slot::kLqr, lqr(k)}});
  }
  EXPECT_LT(last().setpoint.v_m_s, -0.1);  // from +0.3 toward the teleop's -0.5 m/s
  EXPECT_EQ(sup_->counters().control_changes, 2u);
}

// A silent holder loses control after operator_stale_steps: velocity ramps to zero, the robot
// keeps balancing, and nobody is in control until a take-over; a release does the same at once.
TEST_F(SupervisorTest, SilentHolderLosesControlAndTheRobotKeepsBalancing) {
  start_balancing();
  rec_.take(sup_->on_operator(op(true, 1.0)));
  EXPECT_EQ(sup_->report().control_source, kOpSrc);
  int k = 1;
  for (; k <= params_.operator_stale_steps; ++k) step(est(k), {{Slot::kLqr, lqr(k)}});
  EXPECT_EQ(sup_->report().control_source, kOpSrc);
  const std::size_t modes_before = rec_.modes.size();
  step(est(k), {{Slot::kLqr, lqr(k)}});
  ++k;
  EXPECT_EQ(sup_->report().control_source, 0u);
  ASSERT_GT(rec_.modes.size(), modes_before);  // published with that step
  EXPECT_EQ(rec_.modes.back().reason, Reason::kControl);
  EXPECT_EQ(rec_.logs_containing("control lost: 0x"), 1);
  for (int i = 0; i < 1000; ++i, ++k) step(est(k), {{Slot::kLqr, lqr(k)}});
  EXPECT_EQ(last().setpoint.v_m_s, 0.0);
  EXPECT_TRUE(last().setpoint.enabled);
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);  // never a safe stop
  EXPECT_EQ(sup_->counters().safety_trips, 0u);
  // The former holder's plain command is refused now; its take-over is heard.
  auto keep = op(true, 1.0);
  keep.control = data::Control::kKeep;
  rec_.take(sup_->on_operator(keep));
  EXPECT_EQ(sup_->counters().refused_commands, 1u);
  rec_.take(sup_->on_operator(op(true, 1.0)));
  EXPECT_EQ(sup_->report().control_source, kOpSrc);
  // A release: nobody in control at once, the references ramp to zero, still balancing.
  for (int i = 0; i < 300; ++i, ++k) {
    if (i % 20 == 0) rec_.take(sup_->on_operator(keep));
    step(est(k), {{Slot::kLqr, lqr(k)}});
  }
  EXPECT_GT(last().setpoint.v_m_s, 0.2);
  auto release = op(true, 1.0);
  release.control = data::Control::kRelease;
  rec_.take(sup_->on_operator(release));
  EXPECT_EQ(sup_->report().control_source, 0u);
  EXPECT_EQ(rec_.logs_containing("control released by"), 1);
  step(est(k), {{Slot::kLqr, lqr(k)}});
  ++k;
  EXPECT_EQ(last().setpoint.source, data::SetpointSource::kNone);
  for (int i = 0; i < 1000; ++i, ++k) step(est(k), {{Slot::kLqr, lqr(k)}});
  EXPECT_EQ(last().setpoint.v_m_s, 0.0);
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  // A control value the IDL does not name is refused as invalid.
  auto bad = op(true);
  bad.control = static_cast<data::Control>(9);
  rec_.take(sup_->on_operator(bad));
  EXPECT_EQ(sup_->counters().refused_operator, 1u);
  EXPECT_EQ(sup_->report().control_source, 0u);
}

TEST_F(SupervisorTest, NoMotionReferencesOutsideBalancingAndNonFiniteOperatorRefused) {
  rec_.take(sup_->on_operator(op(false, 1.0, 1.0)));
  step(est(0, 0.3), {{Slot::kLqr, lqr(0)}});
  EXPECT_EQ(last().setpoint.v_m_s, 0.0);
  EXPECT_DOUBLE_EQ(last().setpoint.h_m, 0.45);  // follows the robot's height
  EXPECT_FALSE(last().setpoint.enabled);
  auto o = op(true, kNan);
  rec_.take(sup_->on_operator(o));
  EXPECT_EQ(sup_->counters().refused_operator, 1u);
  step(est(1), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kStartup);  // the enable in the refused sample did not count
}

TEST_F(SupervisorTest, RemainingTransitionsAndTimeouts) {
  sv::SupervisorParams p;
  p.maneuver_start_timeout_steps = 2;
  // RESTING -> BALANCING when the robot is set upright while enabled.
  make(p);
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, -1.2, Resting::kSitting), {{Slot::kLqr, lqr(0)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  step(est(1, 0.02), {{Slot::kLqr, lqr(1)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kUpright);

  // STANDING_UP that never starts -> RESTING.
  make(p);
  rec_.take(sup_->on_operator(op(true)));
  step(est(0, -1.3, Resting::kLaying), {{Slot::kLqr, lqr(0)}, {Slot::kRecovery, rec(0, false, 0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 1)));
  for (int k = 1; k <= 2; ++k) {  // the request's step counts
    step(est(k, -1.3, Resting::kLaying),
         {{Slot::kLqr, lqr(k)}, {Slot::kRecovery, rec(k, false, 0)}});
  }
  EXPECT_EQ(sup_->mode(), Mode::kStandingUp);
  step(est(4, -1.3, Resting::kLaying), {{Slot::kLqr, lqr(4)}, {Slot::kRecovery, rec(4, false, 0)}});
  EXPECT_EQ(sup_->mode(), Mode::kResting);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverAborted);

  // SITTING_DOWN that never starts -> BALANCING; one that aborts upright -> BALANCING.
  make(p);
  start_balancing();
  step(est(1), {{Slot::kLqr, lqr(1)}, {Slot::kRecovery, rec(1, false, 0)}});
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kSitDown, 1)));
  for (int k = 2; k <= 3; ++k) {
    step(est(k), {{Slot::kLqr, lqr(k)}, {Slot::kRecovery, rec(k, false, 0)}});
    EXPECT_EQ(sup_->mode(), Mode::kSittingDown) << k;
  }
  step(est(4), {{Slot::kLqr, lqr(4)}, {Slot::kRecovery, rec(4, false, 0)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().reason, Reason::kManeuverAborted);
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kSitDown, 2)));
  step(est(6), {{Slot::kLqr, lqr(6)}, {Slot::kRecovery, rec(6, true, RecoveryPhase::kSitDown)}});
  EXPECT_EQ(sup_->report().hip_owner, Controller::kRecovery);
  step(est(7, 0.1),
       {{Slot::kLqr, lqr(7, 0.3)}, {Slot::kRecovery, rec(7, true, RecoveryPhase::kAborted)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(sup_->report().wheel_owner, Controller::kLqr);
  EXPECT_EQ(last().command.targets.wheel_torque_nm[0], 0.3);

  // A stand-up request while balancing is refused.
  rec_.take(sup_->on_operator(op(true, 0, 0, 0.45, Request::kStandUp, 3)));
  step(est(8), {{Slot::kLqr, lqr(8)}, {Slot::kRecovery, rec(8, false, 0)}});
  EXPECT_EQ(sup_->mode(), Mode::kBalancing);
  EXPECT_EQ(rec_.logs_containing("stand-up while balancing"), 1);
}

TEST_F(SupervisorTest, LqrGoingInactiveWhileBalancingTrips) {
  start_balancing();
  auto p = lqr(1);
  p.active = false;
  step(est(1), {{Slot::kLqr, p}});
  EXPECT_EQ(sup_->mode(), Mode::kSafeStop);
  EXPECT_EQ(sup_->report().reason, Reason::kProposalStale);
  expect_safe(last());
}

// ---- robot_mode publication ----

TEST_F(SupervisorTest, OutputsComeInTheOrderTheyWereDecided) {
  using Kind = sv::Publication::Kind;
  rec_.take(sup_->on_operator(op(true)));
  // The operator's take-over (outside a step) goes out at once.
  EXPECT_EQ(rec_.order, (std::vector<Kind>{Kind::kMode}));
  EXPECT_EQ(rec_.modes.back().reason, Reason::kControl);
  ASSERT_EQ(step(est(0), {{Slot::kLqr, lqr(0)}}), 1u);
  // A mode change decided in a step goes out before that step's command (the controllers' next
  // step acts on it), stamped with it.
  EXPECT_EQ(rec_.order, (std::vector<Kind>{Kind::kMode, Kind::kMode, Kind::kStep}));
  EXPECT_EQ(rec_.modes.back().mode, Mode::kBalancing);
  EXPECT_EQ(rec_.modes.back().header.stamp_ns, stamp(0));

  // A refusal outside a step is reported at once, with its one log line and no command.
  auto rogue = lqr(1, 0.0);
  rogue.header.source_id = kRogueSrc;
  const sv::Output& refused = sup_->on_proposal(Slot::kLqr, rogue);
  ASSERT_EQ(refused.publications().size(), 1u);
  EXPECT_EQ(refused.publications()[0].kind, Kind::kMode);
  EXPECT_EQ(refused.publications()[0].mode.rejected_proposals, 1u);
  ASSERT_EQ(refused.lines().size(), 1u);
  EXPECT_NE(std::string(refused.lines()[0].data()).find("second writer"), std::string::npos);

  // One input that closes the open step and answers its own: both steps, in stamp order, the
  // first one's mode change just before its command.
  rec_.take(sup_->on_estimate(est(1)));  // the LQR misses step 1
  const sv::Output& both = sup_->on_estimate(est(2));
  ASSERT_EQ(both.publications().size(), 3u);
  EXPECT_EQ(both.publications()[0].kind, Kind::kMode);
  EXPECT_EQ(both.publications()[0].mode.mode, Mode::kSafeStop);
  EXPECT_EQ(both.publications()[1].kind, Kind::kStep);
  EXPECT_EQ(both.publications()[1].step.command.header.stamp_ns, stamp(1));
  EXPECT_EQ(both.publications()[2].kind, Kind::kStep);
  EXPECT_EQ(both.publications()[2].step.command.header.stamp_ns, stamp(2));
  EXPECT_EQ(both.publications()[2].step.setpoint.header.stamp_ns, stamp(2));
  EXPECT_EQ(both.dropped(), 0u);
}

TEST_F(SupervisorTest, ModeIsPublishedOnChangeAndEveryPeriodOfSteps) {
  start_balancing();
  const std::size_t after_change = rec_.modes.size();
  // 240 steps: the operator, silent since step 0, keeps control (250 steps) throughout.
  for (int k = 1; k <= 240; ++k) step(est(k), {{Slot::kLqr, lqr(k)}});
  EXPECT_EQ(rec_.modes.size() - after_change, 2u);  // at 100 and 200 steps after the change
  EXPECT_EQ(rec_.modes.back().header.stamp_ns, stamp(200));
}

}  // namespace
