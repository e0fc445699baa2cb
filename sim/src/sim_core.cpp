#include "ascento/sim/sim_core.hpp"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>
#include <BulletCollision/CollisionShapes/btCylinderShape.h>
#include <BulletCollision/CollisionShapes/btStaticPlaneShape.h>
#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyJointLimitConstraint.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

#include "ascento/sim/actuators.hpp"
#include "ascento/sim/rng.hpp"
#include "closure_constraint.hpp"
#include "disturbance_queue.hpp"
#include "sim_core_test_access.hpp"

namespace ascento::sim {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr int kNumLinks = 9;  // per leg: thigh, shank, wheel, coupler; then the payload
constexpr int kPayloadLink = 8;
constexpr int kCommandHistory = detail::DisturbanceQueue::kCommandHistory;
constexpr int kMaxVelocityWindow = 64;
// Collision filter group of every robot part, so that the ToF rays ignore the robot itself.
constexpr int kRobotGroup = 0x40;

constexpr int thigh_link(int s) { return 4 * s; }
constexpr int shank_link(int s) { return 4 * s + 1; }
constexpr int wheel_link(int s) { return 4 * s + 2; }
constexpr int coupler_link(int s) { return 4 * s + 3; }

using Kind = data::DisturbanceKind;
using data::Sensor;
// GroundTruth.active_disturbances has one bit per kind; sensor faults are kept per sensor.
constexpr std::uint32_t kind_bit(Kind k) { return 1u << data::to_underlying(k); }
constexpr std::size_t sensor_index(Sensor s) { return data::to_underlying(s); }

double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

btVector3 bt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

// Direction (in the leg's x-z plane) of a bar at joint angle a about +y from +x.
Eigen::Vector2d bar_dir(double a) { return {std::cos(a), -std::sin(a)}; }
// Joint angle about +y of the direction d (x, z).
double bar_angle(const Eigen::Vector2d& d) { return std::atan2(-d.y(), d.x()); }

void fnv(std::uint64_t& h, const void* p, std::size_t n) {
  const auto* b = static_cast<const unsigned char*>(p);
  for (std::size_t i = 0; i < n; ++i) {
    h ^= b[i];
    h *= 0x100000001b3ull;
  }
}
void fnv_d(std::uint64_t& h, double v) { fnv(h, &v, sizeof v); }

// The multibody solver grows its row and Jacobian arrays whenever a step has more contacts than
// any before; reserving them up front keeps the step path free of allocations.
class ReservedSolver : public btMultiBodyConstraintSolver {
 public:
  ReservedSolver() {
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
};

}  // namespace

struct SimCore::Impl {
  model::RobotParams robot;
  SimConfig cfg;
  WorldConfig world_cfg;
  model::LegKinematics kin;
  double psi_ext = 0, psi_sign = 1;  // knee angle at full extension, flexion sign

  // Bullet objects, in construction order (destroyed in reverse).
  std::unique_ptr<btDefaultCollisionConfiguration> collision_config;
  std::unique_ptr<btCollisionDispatcher> dispatcher;
  std::unique_ptr<btDbvtBroadphase> broadphase;
  std::unique_ptr<ReservedSolver> solver;
  std::unique_ptr<btMultiBodyDynamicsWorld> world;
  std::vector<std::unique_ptr<btCollisionShape>> shapes;
  std::vector<std::unique_ptr<btCollisionObject>> statics;
  std::unique_ptr<btMultiBody> mb;
  std::vector<std::unique_ptr<btMultiBodyLinkCollider>> colliders;
  std::vector<std::unique_ptr<btMultiBodyConstraint>> constraints;
  std::array<detail::JointCouplingConstraint*, 2> knee_closure{};
  std::array<detail::JointCouplingConstraint*, 2> coupler_closure{};
  btMultiBodyLinkCollider* base_collider = nullptr;
  std::array<btMultiBodyLinkCollider*, 2> wheel_collider{};

  // Geometry (body frame B).
  Eigen::Vector3d com_b = Eigen::Vector3d::Zero();  // body CoM
  std::array<double, 2> leg_y{};                    // leg plane y per side
  std::array<double, 2> wheel_y{};                  // wheel centre y per side
  double wheel_half_width = 0;

  // Time and commands.
  std::int64_t t_ns = 0;
  std::uint64_t steps = 0;
  std::int64_t control_dt_ns = 1000000;
  int substeps = 4;
  double dt_sub = 0.00025;
  std::array<data::ActuatorTargets, kCommandHistory> history{};
  std::uint64_t history_count = 0;
  data::ActuatorTargets applied{};  // the command the drives execute

  // Drive outputs of the last substep.
  std::array<double, 2> hip_tau{}, wheel_tau{}, spring_tau{};
  std::array<double, 2> wheel_normal_n{};  // ground normal force on each tyre, last substep
  std::array<double, 2> rolling_tau{};
  std::array<double, 2> hip_speed_used{}, wheel_speed_used{};
  double hip_lag_gain = 1, wheel_lag_gain = 1;  // per physics step, from the time constants
  std::array<Eigen::Vector3d, 2> wheel_test_force{Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero()};

  // Disturbances.
  detail::DisturbanceQueue dist;
  Eigen::Vector3d step_force_sum = Eigen::Vector3d::Zero();
  std::uint32_t step_active = 0;
  double payload_kg = 0;

  // Sensors.
  Rng rng;
  Eigen::Vector3d gyro_bias = Eigen::Vector3d::Zero(), accel_bias = Eigen::Vector3d::Zero();
  Eigen::Vector3d imu_vel_prev = Eigen::Vector3d::Zero();
  bool imu_dropout_prev = false;
  std::array<std::array<double, kMaxVelocityWindow + 1>, 2> enc_hist{};
  std::array<double, 2> wheel_prev_center_fwd{};
  std::array<double, 2> wheel_prev_abs_angle{};
  std::array<double, 2> slip_speed{};
  int tof_every = 10;
  data::Imu imu;
  data::WheelState wheel;
  data::HipState hip;
  data::Tof tof;
  data::GroundTruth gt;
  ContactSet contact_set;
  std::uint32_t seq = 0;

  // Scratch for Bullet calls that take arrays (kept to avoid allocation in the step).
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  std::array<btVector3, kNumLinks + 1> link_omega{}, link_vel{};

  Impl(const model::RobotParams& r, const SimConfig& c, const WorldConfig& w)
      : robot(r), cfg(c), world_cfg(w), kin(model::make_leg_kinematics(r)) {}

  // ---- construction
  void build_world();
  void build_robot();
  void place(const InitialState& init);
  void settle(double seconds, const data::ActuatorTargets& hold);

  // ---- stepping
  void substep(const data::ActuatorTargets& cmd);
  void update_closure_targets();
  void apply_disturbance_forces(double t);
  void update_sensors(bool new_step);
  void update_ground_truth();
  static bool active(const data::Disturbance& d, std::int64_t t) {
    return detail::DisturbanceQueue::active(d, t);
  }

  // ---- geometry helpers
  double hip_q(int s) const { return mb->getJointPos(thigh_link(s)); }
  double hip_qd(int s) const { return mb->getJointVel(thigh_link(s)); }
  Eigen::Matrix3d base_rot() const {
    const btQuaternion q = mb->getWorldToBaseRot().inverse();
    const btMatrix3x3 m(q);
    Eigen::Matrix3d r;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) r(i, j) = m[i][j];
    return r;
  }
  Eigen::Vector3d ref_point_world() const { return eig(mb->getBasePos()) - base_rot() * com_b; }
  Eigen::Vector3d link_pos(int link) const {
    return eig(mb->getLinkCollider(link)->getWorldTransform().getOrigin());
  }
  void lowest_highest(double& lo, double& hi) const;
  double closure_error(int s) const;
};

// ------------------------------------------------------------------------------------------
// Construction

void SimCore::Impl::build_world() {
  collision_config = std::make_unique<btDefaultCollisionConfiguration>();
  dispatcher = std::make_unique<btCollisionDispatcher>(collision_config.get());
  broadphase = std::make_unique<btDbvtBroadphase>();
  solver = std::make_unique<ReservedSolver>();
  world = std::make_unique<btMultiBodyDynamicsWorld>(dispatcher.get(), broadphase.get(),
                                                     solver.get(), collision_config.get());
  world->setGravity(btVector3(0, 0, -robot.gravity_m_s2));
  btContactSolverInfo& info = world->getSolverInfo();
  info.m_numIterations = cfg.solver_iterations;
  info.m_timeStep = dt_sub;
  // Stop iterating once the impulses have converged (squared residual, N^2 s^2).
  info.m_leastSquaresResidualThreshold = 1e-12;

  auto add_static = [&](btCollisionShape* shape, const btTransform& tr, double friction) {
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(shape);
    obj->setWorldTransform(tr);
    obj->setFriction(friction);
    obj->setRestitution(0);
    world->addCollisionObject(obj.get(), btBroadphaseProxy::StaticFilter,
                              btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    statics.push_back(std::move(obj));
  };

  shapes.push_back(std::make_unique<btStaticPlaneShape>(btVector3(0, 0, 1), 0));
  btTransform id;
  id.setIdentity();
  add_static(shapes.back().get(), id, world_cfg.ground_friction);

  for (const Obstacle& o : world_cfg.obstacles) {
    shapes.push_back(std::make_unique<btBoxShape>(bt(0.5 * o.size_m)));
    shapes.back()->setMargin(0.002);
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(bt(o.center_m));
    btQuaternion q(btVector3(0, 0, 1), o.yaw_rad);
    q *= btQuaternion(btVector3(0, 1, 0), o.pitch_rad);
    tr.setRotation(q);
    add_static(shapes.back().get(), tr, o.friction);
  }
}

void SimCore::Impl::build_robot() {
  const auto& l = robot.linkage;
  const auto& g = cfg.geometry;
  com_b = robot.body_com_m;
  leg_y = {g.leg_plane_y_m, -g.leg_plane_y_m};
  wheel_y = {0.5 * robot.track_width_m, -0.5 * robot.track_width_m};
  wheel_half_width = 0.5 * g.wheel_width_m;
  const double thick = g.link_thickness_m;

  mb = std::make_unique<btMultiBody>(kNumLinks, robot.body_mass_kg, bt(robot.body_inertia_kg_m2),
                                     cfg.fixed_base, false);
  mb->setLinearDamping(0);
  mb->setAngularDamping(0);
  mb->setMaxCoordinateVelocity(1000);
  mb->setCanSleep(false);
  mb->setHasSelfCollision(false);
  mb->setUseGyroTerm(true);

  const btQuaternion no_rot(0, 0, 0, 1);
  const btVector3 axis_y(0, 1, 0);
  auto rod_inertia = [&](double m, double len) {
    const double across = m * (len * len + thick * thick) / 12.0;
    return btVector3(m * thick * thick / 6.0, across, across);  // along x, about y, about z
  };
  const double shank_total = l.shank_length_m + l.shank_extension_m;        // C to W
  const double shank_com = 0.5 * (l.shank_length_m - l.shank_extension_m);  // from B along W
  for (int s = 0; s < 2; ++s) {
    const Eigen::Vector3d hip_b(0, leg_y[s], 0);
    const Eigen::Vector3d pivot_b(l.coupler_pivot_x_m, leg_y[s], l.coupler_pivot_z_m);
    // Thigh: A to B, CoM at its middle; frame x along the bar (B - A) at q.
    mb->setupRevolute(thigh_link(s), robot.thigh_mass_kg,
                      rod_inertia(robot.thigh_mass_kg, l.thigh_length_m), -1, no_rot, axis_y,
                      bt(hip_b - com_b), btVector3(0.5 * l.thigh_length_m, 0, 0), true);
    // Shank: pivots on the knee B; frame x along B -> W (knee angle psi from the thigh).
    mb->setupRevolute(shank_link(s), robot.shank_mass_kg,
                      rod_inertia(robot.shank_mass_kg, shank_total), thigh_link(s), no_rot, axis_y,
                      btVector3(0.5 * l.thigh_length_m, 0, 0), btVector3(shank_com, 0, 0), true);
    // Wheel: axle at W, the assembly centred outboard at the wheel's y.
    mb->setupRevolute(wheel_link(s), robot.wheel_mass_kg,
                      btVector3(robot.wheel_tilt_inertia_kg_m2, robot.wheel_spin_inertia_kg_m2,
                                robot.wheel_tilt_inertia_kg_m2),
                      shank_link(s), no_rot, axis_y, btVector3(l.shank_length_m - shank_com, 0, 0),
                      btVector3(0, wheel_y[s] - leg_y[s], 0), true);
    // Coupler: D to C on the body pivot.
    mb->setupRevolute(coupler_link(s), robot.coupler_mass_kg,
                      rod_inertia(robot.coupler_mass_kg, l.coupler_length_m), -1, no_rot, axis_y,
                      bt(pivot_b - com_b), btVector3(0.5 * l.coupler_length_m, 0, 0), true);
  }
  // Payload: a point mass fixed to the body, massless until a payload disturbance places it.
  mb->setupFixed(kPayloadLink, 1e-6, btVector3(1e-9, 1e-9, 1e-9), -1, no_rot, btVector3(0, 0, 0),
                 btVector3(0, 0, 0), true);
  mb->finalizeMultiDof();
  world->addMultiBody(mb.get());

  const int mask = btBroadphaseProxy::AllFilter ^ kRobotGroup;
  auto add_collider = [&](int link, btCollisionShape* shape, double friction) {
    auto col = std::make_unique<btMultiBodyLinkCollider>(mb.get(), link);
    col->setCollisionShape(shape);
    col->setFriction(friction);
    col->setRestitution(0);
    world->addCollisionObject(col.get(), kRobotGroup, mask);
    if (link < 0) {
      mb->setBaseCollider(col.get());
    } else {
      mb->getLink(link).m_collider = col.get();
    }
    btMultiBodyLinkCollider* raw = col.get();
    colliders.push_back(std::move(col));
    return raw;
  };

  // Body: a box around its centre, in the CoM frame of the base.
  {
    auto box = std::make_unique<btBoxShape>(bt(0.5 * g.body_box_size_m));
    box->setMargin(0.002);
    auto compound = std::make_unique<btCompoundShape>();
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(bt(g.body_box_center_m - com_b));
    compound->addChildShape(tr, box.get());
    shapes.push_back(std::move(box));
    for (const SimGeometry::Box& b : g.bumpers) {
      auto bumper = std::make_unique<btBoxShape>(bt(0.5 * b.size_m));
      bumper->setMargin(0.002);
      tr.setOrigin(bt(b.center_m - com_b));
      compound->addChildShape(tr, bumper.get());
      shapes.push_back(std::move(bumper));
    }
    base_collider = add_collider(-1, compound.get(), g.body_friction);
    shapes.push_back(std::move(compound));
  }
  auto bar = [&](double len) {
    auto b = std::make_unique<btBoxShape>(btVector3(0.5 * len, 0.5 * thick, 0.5 * thick));
    b->setMargin(0.002);
    btCollisionShape* raw = b.get();
    shapes.push_back(std::move(b));
    return raw;
  };
  // Tyre: a cylinder about y whose collision margin rounds its edges into a tyre profile of
  // radius tyre_edge_radius, so the rolling contact is a single point at the tread's centre line
  // (a sharp cylinder puts it on an edge) while the wheel still lies flat on its side.
  auto tyre = std::make_unique<btCylinderShape>(
      btVector3(robot.wheel_radius_m, wheel_half_width, robot.wheel_radius_m));
  tyre->setMargin(g.tyre_edge_radius_m);
  btCollisionShape* tyre_raw = tyre.get();
  shapes.push_back(std::move(tyre));
  btCollisionShape* thigh_shape = bar(l.thigh_length_m);
  btCollisionShape* shank_shape = bar(shank_total);
  btCollisionShape* coupler_shape = bar(l.coupler_length_m);
  for (int s = 0; s < 2; ++s) {
    add_collider(thigh_link(s), thigh_shape, g.body_friction);
    add_collider(shank_link(s), shank_shape, g.body_friction);
    wheel_collider[s] = add_collider(wheel_link(s), tyre_raw, robot.wheel_friction_coefficient);
    add_collider(coupler_link(s), coupler_shape, g.body_friction);
  }

  // Loop closures and the hip's mechanical stops.
  for (int s = 0; s < 2; ++s) {
    auto knee = std::make_unique<detail::JointCouplingConstraint>(mb.get(), thigh_link(s),
                                                                  shank_link(s), 50.0);
    auto coupler = std::make_unique<detail::JointCouplingConstraint>(mb.get(), thigh_link(s),
                                                                     coupler_link(s), 50.0);
    knee_closure[s] = knee.get();
    coupler_closure[s] = coupler.get();
    world->addMultiBodyConstraint(knee.get());
    world->addMultiBodyConstraint(coupler.get());
    constraints.push_back(std::move(knee));
    constraints.push_back(std::move(coupler));
    auto stop = std::make_unique<btMultiBodyJointLimitConstraint>(
        mb.get(), thigh_link(s), robot.hip_angle_min_rad, robot.hip_angle_max_rad);
    stop->setMaxAppliedImpulse(50.0);
    world->addMultiBodyConstraint(stop.get());
    constraints.push_back(std::move(stop));
  }

  // Knee angle at full extension and the sign of flexion, as the model defines the spring.
  psi_ext = kin.pose(robot.hip_angle_max_rad).knee_angle_rad;
  psi_sign = wrap(kin.pose(robot.hip_angle_min_rad).knee_angle_rad - psi_ext) >= 0 ? 1.0 : -1.0;
}

// Positions every joint on the closure for hip angle q, the body at the given pose, and moves
// the robot so that its lowest point is `drop` above the ground.
void SimCore::Impl::place(const InitialState& init) {
  double q = init.has_hip_angle ? init.hip_angle_rad : kin.hip_angle_for_height(init.height_m);
  q = std::clamp(q, robot.hip_angle_min_rad, robot.hip_angle_max_rad);
  const model::LegPose p = kin.pose(q);
  if (!p.valid) throw std::invalid_argument("initial hip angle: the linkage does not close");
  const double psi = p.knee_angle_rad;
  const double phi = bar_angle(p.coupler_c - p.pivot_d);
  for (int s = 0; s < 2; ++s) {
    mb->setJointPos(thigh_link(s), q);
    mb->setJointPos(shank_link(s), psi);
    mb->setJointPos(coupler_link(s), phi);
    mb->setJointPos(wheel_link(s), 0);
    for (int link : {thigh_link(s), shank_link(s), coupler_link(s), wheel_link(s)}) {
      mb->setJointVel(link, 0);
    }
  }
  btQuaternion rot(btVector3(0, 0, 1), init.yaw_rad);
  rot *= btQuaternion(btVector3(0, 1, 0), init.pitch_rad);
  rot *= btQuaternion(btVector3(1, 0, 0), init.roll_rad);
  btTransform tr;
  tr.setIdentity();
  tr.setRotation(rot);
  tr.setOrigin(btVector3(init.position_xy_m.x(), init.position_xy_m.y(), 1.0));
  mb->setBaseWorldTransform(tr);
  mb->setBaseVel(btVector3(0, 0, 0));
  mb->setBaseOmega(btVector3(0, 0, 0));
  mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);
  double lo = 0, hi = 0;
  lowest_highest(lo, hi);
  const double lift =
      init.kind == InitialKind::kFree ? init.drop_height_m : std::max(0.0, init.drop_height_m);
  tr.setOrigin(tr.getOrigin() + btVector3(0, 0, lift - lo));
  mb->setBaseWorldTransform(tr);
  if (init.kind == InitialKind::kStanding && init.velocity_m_s != 0) {
    const Eigen::Vector3d fwd(std::cos(init.yaw_rad), std::sin(init.yaw_rad), 0);
    mb->setBaseVel(bt(init.velocity_m_s * fwd));
    for (int s = 0; s < 2; ++s) {
      mb->setJointVel(wheel_link(s), init.velocity_m_s / robot.wheel_radius_m);
    }
  }
  mb->updateCollisionObjectWorldTransforms(scratch_q, scratch_v);
  update_closure_targets();
}

void SimCore::Impl::settle(double seconds, const data::ActuatorTargets& hold) {
  const long n = std::lround(seconds / dt_sub);
  for (long i = 0; i < n; ++i) substep(hold);
}

// ------------------------------------------------------------------------------------------
// Stepping

void SimCore::Impl::update_closure_targets() {
  constexpr double kDq = 1e-6;
  for (int s = 0; s < 2; ++s) {
    // Outside the hip range (pressing into a stop) the closure is evaluated at the stop, where
    // the chain is known to close.
    const double q =
        std::clamp(hip_q(s), robot.hip_angle_min_rad + kDq, robot.hip_angle_max_rad - kDq);
    const model::LegPose p0 = kin.pose(q), pm = kin.pose(q - kDq), pp = kin.pose(q + kDq);
    if (!p0.valid || !pm.valid || !pp.valid) continue;
    const double psi_slope = wrap(pp.knee_angle_rad - pm.knee_angle_rad) / (2 * kDq);
    const double phi0 = bar_angle(p0.coupler_c - p0.pivot_d);
    const double phi_slope =
        wrap(bar_angle(pp.coupler_c - pp.pivot_d) - bar_angle(pm.coupler_c - pm.pivot_d)) /
        (2 * kDq);
    // Targets continuous with the simulated angles (no 2 pi jumps).
    const double psi_now = mb->getJointPos(shank_link(s));
    const double phi_now = mb->getJointPos(coupler_link(s));
    const double psi_t = psi_now + wrap(p0.knee_angle_rad - psi_now) + psi_slope * (hip_q(s) - q);
    const double phi_t = phi_now + wrap(phi0 - phi_now) + phi_slope * (hip_q(s) - q);
    knee_closure[s]->set_target(psi_t, psi_slope, cfg.linkage_erp);
    coupler_closure[s]->set_target(phi_t, phi_slope, cfg.linkage_erp);
  }
}

void SimCore::Impl::apply_disturbance_forces(double t_s) {
  const std::int64_t t = static_cast<std::int64_t>(std::llround(t_s * 1e9));
  const Eigen::Matrix3d R = base_rot();
  for (auto& slot : dist.slots()) {
    if (!slot.used) continue;
    const data::Disturbance& d = slot.d;
    const Eigen::Vector3d v(d.vector[0], d.vector[1], d.vector[2]);
    const Eigen::Vector3d p(d.point_body_m[0], d.point_body_m[1], d.point_body_m[2]);
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    if (d.kind == Kind::kImpulse) {
      if (t >= d.start_ns && !slot.applied) {
        f = v / dt_sub;
        slot.applied = true;
        step_active |= kind_bit(d.kind);
      }
    } else if (d.kind == Kind::kForce) {
      if (active(d, t)) {
        f = v;
        step_active |= kind_bit(d.kind);
      }
    } else if (d.kind == Kind::kPayload) {
      const bool on = active(d, t);
      if (on && !slot.applied) {
        const double i = 1e-4 * d.magnitude;  // a compact mass: small own inertia
        mb->getLink(kPayloadLink).m_mass = d.magnitude;
        mb->getLink(kPayloadLink).m_inertiaLocal = btVector3(i, i, i);
        mb->getLink(kPayloadLink).m_eVector = bt(p - com_b);
        payload_kg = d.magnitude;
        slot.applied = true;
      } else if (!on && slot.applied && d.duration_ns > 0) {
        mb->getLink(kPayloadLink).m_mass = 1e-6;
        mb->getLink(kPayloadLink).m_inertiaLocal = btVector3(1e-9, 1e-9, 1e-9);
        payload_kg = 0;
        slot.used = false;
      }
      if (on) step_active |= kind_bit(d.kind);
    }
    if (f.squaredNorm() > 0) {
      mb->addBaseForce(bt(f));
      mb->addBaseTorque(bt((R * (p - com_b)).cross(f)));
      step_force_sum += f;
    }
  }
}

void SimCore::Impl::substep(const data::ActuatorTargets& cmd) {
  update_closure_targets();
  for (int s = 0; s < 2; ++s) {
    const double q = hip_q(s), qd = hip_qd(s);
    // The drive delivers its demand through a first-order lag (torque bandwidth); the envelope
    // is applied again to what it delivers, so a lagging torque never exceeds it.
    const double hip_demand = hip_drive_torque(cmd, s, q, qd, cfg.hip_drive, robot.hip_motor);
    hip_tau[s] = limit_motor_torque(hip_tau[s] + hip_lag_gain * (hip_demand - hip_tau[s]), qd,
                                    robot.hip_motor);
    hip_speed_used[s] = qd;
    const double wd = mb->getJointVel(wheel_link(s));
    wheel_speed_used[s] = wd;
    const double wheel_demand = wheel_drive_torque(cmd, s, wd, robot.wheel_motor);
    wheel_tau[s] = limit_motor_torque(wheel_tau[s] + wheel_lag_gain * (wheel_demand - wheel_tau[s]),
                                      wd, robot.wheel_motor);
    const double psi = mb->getJointPos(shank_link(s));
    const double flex = psi_sign * wrap(psi - psi_ext);
    const double knee_extend =
        robot.knee_spring.preload_nm + robot.knee_spring.stiffness_nm_rad * flex;
    spring_tau[s] = knee_extend;
    mb->addJointTorque(thigh_link(s), hip_tau[s]);
    mb->addJointTorque(wheel_link(s), wheel_tau[s]);
    mb->addJointTorque(shank_link(s), -psi_sign * knee_extend);
    if (wheel_test_force[s].squaredNorm() > 0) {
      mb->addLinkForce(wheel_link(s), bt(wheel_test_force[s]));
    }
  }
  // Rolling resistance: the tyre's normal force acts ahead of the contact point by
  // rolling_resistance_m, a torque against the rolling direction from the ground. It is applied
  // as an external torque on the wheel, smoothed through zero speed: Bullet's own rolling
  // friction is a Coulomb constraint that locks a wheel at standstill, which a tyre does not.
  {
    const Eigen::Matrix3d R = base_rot();
    const Eigen::Vector3d axle = R.col(1);
    const double body_rate = eig(mb->getBaseOmega()).dot(axle);
    for (int s = 0; s < 2; ++s) {
      const double spin =
          body_rate + hip_qd(s) + mb->getJointVel(shank_link(s)) + mb->getJointVel(wheel_link(s));
      const double v_roll = spin * robot.wheel_radius_m;
      rolling_tau[s] = -robot.wheel_rolling_resistance_m * wheel_normal_n[s] *
                       std::tanh(v_roll / cfg.rolling_resistance_smooth_m_s);
      if (rolling_tau[s] != 0) mb->addLinkTorque(wheel_link(s), bt(rolling_tau[s] * axle));
    }
  }
  apply_disturbance_forces(static_cast<double>(t_ns) * 1e-9);
  world->stepSimulation(dt_sub, 0, dt_sub);
  // Normal forces of this substep, for the next one's rolling resistance.
  wheel_normal_n = {0.0, 0.0};
  const int nm = dispatcher->getNumManifolds();
  for (int i = 0; i < nm; ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    for (int s = 0; s < 2; ++s) {
      if (m->getBody0() != wheel_collider[s] && m->getBody1() != wheel_collider[s]) continue;
      for (int k = 0; k < m->getNumContacts(); ++k) {
        wheel_normal_n[s] += m->getContactPoint(k).getAppliedImpulse() / dt_sub;
      }
    }
  }
}

void SimCore::Impl::lowest_highest(double& lo, double& hi) const {
  lo = 1e9;
  hi = -1e9;
  auto box_extent = [&](const btTransform& tr, const btVector3& half) {
    for (int i = 0; i < 8; ++i) {
      const btVector3 c((i & 1 ? 1 : -1) * half.x(), (i & 2 ? 1 : -1) * half.y(),
                        (i & 4 ? 1 : -1) * half.z());
      const double z = (tr * c).z();
      lo = std::min(lo, z);
      hi = std::max(hi, z);
    }
  };
  {
    const auto* compound = static_cast<const btCompoundShape*>(base_collider->getCollisionShape());
    for (int i = 0; i < compound->getNumChildShapes(); ++i) {
      const auto* box = static_cast<const btBoxShape*>(compound->getChildShape(i));
      box_extent(base_collider->getWorldTransform() * compound->getChildTransform(i),
                 box->getHalfExtentsWithMargin());
    }
  }
  for (int s = 0; s < 2; ++s) {
    for (int link : {thigh_link(s), shank_link(s), coupler_link(s)}) {
      const auto* c = mb->getLinkCollider(link);
      box_extent(
          c->getWorldTransform(),
          static_cast<const btBoxShape*>(c->getCollisionShape())->getHalfExtentsWithMargin());
    }
    // Tyre: a disc of radius r and half-width w about the axle direction a: its vertical extent
    // is r * sqrt(1 - a_z^2) + w * |a_z| (edge rounding neglected, < 1 mm error).
    const btTransform& tr = wheel_collider[s]->getWorldTransform();
    const double az = tr.getBasis().getColumn(1).z();
    const double ext = robot.wheel_radius_m * std::sqrt(std::max(0.0, 1 - az * az)) +
                       wheel_half_width * std::abs(az);
    lo = std::min(lo, tr.getOrigin().z() - ext);
    hi = std::max(hi, tr.getOrigin().z() + ext);
  }
}

double SimCore::Impl::closure_error(int s) const {
  const auto& l = robot.linkage;
  const double q = hip_q(s);
  const double psi = mb->getJointPos(shank_link(s));
  const double phi = mb->getJointPos(coupler_link(s));
  const Eigen::Vector2d b = l.thigh_length_m * bar_dir(q);
  const Eigen::Vector2d c_shank = b - l.shank_extension_m * bar_dir(q + psi);
  const Eigen::Vector2d c_coupler =
      Eigen::Vector2d(l.coupler_pivot_x_m, l.coupler_pivot_z_m) + l.coupler_length_m * bar_dir(phi);
  return (c_shank - c_coupler).norm();
}

void SimCore::Impl::update_ground_truth() {
  data::GroundTruth& g = gt;
  g.header.stamp_ns = t_ns;
  g.header.seq = seq;
  const Eigen::Matrix3d R = base_rot();
  const Eigen::Vector3d ref = ref_point_world();
  const Eigen::Vector3d omega = eig(mb->getBaseOmega());
  const Eigen::Vector3d v_com = eig(mb->getBaseVel());
  const Eigen::Vector3d v_ref = v_com + omega.cross(R * (-com_b));
  const btQuaternion qb = mb->getWorldToBaseRot().inverse();
  for (int i = 0; i < 3; ++i) {
    g.position_m[i] = ref[i];
    g.linear_velocity_m_s[i] = v_ref[i];
    g.angular_velocity_rad_s[i] = omega[i];
  }
  g.orientation_xyzw = {qb.x(), qb.y(), qb.z(), qb.w()};

  // Heading from the wheel axle (body y), which stays horizontal in every posture but sideways;
  // there the body x axis gives it.
  const Eigen::Vector3d zw = Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d xb = R.col(0), yb = R.col(1), zb = R.col(2);
  Eigen::Vector3d fwd = yb.cross(zw);
  if (fwd.norm() < 0.2) fwd = Eigen::Vector3d(xb.x(), xb.y(), 0);
  if (fwd.norm() < 1e-9) fwd = Eigen::Vector3d::UnitX();
  fwd.normalize();
  const Eigen::Vector3d lat = zw.cross(fwd);  // horizontal, to the robot's left
  g.gamma_rad = std::atan2(fwd.y(), fwd.x());
  g.theta_rad = std::atan2(zb.dot(fwd), zb.dot(zw));
  g.theta_dot_rad_s = omega.dot(lat);
  g.roll_rad = std::atan2(yb.dot(zw), yb.dot(lat));
  g.omega_rad_s = omega.dot(zw);

  mb->compTreeLinkVelocities(link_omega.data(), link_vel.data());
  Eigen::Vector3d axle = Eigen::Vector3d::Zero(), axle_v = Eigen::Vector3d::Zero();
  ContactSet cs;
  const int nm = dispatcher->getNumManifolds();
  for (int i = 0; i < nm; ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    bool touching = false;
    for (int k = 0; k < m->getNumContacts(); ++k) {
      if (m->getContactPoint(k).getDistance() < 1e-3) touching = true;
    }
    if (!touching) continue;
    for (const btCollisionObject* o : {m->getBody0(), m->getBody1()}) {
      if (o == base_collider) {
        cs.body = true;
        continue;
      }
      for (int s = 0; s < 2; ++s) {
        if (o == mb->getLinkCollider(thigh_link(s))) cs.thigh[s] = true;
        if (o == mb->getLinkCollider(shank_link(s))) cs.shank[s] = true;
        if (o == mb->getLinkCollider(coupler_link(s))) cs.coupler[s] = true;
        if (o == wheel_collider[s]) cs.wheel[s] = true;
      }
    }
  }
  contact_set = cs;
  const bool any_contact[2] = {cs.wheel[0], cs.wheel[1]};
  const bool body_contact = cs.body || cs.legs();
  const double r = robot.wheel_radius_m;
  for (int s = 0; s < 2; ++s) {
    const btTransform& tr = wheel_collider[s]->getWorldTransform();
    const Eigen::Vector3d c = eig(tr.getOrigin());
    Eigen::Matrix3d Rw;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) Rw(i, j) = tr.getBasis()[i][j];
    const Eigen::Vector3d vw = Rw * eig(link_vel[wheel_link(s) + 1]);
    const Eigen::Vector3d ww = Rw * eig(link_omega[wheel_link(s) + 1]);
    axle += 0.5 * c;
    axle_v += 0.5 * vw;
    g.hip_position_rad[s] = hip_q(s);
    g.wheel_velocity_rad_s[s] = mb->getJointVel(wheel_link(s));
    g.wheel_contact[s] = any_contact[s];
    // Slip: horizontal velocity of the tread point under the axle.
    const Eigen::Vector3d vc = vw + ww.cross(Eigen::Vector3d(0, 0, -r));
    slip_speed[s] = any_contact[s] ? Eigen::Vector2d(vc.x(), vc.y()).norm() : 0.0;
  }
  for (int i = 0; i < 3; ++i) g.axle_midpoint_m[i] = axle[i];
  g.v_m_s = axle_v.dot(fwd);
  g.h_m = 0.5 * (kin.height(hip_q(0)) + kin.height(hip_q(1)));
  g.body_contact = body_contact;
  lowest_highest(g.lowest_point_z_m, g.highest_point_z_m);
  const Eigen::Vector3d fmean = step_force_sum / substeps;
  for (int i = 0; i < 3; ++i) g.external_force_n[i] = fmean[i];
  g.payload_kg = payload_kg;
  g.active_disturbances = step_active;
  g.linkage_closure_error_m = std::max(closure_error(0), closure_error(1));
}

void SimCore::Impl::update_sensors(bool new_step) {
  // Sensor faults active at this sample time.
  const detail::DisturbanceQueue::SensorFaults faults = dist.sensor_faults(t_ns);
  step_active |= faults.active_kinds;
  const auto& extra_noise = faults.extra_noise;
  const auto& bias_vec = faults.bias_vector;
  const auto& bias_mag = faults.bias_magnitude;
  const bool imu_dropped = faults.imu_dropped;
  const double dt = 1e-9 * static_cast<double>(control_dt_ns);
  const Eigen::Matrix3d R = base_rot();

  // IMU: gyro and specific force at the sensor's mounting point, body frame.
  {
    const Eigen::Vector3d omega = eig(mb->getBaseOmega());
    const Eigen::Vector3d r_imu = R * (cfg.imu.position_body_m - com_b);
    const Eigen::Vector3d v_imu = eig(mb->getBaseVel()) + omega.cross(r_imu);
    const Eigen::Vector3d acc =
        new_step ? Eigen::Vector3d((v_imu - imu_vel_prev) / dt) : Eigen::Vector3d::Zero();
    imu_vel_prev = v_imu;
    const Eigen::Vector3d f = R.transpose() * (acc + Eigen::Vector3d(0, 0, robot.gravity_m_s2));
    const Eigen::Vector3d w = R.transpose() * omega;
    if (new_step) {
      const double sq = std::sqrt(dt);
      for (int i = 0; i < 3; ++i) {
        gyro_bias[i] += rng.normal(cfg.imu.gyro_bias_walk_rad_s_sqrt_s * sq);
        accel_bias[i] += rng.normal(cfg.imu.accel_bias_walk_m_s2_sqrt_s * sq);
      }
    }
    imu.header.stamp_ns = t_ns;
    imu.header.seq = seq;
    // The first sample after a dropout tells the reader that samples were lost.
    imu.status =
        imu_dropout_prev && !imu_dropped ? data::ImuStatus::kSampleMissed : data::ImuStatus::kOk;
    imu_dropout_prev = imu_dropped;
    for (int i = 0; i < 3; ++i) {
      double g = w[i] + gyro_bias[i] + rng.normal(cfg.imu.gyro_noise_std_rad_s) +
                 bias_vec[sensor_index(Sensor::kImu)][i] +
                 rng.normal(extra_noise[sensor_index(Sensor::kImu)]);
      double a = f[i] + accel_bias[i] + rng.normal(cfg.imu.accel_noise_std_m_s2) +
                 bias_mag[sensor_index(Sensor::kImu)] +
                 rng.normal(extra_noise[sensor_index(Sensor::kImu)]);
      if (std::abs(g) > cfg.imu.gyro_range_rad_s) {
        g = std::copysign(cfg.imu.gyro_range_rad_s, g);
        imu.status |= data::ImuStatus::kGyroSaturated;
      }
      if (std::abs(a) > cfg.imu.accel_range_m_s2) {
        a = std::copysign(cfg.imu.accel_range_m_s2, a);
        imu.status |= data::ImuStatus::kAccelSaturated;
      }
      imu.angular_velocity_rad_s[i] = g;
      imu.linear_acceleration_m_s2[i] = a;
    }
    imu.temperature_c = cfg.imu.temperature_c;
    imu.sample_counter = static_cast<std::uint32_t>(steps);
  }

  // Wheel encoders: quantised angle, velocity from the quantised angle over a window.
  {
    const double res = 2 * kPi / cfg.wheel_encoder.counts_per_rev;
    const int win = cfg.wheel_encoder.velocity_window_steps;
    wheel.header.stamp_ns = t_ns;
    wheel.header.seq = seq;
    for (int s = 0; s < 2; ++s) {
      const double angle = mb->getJointPos(wheel_link(s));
      const double quant = std::floor(angle / res) * res;
      auto& h = enc_hist[s];
      if (!new_step) h.fill(quant);
      for (int i = win; i > 0; --i) h[i] = h[i - 1];
      h[0] = quant;
      const double vel = (h[0] - h[win]) / (win * dt);
      const double n = extra_noise[sensor_index(Sensor::kWheel)];
      wheel.position_rad[s] = quant + rng.normal(n);
      wheel.velocity_rad_s[s] = vel + bias_vec[sensor_index(Sensor::kWheel)][s] + rng.normal(n);
      wheel.torque_nm[s] = wheel_tau[s] + rng.normal(cfg.wheel_encoder.torque_noise_std_nm);
      wheel.bus_voltage_v[s] = cfg.wheel_encoder.bus_voltage_v;
      const bool enabled = applied.wheel_mode != data::WheelMode::kDisabled;
      wheel.drive_state[s] = enabled ? data::DriveState::kEnabled : data::DriveState::kDisabled;
      wheel.statusword[s] = enabled ? 0x0037 : 0x0040;
      wheel.error_code[s] = 0;
    }
  }

  // Hip actuators.
  {
    const double res = 2 * kPi / cfg.hip_sensor.counts_per_rev;
    hip.header.stamp_ns = t_ns;
    hip.header.seq = seq;
    for (int s = 0; s < 2; ++s) {
      const double n = extra_noise[sensor_index(Sensor::kHip)];
      hip.position_rad[s] = std::round(hip_q(s) / res) * res +
                            bias_vec[sensor_index(Sensor::kHip)][s] + rng.normal(n);
      hip.velocity_rad_s[s] =
          hip_qd(s) + rng.normal(cfg.hip_sensor.velocity_noise_std_rad_s) + rng.normal(n);
      hip.torque_nm[s] =
          hip_tau[s] + rng.normal(cfg.hip_sensor.torque_noise_std_nm) + rng.normal(n);
      hip.temperature_c[s] = cfg.hip_sensor.temperature_c;
      hip.error_code[s] = 0;
      // HipState.mode is the integer of the mode executed; an unknown commanded mode acts as
      // DISABLED (actuators.hpp).
      hip.mode[s] = data::to_underlying(applied.hip_mode[s] <= data::HipMode::kDamping
                                            ? applied.hip_mode[s]
                                            : data::HipMode::kDisabled);
      hip.drive_state[s] = hip.mode[s] == data::to_underlying(data::HipMode::kDisabled)
                               ? data::DriveState::kDisabled
                               : data::DriveState::kEnabled;
    }
  }

  // ToF: ray casts at the sensor's rate, ignoring the robot's own parts.
  if (steps % static_cast<std::uint64_t>(tof_every) == 0) {
    tof.header.stamp_ns = t_ns;
    tof.header.seq = static_cast<std::uint32_t>(steps / tof_every);
    tof.num_sensors = static_cast<std::uint8_t>(cfg.tof.sensors.size());
    tof.valid_mask = 0;
    const Eigen::Vector3d ref = ref_point_world();
    for (std::size_t i = 0; i < cfg.tof.sensors.size(); ++i) {
      const auto& sc = cfg.tof.sensors[i];
      const Eigen::Vector3d from = ref + R * sc.position_body_m;
      const Eigen::Vector3d to = from + R * sc.direction_body * cfg.tof.max_range_m;
      btCollisionWorld::ClosestRayResultCallback cb(bt(from), bt(to));
      cb.m_collisionFilterGroup = btBroadphaseProxy::DefaultFilter;
      cb.m_collisionFilterMask = btBroadphaseProxy::AllFilter ^ kRobotGroup;
      world->rayTest(bt(from), bt(to), cb);
      // Noise is drawn for every sensor every sample so the random sequence does not depend on
      // what the rays hit.
      const double noise =
          rng.normal(cfg.tof.noise_std_m) + rng.normal(extra_noise[sensor_index(Sensor::kTof)]);
      tof.distance_m[i] = 0;
      if (cb.hasHit()) {
        const double d = cb.m_closestHitFraction * cfg.tof.max_range_m + noise +
                         (i < 3 ? bias_vec[sensor_index(Sensor::kTof)][i] : 0.0);
        if (d >= cfg.tof.min_range_m && d <= cfg.tof.max_range_m) {
          tof.distance_m[i] = static_cast<float>(d);
          tof.valid_mask |= static_cast<std::uint8_t>(1u << i);
        }
      }
    }
  }
}

// ------------------------------------------------------------------------------------------

SimCore::SimCore(const model::RobotParams& robot, const SimConfig& sim, const WorldConfig& world,
                 const InitialState& initial, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(robot, sim, world)) {
  Impl& m = *impl_;
  m.substeps = sim.substeps();
  m.dt_sub = sim.physics_dt();
  m.hip_lag_gain = m.dt_sub / (sim.hip_drive.torque_time_constant_s + m.dt_sub);
  m.wheel_lag_gain = m.dt_sub / (sim.wheel_drive.torque_time_constant_s + m.dt_sub);
  m.control_dt_ns = std::llround(1e9 / sim.control_rate_hz);
  m.tof_every = std::max(1, static_cast<int>(std::lround(sim.control_rate_hz / sim.tof.rate_hz)));
  m.rng.reseed(seed);
  for (int i = 0; i < 3; ++i) {
    m.gyro_bias[i] = m.rng.normal(sim.imu.gyro_bias_std_rad_s);
    m.accel_bias[i] = m.rng.normal(sim.imu.accel_bias_std_m_s2);
  }
  m.scratch_q.resize(kNumLinks + 1);
  m.scratch_v.resize(kNumLinks + 1);
  m.build_world();
  m.build_robot();
  m.place(initial);
  if (initial.settle_s > 0) {
    // Resting states settle with the hips holding their angle and the wheels free.
    data::ActuatorTargets hold{};
    const double q = m.hip_q(0);
    hold.hip_mode = {data::HipMode::kPosition, data::HipMode::kPosition};
    hold.hip_position_rad = {q, q};
    m.settle(initial.settle_s, hold);
    for (int s = 0; s < 2; ++s) m.mb->setJointPos(wheel_link(s), 0);
  }
  m.update_ground_truth();
  m.update_sensors(false);
  m.step_active = 0;
}

SimCore::~SimCore() {
  if (!impl_) return;
  Impl& m = *impl_;
  for (auto& c : m.constraints) m.world->removeMultiBodyConstraint(c.get());
  for (auto& c : m.colliders) m.world->removeCollisionObject(c.get());
  m.world->removeMultiBody(m.mb.get());
  for (auto& s : m.statics) m.world->removeCollisionObject(s.get());
}

void SimCore::step(const data::ActuatorTargets& cmd) noexcept {
  Impl& m = *impl_;
  m.history[m.history_count % kCommandHistory] = cmd;
  ++m.history_count;
  // Command faults active at this step decide what the drives execute.
  const detail::DisturbanceQueue::CommandFaults faults = m.dist.command_faults(m.t_ns);
  const bool drop = faults.drop;
  const int delay = faults.delay_steps;
  m.step_active = 0;
  if (drop) {
    m.step_active |= kind_bit(Kind::kCommandDrop);  // the drives keep the last command
  } else if (delay > 0) {
    m.step_active |= kind_bit(Kind::kCommandDelay);
    if (m.history_count > static_cast<std::uint64_t>(delay)) {
      m.applied = m.history[(m.history_count - 1 - delay) % kCommandHistory];
    }
  } else {
    m.applied = cmd;
  }
  m.step_force_sum.setZero();
  for (int i = 0; i < m.substeps; ++i) {
    m.substep(m.applied);
    m.t_ns += m.control_dt_ns / m.substeps;
  }
  m.dist.expire(m.t_ns);
  ++m.steps;
  ++m.seq;
  m.t_ns = static_cast<std::int64_t>(m.steps) * m.control_dt_ns;
  m.update_sensors(true);
  m.update_ground_truth();
}

std::int64_t SimCore::time_ns() const noexcept { return impl_->t_ns; }
std::uint64_t SimCore::step_count() const noexcept { return impl_->steps; }
const data::Imu& SimCore::imu() const noexcept { return impl_->imu; }
const data::WheelState& SimCore::wheel_state() const noexcept { return impl_->wheel; }
const data::HipState& SimCore::hip_state() const noexcept { return impl_->hip; }
const data::Tof& SimCore::tof() const noexcept { return impl_->tof; }
bool SimCore::tof_due() const noexcept {
  return impl_->steps % static_cast<std::uint64_t>(impl_->tof_every) == 0;
}
const data::GroundTruth& SimCore::ground_truth() const noexcept { return impl_->gt; }
const model::LegKinematics& SimCore::kinematics() const noexcept { return impl_->kin; }
const model::RobotParams& SimCore::robot() const noexcept { return impl_->robot; }
const SimConfig& SimCore::config() const noexcept { return impl_->cfg; }

bool SimCore::sensor_available(data::Sensor sensor) const noexcept {
  return impl_->dist.sensor_available(sensor, impl_->t_ns);
}

bool SimCore::apply_disturbance(const data::Disturbance& d) noexcept { return impl_->dist.add(d); }

bool SimCore::state_finite() const noexcept {
  const Impl& m = *impl_;
  const btVector3 p = m.mb->getBasePos(), v = m.mb->getBaseVel(), w = m.mb->getBaseOmega();
  for (int i = 0; i < 3; ++i) {
    if (!std::isfinite(p[i]) || !std::isfinite(v[i]) || !std::isfinite(w[i])) return false;
  }
  for (int i = 0; i < kPayloadLink; ++i) {
    if (!std::isfinite(m.mb->getJointPos(i)) || !std::isfinite(m.mb->getJointVel(i))) {
      return false;
    }
  }
  return true;
}

std::uint64_t SimCore::state_hash() const noexcept {
  const Impl& m = *impl_;
  std::uint64_t h = 0xcbf29ce484222325ull;
  const btVector3 p = m.mb->getBasePos(), v = m.mb->getBaseVel(), w = m.mb->getBaseOmega();
  const btQuaternion q = m.mb->getWorldToBaseRot();
  for (int i = 0; i < 3; ++i) {
    fnv_d(h, p[i]);
    fnv_d(h, v[i]);
    fnv_d(h, w[i]);
  }
  fnv_d(h, q.x());
  fnv_d(h, q.y());
  fnv_d(h, q.z());
  fnv_d(h, q.w());
  for (int i = 0; i < kPayloadLink; ++i) {
    fnv_d(h, m.mb->getJointPos(i));
    fnv_d(h, m.mb->getJointVel(i));
  }
  for (int i = 0; i < 3; ++i) {
    fnv_d(h, m.gyro_bias[i]);
    fnv_d(h, m.accel_bias[i]);
    fnv_d(h, m.imu.angular_velocity_rad_s[i]);
  }
  fnv(h, &m.t_ns, sizeof m.t_ns);
  return h;
}

LegDebug SimCore::leg(int side) const noexcept {
  const Impl& m = *impl_;
  LegDebug d;
  const int s = side == 0 ? 0 : 1;
  d.hip_angle_rad = m.hip_q(s);
  d.hip_velocity_rad_s = m.hip_qd(s);
  d.knee_angle_rad = m.mb->getJointPos(shank_link(s));
  d.wheel_angle_rad = m.mb->getJointPos(wheel_link(s));
  d.wheel_velocity_rad_s = m.mb->getJointVel(wheel_link(s));
  // Wheel centre from Bullet's own link transform, back into the body frame, so that this
  // checks the assembled multibody, not the formulas it was built from.
  const Eigen::Vector3d wc = m.link_pos(wheel_link(s));
  const Eigen::Vector3d in_b = m.base_rot().transpose() * (wc - m.ref_point_world());
  d.wheel_center_xz_m = {in_b.x(), in_b.z()};
  d.wheel_center_world_m = wc;
  d.hip_torque_nm = m.hip_tau[s];
  d.wheel_torque_nm = m.wheel_tau[s];
  d.hip_drive_speed_rad_s = m.hip_speed_used[s];
  d.wheel_drive_speed_rad_s = m.wheel_speed_used[s];
  d.spring_knee_torque_nm = m.spring_tau[s];
  d.closure_error_m = m.closure_error(s);
  d.slip_speed_m_s = m.slip_speed[s];
  return d;
}

const data::ActuatorTargets& SimCore::applied_command() const noexcept { return impl_->applied; }

const ContactSet& SimCore::contacts() const noexcept { return impl_->contact_set; }

// ------------------------------------------------------------------------------------------
// Test access (src/sim_core_test_access.hpp)

void SimCoreTestAccess::step_physics_only(SimCore& core) noexcept {
  SimCore::Impl& m = *core.impl_;
  m.substep(m.applied);
  m.t_ns += m.control_dt_ns / m.substeps;
}

void SimCoreTestAccess::set_wheel_test_force(SimCore& core, int side,
                                             const Eigen::Vector3d& f) noexcept {
  core.impl_->wheel_test_force[side == 0 ? 0 : 1] = f;
}

double SimCore::total_mass() const noexcept {
  const Impl& m = *impl_;
  double sum = m.mb->getBaseMass();
  for (int i = 0; i < kNumLinks; ++i) sum += m.mb->getLinkMass(i);
  return sum;
}

Eigen::Vector3d SimCore::center_of_mass() const noexcept {
  const Impl& m = *impl_;
  Eigen::Vector3d sum = m.mb->getBaseMass() * eig(m.mb->getBasePos());
  for (int i = 0; i < kPayloadLink; ++i) sum += m.mb->getLinkMass(i) * m.link_pos(i);
  const Eigen::Vector3d payload =
      eig(m.mb->getBasePos()) + m.base_rot() * eig(m.mb->getLink(kPayloadLink).m_eVector);
  sum += m.mb->getLinkMass(kPayloadLink) * payload;
  return sum / total_mass();
}

}  // namespace ascento::sim
