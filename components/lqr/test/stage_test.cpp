// LqrStage: what the LQR node decides per estimate (the core the node and replay tests drive).
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "ascento/lqr/lqr_stage.hpp"
#include "ascento/model/leg_kinematics.hpp"
#include "lqr_test_config.hpp"

namespace ascento::lqr {
namespace {

struct Fixture {
  testing::Configs c = testing::load_configs();
  GainSchedule schedule = GainSchedule::design(c.robot, model::make_leg_kinematics(c.robot), c.lqr);
};

data::StateEstimate upright(std::int64_t stamp_ns, double h) {
  data::StateEstimate e;
  e.header.stamp_ns = stamp_ns;
  e.h_m = h;
  return e;
}

TEST(LqrStage, MatchesTheControllerAndFollowsTheMeasuredHeightUntilInCharge) {
  Fixture f;
  LqrStage stage(f.c.robot, f.c.lqr, f.schedule);
  const LqrController reference(f.schedule, f.c.lqr.torque_limit_nm);
  data::StateEstimate e = upright(0, 0.45);
  e.theta_rad = 0.02;
  e.v_m_s = 0.1;
  ASSERT_TRUE(stage.set_setpoint(testing::setpoint(0.5, 0.2, 0.60)));
  const StageProposal p = stage.step(e);
  LqrInput in;
  in.theta_rad = 0.02;
  in.v_m_s = 0.1;
  in.h_m = 0.45;
  in.v_ref_m_s = 0.5;
  in.omega_ref_rad_s = 0.2;
  in.plain_gains = true;  // not balancing yet: the integral is not running
  const LqrOutput u = reference.update(in);
  EXPECT_TRUE(p.active);
  EXPECT_EQ(p.stamp_ns, 0);
  EXPECT_EQ(p.wheel_torque_nm, u.wheel_torque_nm);
  // Not in charge: the height target stays at the measured height, not the setpoint's 0.60.
  for (int k = 1; k < 50; ++k)
    EXPECT_DOUBLE_EQ(stage.step(upright(k * 1'000'000, 0.45)).hips.height_m, 0.45);
  // In charge: it moves toward the setpoint at the configured rate (dt from the stamps).
  stage.set_in_charge(true);
  const double h1 = stage.step(upright(50'000'000, 0.45)).hips.height_m;
  EXPECT_NEAR(h1 - 0.45, f.c.lqr.height.height_rate_m_s * 0.001, 1e-9);
  const double h2 = stage.step(upright(60'000'000, 0.45)).hips.height_m;  // a 10 ms gap
  EXPECT_NEAR(h2 - h1, f.c.lqr.height.height_rate_m_s * 0.010, 1e-9);
}

TEST(LqrStage, RefusesANonFiniteSetpointAndKeepsThePrevious) {
  Fixture f;
  LqrStage stage(f.c.robot, f.c.lqr, f.schedule);
  ASSERT_TRUE(stage.set_setpoint(testing::setpoint(0.5, 0.0, 0.45)));
  const auto with_ref = stage.step(upright(0, 0.45)).wheel_torque_nm;
  EXPECT_FALSE(
      stage.set_setpoint(testing::setpoint(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.45)));
  EXPECT_FALSE(
      stage.set_setpoint(testing::setpoint(0.0, 0.0, std::numeric_limits<double>::infinity())));
  LqrStage fresh(f.c.robot, f.c.lqr, f.schedule);
  ASSERT_TRUE(fresh.set_setpoint(testing::setpoint(0.5, 0.0, 0.45)));
  EXPECT_EQ(stage.step(upright(1'000'000, 0.45)).wheel_torque_nm,
            (fresh.step(upright(0, 0.45)), fresh.step(upright(1'000'000, 0.45)).wheel_torque_nm));
  EXPECT_NE(with_ref[0], 0.0);
}

TEST(LqrStage, ANonFiniteEstimateGivesAnInactiveZeroTorqueProposal) {
  Fixture f;
  LqrStage stage(f.c.robot, f.c.lqr, f.schedule);
  data::StateEstimate e = upright(0, 0.45);
  e.theta_rad = std::numeric_limits<double>::quiet_NaN();
  const StageProposal p = stage.step(e);
  EXPECT_FALSE(p.active);
  EXPECT_EQ(p.wheel_torque_nm[0], 0.0);
  EXPECT_EQ(p.wheel_torque_nm[1], 0.0);
  // No height yet: inactive too, even with a finite attitude.
  LqrStage no_height(f.c.robot, f.c.lqr, f.schedule);
  EXPECT_FALSE(no_height.step(upright(0, std::numeric_limits<double>::quiet_NaN())).active);
}

// The integral design runs while balancing and in a jump's ground approach; the extension and
// the flight hold it; every other mode clears it.
TEST(LqrIntegralMode, FollowsTheModeAndTheJumpPhase) {
  using data::JumpPhase;
  using data::Mode;
  EXPECT_EQ(lqr_integral_mode(Mode::kBalancing, 0), IntegralMode::kIntegrate);
  EXPECT_EQ(lqr_integral_mode(Mode::kJumping, JumpPhase::kRetract), IntegralMode::kIntegrate);
  EXPECT_EQ(lqr_integral_mode(Mode::kJumping, JumpPhase::kTrigger), IntegralMode::kIntegrate);
  for (const std::uint8_t phase : {JumpPhase::kIdle, JumpPhase::kExtract, JumpPhase::kFlight,
                                   JumpPhase::kLand, JumpPhase::kDone, JumpPhase::kAborted}) {
    EXPECT_EQ(lqr_integral_mode(Mode::kJumping, phase), IntegralMode::kHold) << int(phase);
  }
  for (const Mode mode : {Mode::kStartup, Mode::kResting, Mode::kStandingUp, Mode::kSittingDown,
                          Mode::kSafeStop, Mode::kFault}) {
    EXPECT_EQ(lqr_integral_mode(mode, JumpPhase::kRetract), IntegralMode::kReset)
        << data::to_string(mode);
    EXPECT_FALSE(lqr_in_charge(mode)) << data::to_string(mode);
  }
  EXPECT_TRUE(lqr_in_charge(Mode::kBalancing));
  EXPECT_TRUE(lqr_in_charge(Mode::kJumping));
}

// The published proposal: the LQR asks for wheels and hips, torque and position modes while
// active, both disabled otherwise; the phase says whether a torque was limited.
TEST(LqrStage, TheJumpsExtractionDampsThePitchRateWithTheWheels) {
  Fixture f;
  const double k = f.c.lqr.takeoff.pitch_damping_nm_s_rad;
  ASSERT_GT(k, 0) << "config/controllers.yaml lqr.takeoff";
  LqrConfig undamped = f.c.lqr;
  undamped.takeoff.pitch_damping_nm_s_rad = 0;
  const auto torque_in = [&](const LqrConfig& cfg, data::Mode mode, std::uint8_t phase,
                             double theta_dot) {
    LqrStage stage(f.c.robot, cfg, f.schedule);
    stage.set_setpoint(testing::setpoint(0.0, 0.0, 0.31));
    data::RobotMode m;
    m.mode = mode;
    m.phase = phase;
    stage.set_robot_mode(m);
    data::StateEstimate e = upright(0, 0.31);
    e.theta_dot_rad_s = theta_dot;
    return stage.step(e).wheel_torque_nm;
  };
  using data::JumpPhase;
  using data::Mode;
  // Pitching up (theta_dot > 0, forward) at 0.1 rad/s: in the extraction each wheel adds
  // k x 0.1 (its reaction pitches the body back); in every other phase and mode nothing.
  const auto plain = torque_in(undamped, Mode::kJumping, JumpPhase::kExtract, 0.1);
  const auto damped = torque_in(f.c.lqr, Mode::kJumping, JumpPhase::kExtract, 0.1);
  for (std::size_t i = 0; i < 2; ++i) EXPECT_NEAR(damped[i] - plain[i], k * 0.1, 1e-9);
  for (const std::uint8_t phase : {JumpPhase::kIdle, JumpPhase::kRetract, JumpPhase::kTrigger,
                                   JumpPhase::kFlight, JumpPhase::kLand, JumpPhase::kDone}) {
    EXPECT_EQ(torque_in(f.c.lqr, Mode::kJumping, phase, 0.1),
              torque_in(undamped, Mode::kJumping, phase, 0.1))
        << int(phase);
  }
  EXPECT_EQ(torque_in(f.c.lqr, Mode::kBalancing, JumpPhase::kExtract, 0.1),
            torque_in(undamped, Mode::kBalancing, JumpPhase::kExtract, 0.1))
      << "a jump phase outside jumping is nothing";
  // Within the torque limit.
  for (double w : torque_in(f.c.lqr, Mode::kJumping, JumpPhase::kExtract, 5.0))
    EXPECT_NEAR(w, f.c.lqr.torque_limit_nm, 1e-12);
}

TEST(LqrStage, ProposalAsksForBothOwnershipsAndDisablesEverythingWhenInactive) {
  StageProposal p;
  p.stamp_ns = 42;
  p.active = true;
  p.saturated = true;
  p.wheel_torque_nm = {1.5, -2.0};
  p.hips.position_rad = {0.3, 0.31};
  p.hips.velocity_rad_s = {0.01, 0.02};
  p.hips.torque_ff_nm = {4.0, 4.5};
  const data::ControlProposal c = control_proposal(p);
  EXPECT_EQ(c.header.stamp_ns, 42);
  EXPECT_EQ(c.controller, data::Controller::kLqr);
  EXPECT_EQ(c.ownership, data::Own::kBoth);
  EXPECT_TRUE(c.active);
  EXPECT_FALSE(c.request_balance);
  EXPECT_EQ(c.phase, data::LqrPhase::kSaturated);
  EXPECT_EQ(c.targets.wheel_mode, data::WheelMode::kTorque);
  EXPECT_EQ(c.targets.wheel_torque_nm, p.wheel_torque_nm);
  EXPECT_EQ(c.targets.hip_mode[0], data::HipMode::kPosition);
  EXPECT_EQ(c.targets.hip_mode[1], data::HipMode::kPosition);
  EXPECT_EQ(c.targets.hip_position_rad, p.hips.position_rad);
  EXPECT_EQ(c.targets.hip_velocity_rad_s, p.hips.velocity_rad_s);
  EXPECT_EQ(c.targets.hip_torque_ff_nm, p.hips.torque_ff_nm);
  p.active = false;
  p.saturated = false;
  const data::ControlProposal off = control_proposal(p);
  EXPECT_FALSE(off.active);
  EXPECT_EQ(off.phase, data::LqrPhase::kBalancing);
  EXPECT_EQ(off.targets.wheel_mode, data::WheelMode::kDisabled);
  EXPECT_EQ(off.targets.hip_mode[0], data::HipMode::kDisabled);
  EXPECT_EQ(off.targets.hip_mode[1], data::HipMode::kDisabled);
}

}  // namespace
}  // namespace ascento::lqr
