// The recovery core's phase machine with synthetic estimates: stand-up from laying, sitting and
// planking (legs in first, torque direction, the energy cut-off, hand-over with request_balance),
// sideways refused, sit-down, and every abort path.
#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

#include "ascento/model/pendulum.hpp"
#include "ascento/recovery/recovery_controller.hpp"
#include "ascento/testing/core_test_util.hpp"

namespace ascento::recovery {
namespace {

// config/robot.yaml and config/recovery.yaml with `overrides` ("recovery.key=value").
auto load(const std::vector<std::string>& overrides = {}) {
  return ascento::testing::load_robot_and_config(
      "recovery.yaml", "recovery", model::load_robot_params, load_recovery_config, overrides);
}
using Loaded = decltype(load());

class RecoveryCore : public ascento::testing::ManeuverCoreTest<RecoveryInput, RecoveryOutput> {
 protected:
  RecoveryCore()
      : l_(load()), legs_(model::make_leg_kinematics(l_.robot)), core_(l_.robot, l_.config) {
    in_.estimate.hip_position_rad = {0.5, 0.5};
  }
  RecoveryOutput step(data::Mode mode) { return step_core(core_, in_, mode); }
  // Resting at `r` and tilt `theta`, then the mode turns STANDING_UP: the first output.
  RecoveryOutput request_stand_up(data::Resting r, double theta) {
    in_.estimate.resting_position = r;
    in_.estimate.theta_rad = theta;
    step(data::Mode::kResting);
    return step(data::Mode::kStandingUp);
  }
  RecoveryOutput run_until(std::uint8_t want, data::Mode mode, int n) {
    RecoveryOutput o;
    for (int k = 0; k < n; ++k) {
      o = step(mode);
      if (o.proposal.targets.hip_mode[0] == data::HipMode::kImpedance)
        in_.estimate.hip_position_rad = o.proposal.targets.hip_position_rad;
      if (o.proposal.phase == want) return o;
    }
    ADD_FAILURE() << "phase " << static_cast<int>(want) << " not reached";
    return o;
  }

  Loaded l_;
  model::LegKinematics legs_;
  RecoveryController core_;
  RecoveryInput in_;
};

TEST_F(RecoveryCore, InactiveOutsideItsModes) {
  for (data::Mode mode : {data::Mode::kStartup, data::Mode::kResting, data::Mode::kBalancing,
                          data::Mode::kJumping, data::Mode::kSafeStop}) {
    in_.estimate.resting_position = data::Resting::kSitting;
    const auto o = step(mode);
    EXPECT_FALSE(o.proposal.active);
    EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kIdle);
  }
  EXPECT_TRUE(events_.empty());
}

TEST_F(RecoveryCore, FromSittingRetractThenBackwardTorqueThenHandover) {
  in_.estimate.resting_position = data::Resting::kSitting;
  in_.estimate.theta_rad = -1.0;
  in_.estimate.hip_position_rad = {0.8, 0.8};  // legs extended, as the robot sat down
  step(data::Mode::kResting);
  auto o = step(data::Mode::kStandingUp);
  ASSERT_EQ(o.proposal.phase, data::RecoveryPhase::kRetract);  // legs in first (paper IV-C, Fig. 6)
  EXPECT_TRUE(o.proposal.active);
  EXPECT_EQ(o.proposal.ownership, data::Own::kBoth);
  EXPECT_EQ(o.status.maneuver, data::Maneuver::kStandUp);
  EXPECT_EQ(o.proposal.targets.wheel_torque_nm[0], 0.0);
  // The wheels are damped while the legs come in, so the robot does not roll away.
  EXPECT_EQ(o.proposal.targets.wheel_mode, data::WheelMode::kDamping);
  EXPECT_EQ(o.proposal.targets.wheel_damping_nm_s_rad, l_.config.retract_wheel_damping_nm_s_rad);
  o = run_until(data::RecoveryPhase::kApplyTorque, data::Mode::kStandingUp, 3000);
  EXPECT_EQ(o.proposal.targets.wheel_mode, data::WheelMode::kTorque);
  EXPECT_NEAR(in_.estimate.hip_position_rad[0],
              legs_.hip_angle_for_height(l_.config.crouch_height_m),
              l_.config.retract_tolerance_rad);
  EXPECT_LT(o.proposal.targets.wheel_torque_nm[0], 0.0);
  EXPECT_NEAR(o.proposal.targets.wheel_torque_nm[1], -l_.config.stand_torque_nm, 1e-12);
  // Rising, but not yet with the energy to reach upright: the torque stays on.
  in_.estimate.resting_position = data::Resting::kNone;
  in_.estimate.theta_rad = -0.8;
  in_.estimate.theta_dot_rad_s = 0.5;
  ASSERT_LT(core_.energy_ratio(in_.estimate.theta_rad, in_.estimate.theta_dot_rad_s),
            l_.config.energy_margin);
  o = step(data::Mode::kStandingUp);
  EXPECT_NEAR(o.proposal.targets.wheel_torque_nm[0], -l_.config.stand_torque_nm, 1e-12);
  // Enough energy: the body coasts up, and keeps coasting as it slows on the way.
  in_.estimate.theta_dot_rad_s = 6.0;
  ASSERT_GE(core_.energy_ratio(in_.estimate.theta_rad, in_.estimate.theta_dot_rad_s),
            l_.config.energy_margin);
  o = step(data::Mode::kStandingUp);
  EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kApplyTorque);
  EXPECT_EQ(o.proposal.targets.wheel_torque_nm[0], 0.0);
  in_.estimate.theta_rad = -0.6;
  in_.estimate.theta_dot_rad_s = 0.5;
  o = step(data::Mode::kStandingUp);
  EXPECT_EQ(o.proposal.targets.wheel_torque_nm[0], 0.0);
  in_.estimate.theta_rad = -0.1;
  o = step(data::Mode::kStandingUp);
  ASSERT_EQ(o.proposal.phase, data::RecoveryPhase::kHandover);
  EXPECT_TRUE(o.proposal.active);
  EXPECT_TRUE(o.proposal.request_balance);
  EXPECT_EQ(o.status.result, data::ManeuverResult::kSucceeded);
  o = step(data::Mode::kBalancing);
  EXPECT_FALSE(o.proposal.active);
  EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kIdle);
}

TEST_F(RecoveryCore, NoTorqueBelowTheCoastTilt) {
  request_stand_up(data::Resting::kSitting, -1.0);
  run_until(data::RecoveryPhase::kApplyTorque, data::Mode::kStandingUp, 3000);
  in_.estimate.resting_position = data::Resting::kNone;
  in_.estimate.theta_rad = -(l_.config.coast_tilt_rad - 0.01);
  in_.estimate.theta_dot_rad_s = 0.0;  // no energy at all, but already inside the coast tilt
  EXPECT_EQ(step(data::Mode::kStandingUp).proposal.targets.wheel_torque_nm[0], 0.0);
}

TEST_F(RecoveryCore, EnergyRatioOfTheCrouchedPendulum) {
  // Zero at rest, quadratic in the rate, and a larger tilt needs a faster swing.
  EXPECT_EQ(core_.energy_ratio(-0.7, 0.0), 0.0);
  const double r1 = core_.energy_ratio(-0.7, 1.0);
  EXPECT_GT(r1, 0.0);
  EXPECT_NEAR(core_.energy_ratio(-0.7, 2.0), 4.0 * r1, 1e-9 * r1);
  EXPECT_NEAR(core_.energy_ratio(-0.7, -2.0), 4.0 * r1, 1e-9 * r1);
  EXPECT_GT(core_.energy_ratio(-0.4, 1.0), r1);
  // Against the pendulum's own figures: 1/2 J w^2 = M g l (1 - cos(theta - theta_eq)).
  const model::PendulumParams p = model::make_pendulum(l_.robot, legs_, l_.config.crouch_height_m);
  const double j = p.inertia_kg_m2(1, 1) + p.mass_kg * p.com_distance_m * p.com_distance_m;
  const double theta = 0.75;
  const double w = std::sqrt(2 * p.mass_kg * p.gravity_m_s2 * p.com_distance_m *
                             (1 - std::cos(theta - p.theta_eq())) / j);
  EXPECT_NEAR(core_.energy_ratio(theta, w), 1.0, 1e-9);
}

TEST_F(RecoveryCore, FromPlankingRetractThenForwardTorque) {
  in_.estimate.resting_position = data::Resting::kPlanking;
  in_.estimate.theta_rad = 1.0;
  step(data::Mode::kResting);
  ASSERT_EQ(step(data::Mode::kStandingUp).proposal.phase, data::RecoveryPhase::kRetract);
  const auto o = run_until(data::RecoveryPhase::kApplyTorque, data::Mode::kStandingUp, 3000);
  EXPECT_GT(o.proposal.targets.wheel_torque_nm[0], 0.0);
  EXPECT_LE(o.proposal.targets.wheel_torque_nm[0], l_.robot.wheel_motor.peak_torque_nm);
  const std::vector<std::uint8_t> want{data::RecoveryPhase::kRetract,
                                       data::RecoveryPhase::kApplyTorque};
  ASSERT_EQ(events_.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(events_[i].phase, want[i]);
}

TEST_F(RecoveryCore, FromLayingRetractExtractThenTorque) {
  in_.estimate.resting_position = data::Resting::kLaying;
  in_.estimate.theta_rad = -1.6;
  step(data::Mode::kResting);
  auto o = step(data::Mode::kStandingUp);
  ASSERT_EQ(o.proposal.phase, data::RecoveryPhase::kRetract);
  EXPECT_EQ(o.proposal.targets.wheel_torque_nm[0], 0.0);
  o = run_until(data::RecoveryPhase::kControlledExtraction, data::Mode::kStandingUp, 3000);
  EXPECT_NEAR(in_.estimate.hip_position_rad[0],
              legs_.hip_angle_for_height(l_.config.crouch_height_m),
              l_.config.retract_tolerance_rad);
  // Extraction moves the hips out along the trajectory while the robot is still laying ...
  const int out_steps = static_cast<int>(l_.config.extraction_duration_s * 1000);
  for (int k = 0; k < out_steps; ++k)
    o = run_until(data::RecoveryPhase::kControlledExtraction, data::Mode::kStandingUp, 1);
  EXPECT_NEAR(o.proposal.targets.hip_position_rad[0],
              legs_.hip_angle_for_height(l_.config.extraction_height_m), 0.02);
  EXPECT_EQ(o.proposal.targets.wheel_torque_nm[0], 0.0);
  // ... then in again; tipped onto the wheels (sitting) the torque phase starts once they are.
  in_.estimate.resting_position = data::Resting::kSitting;
  in_.estimate.theta_rad = -1.0;
  o = step(data::Mode::kStandingUp);
  EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kControlledExtraction);
  o = run_until(data::RecoveryPhase::kApplyTorque, data::Mode::kStandingUp,
                static_cast<int>(l_.config.retract_duration_s * 1000) + 5);
  EXPECT_NEAR(in_.estimate.hip_position_rad[0],
              legs_.hip_angle_for_height(l_.config.crouch_height_m), 0.02);
  EXPECT_LT(o.proposal.targets.wheel_torque_nm[0], 0.0);  // as from sitting
  const std::vector<std::uint8_t> want{data::RecoveryPhase::kRetract,
                                       data::RecoveryPhase::kControlledExtraction,
                                       data::RecoveryPhase::kApplyTorque};
  ASSERT_EQ(events_.size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) EXPECT_EQ(events_[i].phase, want[i]);
}

TEST_F(RecoveryCore, ExtractionThatDoesNotTipAborts) {
  request_stand_up(data::Resting::kLaying, -1.6);
  run_until(data::RecoveryPhase::kControlledExtraction, data::Mode::kStandingUp, 3000);
  const auto o = run_until(
      data::RecoveryPhase::kAborted, data::Mode::kStandingUp,
      static_cast<int>((l_.config.extraction_duration_s + l_.config.extraction_timeout_s) * 1000) +
          5);
  EXPECT_FALSE(o.proposal.active);
  EXPECT_EQ(events_.back().result, data::ManeuverResult::kAborted);
  EXPECT_NE(std::string(events_.back().detail.view()).find("not sitting"), std::string::npos);
}

TEST_F(RecoveryCore, SidewaysRefused) {
  in_.estimate.resting_position = data::Resting::kSideways;
  in_.estimate.theta_rad = 0.2;
  in_.estimate.roll_rad = 1.4;
  step(data::Mode::kResting);
  expect_refused_for_good(core_, in_, data::Mode::kStandingUp, data::RecoveryPhase::kAborted,
                          "not recoverable", 50);
}

TEST_F(RecoveryCore, StandUpTimesOut) {
  request_stand_up(data::Resting::kSitting, -1.0);
  run_until(data::RecoveryPhase::kApplyTorque, data::Mode::kStandingUp, 3000);
  const auto o = run_until(data::RecoveryPhase::kAborted, data::Mode::kStandingUp,
                           static_cast<int>(l_.config.apply_timeout_s * 1000) + 5);
  EXPECT_FALSE(o.proposal.active);
  EXPECT_EQ(events_.back().result, data::ManeuverResult::kAborted);
}

TEST_F(RecoveryCore, SkiddingInsteadOfRisingAborts) {
  // Planking, forward torque: a robot that slides along the floor faster than the limit while
  // its body does not come up is stopped (the simulator's planking robot skidded 10 m).
  request_stand_up(data::Resting::kPlanking, 1.0);
  run_until(data::RecoveryPhase::kApplyTorque, data::Mode::kStandingUp, 3000);
  in_.estimate.v_m_s = l_.config.apply_max_speed_m_s - 0.01;
  EXPECT_EQ(step(data::Mode::kStandingUp).proposal.phase, data::RecoveryPhase::kApplyTorque);
  in_.estimate.v_m_s = l_.config.apply_max_speed_m_s + 0.01;
  const auto o = step(data::Mode::kStandingUp);
  EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kAborted);
  EXPECT_FALSE(o.proposal.active);
  EXPECT_EQ(o.proposal.targets.wheel_torque_nm[0], 0.0);
  ASSERT_FALSE(events_.empty());
  EXPECT_EQ(events_.back().result, data::ManeuverResult::kAborted);
  EXPECT_NE(std::string(events_.back().detail.view()).find("skidding"), std::string::npos);
}

TEST_F(RecoveryCore, NonFiniteAndRollAbort) {
  request_stand_up(data::Resting::kPlanking, 1.2);
  in_.estimate.theta_dot_rad_s = std::nan("");
  auto o = step(data::Mode::kStandingUp);
  EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kAborted);
  EXPECT_FALSE(o.proposal.active);
  step(data::Mode::kResting);
  step(data::Mode::kResting);
  in_.estimate.theta_dot_rad_s = 0;
  step(data::Mode::kStandingUp);
  in_.estimate.roll_rad = l_.config.roll_limit_rad + 0.1;
  o = step(data::Mode::kStandingUp);
  EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kAborted);
  EXPECT_NE(std::string(o.status.detail.view()).find("roll"), std::string::npos);
}

TEST_F(RecoveryCore, ModeLeavingAborts) {
  request_stand_up(data::Resting::kSitting, -1.0);
  auto o = step(data::Mode::kSafeStop);
  EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kAborted);
  EXPECT_FALSE(o.proposal.active);
  EXPECT_EQ(step(data::Mode::kSafeStop).proposal.phase, data::RecoveryPhase::kIdle);
}

TEST_F(RecoveryCore, SitDownSmallTorqueUntilResting) {
  step(data::Mode::kBalancing);
  auto o = step(data::Mode::kSittingDown);
  ASSERT_EQ(o.proposal.phase, data::RecoveryPhase::kSitDown);
  EXPECT_EQ(o.status.maneuver, data::Maneuver::kSitDown);
  EXPECT_TRUE(o.proposal.active);
  EXPECT_EQ(o.proposal.ownership, data::Own::kBoth);
  // Backward: a small forward wheel torque pitches the body back.
  EXPECT_NEAR(o.proposal.targets.wheel_torque_nm[0], l_.config.sit_torque_nm, 1e-12);
  EXPECT_LT(o.proposal.targets.wheel_torque_nm[0], l_.robot.wheel_motor.peak_torque_nm / 2);
  // Falling back faster than the limit: the wheels run backward under the body to brake it.
  in_.estimate.theta_rad = -0.4;
  in_.estimate.theta_dot_rad_s = -(l_.config.max_fall_rate_rad_s + 0.1);
  o = step(data::Mode::kSittingDown);
  EXPECT_NEAR(o.proposal.targets.wheel_torque_nm[0],
              l_.config.sit_torque_nm - 0.1 * l_.config.rate_gain_nm_s_rad, 1e-9);
  EXPECT_LT(o.proposal.targets.wheel_torque_nm[1], 0.0);
  in_.estimate.theta_dot_rad_s =
      -(l_.config.max_fall_rate_rad_s + 10.0);  // braking saturates at the peak
  EXPECT_NEAR(step(data::Mode::kSittingDown).proposal.targets.wheel_torque_nm[0],
              -l_.robot.wheel_motor.peak_torque_nm, 1e-12);
  in_.estimate.theta_rad = -0.8;
  in_.estimate.theta_dot_rad_s = -1.0;
  in_.estimate.resting_position = data::Resting::kSitting;  // still falling: not done
  o = step(data::Mode::kSittingDown);
  EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kSitDown);
  EXPECT_NEAR(o.proposal.targets.wheel_torque_nm[0], l_.config.sit_torque_nm, 1e-12);
  in_.estimate.theta_dot_rad_s = 0.0;
  o = step(data::Mode::kSittingDown);
  ASSERT_EQ(o.proposal.phase, data::RecoveryPhase::kDone);
  EXPECT_TRUE(o.proposal.active);
  EXPECT_EQ(o.status.result, data::ManeuverResult::kSucceeded);
  EXPECT_EQ(step(data::Mode::kResting).proposal.phase, data::RecoveryPhase::kIdle);
}

TEST_F(RecoveryCore, SitDownFrontDirectionAndTimeout) {
  RecoveryConfig cfg = l_.config;
  cfg.sit_backward = false;
  RecoveryController core(l_.robot, cfg);
  RecoveryInput in;
  in.mode = data::Mode::kBalancing;
  in.estimate.header.stamp_ns = 1'000'000;
  core.update(in);
  in.mode = data::Mode::kSittingDown;
  RecoveryOutput o;
  for (int k = 0; k < static_cast<int>(cfg.sit_timeout_s * 1000) + 5; ++k) {
    in.estimate.header.stamp_ns += 1'000'000;
    o = core.update(in);
    if (k == 0) {
      EXPECT_LT(o.proposal.targets.wheel_torque_nm[0], 0.0);
    }
    if (o.proposal.phase == data::RecoveryPhase::kAborted) break;
  }
  EXPECT_EQ(o.proposal.phase, data::RecoveryPhase::kAborted);
  ASSERT_TRUE(o.has_status);
  EXPECT_EQ(o.status.result, data::ManeuverResult::kAborted);
}

TEST_F(RecoveryCore, SitDownRefusedUnlessBalancing) {
  step(data::Mode::kResting);
  const auto o = step(data::Mode::kSittingDown);
  EXPECT_FALSE(o.proposal.active);
  ASSERT_TRUE(o.has_status);
  EXPECT_EQ(o.status.result, data::ManeuverResult::kRefused);
}

// ---- The stages of update(), each on its own ----

TEST_F(RecoveryCore, RetractCheckWaitsForTheCrouchThenGoesOnByTheStartingPosition) {
  const double q = legs_.hip_angle_for_height(l_.config.crouch_height_m);
  const double t = l_.config.retract_duration_s;
  data::StateEstimate e = in_.estimate;
  e.hip_position_rad = {q, q};
  EXPECT_FALSE(core_.check_retract(e, t - 1e-6));
  auto next = core_.check_retract(e, t);  // from sitting or planking: the torque phase
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::RecoveryPhase::kApplyTorque);
  request_stand_up(data::Resting::kLaying, -1.6);  // from laying: the extraction first
  next = core_.check_retract(e, t);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::RecoveryPhase::kControlledExtraction);
  e.hip_position_rad = {q + 0.3, q + 0.3};
  EXPECT_FALSE(core_.check_retract(e, t + l_.config.retract_timeout_s));
  next = core_.check_retract(e, t + l_.config.retract_timeout_s + 1e-3);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::RecoveryPhase::kAborted);
  EXPECT_EQ(next->result, data::ManeuverResult::kAborted);
}

TEST_F(RecoveryCore, ExtractionCheckWaitsForOutAndInAgainThenSitting) {
  const double out_in = l_.config.extraction_duration_s + l_.config.retract_duration_s;
  data::StateEstimate e = in_.estimate;
  e.theta_rad = -(l_.config.sitting_tilt_rad - 0.1);  // tipped onto the wheels
  EXPECT_FALSE(core_.check_extraction(e, out_in - 1e-3));
  const auto next = core_.check_extraction(e, out_in);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::RecoveryPhase::kApplyTorque);
  e.theta_rad = -1.6;  // still laying
  const double limit = l_.config.extraction_duration_s + l_.config.extraction_timeout_s;
  EXPECT_FALSE(core_.check_extraction(e, limit));
  const auto late = core_.check_extraction(e, limit + 1e-3);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->next, data::RecoveryPhase::kAborted);
  EXPECT_NE(std::string(late->detail).find("not sitting"), std::string::npos);
}

TEST_F(RecoveryCore, ApplyTorqueCheckHandsOverUprightAndAbortsWhenSkiddingOrLate) {
  request_stand_up(data::Resting::kSitting, -1.0);  // backward torque, rising: theta_dot > 0
  data::StateEstimate e = in_.estimate;
  e.theta_rad = -(l_.config.handover_tilt_rad - 0.01);
  auto next = core_.check_apply_torque(e, 0.5);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::RecoveryPhase::kHandover);
  EXPECT_EQ(next->result, data::ManeuverResult::kSucceeded);
  e.theta_rad = -0.8;
  e.v_m_s = l_.config.apply_max_speed_m_s + 0.1;
  e.theta_dot_rad_s = 1.0;  // fast, but the body rises: not skidding
  EXPECT_FALSE(core_.check_apply_torque(e, 0.5));
  e.theta_dot_rad_s = 0.0;
  next = core_.check_apply_torque(e, 0.5);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::RecoveryPhase::kAborted);
  EXPECT_NE(std::string(next->detail).find("skidding"), std::string::npos);
  e.v_m_s = 0;
  EXPECT_FALSE(core_.check_apply_torque(e, l_.config.apply_timeout_s));
  next = core_.check_apply_torque(e, l_.config.apply_timeout_s + 1e-3);
  ASSERT_TRUE(next);
  EXPECT_NE(std::string(next->detail).find("not upright"), std::string::npos);
}

TEST_F(RecoveryCore, SitDownCheckIsDoneAtRestInARestingPosition) {
  data::StateEstimate e = in_.estimate;
  e.resting_position = data::Resting::kSitting;
  e.theta_dot_rad_s = -(l_.config.rest_rate_rad_s + 0.1);  // still falling
  EXPECT_FALSE(core_.check_sit_down(e, 1.0));
  e.theta_dot_rad_s = 0;
  const auto next = core_.check_sit_down(e, 1.0);
  ASSERT_TRUE(next);
  EXPECT_EQ(next->next, data::RecoveryPhase::kDone);
  EXPECT_EQ(next->result, data::ManeuverResult::kSucceeded);
  e.resting_position = data::Resting::kNone;  // at rest, but not resting on anything
  EXPECT_FALSE(core_.check_sit_down(e, l_.config.sit_timeout_s));
  const auto late = core_.check_sit_down(e, l_.config.sit_timeout_s + 1e-3);
  ASSERT_TRUE(late);
  EXPECT_EQ(late->next, data::RecoveryPhase::kAborted);
}

TEST_F(RecoveryCore, RetractAndExtractionTargetsMoveTheHipsWithTheWheelsDamped) {
  in_.estimate.hip_position_rad = {0.8, 0.8};
  request_stand_up(data::Resting::kLaying, -1.6);  // the trajectories start at 0.8 rad
  const double q_crouch = legs_.hip_angle_for_height(l_.config.crouch_height_m);
  const double q_out = legs_.hip_angle_for_height(l_.config.extraction_height_m);
  const double t_in = l_.config.retract_duration_s, t_out = l_.config.extraction_duration_s;
  EXPECT_NEAR(core_.retract_targets(0).hip_position_rad[0], 0.8, 1e-12);
  const auto in = core_.retract_targets(t_in);
  EXPECT_NEAR(in.hip_position_rad[0], q_crouch, 1e-12);
  EXPECT_EQ(in.hip_velocity_rad_s[1], 0.0);
  const auto out = core_.extraction_targets(t_out - 1e-9);
  EXPECT_NEAR(out.hip_position_rad[0], q_out, 1e-6);
  const auto back = core_.extraction_targets(t_out + t_in);
  EXPECT_NEAR(back.hip_position_rad[1], q_crouch, 1e-12);
  for (const auto& t : {in, out, back}) {
    EXPECT_EQ(t.wheel_mode, data::WheelMode::kDamping);
    EXPECT_EQ(t.wheel_damping_nm_s_rad, l_.config.retract_wheel_damping_nm_s_rad);
    EXPECT_EQ(t.wheel_torque_nm[0], 0.0);
    EXPECT_EQ(t.hip_mode[0], data::HipMode::kImpedance);
    EXPECT_EQ(t.hip_kp_nm_rad[1], l_.config.hip_kp_nm_rad);
  }
}

TEST_F(RecoveryCore, ApplyTorqueTargetsPushOnlyWithTheLegsInAndStopForGoodWhenCoasting) {
  request_stand_up(data::Resting::kSitting, -1.0);  // direction: backward (negative)
  data::StateEstimate e = in_.estimate;
  e.hip_position_rad = {0.8, 0.8};  // legs still out, trajectory not done: no torque yet
  EXPECT_EQ(core_.apply_torque_targets(e, 0.1).wheel_torque_nm[0], 0.0);
  const double q_crouch = legs_.hip_angle_for_height(l_.config.crouch_height_m);
  e.hip_position_rad = {q_crouch, q_crouch};
  auto t = core_.apply_torque_targets(e, 0.1);
  EXPECT_EQ(t.wheel_mode, data::WheelMode::kTorque);
  EXPECT_NEAR(t.wheel_torque_nm[0], -l_.config.stand_torque_nm, 1e-12);
  EXPECT_EQ(t.wheel_torque_nm[0], t.wheel_torque_nm[1]);
  // Rising faster than the limit: less torque.
  e.theta_dot_rad_s = l_.config.max_rise_rate_rad_s + 0.1;
  ASSERT_LT(core_.energy_ratio(e.theta_rad, e.theta_dot_rad_s), l_.config.energy_margin);
  t = core_.apply_torque_targets(e, 0.1);
  EXPECT_LT(std::abs(t.wheel_torque_nm[0]), l_.config.stand_torque_nm);
  // Below the coast tilt: none.
  e.theta_dot_rad_s = 0;
  e.theta_rad = -(l_.config.coast_tilt_rad - 0.01);
  EXPECT_EQ(core_.apply_torque_targets(e, 0.1).wheel_torque_nm[0], 0.0);
  // Enough energy once: none from then on, even with the energy gone.
  e.theta_rad = -0.8;
  e.theta_dot_rad_s = 6.0;
  ASSERT_GE(core_.energy_ratio(e.theta_rad, e.theta_dot_rad_s), l_.config.energy_margin);
  EXPECT_EQ(core_.apply_torque_targets(e, 0.1).wheel_torque_nm[0], 0.0);
  e.theta_dot_rad_s = 0;
  EXPECT_EQ(core_.apply_torque_targets(e, 0.1).wheel_torque_nm[0], 0.0);
}

TEST_F(RecoveryCore, SitDownTargetsTipTheChosenWayAndBrakeAFastFall) {
  step(data::Mode::kBalancing);
  step(data::Mode::kSittingDown);  // backward: positive wheel torque
  data::StateEstimate e = in_.estimate;
  EXPECT_NEAR(core_.sit_down_targets(e, 0.1).wheel_torque_nm[0], l_.config.sit_torque_nm, 1e-12);
  e.theta_dot_rad_s = -(l_.config.max_fall_rate_rad_s - 0.1);  // falling, within the limit
  EXPECT_NEAR(core_.sit_down_targets(e, 0.1).wheel_torque_nm[1], l_.config.sit_torque_nm, 1e-12);
  e.theta_dot_rad_s = -(l_.config.max_fall_rate_rad_s + 1.0);
  EXPECT_NEAR(core_.sit_down_targets(e, 0.1).wheel_torque_nm[0],
              l_.config.sit_torque_nm - l_.config.rate_gain_nm_s_rad, 1e-9);
  // Not clipped here; the proposal clips to the motor's peak.
  e.theta_dot_rad_s = -(l_.config.max_fall_rate_rad_s + 10.0);
  in_.estimate = e;
  EXPECT_LT(core_.sit_down_targets(e, 0.1).wheel_torque_nm[0],
            -l_.robot.wheel_motor.peak_torque_nm);
  const auto p = core_.phase_proposal(e);
  EXPECT_EQ(p.targets.wheel_torque_nm[0], -l_.robot.wheel_motor.peak_torque_nm);
  EXPECT_TRUE(p.active);
  EXPECT_EQ(p.ownership, data::Own::kBoth);
}

TEST_F(RecoveryCore, HoldTargetsKeepTheHipsWhereTheyAreWithoutWheelTorque) {
  data::StateEstimate e = in_.estimate;
  e.hip_position_rad = {0.6, 0.7};
  const auto t = core_.hold_targets(e);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(t.hip_position_rad[i], 0.65, 1e-12);
    EXPECT_EQ(t.hip_velocity_rad_s[i], 0.0);
    EXPECT_EQ(t.wheel_torque_nm[i], 0.0);
  }
  EXPECT_EQ(t.wheel_mode, data::WheelMode::kTorque);
  const auto idle = core_.phase_proposal(e);  // idle: inactive, asking nothing
  EXPECT_FALSE(idle.active);
  EXPECT_EQ(idle.ownership, data::Own::kNone);
}

TEST_F(RecoveryCore, ModeCheckStartsFromItsModeAndAbortsWhenTheModeLeaves) {
  RecoveryOutput out;
  in_.estimate.resting_position = data::Resting::kSitting;
  in_.mode = data::Mode::kStandingUp;
  core_.check_mode(in_, data::Mode::kResting, true, out);
  ASSERT_TRUE(out.has_status);
  EXPECT_EQ(out.status.phase, data::RecoveryPhase::kRetract);
  EXPECT_EQ(core_.maneuver(), data::Maneuver::kStandUp);
  out = RecoveryOutput{};
  core_.check_mode(in_, data::Mode::kStandingUp, false, out);  // running: non-finite aborts
  ASSERT_TRUE(out.has_status);
  EXPECT_EQ(out.status.phase, data::RecoveryPhase::kAborted);
  out = RecoveryOutput{};
  in_.mode = data::Mode::kResting;
  core_.check_mode(in_, data::Mode::kStandingUp, true, out);  // ended: idle again
  EXPECT_FALSE(out.has_status);
  EXPECT_EQ(core_.phase(), data::RecoveryPhase::kIdle);
  in_.mode = data::Mode::kSittingDown;
  core_.check_mode(in_, data::Mode::kResting, true, out);
  ASSERT_TRUE(out.has_status);
  EXPECT_EQ(out.status.result, data::ManeuverResult::kRefused);  // only from balancing
}

TEST(RecoveryConfig, BadValues) {
  const auto robot = load().robot;
  const auto tree =
      params::Tree::from_string("recovery:\n  apply_torque:\n    wheel_torque_nm: 5\n", "bad.yaml");
  try {
    load_recovery_config(tree.section("recovery"), robot);
    FAIL() << "no error";
  } catch (const params::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("bad.yaml:3"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("recovery.apply_torque.wheel_torque_nm"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(load({"recovery.sit_down.direction=left"}), params::ConfigError);
  EXPECT_THROW(load({"recovery.typo=1"}), params::ConfigError);
  EXPECT_NO_THROW(load());
}

}  // namespace
}  // namespace ascento::recovery
