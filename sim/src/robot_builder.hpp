// The Bullet side of the simulator: the world (ground plane, obstacles) and the Ascento robot of
// config/robot.yaml as one multibody, built from the model's masses, inertias, linkage and hip
// range. SimCore steps what this builds; tests check it against the model. Internal to sim/src.
//
// Multibody layout: the body is the base; per side s (0 left, 1 right) the links thigh (hip
// joint), shank (knee joint), wheel (axle at W), coupler (body pivot D), then one payload link
// fixed to the body (massless until a payload disturbance places it). Body frame B: x forward,
// y left, z up, origin at the hip axis centre; the base frame is the body's CoM frame.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraintSolver.h>
#include <BulletDynamics/Featherstone/btMultiBodyDynamicsWorld.h>
#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>
#include <btBulletDynamicsCommon.h>

#include <Eigen/Core>

#include <array>
#include <memory>
#include <vector>

#include "ascento/model/leg_kinematics.hpp"
#include "ascento/model/robot_params.hpp"
#include "ascento/sim/config.hpp"
#include "closure_constraint.hpp"

namespace ascento::sim::detail {

constexpr double kPi = 3.14159265358979323846;
constexpr int kNumLinks = 9;  // per leg: thigh, shank, wheel, coupler; then the payload
constexpr int kPayloadLink = 8;
// The payload link while no payload is placed: a negligible mass and inertia (kg, kg m^2).
constexpr double kNoPayloadMassKg = 1e-6;
constexpr double kNoPayloadInertia = 1e-9;
// Collision filter group of every robot part, so that the ToF rays ignore the robot itself.
constexpr int kRobotGroup = 0x40;

constexpr int thigh_link(int s) { return 4 * s; }
constexpr int shank_link(int s) { return 4 * s + 1; }
constexpr int wheel_link(int s) { return 4 * s + 2; }
constexpr int coupler_link(int s) { return 4 * s + 3; }

// Angle wrapped into (-pi, pi].
inline double wrap(double a) {
  while (a > kPi) a -= 2 * kPi;
  while (a <= -kPi) a += 2 * kPi;
  return a;
}

inline btVector3 bt(const Eigen::Vector3d& v) { return {v.x(), v.y(), v.z()}; }
inline Eigen::Vector3d eig(const btVector3& v) { return {v.x(), v.y(), v.z()}; }

// The multibody solver grows its row and Jacobian arrays whenever a step has more contacts than
// any before; reserving them up front keeps the step path free of allocations.
class ReservedSolver : public btMultiBodyConstraintSolver {
 public:
  ReservedSolver();
};

// Everything Bullet holds for one simulated robot in its world, and the geometry derived from
// the model while building it. Owns the Bullet objects; the destructor takes them out of the
// world before they are freed.
struct BulletRobot {
  BulletRobot() = default;
  ~BulletRobot();
  BulletRobot(const BulletRobot&) = delete;
  BulletRobot& operator=(const BulletRobot&) = delete;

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
  std::array<JointCouplingConstraint*, 2> knee_closure{};
  std::array<JointCouplingConstraint*, 2> coupler_closure{};
  btMultiBodyLinkCollider* base_collider = nullptr;
  std::array<btMultiBodyLinkCollider*, 2> wheel_collider{};

  // Geometry (body frame B).
  Eigen::Vector3d com_b = Eigen::Vector3d::Zero();  // body CoM
  std::array<double, 2> leg_y{};                    // leg plane y per side
  std::array<double, 2> wheel_y{};                  // wheel centre y per side
  double wheel_half_width = 0;
  double psi_ext = 0, psi_sign = 1;  // knee angle at full extension, flexion sign
};

// The world: gravity (robot.gravity_m_s2, -z), the solver (sim.solver_iterations at the physics
// step dt_sub_s), the ground plane z = 0 with world.ground_friction and one static box per
// obstacle. Fills collision_config .. world, shapes and statics of `r`.
void build_world(BulletRobot& r, const model::RobotParams& robot, const SimConfig& sim,
                 const WorldConfig& world, double dt_sub_s);

// The robot, into the world build_world made: links with the model's masses and inertias (bars
// as slender rods of sim.geometry.link_thickness_m), colliders, the two closure constraints per
// leg and the hip's mechanical stops at [hip_angle_min_rad, hip_angle_max_rad]. Every joint is
// at angle 0; SimCore places it.
void build_robot(BulletRobot& r, const model::RobotParams& robot, const SimConfig& sim,
                 const model::LegKinematics& kin);

}  // namespace ascento::sim::detail
