// Replay regression on the second reference recording, a closed-loop run with both maneuvers
// (data/maneuvers_reference.mcap, made by `data/regenerate.sh BUILD maneuvers` from
// config/deployments/sim-recorded-maneuvers.yaml): the robot starts sitting, stands up, balances,
// jumps on the spot and lands. It is replayed into the estimator, LQR, jump, recovery and
// supervisor cores straight from the file, without DDS, with the parameters the deployment gave
// the nodes; every output must equal the recorded one bit for bit (the count of compared
// messages per topic is printed). The other tests show that the comparison can fail and says
// where, and how the supervisor's replay decides which steps it covers.
#include <gtest/gtest.h>

#include <cstdio>
#include <filesystem>
#include <set>
#include <utility>

#include "replay_check.hpp"

namespace ascento::replay {
namespace {

const std::string kReference = ASCENTO_MANEUVERS_REFERENCE;

StackConfig deployment_config(std::vector<std::string> overrides = {}) {
  return load_maneuvers_config(ASCENTO_TEST_CONFIG_DIR, std::move(overrides));
}

const Recording& reference() {
  static const Recording r = load_recording(kReference);
  return r;
}

std::string describe(const CoreReport& r) {
  return summary(r) +
         "\n  (a core changed behaviour: fix it, or regenerate the recording on purpose with "
         "test/replay/data/regenerate.sh BUILD maneuvers and say why in the commit)";
}

// The stamp of the first recorded maneuver_status of `maneuver` entering `phase`; -1 if none.
std::int64_t status_stamp(std::uint8_t maneuver, std::uint8_t phase) {
  for (const auto& s : reference().status) {
    if (s.msg.maneuver() == maneuver && s.msg.phase() == phase) return s.msg.header().stamp_ns();
  }
  return -1;
}

TEST(ReplayManeuvers, ReferenceRecordingHoldsAStandUpAndAJump) {
  const auto& r = reference();
  // 3.67 s of lockstep at 1 kHz: one sample per step on every control topic, and the
  // supervisor's shutdown command if the recorder took it.
  constexpr std::size_t kSteps = 3670;
  EXPECT_EQ(stamps(r.imu).back(), static_cast<std::int64_t>(kSteps - 1) * 1'000'000);
  for (const std::size_t n :
       {r.estimate.size(), r.lqr.size(), r.jump.size(), r.recovery.size(), r.setpoint.size()}) {
    EXPECT_EQ(n, kSteps);
  }
  EXPECT_GE(r.command.size(), kSteps);
  EXPECT_FALSE(r.tof.empty());
  EXPECT_FALSE(r.operator_command.empty());

  // The robot started sitting (leaning back on its wheels and rear bar).
  EXPECT_LT(r.estimate.front().msg.theta_rad(), -1.0);
  // The supervisor's modes: a stand-up, balancing, a jump, balancing again.
  std::vector<std::uint8_t> modes;
  for (const auto& m : r.mode) {
    if (modes.empty() || modes.back() != m.msg.mode()) modes.push_back(m.msg.mode());
  }
  const std::vector<std::uint8_t> expected = {msg::MODE_STARTUP,     msg::MODE_RESTING,
                                              msg::MODE_STANDING_UP, msg::MODE_BALANCING,
                                              msg::MODE_JUMPING,     msg::MODE_BALANCING};
  EXPECT_EQ(modes, expected);

  // The stand-up reached its end: HANDOVER, succeeded, after the torque phase.
  bool torque = false, handed_over = false;
  for (const auto& s : r.status) {
    if (s.msg.maneuver() != msg::MANEUVER_STAND_UP) continue;
    torque = torque || s.msg.phase() == msg::RECOVERY_PHASE_APPLY_TORQUE;
    handed_over = handed_over || (s.msg.phase() == msg::RECOVERY_PHASE_HANDOVER &&
                                  s.msg.result() == msg::MANEUVER_RESULT_SUCCEEDED);
  }
  EXPECT_TRUE(torque && handed_over);

  // The jump went through every phase, in order, and succeeded.
  std::vector<std::uint8_t> phases;
  for (const auto& s : r.status) {
    if (s.msg.maneuver() == msg::MANEUVER_JUMP) phases.push_back(s.msg.phase());
  }
  const std::vector<std::uint8_t> jump_phases = {msg::JUMP_PHASE_RETRACT, msg::JUMP_PHASE_TRIGGER,
                                                 msg::JUMP_PHASE_EXTRACT, msg::JUMP_PHASE_FLIGHT,
                                                 msg::JUMP_PHASE_LAND,    msg::JUMP_PHASE_DONE};
  EXPECT_EQ(phases, jump_phases);
  std::set<std::uint8_t> proposed;
  for (const auto& p : r.jump) proposed.insert(p.msg.phase());
  EXPECT_TRUE(proposed.count(msg::JUMP_PHASE_FLIGHT) && proposed.count(msg::JUMP_PHASE_LAND));

  EXPECT_LT(std::filesystem::file_size(kReference), 2'200'000u)
      << "the committed recording should stay small";
}

TEST(ReplayManeuvers, EveryCoreReproducesEveryRecordedOutput) {
  const auto config = deployment_config();
  for (const auto& rep : {replay_estimator(reference(), config), replay_lqr(reference(), config),
                          replay_jump(reference(), config), replay_recovery(reference(), config),
                          replay_supervisor(reference(), config)}) {
    std::printf("%s\n", summary(rep).c_str());
    EXPECT_TRUE(rep.ok()) << describe(rep);
    EXPECT_GT(rep.matched, 0u) << rep.core;
  }
}

TEST(ReplayManeuvers, SupervisorCoversEveryStep) {
  const auto rep = replay_supervisor(reference(), deployment_config());
  EXPECT_EQ(rep.steps, 3670u);
  EXPECT_EQ(rep.covered_steps, rep.steps);
  ASSERT_EQ(rep.topics.size(), 3u);
  EXPECT_EQ(rep.topics[0].matched, reference().setpoint.size());
  EXPECT_EQ(rep.topics[1].matched, reference().command.size());
  EXPECT_EQ(rep.topics[2].matched, reference().mode.size());
}

// A perturbed parameter of a maneuver changes nothing before the maneuver starts: the first
// difference is in that controller's proposal, at or after the start, everything before it
// reproduced.
void expect_difference_from(const CoreReport& rep, const std::string& topic, std::int64_t from,
                            const std::string& field_prefix) {
  ASSERT_TRUE(rep.first_difference.has_value()) << rep.core << ": the perturbation went unnoticed";
  const auto& d = *rep.first_difference;
  EXPECT_EQ(d.topic, topic);
  ASSERT_GE(from, 0);
  EXPECT_GE(d.stamp_ns, from) << to_string(d);
  EXPECT_EQ(d.field.rfind(field_prefix, 0), 0u) << to_string(d);
  EXPECT_NE(d.recorded, d.replayed);
  EXPECT_FALSE(rep.ok());
}

TEST(ReplayManeuvers, PerturbedJumpGainIsCaughtOnceTheJumpStarts) {
  const auto rep = replay_jump(reference(), deployment_config({"jump.retract.kp_nm_rad=151"}));
  const std::int64_t start = status_stamp(msg::MANEUVER_JUMP, msg::JUMP_PHASE_RETRACT);
  expect_difference_from(rep, "rt/ctrl/jump", start, "targets.hip_kp_nm_rad[");
  EXPECT_EQ(rep.first_difference->stamp_ns, start);
  EXPECT_GE(rep.matched, static_cast<std::size_t>(start / 1'000'000));
}

TEST(ReplayManeuvers, PerturbedRecoveryGainIsCaughtOnceTheStandUpStarts) {
  const auto rep = replay_recovery(reference(), deployment_config({"recovery.hip_kp_nm_rad=201"}));
  const std::int64_t start = status_stamp(msg::MANEUVER_STAND_UP, msg::RECOVERY_PHASE_RETRACT);
  expect_difference_from(rep, "rt/ctrl/recovery", start, "targets.hip_kp_nm_rad[");
  EXPECT_EQ(rep.first_difference->stamp_ns, start);
}

// In the step a maneuver is requested the controller is not active yet: the supervisor's own
// safe command (hips damped) answers it. A changed damping shows first in the command of the
// step the stand-up was requested in, everything before it reproduced.
TEST(ReplayManeuvers, PerturbedSafeStateIsCaughtWhenTheStandUpIsRequested) {
  const auto rep = replay_supervisor(
      reference(), deployment_config({"supervisor.safe_state.hip_damping_nm_s_rad=2.5"}));
  std::int64_t requested = -1;
  for (const auto& m : reference().mode) {
    if (m.msg.mode() == msg::MODE_STANDING_UP) {
      requested = m.msg.header().stamp_ns();
      break;
    }
  }
  ASSERT_GE(requested, 0);
  expect_difference_from(rep, "rt/actuator_command", requested, "targets.hip_kd_nm_s_rad[");
  EXPECT_EQ(rep.first_difference->stamp_ns, requested);
  EXPECT_EQ(rep.first_difference->index, static_cast<std::size_t>(requested / 1'000'000));
}

// The supervisor takes its inputs in the order they were published: the operator command with
// the jump request, taken as published after the last proposal of its step, reaches the
// supervisor after that step was decided; the step's command is then still a balancing one.
TEST(ReplayManeuvers, AnOperatorCommandAfterItsStepMovesTheModeChange) {
  Recording r = reference();
  auto* request = static_cast<Recorded<msg::OperatorCommand>*>(nullptr);
  for (auto& c : r.operator_command) {
    if (c.msg.request() == msg::REQUEST_JUMP) {
      request = &c;
      break;
    }
  }
  ASSERT_NE(request, nullptr) << "no jump request recorded";
  const std::int64_t step = request->msg.header().stamp_ns();
  std::uint64_t decided = 0;
  for (const auto* v : {&r.lqr, &r.jump, &r.recovery}) {
    for (const auto& p : *v) {
      if (p.msg.header().stamp_ns() == step) decided = std::max(decided, p.publish_time_ns);
    }
  }
  request->publish_time_ns = decided + 1;
  const auto rep = replay_supervisor(r, deployment_config());
  ASSERT_TRUE(rep.first_difference.has_value());
  const auto& d = *rep.first_difference;
  EXPECT_EQ(d.topic, "rt/actuator_command") << to_string(d);
  EXPECT_EQ(d.stamp_ns, step) << to_string(d);
  EXPECT_EQ(d.field, "mode") << to_string(d);
  EXPECT_EQ(d.recorded, std::to_string(msg::MODE_JUMPING)) << to_string(d);
  EXPECT_EQ(d.replayed, std::to_string(msg::MODE_BALANCING)) << to_string(d);
}

// A step whose inputs did not all arrive ends the supervisor's replay there: the steps before it
// are compared (and reproduced), the rest are not.
TEST(ReplayManeuvers, SupervisorReplayEndsAtAStepWithAMissingProposal) {
  Recording r = reference();
  constexpr std::size_t kStep = 2000;
  ASSERT_EQ(r.jump[kStep].msg.header().stamp_ns(), static_cast<std::int64_t>(kStep) * 1'000'000);
  r.jump.erase(r.jump.begin() + kStep);
  const auto rep = replay_supervisor(r, deployment_config());
  EXPECT_EQ(rep.steps, 3670u);
  EXPECT_EQ(rep.covered_steps, kStep);
  EXPECT_TRUE(rep.ok()) << describe(rep);
  ASSERT_EQ(rep.topics.size(), 3u);
  EXPECT_EQ(rep.topics[0].matched, kStep);  // setpoints of steps 0 .. kStep-1
  EXPECT_EQ(rep.topics[1].matched, kStep);  // commands likewise, no shutdown command
}

}  // namespace
}  // namespace ascento::replay
