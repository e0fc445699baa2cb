// The robot builder alone: the multibody it builds has the masses, inertias, joint tree, joint
// limits and contact properties of config/robot.yaml and config/sim.yaml, and the world the
// ground and obstacles of the world file.
#include "../src/robot_builder.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <gtest/gtest.h>

#include "test_support.hpp"

namespace ascento::sim::detail {
namespace {

struct Built {
  SimSetup s;
  model::LegKinematics kin;
  BulletRobot r;
  explicit Built(const std::string& world = "flat")
      : s(test::setup("standing", {}, world)), kin(model::make_leg_kinematics(s.robot)) {
    build_world(r, s.robot, s.sim, s.world, s.sim.physics_dt());
    build_robot(r, s.robot, s.sim, kin);
  }
};

// A slender rod of mass m and length len with a square section of side t, about its axis (x),
// and across it (y, z).
btVector3 rod(double m, double len, double t) {
  const double across = m * (len * len + t * t) / 12.0;
  return {m * t * t / 6.0, across, across};
}

void expect_vec_eq(const btVector3& a, const btVector3& b) {
  for (int i = 0; i < 3; ++i) EXPECT_NEAR(a[i], b[i], 1e-12) << "axis " << i;
}

TEST(RobotBuilder, MassesAddUpToTheModel) {
  Built b;
  const auto& robot = b.s.robot;
  const btMultiBody& mb = *b.r.mb;
  ASSERT_EQ(mb.getNumLinks(), kNumLinks);
  EXPECT_DOUBLE_EQ(mb.getBaseMass(), robot.body_mass_kg);
  double sum = mb.getBaseMass();
  for (int s = 0; s < 2; ++s) {
    EXPECT_DOUBLE_EQ(mb.getLinkMass(thigh_link(s)), robot.thigh_mass_kg);
    EXPECT_DOUBLE_EQ(mb.getLinkMass(shank_link(s)), robot.shank_mass_kg);
    EXPECT_DOUBLE_EQ(mb.getLinkMass(wheel_link(s)), robot.wheel_mass_kg);
    EXPECT_DOUBLE_EQ(mb.getLinkMass(coupler_link(s)), robot.coupler_mass_kg);
  }
  for (int i = 0; i < kNumLinks; ++i) sum += mb.getLinkMass(i);
  EXPECT_LT(mb.getLinkMass(kPayloadLink), 1e-5);  // no payload until one is placed
  EXPECT_NEAR(sum, robot.total_mass_kg, 0.01 * robot.total_mass_kg);
  EXPECT_FALSE(mb.hasFixedBase());
}

TEST(RobotBuilder, InertiasAreTheModelsAndRodsOfTheBarsLengths) {
  Built b;
  const auto& robot = b.s.robot;
  const auto& l = robot.linkage;
  const double t = b.s.sim.geometry.link_thickness_m;
  const btMultiBody& mb = *b.r.mb;
  expect_vec_eq(mb.getBaseInertia(), bt(robot.body_inertia_kg_m2));
  for (int s = 0; s < 2; ++s) {
    expect_vec_eq(mb.getLinkInertia(thigh_link(s)), rod(robot.thigh_mass_kg, l.thigh_length_m, t));
    expect_vec_eq(mb.getLinkInertia(shank_link(s)),
                  rod(robot.shank_mass_kg, l.shank_length_m + l.shank_extension_m, t));
    expect_vec_eq(mb.getLinkInertia(coupler_link(s)),
                  rod(robot.coupler_mass_kg, l.coupler_length_m, t));
    // The wheel spins about the axle (y).
    expect_vec_eq(mb.getLinkInertia(wheel_link(s)),
                  btVector3(robot.wheel_tilt_inertia_kg_m2, robot.wheel_spin_inertia_kg_m2,
                            robot.wheel_tilt_inertia_kg_m2));
  }
}

TEST(RobotBuilder, JointTreeIsTheFourBarOnRevolutesAboutY) {
  Built b;
  const btMultiBody& mb = *b.r.mb;
  for (int s = 0; s < 2; ++s) {
    EXPECT_EQ(mb.getParent(thigh_link(s)), -1);
    EXPECT_EQ(mb.getParent(shank_link(s)), thigh_link(s));
    EXPECT_EQ(mb.getParent(wheel_link(s)), shank_link(s));
    EXPECT_EQ(mb.getParent(coupler_link(s)), -1);
    for (int link : {thigh_link(s), shank_link(s), wheel_link(s), coupler_link(s)}) {
      EXPECT_EQ(mb.getLink(link).m_jointType, btMultibodyLink::eRevolute) << link;
      expect_vec_eq(mb.getLink(link).getAxisTop(0), btVector3(0, 1, 0));
    }
  }
  EXPECT_EQ(mb.getLink(kPayloadLink).m_jointType, btMultibodyLink::eFixed);
  // Left leg at +y, right at -y; wheels at half the track width.
  EXPECT_GT(b.r.leg_y[0], 0);
  EXPECT_DOUBLE_EQ(b.r.leg_y[1], -b.r.leg_y[0]);
  EXPECT_DOUBLE_EQ(b.r.wheel_y[0] - b.r.wheel_y[1], b.s.robot.track_width_m);
}

TEST(RobotBuilder, HipStopsAtTheModelsRangeAndClosuresPerLeg) {
  Built b;
  const auto& robot = b.s.robot;
  int stops = 0;
  for (const auto& c : b.r.constraints) {
    const auto* stop = dynamic_cast<const btMultiBodyJointLimitConstraint*>(c.get());
    if (!stop) continue;
    ++stops;
    EXPECT_DOUBLE_EQ(stop->getLowerBound(), robot.hip_angle_min_rad);
    EXPECT_DOUBLE_EQ(stop->getUpperBound(), robot.hip_angle_max_rad);
  }
  EXPECT_EQ(stops, 2);
  EXPECT_EQ(b.r.constraints.size(), 6u);  // a knee and a coupler closure and a stop per leg
  for (int s = 0; s < 2; ++s) {
    EXPECT_NE(b.r.knee_closure[s], nullptr);
    EXPECT_NE(b.r.coupler_closure[s], nullptr);
  }
  // The spring's reference: the knee angle of the fully extended leg.
  EXPECT_DOUBLE_EQ(b.r.psi_ext, b.kin.pose(robot.hip_angle_max_rad).knee_angle_rad);
  EXPECT_EQ(std::abs(b.r.psi_sign), 1.0);
}

TEST(RobotBuilder, CollidersCarryTheFrictionsAndIgnoreEachOther) {
  Built b;
  // Body, then per leg thigh, shank, wheel, coupler.
  ASSERT_EQ(b.r.colliders.size(), 9u);
  EXPECT_EQ(b.r.base_collider, b.r.colliders[0].get());
  EXPECT_DOUBLE_EQ(b.r.base_collider->getFriction(), b.s.sim.geometry.body_friction);
  for (int s = 0; s < 2; ++s) {
    ASSERT_NE(b.r.wheel_collider[s], nullptr);
    EXPECT_DOUBLE_EQ(b.r.wheel_collider[s]->getFriction(), b.s.robot.wheel_friction_coefficient);
    EXPECT_EQ(b.r.mb->getLinkCollider(wheel_link(s)), b.r.wheel_collider[s]);
  }
  for (const auto& c : b.r.colliders) {
    const btBroadphaseProxy* proxy = c->getBroadphaseHandle();
    ASSERT_NE(proxy, nullptr);
    EXPECT_EQ(proxy->m_collisionFilterGroup, kRobotGroup);
    EXPECT_EQ(proxy->m_collisionFilterMask & kRobotGroup, 0);
  }
}

TEST(RobotBuilder, WorldHasTheGroundAndOneBoxPerObstacle) {
  Built flat;
  ASSERT_EQ(flat.r.statics.size(), 1u);
  EXPECT_DOUBLE_EQ(flat.r.statics[0]->getFriction(), flat.s.world.ground_friction);
  EXPECT_DOUBLE_EQ(flat.r.world->getGravity().z(), -flat.s.robot.gravity_m_s2);
  EXPECT_EQ(flat.r.world->getSolverInfo().m_numIterations, flat.s.sim.solver_iterations);
  Built step("step_10cm");
  ASSERT_FALSE(step.s.world.obstacles.empty());
  ASSERT_EQ(step.r.statics.size(), 1 + step.s.world.obstacles.size());
  for (std::size_t i = 0; i < step.s.world.obstacles.size(); ++i) {
    const Obstacle& o = step.s.world.obstacles[i];
    const btVector3 c = step.r.statics[i + 1]->getWorldTransform().getOrigin();
    for (int k = 0; k < 3; ++k) EXPECT_NEAR(c[k], o.center_m[k], 1e-12);
    EXPECT_DOUBLE_EQ(step.r.statics[i + 1]->getFriction(), o.friction);
  }
}

}  // namespace
}  // namespace ascento::sim::detail
