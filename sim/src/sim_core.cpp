#include "ascento/sim/sim_core.hpp"

#include <BulletCollision/CollisionShapes/btBoxShape.h>
#include <BulletCollision/CollisionShapes/btCompoundShape.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>

#include "ascento/sim/actuators.hpp"
#include "disturbance_injector.hpp"
#include "robot_builder.hpp"
#include "sensor_models.hpp"
#include "sim_core_test_access.hpp"

namespace ascento::sim {
namespace {

using namespace detail;  // NOLINT: the robot's link indices and Bullet conversions
constexpr int kCommandHistory = DisturbanceQueue::kCommandHistory;

using Kind = data::DisturbanceKind;
// GroundTruth.active_disturbances has one bit per kind; sensor faults are kept per sensor.
constexpr std::uint32_t kind_bit(Kind k) { return 1u << data::to_underlying(k); }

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

// The disturbance injector's forces and payload, on the multibody's base and payload link.
class MultibodyTarget final : public DisturbanceTarget {
 public:
  explicit MultibodyTarget(BulletRobot& r) : r_(r), mb_(*r.mb) {}
  void place_obstacle(const Eigen::Vector3d& centre_w, const Eigen::Vector3d& size_m,
                      double yaw_rad) override {
    // Like build_world's obstacles: one static box, kept with the world's statics.
    r_.shapes.push_back(std::make_unique<btBoxShape>(bt(0.5 * size_m)));
    r_.shapes.back()->setMargin(0.002);
    btTransform tr;
    tr.setIdentity();
    tr.setOrigin(bt(centre_w));
    tr.setRotation(btQuaternion(btVector3(0, 0, 1), yaw_rad));
    auto obj = std::make_unique<btCollisionObject>();
    obj->setCollisionShape(r_.shapes.back().get());
    obj->setWorldTransform(tr);
    obj->setFriction(r_.statics.front()->getFriction());
    obj->setRestitution(0);
    r_.world->addCollisionObject(obj.get(), btBroadphaseProxy::StaticFilter,
                                 btBroadphaseProxy::AllFilter ^ btBroadphaseProxy::StaticFilter);
    r_.statics.push_back(std::move(obj));
  }
  void add_body_force(const Eigen::Vector3d& f, const Eigen::Vector3d& torque) override {
    mb_.addBaseForce(bt(f));
    mb_.addBaseTorque(bt(torque));
  }
  void place_payload(double mass_kg, double inertia, const Eigen::Vector3d& offset_b) override {
    mb_.getLink(kPayloadLink).m_mass = mass_kg;
    mb_.getLink(kPayloadLink).m_inertiaLocal = btVector3(inertia, inertia, inertia);
    mb_.getLink(kPayloadLink).m_eVector = bt(offset_b);
  }
  void remove_payload() override {
    mb_.getLink(kPayloadLink).m_mass = kNoPayloadMassKg;
    mb_.getLink(kPayloadLink).m_inertiaLocal =
        btVector3(kNoPayloadInertia, kNoPayloadInertia, kNoPayloadInertia);
  }

 private:
  BulletRobot& r_;
  btMultiBody& mb_;
};

// The ToF rays in the Bullet world, ignoring the robot's own colliders.
class WorldRays final : public RayCaster {
 public:
  explicit WorldRays(btCollisionWorld& world) : world_(world) {}
  double cast(const Eigen::Vector3d& from, const Eigen::Vector3d& to) const override {
    btCollisionWorld::ClosestRayResultCallback cb(bt(from), bt(to));
    cb.m_collisionFilterGroup = btBroadphaseProxy::DefaultFilter;
    cb.m_collisionFilterMask = btBroadphaseProxy::AllFilter ^ kRobotGroup;
    world_.rayTest(bt(from), bt(to), cb);
    return cb.hasHit() ? cb.m_closestHitFraction : -1.0;
  }

 private:
  btCollisionWorld& world_;
};

}  // namespace

// The built robot (BulletRobot: the Bullet objects and the geometry) and its stepping state.
struct SimCore::Impl : BulletRobot {
  model::RobotParams robot;
  SimConfig cfg;
  WorldConfig world_cfg;
  model::LegKinematics kin;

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

  // Disturbances and sensors.
  DisturbanceInjector dist;
  std::uint32_t step_active = 0;
  SensorModels sensors;
  std::array<double, 2> slip_speed{};
  data::GroundTruth gt;
  ContactSet contact_set;
  std::uint32_t seq = 0;

  // Scratch for Bullet calls that take arrays (kept to avoid allocation in the step).
  btAlignedObjectArray<btQuaternion> scratch_q;
  btAlignedObjectArray<btVector3> scratch_v;
  std::array<btVector3, kNumLinks + 1> link_omega{}, link_vel{};

  // The simulated robot is robot.yaml's with the configuration's model error (neutral: the same).
  Impl(const model::RobotParams& r, const SimConfig& c, const WorldConfig& w, std::uint64_t seed)
      : robot(with_model_error(r, c.model_error)),
        cfg(c.with_model_error()),
        world_cfg(w),
        kin(model::make_leg_kinematics(robot)),
        sensors(cfg, robot.gravity_m_s2, seed) {}

  // ---- construction
  void place(const InitialState& init);
  void settle(double seconds, const data::ActuatorTargets& hold);

  // ---- stepping
  void substep(const data::ActuatorTargets& cmd);
  void update_closure_targets();
  void apply_drive_torques(const data::ActuatorTargets& cmd);
  void apply_rolling_resistance();
  void update_sensors(bool new_step);
  void update_ground_truth();
  Eigen::Vector3d update_pose(data::GroundTruth& g) const;
  void update_contacts();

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

void SimCore::Impl::apply_drive_torques(const data::ActuatorTargets& cmd) {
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
}

// Rolling resistance: the tyre's normal force acts ahead of the contact point by
// rolling_resistance_m, a torque against the rolling direction from the ground. It is applied
// as an external torque on the wheel, smoothed through zero speed: Bullet's own rolling
// friction is a Coulomb constraint that locks a wheel at standstill, which a tyre does not.
void SimCore::Impl::apply_rolling_resistance() {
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

void SimCore::Impl::substep(const data::ActuatorTargets& cmd) {
  update_closure_targets();
  apply_drive_torques(cmd);
  apply_rolling_resistance();
  MultibodyTarget target(*this);
  step_active |= dist.apply(t_ns, base_rot(), com_b, dt_sub, target);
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

// Pose, twist and the tilt angles of the body's reference point; returns the heading (W).
Eigen::Vector3d SimCore::Impl::update_pose(data::GroundTruth& g) const {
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
  return fwd;
}

// Which parts touch anything (within 1 mm), from the collision manifolds of the last substep.
void SimCore::Impl::update_contacts() {
  ContactSet cs;
  const int nm = dispatcher->getNumManifolds();
  for (int i = 0; i < nm; ++i) {
    const btPersistentManifold* m = dispatcher->getManifoldByIndexInternal(i);
    bool touching = false;
    for (int k = 0; k < m->getNumContacts(); ++k) {
      if (m->getContactPoint(k).getDistance() < 1e-3) touching = true;
    }
    if (!touching) continue;
    // statics[0] is the floor; every other static object is an obstacle of the world.
    for (std::size_t k = 1; k < statics.size(); ++k)
      if (m->getBody0() == statics[k].get() || m->getBody1() == statics[k].get())
        cs.obstacle = true;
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
}

void SimCore::Impl::update_ground_truth() {
  data::GroundTruth& g = gt;
  g.header.stamp_ns = t_ns;
  g.header.seq = seq;
  const Eigen::Vector3d fwd = update_pose(g);
  mb->compTreeLinkVelocities(link_omega.data(), link_vel.data());
  Eigen::Vector3d axle = Eigen::Vector3d::Zero(), axle_v = Eigen::Vector3d::Zero();
  update_contacts();
  const ContactSet& cs = contact_set;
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
  g.obstacle_contact = cs.obstacle;
  lowest_highest(g.lowest_point_z_m, g.highest_point_z_m);
  const Eigen::Vector3d fmean = dist.force_sum() / substeps;
  for (int i = 0; i < 3; ++i) g.external_force_n[i] = fmean[i];
  g.payload_kg = dist.payload_kg();
  g.active_disturbances = step_active;
  g.linkage_closure_error_m = std::max(closure_error(0), closure_error(1));
}

void SimCore::Impl::update_sensors(bool new_step) {
  // Sensor faults active at this sample time.
  const DisturbanceQueue::SensorFaults faults = dist.queue().sensor_faults(t_ns, control_dt_ns);
  step_active |= faults.active_kinds;
  TrueState x;
  x.t_ns = t_ns;
  x.seq = seq;
  x.step = steps;
  x.body_to_world = base_rot();
  x.com_velocity_w = eig(mb->getBaseVel());
  x.omega_w = eig(mb->getBaseOmega());
  x.com_b = com_b;
  x.ref_point_w = ref_point_world();
  for (int s = 0; s < 2; ++s) {
    x.wheel_angle_rad[s] = mb->getJointPos(wheel_link(s));
    x.hip_angle_rad[s] = hip_q(s);
    x.hip_velocity_rad_s[s] = hip_qd(s);
    x.hip_torque_nm[s] = hip_tau[s];
    x.wheel_torque_nm[s] = wheel_tau[s];
  }
  x.applied = applied;
  sensors.update(x, faults, new_step, WorldRays(*world));
}

// ------------------------------------------------------------------------------------------

SimCore::SimCore(const model::RobotParams& robot, const SimConfig& sim, const WorldConfig& world,
                 const InitialState& initial, std::uint64_t seed)
    : impl_(std::make_unique<Impl>(robot, sim, world, seed)) {
  Impl& m = *impl_;
  const SimConfig& cfg = m.cfg;
  m.substeps = cfg.substeps();
  m.dt_sub = cfg.physics_dt();
  m.hip_lag_gain = m.dt_sub / (cfg.hip_drive.torque_time_constant_s + m.dt_sub);
  m.wheel_lag_gain = m.dt_sub / (cfg.wheel_drive.torque_time_constant_s + m.dt_sub);
  m.control_dt_ns = std::llround(1e9 / cfg.control_rate_hz);
  m.scratch_q.resize(kNumLinks + 1);
  m.scratch_v.resize(kNumLinks + 1);
  build_world(m, m.robot, cfg, world, m.dt_sub);
  build_robot(m, m.robot, cfg, m.kin);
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

SimCore::~SimCore() = default;  // BulletRobot takes its objects out of the world

void SimCore::step(const data::ActuatorTargets& cmd) noexcept {
  Impl& m = *impl_;
  m.history[m.history_count % kCommandHistory] = cmd;
  ++m.history_count;
  // Command faults active at this step decide what the drives execute.
  const DisturbanceQueue::CommandFaults faults = m.dist.queue().command_faults(m.t_ns);
  const bool drop = faults.drop;
  // A delay disturbance adds to the model error's actuator latency (ground truth flags only it).
  const int delay = faults.delay_steps + m.cfg.model_error.actuator_delay_steps;
  m.step_active = 0;
  if (drop) {
    m.step_active |= kind_bit(Kind::kCommandDrop);  // the drives keep the last command
  } else if (delay > 0) {
    if (faults.delay_steps > 0) m.step_active |= kind_bit(Kind::kCommandDelay);
    if (m.history_count > static_cast<std::uint64_t>(delay)) {
      m.applied = m.history[(m.history_count - 1 - delay) % kCommandHistory];
    }
  } else {
    m.applied = cmd;
  }
  m.dist.begin_step();
  for (int i = 0; i < m.substeps; ++i) {
    m.substep(m.applied);
    m.t_ns += m.control_dt_ns / m.substeps;
  }
  m.dist.queue().expire(m.t_ns);
  ++m.steps;
  ++m.seq;
  m.t_ns = static_cast<std::int64_t>(m.steps) * m.control_dt_ns;
  m.update_sensors(true);
  m.update_ground_truth();
}

std::int64_t SimCore::time_ns() const noexcept { return impl_->t_ns; }
std::uint64_t SimCore::step_count() const noexcept { return impl_->steps; }
const data::Imu& SimCore::imu() const noexcept { return impl_->sensors.imu(); }
const data::WheelState& SimCore::wheel_state() const noexcept { return impl_->sensors.wheel(); }
const data::HipState& SimCore::hip_state() const noexcept { return impl_->sensors.hip(); }
const data::Tof& SimCore::tof() const noexcept { return impl_->sensors.tof(); }
bool SimCore::tof_due() const noexcept { return impl_->sensors.tof_due(impl_->steps); }
const data::GroundTruth& SimCore::ground_truth() const noexcept { return impl_->gt; }
const model::LegKinematics& SimCore::kinematics() const noexcept { return impl_->kin; }
const model::RobotParams& SimCore::robot() const noexcept { return impl_->robot; }
const SimConfig& SimCore::config() const noexcept { return impl_->cfg; }

bool SimCore::sensor_available(data::Sensor sensor) const noexcept {
  return impl_->dist.queue().sensor_available(sensor, impl_->t_ns);
}

bool SimCore::apply_disturbance(const data::Disturbance& d) noexcept {
  return impl_->dist.queue().add(d);
}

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
    fnv_d(h, m.sensors.gyro_bias()[i]);
    fnv_d(h, m.sensors.accel_bias()[i]);
    fnv_d(h, m.sensors.imu().angular_velocity_rad_s[i]);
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
