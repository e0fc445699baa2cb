#include "robot_builder.hpp"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>

namespace ascento::sim::detail {
namespace {

// Links and joints of the multibody with their masses and inertias, added to the world.
void set_up_links(BulletRobot& r, const model::RobotParams& robot, const SimConfig& sim) {
  const auto& l = robot.linkage;
  const double thick = sim.geometry.link_thickness_m;
  r.mb = std::make_unique<btMultiBody>(kNumLinks, robot.body_mass_kg, bt(robot.body_inertia_kg_m2),
                                       sim.fixed_base, false);
  btMultiBody& mb = *r.mb;
  mb.setLinearDamping(0);
  mb.setAngularDamping(0);
  mb.setMaxCoordinateVelocity(1000);
  mb.setCanSleep(false);
  mb.setHasSelfCollision(false);
  mb.setUseGyroTerm(true);

  const btQuaternion no_rot(0, 0, 0, 1);
  const btVector3 axis_y(0, 1, 0);
  auto rod_inertia = [&](double m, double len) {
    const double across = m * (len * len + thick * thick) / 12.0;
    return btVector3(m * thick * thick / 6.0, across, across);  // along x, about y, about z
  };
  const double shank_total = l.shank_length_m + l.shank_extension_m;        // C to W
  const double shank_com = 0.5 * (l.shank_length_m - l.shank_extension_m);  // from B along W
  const Eigen::Vector3d& com_b = r.com_b;
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d hip_b(0, r.leg_y[s], 0);
    const Eigen::Vector3d pivot_b(l.coupler_pivot_x_m, r.leg_y[s], l.coupler_pivot_z_m);
    // Thigh: A to B, CoM at its middle; frame x along the bar (B - A) at q.
    mb.setupRevolute(thigh_link(s), robot.thigh_mass_kg,
                     rod_inertia(robot.thigh_mass_kg, l.thigh_length_m), -1, no_rot, axis_y,
                     bt(hip_b - com_b), btVector3(0.5 * l.thigh_length_m, 0, 0), true);
    // Shank: pivots on the knee B; frame x along B -> W (knee angle psi from the thigh).
    mb.setupRevolute(shank_link(s), robot.shank_mass_kg,
                     rod_inertia(robot.shank_mass_kg, shank_total), thigh_link(s), no_rot, axis_y,
                     btVector3(0.5 * l.thigh_length_m, 0, 0), btVector3(shank_com, 0, 0), true);
    // Wheel: axle at W, the assembly centred outboard at the wheel's y.
    mb.setupRevolute(wheel_link(s), robot.wheel_mass_kg,
                     btVector3(robot.wheel_tilt_inertia_kg_m2, robot.wheel_spin_inertia_kg_m2,
                               robot.wheel_tilt_inertia_kg_m2),
                     shank_link(s), no_rot, axis_y, btVector3(l.shank_length_m - shank_com, 0, 0),
                     btVector3(0, r.wheel_y[s] - r.leg_y[s], 0), true);
    // Coupler: D to C on the body pivot.
    mb.setupRevolute(coupler_link(s), robot.coupler_mass_kg,
                     rod_inertia(robot.coupler_mass_kg, l.coupler_length_m), -1, no_rot, axis_y,
                     bt(pivot_b - com_b), btVector3(0.5 * l.coupler_length_m, 0, 0), true);
  }
  // Payload: a point mass fixed to the body, massless until a payload disturbance places it.
  mb.setupFixed(kPayloadLink, kNoPayloadMassKg,
                btVector3(kNoPayloadInertia, kNoPayloadInertia, kNoPayloadInertia), -1, no_rot,
                btVector3(0, 0, 0), btVector3(0, 0, 0), true);
  mb.finalizeMultiDof();
  r.world->addMultiBody(r.mb.get());
}

// The body's compound box (box and bumpers, in the base's CoM frame), the bars' boxes and the
// tyres, as colliders of the robot's group that do not collide with each other.
void add_colliders(BulletRobot& r, const model::RobotParams& robot, const SimConfig& sim) {
  const auto& l = robot.linkage;
  const auto& g = sim.geometry;
  const double thick = g.link_thickness_m;
  const int mask = btBroadphaseProxy::AllFilter ^ kRobotGroup;
  auto add_collider = [&](int link, btCollisionShape* shape, double friction) {
    auto col = std::make_unique<btMultiBodyLinkCollider>(r.mb.get(), link);
    col->setCollisionShape(shape);
    col->setFriction(friction);
    col->setRestitution(0);
    r.world->addCollisionObject(col.get(), kRobotGroup, mask);
    if (link < 0) {
      r.mb->setBaseCollider(col.get());
    } else {
      r.mb->getLink(link).m_collider = col.get();
    }
    btMultiBodyLinkCollider* raw = col.get();
    r.colliders.push_back(std::move(col));
    return raw;
  };

  // Body: a box around its centre, in the CoM frame of the base.
  {
    auto box = std::make_unique<btBoxShape>(bt(0.5 * g.body_box_size_m));
    box->setMargin(0.002);
    auto compound = std::make_unique<btCompoundShape>();
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(bt(g.body_box_center_m - r.com_b));
    compound->addChildShape(tr, box.get());
    r.shapes.push_back(std::move(box));
    for (const SimGeometry::Box& b : g.bumpers) {
      auto bumper = std::make_unique<btBoxShape>(bt(0.5 * b.size_m));
      bumper->setMargin(0.002);
      tr.setOrigin(bt(b.center_m - r.com_b));
      compound->addChildShape(tr, bumper.get());
      r.shapes.push_back(std::move(bumper));
    }
    r.base_collider = add_collider(-1, compound.get(), g.body_friction);
    r.shapes.push_back(std::move(compound));
  }
  auto bar = [&](double len) {
    auto b = std::make_unique<btBoxShape>(btVector3(0.5 * len, 0.5 * thick, 0.5 * thick));
    b->setMargin(0.002);
    btCollisionShape* raw = b.get();
    r.shapes.push_back(std::move(b));
    return raw;
  };
  // Tyre: a cylinder about y whose collision margin rounds its edges into a tyre profile of
  // radius tyre_edge_radius, so the rolling contact is a single point at the tread's centre line
  // (a sharp cylinder puts it on an edge) while the wheel still lies flat on its side.
  auto tyre = std::make_unique<btCylinderShape>(
      btVector3(robot.wheel_radius_m, r.wheel_half_width, robot.wheel_radius_m));
  tyre->setMargin(g.tyre_edge_radius_m);
  btCollisionShape* tyre_raw = tyre.get();
  r.shapes.push_back(std::move(tyre));
  btCollisionShape* thigh_shape = bar(l.thigh_length_m);
  btCollisionShape* shank_shape = bar(l.shank_length_m + l.shank_extension_m);
  btCollisionShape* coupler_shape = bar(l.coupler_length_m);
  for (int s = 0; s < 2; ++s) {
    add_collider(thigh_link(s), thigh_shape, g.body_friction);
    add_collider(shank_link(s), shank_shape, g.body_friction);
    r.wheel_collider[s] = add_collider(wheel_link(s), tyre_raw, robot.wheel_friction_coefficient);
    add_collider(coupler_link(s), coupler_shape, g.body_friction);
  }
}

// Loop closures (knee and coupler angle coupled to the hip) and the hip's mechanical stops.
void add_closures_and_stops(BulletRobot& r, const model::RobotParams& robot) {
  for (int s = 0; s < 2; ++s) {
    auto knee =
        std::make_unique<JointCouplingConstraint>(r.mb.get(), thigh_link(s), shank_link(s), 50.0);
    auto coupler =
        std::make_unique<JointCouplingConstraint>(r.mb.get(), thigh_link(s), coupler_link(s), 50.0);
    r.knee_closure[s] = knee.get();
    r.coupler_closure[s] = coupler.get();
    r.world->addMultiBodyConstraint(knee.get());
    r.world->addMultiBodyConstraint(coupler.get());
    r.constraints.push_back(std::move(knee));
    r.constraints.push_back(std::move(coupler));
    auto stop = std::make_unique<btMultiBodyJointLimitConstraint>(
        r.mb.get(), thigh_link(s), robot.hip_angle_min_rad, robot.hip_angle_max_rad);
    stop->setMaxAppliedImpulse(50.0);
    r.world->addMultiBodyConstraint(stop.get());
    r.constraints.push_back(std::move(stop));
  }
}

}  // namespace

ReservedSolver::ReservedSolver() {
  constexpr int kRows = 1024;
  constexpr int kJacobian = 1 << 16;
  for (auto* a :
       {&m_multiBodyNonContactConstraints, &m_multiBodyNormalContactConstraints,
        &m_multiBodyFrictionContactConstraints, &m_multiBodyTorsionalFrictionContactConstraints,
        &m_multiBodySpinningFrictionContactConstraints}) {
    a->reserve(kRows);
  }
  m_data.m_jacobians.reserve(kJacobian);
  m_data.m_deltaVelocitiesUnitImpulse.reserve(kJacobian);
  m_data.m_deltaVelocities.reserve(kJacobian);
  m_tmpSolverContactConstraintPool.reserve(kRows);
  m_tmpSolverNonContactConstraintPool.reserve(kRows);
  m_tmpSolverContactFrictionConstraintPool.reserve(kRows);
  m_tmpSolverBodyPool.reserve(64);
}

BulletRobot::~BulletRobot() {
  if (!world) return;
  for (auto& c : constraints) world->removeMultiBodyConstraint(c.get());
  for (auto& c : colliders) world->removeCollisionObject(c.get());
  if (mb) world->removeMultiBody(mb.get());
  for (auto& s : statics) world->removeCollisionObject(s.get());
}

void build_world(BulletRobot& r, const model::RobotParams& robot, const SimConfig& sim,
                 const WorldConfig& world_cfg, double dt_sub_s) {
  r.collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  r.dispatcher = std::make_unique<btCollisionDispatcher>(r.collision_config.get());
  r.broadphase = std::make_unique<btDbvtBroadphase>();
  r.solver = std::make_unique<ReservedSolver>();
  r.world = std::make_unique<btMultiBodyDynamicsWorld>(r.dispatcher.get(), r.broadphase.get(),
                                                       r.solver.get(), r.collision_config.get());
  r.world->setGravity(btVector3(0, 0, -robot.gravity_m_s2));
  btContactSolverInfo& info = r.world->getSolverInfo();
  info.m_numIterations = sim.solver_iterations;
  info.m_timeStep = dt_sub_s;
  // Stop iterating once the impulses have converged (squared residual, N^2 s^2).
  info.m_leastSquaresResidualThreshold = 1e-12;

  auto add_static = [&](btCollisionShape* shape, const btTransform& tr, double friction) {
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape);
    obj->setWorldTransform(tr);
    obj->setFriction(friction);
    obj->setRestitution(0);
    r.world->addCollisionObject(obj.get(), btBroadphaseProxy::StaticFilter,
                                btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    r.statics.push_back(std::move(obj));
  };

  r.shapes.push_back(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0));
  btTransform id;
  id.setIdentity();
  add_static(r.shapes.back().get(), id, world_cfg.ground_friction);

  for (const Obstacle& o : world_cfg.obstacles) {
    r.shapes.push_back(std::make_unique<btBoxShape>(bt(0.5 * o.size_m)));
    r.shapes.back()->setMargin(0.002);
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(bt(o.center_m));
    btQuaternion q(btVector3(0, 0, 1), o.yaw_rad);
    q *= btQuaternion(btVector3(0, 1, 0), o.pitch_rad);
    tr.setRotation(q);
    add_static(r.shapes.back().get(), tr, o.friction);
  }
}

void build_robot(BulletRobot& r, const model::RobotParams& robot, const SimConfig& sim,
                 const model::LegKinematics& kin) {
  const auto& g = sim.geometry;
  r.com_b = robot.body_com_m;
  r.leg_y = {g.leg_plane_y_m, -g.leg_plane_y_m};
  r.wheel_y = {0.5 * robot.track_width_m, -0.5 * robot.track_width_m};
  r.wheel_half_width = 0.5 * g.wheel_width_m;
  set_up_links(r, robot, sim);
  add_colliders(r, robot, sim);
  add_closures_and_stops(r, robot);
  // Knee angle at full extension and the sign of flexion, as the model defines the spring.
  r.psi_ext = kin.pose(robot.hip_angle_max_rad).knee_angle_rad;
  r.psi_sign = wrap(kin.pose(robot.hip_angle_min_rad).knee_angle_rad - r.psi_ext) >= 0 ? 1.0 : -1.0;
}

}  // namespace ascento::sim::detail
