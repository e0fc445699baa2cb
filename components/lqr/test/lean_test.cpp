// The lean: per-leg height targets that roll the body by beta (HeightController), its limits and
// rate limit, its sources in LqrStage (lean.mode), and beta = 0 giving exactly the level path.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "ascento/lqr/height_controller.hpp"
#include "ascento/lqr/lqr_stage.hpp"
#include "ascento/model/lean.hpp"
#include "ascento/model/leg_kinematics.hpp"
#include "lqr_test_config.hpp"

namespace ascento::lqr {
namespace {

constexpr double kDt = 1e-3;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

class Lean : public ::testing::Test {
 protected:
  testing::Configs c = testing::load_configs();
  model::LegKinematics legs = model::make_leg_kinematics(c.robot);
  double load = 0.5 * (c.robot.total_mass_kg - 2 * c.robot.wheel_mass_kg) * 9.81;
  double track = c.robot.track_width_m;
  RollConfig roll(double max_rad) const {
    return {track, max_rad, c.lqr.lean.smoothing_s, c.lqr.lean.rate_max_rad_s};
  }
  HeightController make(double max_rad, double h0) const {
    HeightController hc(legs, c.lqr.height, load, roll(max_rad));
    hc.reset(h0);
    return hc;
  }
};

void expect_same(const HipTargets& a, const HipTargets& b, int k) {
  EXPECT_EQ(a.position_rad, b.position_rad) << k;
  EXPECT_EQ(a.velocity_rad_s, b.velocity_rad_s) << k;
  EXPECT_EQ(a.torque_ff_nm, b.torque_ff_nm) << k;
  EXPECT_EQ(a.height_m, b.height_m) << k;
  EXPECT_EQ(a.reference_valid, b.reference_valid) << k;
}

// The level path as it was before the lean (one height, one hip angle for both legs), kept here
// as the reference that beta = 0 must reproduce bit for bit.
struct LevelReference {
  const model::LegKinematics& legs;
  HeightControllerConfig config;
  double load;
  double h, q;
  HipTargets update(double h_ref, double dt) {
    HipTargets t;
    double qdot = 0;
    if (!std::isfinite(h_ref)) {
      t.reference_valid = false;
    } else {
      const double goal = std::clamp(h_ref, legs.height_min(), legs.height_max());
      const double max_dh = config.height_rate_m_s * dt;
      const double h_next = h + std::clamp(goal - h, -max_dh, max_dh);
      const double q_goal = legs.hip_angle_for_height(h_next);
      const double max_dq = config.hip_rate_rad_s * dt;
      const double q_next = q + std::clamp(q_goal - q, -max_dq, max_dq);
      qdot = (q_next - q) / dt;
      q = q_next;
      h = (q_next == q_goal) ? h_next : legs.height(q_next);
    }
    t.position_rad = {q, q};
    t.velocity_rad_s = {qdot, qdot};
    const double ff = legs.hip_torque_for_vertical_force(q, load) - legs.spring_hip_torque(q);
    t.torque_ff_nm = {ff, ff};
    t.height_m = h;
    return t;
  }
};

TEST_F(Lean, ZeroBetaIsExactlyTheLevelPath) {
  // Height changes over the whole range (the hip rate limit binds near the retracted end with a
  // fast height rate), out-of-range and non-finite references.
  HeightControllerConfig fast = c.lqr.height;
  fast.height_rate_m_s = 1.5;
  for (const HeightControllerConfig& cfg : {c.lqr.height, fast}) {
    HeightController lean(legs, cfg, load, roll(0.4));
    HeightController no_roll(legs, cfg, load);
    lean.reset(0.40);
    no_roll.reset(0.40);
    LevelReference ref{legs, cfg, load, 0.40, legs.hip_angle_for_height(0.40)};
    std::vector<double> refs;
    for (int k = 0; k < 6000; ++k) {
      const double t = k * kDt;
      refs.push_back(t < 2 ? 0.31 : t < 4 ? 0.66 : t < 4.5 ? 2.0 : t < 4.501 ? kNaN : 0.45);
    }
    for (int k = 0; k < static_cast<int>(refs.size()); ++k) {
      const HipTargets a = lean.update(refs[k], 0.0, kDt);
      const HipTargets b = no_roll.update(refs[k], kDt);
      const HipTargets r = ref.update(refs[k], kDt);
      expect_same(a, r, k);
      expect_same(b, r, k);
      EXPECT_EQ(a.leg_height_m[0], a.leg_height_m[1]);
      EXPECT_EQ(a.roll_rad, 0.0);
      EXPECT_FALSE(a.roll_limited);
      if (::testing::Test::HasFailure()) return;
    }
  }
}

// Steps of update(h, beta) until the filtered roll has settled (5 s: 33 time constants).
HipTargets settle(HeightController& hc, double h, double beta, int steps = 5000) {
  HipTargets t;
  for (int k = 0; k < steps; ++k) t = hc.update(h, beta, kDt);
  return t;
}

TEST_F(Lean, PerLegTargetsRollTheBodyAboutTheMeanHeight) {
  HeightController hc = make(0.4, 0.45);
  const HipTargets t = settle(hc, 0.45, 0.2);
  // + beta = left side up: the left leg longer (the estimator's atan2(h_left - h_right, track)).
  const model::LegHeights want = model::leg_heights_for_roll(0.45, 0.2, track);
  EXPECT_NEAR(t.leg_height_m[0], want.left_m, 1e-9);
  EXPECT_NEAR(t.leg_height_m[1], want.right_m, 1e-9);
  EXPECT_GT(t.leg_height_m[0], t.leg_height_m[1]);
  EXPECT_NEAR(t.height_m, 0.45, 1e-12);
  EXPECT_NEAR(t.roll_rad, 0.2, 1e-9);
  EXPECT_EQ(t.roll_goal_rad, 0.2);
  EXPECT_FALSE(t.roll_limited);
  for (std::size_t i = 0; i < 2; ++i) {
    EXPECT_NEAR(legs.height(t.position_rad[i]), t.leg_height_m[i], 1e-9);
    // Each leg's feed-forward at its own angle.
    const double q = t.position_rad[i];
    EXPECT_NEAR((t.torque_ff_nm[i] + legs.spring_hip_torque(q)) / legs.jacobian(q).dh_dq, load,
                1e-6 * load);
  }
  EXPECT_GT(t.position_rad[0], t.position_rad[1]);  // increasing q extends the leg
}

TEST_F(Lean, RollIsClampedToTheCapAndToWhatTheLegRangeLeaves) {
  // The cap.
  HeightController capped = make(0.4, 0.45);
  HipTargets t = settle(capped, 0.45, -0.6);
  EXPECT_TRUE(t.roll_limited);
  EXPECT_EQ(t.roll_goal_rad, -0.4);
  EXPECT_NEAR(t.roll_rad, -0.4, 1e-9);
  EXPECT_NEAR(t.height_m, 0.45, 1e-12);
  // The legs' range: at 0.45 m the short leg reaches 0.31 m at atan(0.14 / 0.2) = 0.611 rad; the
  // roll gives way, not the mean height.
  HeightController wide = make(0.8, 0.45);
  const double limit = std::atan(0.14 / (0.5 * track));
  double lowest = 1;
  for (int k = 0; k < 5000; ++k) {
    t = wide.update(0.45, 0.75, kDt);
    lowest = std::min(lowest, t.leg_height_m[1]);
  }
  EXPECT_TRUE(t.roll_limited);
  EXPECT_NEAR(t.roll_goal_rad, limit, 1e-12);
  EXPECT_NEAR(t.roll_rad, limit, 1e-9);
  EXPECT_NEAR(t.leg_height_m[1], c.robot.height_min_m, 1e-9);
  EXPECT_GE(lowest, c.robot.height_min_m);  // critically damped: never beyond the range
  EXPECT_NEAR(t.height_m, 0.45, 1e-12);
  // At an end of the range there is no room to roll: the legs go level there, each within the
  // range all the way.
  for (int k = 0; k < 5000; ++k) {
    t = wide.update(0.66, 0.3, kDt);
    EXPECT_LE(t.leg_height_m[0], c.robot.height_max_m) << k;
    EXPECT_GE(t.leg_height_m[1], c.robot.height_min_m) << k;
  }
  EXPECT_TRUE(t.roll_limited);
  EXPECT_EQ(t.roll_goal_rad, 0.0);
  EXPECT_NEAR(t.leg_height_m[0], 0.66, 1e-12);
  EXPECT_NEAR(t.leg_height_m[1], 0.66, 1e-12);
  // Beyond the range: the mean is clamped first, then the roll fits about it.
  t = settle(wide, 0.20, 0.3);
  EXPECT_NEAR(t.height_m, 0.31, 1e-12);
  EXPECT_NEAR(t.roll_rad, 0.0, 1e-12);
  // No roll limit configured (the default RollConfig): always level.
  HeightController level(legs, c.lqr.height, load);
  level.reset(0.45);
  t = settle(level, 0.45, 0.3, 500);
  EXPECT_EQ(t.leg_height_m[0], t.leg_height_m[1]);
  EXPECT_TRUE(t.roll_limited);
}

TEST_F(Lean, TheRollStartsAndStopsSmoothlyAndARollAloneKeepsTheMean) {
  HeightController hc = make(0.4, 0.45);
  const double rate = c.lqr.height.height_rate_m_s;
  const double roll_rate = c.lqr.lean.rate_max_rad_s;
  std::array<double, 2> prev = {0.45, 0.45};
  double prev_rate = 0, max_roll = 0, max_accel = 0;
  HipTargets t;
  int settled_at = -1;
  for (int k = 0; k < 3000; ++k) {
    t = hc.update(0.45, 0.3, kDt);
    if (k == 0) EXPECT_LT(std::abs(t.roll_rate_rad_s), 0.05 * roll_rate);  // no step in rate
    for (std::size_t i = 0; i < 2; ++i) {
      EXPECT_LE(std::abs(t.leg_height_m[i] - prev[i]), rate * kDt + 1e-12);
    }
    EXPECT_NEAR(t.height_m, 0.45, 1e-12);  // opposite legs, equal rates
    EXPECT_LE(std::abs(t.roll_rate_rad_s), roll_rate + 1e-12);
    max_accel = std::max(max_accel, std::abs(t.roll_rate_rad_s - prev_rate) / kDt);
    max_roll = std::max(max_roll, t.roll_rad);
    if (settled_at < 0 && std::abs(t.roll_rad - 0.3) < 0.01 * 0.3) settled_at = k;
    prev = t.leg_height_m;
    prev_rate = t.roll_rate_rad_s;
  }
  EXPECT_LE(max_roll, 0.3 + 1e-9);  // no overshoot
  // Critically damped at 0.15 s: within 1 % after 6.6 time constants (~1 s); the roll
  // acceleration stays at the filter's 1/smoothing^2 per rad of error (13 rad/s^2 for 0.3 rad).
  EXPECT_GT(settled_at, 0);
  EXPECT_LT(settled_at * kDt, 7 * c.lqr.lean.smoothing_s);
  EXPECT_LT(max_accel, 0.3 / std::pow(c.lqr.lean.smoothing_s, 2) + 1e-6);
  // A roll with a height change: each leg still at most at the rate, and both arrive.
  for (int k = 0; k < 5000; ++k) {
    t = hc.update(0.55, -0.3, kDt);
    for (std::size_t i = 0; i < 2; ++i)
      EXPECT_LE(std::abs(t.leg_height_m[i] - prev[i]), rate * kDt + 1e-12);
    prev = t.leg_height_m;
  }
  EXPECT_NEAR(t.height_m, 0.55, 1e-9);
  EXPECT_NEAR(t.roll_rad, -0.3, 1e-9);
  // reset() levels the legs and stops the filter.
  hc.reset(0.45);
  t = hc.update(0.45, 0.0, kDt);
  EXPECT_EQ(t.leg_height_m[0], t.leg_height_m[1]);
  EXPECT_EQ(t.roll_rate_rad_s, 0.0);
}

TEST_F(Lean, ANonFiniteRollHoldsTheTargets) {
  HeightController hc = make(0.4, 0.45);
  const HipTargets t = settle(hc, 0.45, 0.2, 100);
  for (const double bad : {kNaN, std::numeric_limits<double>::infinity()}) {
    const HipTargets held = hc.update(0.45, bad, kDt);
    EXPECT_FALSE(held.reference_valid);
    EXPECT_EQ(held.position_rad, t.position_rad);
    EXPECT_EQ(held.velocity_rad_s[0], 0.0);
    EXPECT_EQ(held.velocity_rad_s[1], 0.0);
  }
  EXPECT_THROW(HeightController(legs, c.lqr.height, load, {0.0, 0.2}), std::invalid_argument);
  EXPECT_THROW(HeightController(legs, c.lqr.height, load, {track, -0.1}), std::invalid_argument);
  EXPECT_THROW(HeightController(legs, c.lqr.height, load, {track, 0.2, 0.0, 1.0}),
               std::invalid_argument);
  EXPECT_THROW(HeightController(legs, c.lqr.height, load, {track, 0.2, 0.15, 0.0}),
               std::invalid_argument);
}

// ---- LqrStage: where the lean comes from ----

struct StageFixture {
  testing::Configs c = testing::load_configs();
  GainSchedule schedule = GainSchedule::design(c.robot, model::make_leg_kinematics(c.robot), c.lqr);
};

data::StateEstimate estimate(std::int64_t k, double h) {
  data::StateEstimate e;
  e.header.stamp_ns = k * 1'000'000;
  e.h_m = h;
  return e;
}

data::Setpoint with_beta(double v, double omega, double h, double beta) {
  data::Setpoint s = testing::setpoint(v, omega, h);
  s.beta_rad = beta;
  return s;
}

HipTargets run(LqrStage& stage, int steps, bool in_charge = true) {
  stage.set_in_charge(in_charge);
  HipTargets t;
  for (int k = 0; k < steps; ++k) t = stage.step(estimate(k, 0.45)).hips;
  return t;
}

TEST(LqrStageLean, CommandModeFollowsTheSetpointsBetaOnlyInCharge) {
  StageFixture f;
  ASSERT_EQ(f.c.lqr.lean.mode, LeanMode::kCommand);  // the committed default
  LqrStage stage(f.c.robot, f.c.lqr, f.schedule);
  ASSERT_TRUE(stage.set_setpoint(with_beta(0, 0, 0.45, 0.25)));
  EXPECT_EQ(run(stage, 200, false).roll_rad, 0.0);  // not in charge: level, at the measurement
  const HipTargets t = run(stage, 5000);
  EXPECT_NEAR(t.roll_rad, 0.25, 1e-9);
  EXPECT_NEAR(t.height_m, 0.45, 1e-12);
  // A non-finite beta is refused like any other non-finite reference.
  EXPECT_FALSE(stage.set_setpoint(with_beta(0, 0, 0.45, kNaN)));
  // Off: the setpoint's beta is ignored.
  LqrConfig off = f.c.lqr;
  off.lean.mode = LeanMode::kOff;
  LqrStage level(f.c.robot, off, f.schedule);
  ASSERT_TRUE(level.set_setpoint(with_beta(0, 0, 0.45, 0.25)));
  const HipTargets l = run(level, 5000);
  EXPECT_EQ(l.leg_height_m[0], l.leg_height_m[1]);
}

TEST(LqrStageLean, AutoModeLeansIntoTheTurnFromTheReferences) {
  StageFixture f;
  LqrConfig cfg = f.c.lqr;
  cfg.lean.mode = LeanMode::kAuto;
  LqrStage stage(f.c.robot, cfg, f.schedule);
  // A forward left turn, 1.5 m/s at 1.6 rad/s: 2.4 m/s^2 to the left; the operator's beta is not
  // used in auto. Outside the integral mode the velocity reference sits at the setpoint.
  ASSERT_TRUE(stage.set_setpoint(with_beta(1.5, 1.6, 0.45, 0.3)));
  HipTargets t = run(stage, 5000);
  const double want = -std::atan(1.5 * 1.6 / f.c.robot.gravity_m_s2);
  EXPECT_NEAR(t.roll_goal_rad, want, 1e-12);
  EXPECT_NEAR(t.roll_rad, want, 1e-9);
  EXPECT_LT(t.leg_height_m[0], t.leg_height_m[1]);  // left (inner) side down
  // Backwards the same yaw rate is a turn to the right: lean right.
  ASSERT_TRUE(stage.set_setpoint(with_beta(-1.5, 1.6, 0.45, 0)));
  t = run(stage, 5000);
  EXPECT_NEAR(t.roll_rad, -want, 1e-9);
  // Harder than the cap asks for (tan(0.4) g = 4.1 m/s^2): held at the cap.
  ASSERT_TRUE(stage.set_setpoint(with_beta(2.5, 2.0, 0.45, 0)));
  t = run(stage, 5000);
  EXPECT_TRUE(t.roll_limited);
  EXPECT_NEAR(t.roll_rad, -cfg.lean.max_rad, 1e-9);
  // On the spot: no lean.
  ASSERT_TRUE(stage.set_setpoint(with_beta(0.0, 1.1, 0.45, 0)));
  t = run(stage, 5000);
  EXPECT_NEAR(t.roll_rad, 0.0, 1e-9);
}

TEST(LqrStageLean, ZeroBetaProposalsEqualTheLevelOnes) {
  // The committed default (command) with beta = 0 against lean off: every proposal bit-equal,
  // through a drive, a turn and a height change with the mode rules.
  StageFixture f;
  LqrConfig off = f.c.lqr;
  off.lean.mode = LeanMode::kOff;
  LqrStage a(f.c.robot, f.c.lqr, f.schedule);
  LqrStage b(f.c.robot, off, f.schedule);
  data::RobotMode mode;
  mode.mode = data::Mode::kBalancing;
  a.set_robot_mode(mode);
  b.set_robot_mode(mode);
  for (int k = 0; k < 3000; ++k) {
    const data::Setpoint s =
        with_beta(k < 1500 ? 1.0 : 0.0, k < 1000 ? 0.8 : 0.0, k < 2000 ? 0.55 : 0.35, 0.0);
    ASSERT_TRUE(a.set_setpoint(s));
    ASSERT_TRUE(b.set_setpoint(s));
    data::StateEstimate e = estimate(k, 0.45 + 1e-5 * k);
    e.theta_rad = 0.01 * std::sin(0.01 * k);
    e.v_m_s = 0.5 * std::sin(0.003 * k);
    e.omega_rad_s = 0.3;
    const data::ControlProposal pa = control_proposal(a.step(e));
    const data::ControlProposal pb = control_proposal(b.step(e));
    ASSERT_EQ(pa.targets.hip_position_rad, pb.targets.hip_position_rad) << k;
    ASSERT_EQ(pa.targets.hip_velocity_rad_s, pb.targets.hip_velocity_rad_s) << k;
    ASSERT_EQ(pa.targets.hip_torque_ff_nm, pb.targets.hip_torque_ff_nm) << k;
    ASSERT_EQ(pa.targets.wheel_torque_nm, pb.targets.wheel_torque_nm) << k;
  }
}

TEST(LqrStageLean, ConfigReadsTheModeAndRefusesAnUnknownOne) {
  StageFixture f;
  const std::string base =
      "lqr:\n  weights: {q_theta: 100, q_theta_dot: 1, q_v: 4, q_omega: 4, r_left: 0.33, "
      "r_right: 0.33}\n";
  const auto parse = [&](const std::string& lean) {
    const auto tree = ascento::params::Tree::from_string(base + lean, "controllers.yaml");
    return load_lqr_config(tree.section("lqr"), f.c.robot);
  };
  const LqrConfig defaults = parse("");
  EXPECT_EQ(defaults.lean.mode, LeanMode::kCommand);
  EXPECT_DOUBLE_EQ(defaults.lean.max_rad, 0.4);
  EXPECT_DOUBLE_EQ(defaults.lean.smoothing_s, 0.15);
  EXPECT_DOUBLE_EQ(defaults.lean.rate_max_rad_s, 1.0);
  const LqrConfig a = parse("  lean: {mode: auto, max_rad: 0.3}\n");
  EXPECT_EQ(a.lean.mode, LeanMode::kAuto);
  EXPECT_DOUBLE_EQ(a.lean.max_rad, 0.3);
  EXPECT_EQ(parse("  lean: {mode: off}\n").lean.mode, LeanMode::kOff);
  try {
    parse("  lean: {mode: sideways}\n");
    FAIL() << "unknown mode accepted";
  } catch (const ascento::params::ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("lqr.lean.mode"), std::string::npos) << e.what();
  }
  EXPECT_THROW(parse("  lean: {max_rad: 0.9}\n"), ascento::params::ConfigError);
  EXPECT_THROW(parse("  lean: {smoothing_s: 0}\n"), ascento::params::ConfigError);
  EXPECT_THROW(parse("  lean: {rate_max_rad_s: 0}\n"), ascento::params::ConfigError);
}

}  // namespace
}  // namespace ascento::lqr
