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

StageEstimate upright(std::int64_t stamp_ns, double h) {
  StageEstimate e;
  e.stamp_ns = stamp_ns;
  e.h_m = h;
  return e;
}

TEST(LqrStage, MatchesTheControllerAndFollowsTheMeasuredHeightUntilInCharge) {
  Fixture f;
  LqrStage stage(f.c.robot, f.c.lqr, f.schedule);
  const LqrController reference(f.schedule, f.c.lqr.torque_limit_nm);
  StageEstimate e = upright(0, 0.45);
  e.theta_rad = 0.02;
  e.v_m_s = 0.1;
  ASSERT_TRUE(stage.set_setpoint({0.5, 0.2, 0.60}));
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
  ASSERT_TRUE(stage.set_setpoint({0.5, 0.0, 0.45}));
  const auto with_ref = stage.step(upright(0, 0.45)).wheel_torque_nm;
  EXPECT_FALSE(stage.set_setpoint({std::numeric_limits<double>::quiet_NaN(), 0.0, 0.45}));
  EXPECT_FALSE(stage.set_setpoint({0.0, 0.0, std::numeric_limits<double>::infinity()}));
  LqrStage fresh(f.c.robot, f.c.lqr, f.schedule);
  ASSERT_TRUE(fresh.set_setpoint({0.5, 0.0, 0.45}));
  EXPECT_EQ(stage.step(upright(1'000'000, 0.45)).wheel_torque_nm,
            (fresh.step(upright(0, 0.45)), fresh.step(upright(1'000'000, 0.45)).wheel_torque_nm));
  EXPECT_NE(with_ref[0], 0.0);
}

TEST(LqrStage, ANonFiniteEstimateGivesAnInactiveZeroTorqueProposal) {
  Fixture f;
  LqrStage stage(f.c.robot, f.c.lqr, f.schedule);
  StageEstimate e = upright(0, 0.45);
  e.theta_rad = std::numeric_limits<double>::quiet_NaN();
  const StageProposal p = stage.step(e);
  EXPECT_FALSE(p.active);
  EXPECT_EQ(p.wheel_torque_nm[0], 0.0);
  EXPECT_EQ(p.wheel_torque_nm[1], 0.0);
  // No height yet: inactive too, even with a finite attitude.
  LqrStage no_height(f.c.robot, f.c.lqr, f.schedule);
  EXPECT_FALSE(no_height.step(upright(0, std::numeric_limits<double>::quiet_NaN())).active);
}

}  // namespace
}  // namespace ascento::lqr
