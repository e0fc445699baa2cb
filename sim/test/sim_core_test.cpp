// SimCore as a whole: determinism, contact behaviour, resting positions, sensors, disturbances.
#include "ascento/sim/sim_core.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "test_support.hpp"

namespace ascento::sim {
namespace {

using test::hold_hips;
using test::make_core;
using test::setup;
using test::StandInBalancer;

constexpr double kPi = 3.14159265358979323846;

// A closed-loop run with the stand-in balancer, sensor noise on (config/sim.yaml) and a stick
// hit at 1 s; returns the hash of the whole trajectory (every step's state).
std::uint64_t balanced_run(std::uint64_t seed, int steps, double* max_tilt = nullptr) {
  const SimSetup s = setup("standing");
  auto core = make_core(s, seed);
  StandInBalancer ctrl(*core, core->leg(0).hip_angle_rad);
  data::Disturbance hit{.kind = data::DisturbanceKind::kImpulse,
                        .start_ns = 1'000'000'000,
                        .vector = {2.0, 0.5, 0.0},
                        .point_body_m = {0.1, 0.0, 0.1}};
  EXPECT_TRUE(core->apply_disturbance(hit));
  std::uint64_t h = 1469598103934665603ull;
  double tilt = 0;
  for (int i = 0; i < steps; ++i) {
    core->step(ctrl.update(*core));
    h = (h ^ core->state_hash()) * 1099511628211ull;
    tilt = std::max(tilt, std::abs(core->ground_truth().theta_rad));
  }
  if (max_tilt) *max_tilt = tilt;
  return h;
}

TEST(Determinism, SameSeedSameTrajectoryOtherSeedOther) {
  double tilt = 0;
  const std::uint64_t a = balanced_run(7, 3000, &tilt);
  const std::uint64_t b = balanced_run(7, 3000);
  const std::uint64_t c = balanced_run(8, 3000);
  EXPECT_EQ(a, b);
  EXPECT_NE(a, c);
  EXPECT_LT(tilt, 0.3);  // the stand-in kept it upright through the hit
}

TEST(Contact, NoSpuriousWheelSlipWhileBalancingAtStandstill) {
  const SimSetup s = setup("standing");
  auto core = make_core(s, 3);
  StandInBalancer ctrl(*core, core->leg(0).hip_angle_rad);
  double slip[2] = {0, 0};
  double wheel_travel = 0;
  const int n = 10000;  // 10 s
  for (int i = 0; i < n; ++i) {
    core->step(ctrl.update(*core));
    for (int k = 0; k < 2; ++k) slip[k] += core->leg(k).slip_speed_m_s * s.sim.control_dt();
    wheel_travel += std::abs(core->ground_truth().v_m_s) * s.sim.control_dt();
    ASSERT_TRUE(core->ground_truth().wheel_contact[0] && core->ground_truth().wheel_contact[1]);
  }
  EXPECT_LT(std::abs(core->ground_truth().theta_rad), 0.1);
  EXPECT_FALSE(core->ground_truth().body_contact);
  // The wheels roll: their tread under the axle is at rest on the floor.
  EXPECT_LT(slip[0], 1e-3) << "wheel travel " << wheel_travel;
  EXPECT_LT(slip[1], 1e-3);
  RecordProperty("slip_10s_m", std::to_string(std::max(slip[0], slip[1])));
}

enum class Resting { kNone, kLaying, kSitting, kPlanking, kSideways };

// The paper's resting positions (IV-C) from the ground truth: tilt and what touches the floor.
Resting classify(const data::GroundTruth& g) {
  if (std::abs(g.roll_rad) > 0.6) {
    return (g.wheel_contact[0] != g.wheel_contact[1]) ? Resting::kSideways : Resting::kNone;
  }
  if (!g.body_contact) return Resting::kNone;
  const bool wheels = g.wheel_contact[0] && g.wheel_contact[1];
  if (g.theta_rad > 0.5 && wheels) return Resting::kPlanking;
  if (g.theta_rad < -0.5) return wheels ? Resting::kSitting : Resting::kLaying;
  return Resting::kNone;
}

bool at_rest(const data::GroundTruth& g) {
  const double v = std::hypot(g.linear_velocity_m_s[0], g.linear_velocity_m_s[1]);
  const double w = std::hypot(std::hypot(g.angular_velocity_rad_s[0], g.angular_velocity_rad_s[1]),
                              g.angular_velocity_rad_s[2]);
  return v < 0.01 && w < 0.02;
}

TEST(Resting, ZeroTorqueFromStandingFallsIntoARestingPosition) {
  const SimSetup s = setup("standing");
  auto core = make_core(s, 1);
  const data::ActuatorTargets off{};  // every drive disabled: no torque anywhere
  for (int i = 0; i < 6000; ++i) core->step(off);
  EXPECT_TRUE(core->state_finite());
  const data::GroundTruth& g = core->ground_truth();
  EXPECT_TRUE(at_rest(g));
  EXPECT_TRUE(g.body_contact);
  EXPECT_NE(classify(g), Resting::kNone) << "theta " << g.theta_rad << " roll " << g.roll_rad;
  std::printf("fell to rest: theta %+.3f rad, roll %+.3f rad, class %d\n", g.theta_rad, g.roll_rad,
              static_cast<int>(classify(g)));
  EXPECT_LT(g.linkage_closure_error_m, 1e-4);
}

TEST(Resting, EachInitialRestingPositionIsStable) {
  const struct {
    const char* name;
    Resting expected;
  } cases[] = {{"laying", Resting::kLaying},
               {"sitting", Resting::kSitting},
               {"planking", Resting::kPlanking},
               {"sideways", Resting::kSideways}};
  for (const auto& c : cases) {
    const SimSetup s = setup(c.name);
    auto core = make_core(s, 1);
    const data::GroundTruth g0 = core->ground_truth();
    EXPECT_EQ(classify(g0), c.expected)
        << c.name << " theta " << g0.theta_rad << " roll " << g0.roll_rad;
    const double q = core->leg(0).hip_angle_rad;
    data::ActuatorTargets hold = hold_hips(q);
    hold.wheel_mode = data::WheelMode::kDisabled;
    for (int i = 0; i < 2000; ++i) core->step(hold);
    const data::GroundTruth& g = core->ground_truth();
    EXPECT_TRUE(at_rest(g)) << c.name;
    EXPECT_EQ(classify(g), c.expected) << c.name;
    EXPECT_NEAR(g.theta_rad, g0.theta_rad, 0.03) << c.name;
    EXPECT_NEAR(g.roll_rad, g0.roll_rad, 0.03) << c.name;
    EXPECT_NEAR(g.position_m[0], g0.position_m[0], 0.01) << c.name;
    std::printf("%-9s theta %+.3f rad roll %+.3f rad wheels %d%d body %d\n", c.name, g.theta_rad,
                g.roll_rad, g.wheel_contact[0], g.wheel_contact[1], g.body_contact);
  }
}

// The bumpers (config/sim.yaml) make the crouched robot rest where 2 x 3.5 Nm can swing it up
// (sim/README.md, "Resting positions"): sitting and planking within 0.85 rad of upright on the
// wheels and a bumper, laying on its back with the wheels in the air until the legs extend.
TEST(Resting, CrouchedPosturesAreWithinTheWheelsReach) {
  for (const char* name : {"sitting", "planking"}) {
    const SimSetup s = setup(name);
    auto core = make_core(s, 1);
    const double q0 = core->leg(0).hip_angle_rad;
    const double qc = core->kinematics().hip_angle_for_height(0.31);
    for (int i = 0; i < 1500; ++i) {
      data::ActuatorTargets c = hold_hips(q0 + (qc - q0) * std::min(1.0, i / 500.0));
      c.wheel_mode = data::WheelMode::kDisabled;
      core->step(c);
    }
    const data::GroundTruth& g = core->ground_truth();
    EXPECT_TRUE(at_rest(g)) << name;
    EXPECT_TRUE(g.wheel_contact[0] && g.wheel_contact[1]) << name;
    EXPECT_TRUE(g.body_contact) << name;
    EXPECT_GT(std::abs(g.theta_rad), 0.6) << name;
    EXPECT_LT(std::abs(g.theta_rad), 0.85) << name;
    std::printf("%-9s crouched: theta %+.3f rad\n", name, g.theta_rad);
  }
  // Laying: extending the legs fully tips the robot off its back onto its wheels.
  const SimSetup s = setup("laying");
  auto core = make_core(s, 1);
  EXPECT_FALSE(core->ground_truth().wheel_contact[0] || core->ground_truth().wheel_contact[1]);
  const double q_out = s.robot.hip_angle_max_rad;
  const double q0 = core->leg(0).hip_angle_rad;
  for (int i = 0; i < 2000; ++i) {
    data::ActuatorTargets c = hold_hips(i < 600 ? q_out : q0);
    c.wheel_mode = data::WheelMode::kDisabled;
    core->step(c);
  }
  const data::GroundTruth& g = core->ground_truth();
  EXPECT_TRUE(g.wheel_contact[0] && g.wheel_contact[1]);
  EXPECT_GT(g.theta_rad, -0.85);
  EXPECT_LT(g.theta_rad, -0.6);
}

TEST(Sensors, ImuAtRestReadsGravityAndNoRotation) {
  const SimSetup s = setup("laying");  // resting on its back
  auto core = make_core(s, 5);
  const double q = core->leg(0).hip_angle_rad;
  data::ActuatorTargets hold = hold_hips(q);
  hold.wheel_mode = data::WheelMode::kDisabled;
  Eigen::Vector3d acc = Eigen::Vector3d::Zero(), gyro = Eigen::Vector3d::Zero();
  Eigen::Vector3d truth = Eigen::Vector3d::Zero();
  const int n = 500;
  for (int i = 0; i < n; ++i) {
    core->step(hold);
    for (int k = 0; k < 3; ++k) truth[k] += core->ground_truth().angular_velocity_rad_s[k] / n;
    for (int k = 0; k < 3; ++k) {
      acc[k] += core->imu().linear_acceleration_m_s2[k] / n;
      gyro[k] += core->imu().angular_velocity_rad_s[k] / n;
    }
    EXPECT_EQ(core->imu().sample_counter, core->step_count());
  }
  const double theta = core->ground_truth().theta_rad;
  const double g = s.robot.gravity_m_s2;
  // Specific force is the floor's reaction to gravity in the body frame: pitched by theta
  // (+ forward), the body x axis points down by theta, so (-g sin theta, ~0, g cos theta).
  EXPECT_NEAR(acc.x(), -g * std::sin(theta), 0.08);
  EXPECT_NEAR(acc.z(), g * std::cos(theta), 0.08);
  // At rest the gyro reads its bias (drawn per seed with gyro_bias_std per axis) and noise.
  EXPECT_LT(truth.norm(), 1e-3);
  EXPECT_LT(gyro.norm(), 5 * std::sqrt(3.0) * s.sim.imu.gyro_bias_std_rad_s);
  EXPECT_EQ(core->imu().status, data::ImuStatus::kOk);
}

TEST(Sensors, EncodersAreQuantised) {
  const SimSetup s = setup("airborne", {"sim.fixed_base=true"});
  auto core = make_core(s, 5);
  data::ActuatorTargets c = hold_hips(core->leg(0).hip_angle_rad, 0.5);
  for (int i = 0; i < 50; ++i) core->step(c);
  const double res = 2 * kPi / s.sim.wheel_encoder.counts_per_rev;
  const double counts = core->wheel_state().position_rad[0] / res;
  EXPECT_NEAR(counts, std::round(counts), 1e-6);
  EXPECT_NEAR(core->wheel_state().position_rad[0], core->leg(0).wheel_angle_rad, res);
}

TEST(Sensors, TofSeesTheStepAtItsGeometricDistance) {
  // 0.9 m before the step the rays meet its face.
  const SimSetup s = setup("before_step_10cm", {}, "step_10cm");
  auto core = make_core(s, 9);
  ASSERT_TRUE(core->tof_due());
  const data::Tof& t = core->tof();
  ASSERT_EQ(t.num_sensors, 8);
  // The level sensors (2..7: the planner's) pass over the 0.10 m step's face: only the
  // forward pair that looks down sees it.
  EXPECT_EQ(t.valid_mask & 0b100, 0) << "the level sensor ahead sees nothing within 2 m";
  // Hand calculation: the ray from the sensor, down its axis, meets the floor before the step,
  // the step's face (x = 1.5) or its top (z = 0.10).
  const data::GroundTruth& g = core->ground_truth();
  for (int i = 0; i < 2; ++i) {
    const auto& sc = s.sim.tof.sensors[i];
    const Eigen::Vector3d o = Eigen::Vector3d(g.position_m[0], g.position_m[1], g.position_m[2]) +
                              sc.position_body_m;  // upright at start, yaw 0
    const Eigen::Vector3d d = sc.direction_body;
    double dist = (1.5 - o.x()) / d.x();
    if (o.z() + dist * d.z() < 0.0)
      dist = o.z() / -d.z();
    else if (o.z() + dist * d.z() > 0.10)
      dist = (0.10 - o.z()) / d.z();
    ASSERT_TRUE(t.valid_mask & (1u << i));
    EXPECT_NEAR(t.distance_m[i], dist, 4 * s.sim.tof.noise_std_m) << "sensor " << i;
  }
  // The next sample comes at the sensor's rate.
  core->step(hold_hips(core->leg(0).hip_angle_rad));
  EXPECT_FALSE(core->tof_due());
  // On a flat floor the rays meet the ground.
  const SimSetup sf = setup("standing");
  auto flat = make_core(sf, 9);
  ASSERT_EQ(flat->tof().valid_mask, 3);
  const data::GroundTruth& gf = flat->ground_truth();
  for (int i = 0; i < 2; ++i) {
    const auto& sc = sf.sim.tof.sensors[i];
    const double z = gf.position_m[2] + sc.position_body_m.z();
    EXPECT_NEAR(flat->tof().distance_m[i], z / -sc.direction_body.z(), 4 * sf.sim.tof.noise_std_m);
  }
}

TEST(World, ObstaclesAreSolid) {
  // Dropped onto the 0.10 m step of the jump world, the robot ends up resting on its top.
  SimSetup s = setup("airborne", {}, "step_10cm");
  s.initial.position_xy_m = {2.5, 0.0};
  s.initial.drop_height_m = 0.2;
  auto core = make_core(s, 1);
  const data::ActuatorTargets off{};
  for (int i = 0; i < 2000; ++i) core->step(off);
  EXPECT_NEAR(core->ground_truth().lowest_point_z_m, 0.10, 0.003);
  EXPECT_TRUE(core->ground_truth().wheel_contact[0] || core->ground_truth().body_contact);
}

TEST(Disturbances, ImpulseAndForceChangeMomentumAsStated) {
  const SimSetup s = setup("airborne");
  auto core = make_core(s, 1);
  const double m = core->total_mass();
  const data::ActuatorTargets hold = hold_hips(core->leg(0).hip_angle_rad);
  data::Disturbance imp{.kind = data::DisturbanceKind::kImpulse,
                        .start_ns = 20'000'000,
                        .vector = {3.0, 0.0, 0.0},
                        .point_body_m = {0.0, 0.0, 0.1}};
  data::Disturbance push{.kind = data::DisturbanceKind::kForce,
                         .start_ns = 100'000'000,
                         .duration_ns = 100'000'000,
                         .vector = {0.0, 20.0, 0.0}};
  ASSERT_TRUE(core->apply_disturbance(imp));
  ASSERT_TRUE(core->apply_disturbance(push));
  Eigen::Vector3d c_prev = core->center_of_mass();
  auto com_velocity = [&](Eigen::Vector3d& prev) {
    const Eigen::Vector3d c = core->center_of_mass();
    Eigen::Vector3d v = (c - prev) / s.sim.control_dt();
    prev = c;
    return v;
  };
  for (int i = 0; i < 10; ++i) core->step(hold);
  c_prev = core->center_of_mass();
  core->step(hold);
  const Eigen::Vector3d v_before = com_velocity(c_prev);
  for (int i = 0; i < 20; ++i) core->step(hold);  // through t = 20 ms
  c_prev = core->center_of_mass();
  core->step(hold);
  const Eigen::Vector3d v_after = com_velocity(c_prev);
  EXPECT_NEAR(v_after.x() - v_before.x(), 3.0 / m, 0.01 * 3.0 / m);
  bool saw_force = false;
  for (int i = 0; i < 250; ++i) {
    core->step(hold);
    const data::GroundTruth& g = core->ground_truth();
    if (g.active_disturbances & (1u << data::to_underlying(data::DisturbanceKind::kForce))) {
      saw_force = true;
      EXPECT_NEAR(g.external_force_n[1], 20.0, 1e-9);
    }
  }
  EXPECT_TRUE(saw_force);
  c_prev = core->center_of_mass();
  core->step(hold);
  const Eigen::Vector3d v_end = com_velocity(c_prev);
  EXPECT_NEAR(v_end.y(), 20.0 * 0.1 / m, 0.02 * 2.0 / m);
}

TEST(Disturbances, PayloadAddsMassAtItsPoint) {
  const SimSetup s = setup("standing");
  auto core = make_core(s, 1);
  const double m0 = core->total_mass();
  const Eigen::Vector3d c0 = core->center_of_mass();
  data::Disturbance p{.kind = data::DisturbanceKind::kPayload,
                      .start_ns = 5'000'000,
                      .point_body_m = {0.1, 0.0, 0.1},
                      .magnitude = 2.0};
  ASSERT_TRUE(core->apply_disturbance(p));
  const data::ActuatorTargets hold = hold_hips(core->leg(0).hip_angle_rad);
  for (int i = 0; i < 10; ++i) core->step(hold);
  EXPECT_NEAR(core->total_mass(), m0 + 2.0, 1e-6);
  EXPECT_DOUBLE_EQ(core->ground_truth().payload_kg, 2.0);
  // CoM moves towards the payload: x by 2 / (m0 + 2) of the 0.1 m offset (minus the CoM's).
  const Eigen::Vector3d c = core->center_of_mass();
  const Eigen::Vector3d ref(core->ground_truth().position_m[0], core->ground_truth().position_m[1],
                            core->ground_truth().position_m[2]);
  const double expected_x = (m0 * c0.x() + 2.0 * (ref.x() + 0.1)) / (m0 + 2);
  EXPECT_NEAR(c.x(), expected_x, 2e-3);
}

TEST(Disturbances, SensorFaults) {
  const SimSetup s = setup("standing");
  auto core = make_core(s, 1);
  const data::ActuatorTargets hold = hold_hips(core->leg(0).hip_angle_rad);
  data::Disturbance drop{.kind = data::DisturbanceKind::kSensorDropout,
                         .sensor = data::Sensor::kWheel,
                         .start_ns = 10'000'000,
                         .duration_ns = 5'000'000};
  data::Disturbance bias{.kind = data::DisturbanceKind::kSensorBias,
                         .sensor = data::Sensor::kImu,
                         .start_ns = 20'000'000,
                         .duration_ns = 10'000'000,
                         .vector = {0.0, 0.5, 0.0}};
  ASSERT_TRUE(core->apply_disturbance(drop));
  ASSERT_TRUE(core->apply_disturbance(bias));
  for (int i = 0; i < 40; ++i) {
    core->step(hold);
    const std::int64_t t = core->time_ns();
    EXPECT_EQ(core->sensor_available(data::Sensor::kWheel), !(t >= 10'000'000 && t < 15'000'000))
        << t;
    EXPECT_TRUE(core->sensor_available(data::Sensor::kImu));
    const double gyro_y = core->imu().angular_velocity_rad_s[1];
    const double truth = core->ground_truth().theta_dot_rad_s;
    if (t >= 20'000'000 && t < 30'000'000) {
      EXPECT_NEAR(gyro_y - truth, 0.5, 0.02) << t;
    } else {
      EXPECT_NEAR(gyro_y - truth, 0.0, 0.02) << t;
    }
  }
  data::Disturbance noise{.kind = data::DisturbanceKind::kSensorNoise,
                          .sensor = data::Sensor::kHip,
                          .start_ns = core->time_ns(),
                          .duration_ns = 100'000'000,
                          .magnitude = 0.2};
  ASSERT_TRUE(core->apply_disturbance(noise));
  double sq = 0;
  for (int i = 0; i < 100; ++i) {
    core->step(hold);
    const double e = core->hip_state().position_rad[0] - core->leg(0).hip_angle_rad;
    sq += e * e / 100;
  }
  EXPECT_NEAR(std::sqrt(sq), 0.2, 0.05);
}

TEST(Disturbances, CommandDropHoldsAndDelayShifts) {
  const SimSetup s = setup("airborne", {"sim.fixed_base=true"});
  auto core = make_core(s, 1);
  const double q = core->leg(0).hip_angle_rad;
  data::Disturbance drop{
      .kind = data::DisturbanceKind::kCommandDrop, .start_ns = 5'000'000, .duration_ns = 5'000'000};
  data::Disturbance delay{.kind = data::DisturbanceKind::kCommandDelay,
                          .start_ns = 20'000'000,
                          .duration_ns = 10'000'000,
                          .magnitude = 3};
  ASSERT_TRUE(core->apply_disturbance(drop));
  ASSERT_TRUE(core->apply_disturbance(delay));
  for (int k = 0; k < 35; ++k) {
    const std::int64_t t = core->time_ns();
    const double cmd = 0.01 * k;  // a different wheel torque every step
    core->step(hold_hips(q, cmd));
    const double applied = core->applied_command().wheel_torque_nm[0];
    if (t >= 5'000'000 && t < 10'000'000) {
      EXPECT_NEAR(applied, 0.01 * 4, 1e-12) << t;  // the last command before the drop
    } else if (t >= 20'000'000 && t < 30'000'000) {
      EXPECT_NEAR(applied, 0.01 * (k - 3), 1e-12) << t;
    } else {
      EXPECT_NEAR(applied, cmd, 1e-12) << t;
    }
  }
}

TEST(Disturbances, MalformedOnesAreRefused) {
  auto core = make_core(setup("standing"), 1);
  data::Disturbance d{.kind = static_cast<data::DisturbanceKind>(42)};
  EXPECT_FALSE(core->apply_disturbance(d));
  d.kind = data::DisturbanceKind::kForce;
  d.duration_ns = 0;  // a force needs a duration
  EXPECT_FALSE(core->apply_disturbance(d));
  d.duration_ns = 1000;
  d.vector[0] = std::nan("");
  EXPECT_FALSE(core->apply_disturbance(d));
}

TEST(Commands, NonFiniteCommandsGiveZeroTorque) {
  auto core = make_core(setup("airborne", {"sim.fixed_base=true"}), 1);
  data::ActuatorTargets c = hold_hips(std::nan(""), std::nan(""));
  core->step(c);
  EXPECT_EQ(core->leg(0).hip_torque_nm, 0.0);
  EXPECT_EQ(core->leg(0).wheel_torque_nm, 0.0);
}

}  // namespace
}  // namespace ascento::sim

namespace ascento::sim {
namespace {

// ---- model error: the simulated robot made different from the controllers' robot.yaml ----

TEST(ModelError, NeutralIsTheSameTrajectory) {
  // Written out, a neutral model error changes nothing: not one step's state.
  const SimSetup plain = setup("standing");
  const SimSetup neutral = setup("standing", {"sim.model_error.body_mass_scale=1.0",
                                              "sim.model_error.actuator_delay_steps=0"});
  EXPECT_TRUE(neutral.sim.model_error.neutral());
  auto a = make_core(plain, 4);
  auto b = make_core(neutral, 4);
  StandInBalancer ca(*a, a->leg(0).hip_angle_rad), cb(*b, b->leg(0).hip_angle_rad);
  for (int i = 0; i < 500; ++i) {
    a->step(ca.update(*a));
    b->step(cb.update(*b));
    ASSERT_EQ(a->state_hash(), b->state_hash()) << "step " << i;
  }
}

TEST(ModelError, HeavierBodyHeavierRobot) {
  const SimSetup s = setup("standing", {"sim.model_error.body_mass_scale=1.1",
                                        "sim.model_error.body_com_offset_m=[0.0, 0.0, 0.02]",
                                        "sim.model_error.body_inertia_scale=0.9"});
  auto core = make_core(s, 1);
  EXPECT_NEAR(core->robot().body_mass_kg, 1.1 * s.robot.body_mass_kg, 1e-12);
  EXPECT_NEAR(core->robot().total_mass_kg, s.robot.total_mass_kg + 0.1 * s.robot.body_mass_kg,
              1e-12);
  EXPECT_NEAR(core->robot().body_com_m.z(), s.robot.body_com_m.z() + 0.02, 1e-12);
  EXPECT_NEAR(core->robot().body_inertia_kg_m2.y(), 0.9 * s.robot.body_inertia_kg_m2.y(), 1e-12);
  // The Bullet robot is built from it: its mass is the heavier one, the plain one's is not.
  const auto plain = make_core(setup("standing"), 1);
  EXPECT_NEAR(core->total_mass() - plain->total_mass(), 0.1 * s.robot.body_mass_kg, 1e-9);
}

TEST(ModelError, CommandsAreExecutedLate) {
  const SimSetup s = setup("standing", {"sim.model_error.actuator_delay_steps=2"});
  auto core = make_core(s, 1);
  data::ActuatorTargets cmd = hold_hips(core->leg(0).hip_angle_rad);
  for (int i = 0; i < 5; ++i) {
    cmd.wheel_torque_nm = {0.1 * i, 0.1 * i};
    core->step(cmd);
    // Step i executes the command of step i - 2 (the first two keep the drives' initial one).
    EXPECT_DOUBLE_EQ(core->applied_command().wheel_torque_nm[0], i >= 2 ? 0.1 * (i - 2) : 0.0) << i;
  }
  // Latency is a property of the robot, not a disturbance: the ground truth flags none.
  EXPECT_EQ(core->ground_truth().active_disturbances, 0u);
}

TEST(ModelError, ImuBiasAndNoiseScale) {
  // Without noise (scale 0) the gyro at rest reads the drawn bias plus the added one, exactly
  // the same every sample; the drawn bias is the same as without the added one.
  const SimSetup quiet = setup("laying", {"sim.model_error.sensor_noise_scale=0"});
  const SimSetup biased = setup("laying", {"sim.model_error.sensor_noise_scale=0",
                                           "sim.model_error.gyro_bias_rad_s=[0.0, 0.01, 0.0]"});
  auto a = make_core(quiet, 5);
  auto b = make_core(biased, 5);
  data::ActuatorTargets hold = hold_hips(a->leg(0).hip_angle_rad);
  hold.wheel_mode = data::WheelMode::kDisabled;
  for (int i = 0; i < 50; ++i) {
    a->step(hold);
    b->step(hold);
  }
  EXPECT_NEAR(b->imu().angular_velocity_rad_s[1] - a->imu().angular_velocity_rad_s[1], 0.01, 1e-6);
  EXPECT_NEAR(b->imu().angular_velocity_rad_s[0], a->imu().angular_velocity_rad_s[0], 1e-9);
}

}  // namespace
}  // namespace ascento::sim
