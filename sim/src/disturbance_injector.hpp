// Applies the queued force, impulse and payload disturbances to the robot, one physics substep
// at a time: what the disturbance queue says is active, turned into forces on the body and mass
// on its payload link. No Bullet: the robot is reached through DisturbanceTarget. Internal to
// sim/src. No allocation, no exceptions.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstdint>

#include "disturbance_queue.hpp"

namespace ascento::sim::detail {

// What the injector acts on: the body of the robot (SimCore: the Bullet multibody's base and
// its payload link; tests: a recorder).
class DisturbanceTarget {
 public:
  // A force (N, world frame) at the body's CoM plus the torque (N m, world frame) of applying
  // it away from the CoM; for one physics substep.
  virtual void add_body_force(const Eigen::Vector3d& force_w, const Eigen::Vector3d& torque_w) = 0;
  // A compact mass `mass_kg` with own inertia `inertia_kg_m2` on each axis at `offset_b` (m,
  // body axes, from the body's CoM), until remove_payload().
  virtual void place_payload(double mass_kg, double inertia_kg_m2,
                             const Eigen::Vector3d& offset_b) = 0;
  virtual void remove_payload() = 0;
  // A static box of `size_m` (full extents) centred at `centre_w`, turned by `yaw_rad` about
  // W z, into the world for good (rays and contacts see it from the next substep).
  virtual void place_obstacle(const Eigen::Vector3d& centre_w, const Eigen::Vector3d& size_m,
                              double yaw_rad) = 0;

 protected:
  ~DisturbanceTarget() = default;
};

class DisturbanceInjector {
 public:
  // The entries; SimCore queues into it and reads the sensor and command faults from it.
  DisturbanceQueue& queue() noexcept { return queue_; }
  const DisturbanceQueue& queue() const noexcept { return queue_; }

  // One physics substep of length dt_sub_s starting at sim time t_ns, in queue order:
  // an IMPULSE (vector, N s) is given as the force vector / dt_sub_s over the first substep at
  // or after its start, once; a FORCE (vector, N) acts while it is active; a PAYLOAD is placed
  // when it becomes active and removed when a timed one ends (its slot is then freed). Forces
  // act at point_body_m: `body_to_world` (rotation) and `com_b` (body CoM, m) give the torque.
  // Returns the kind bits (1 << kind) of the disturbances that acted.
  std::uint32_t apply(std::int64_t t_ns, const Eigen::Matrix3d& body_to_world,
                      const Eigen::Vector3d& com_b, double dt_sub_s,
                      DisturbanceTarget& target) noexcept;

  // Sum of the forces applied since begin_step() (N, world frame), for the step's ground truth.
  void begin_step() noexcept { force_sum_.setZero(); }
  const Eigen::Vector3d& force_sum() const noexcept { return force_sum_; }
  // The payload placed now (kg, 0 if none).
  double payload_kg() const noexcept { return payload_kg_; }

 private:
  DisturbanceQueue queue_;
  Eigen::Vector3d force_sum_ = Eigen::Vector3d::Zero();
  double payload_kg_ = 0;
};

}  // namespace ascento::sim::detail
