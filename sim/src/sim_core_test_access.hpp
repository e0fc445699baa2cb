// Hooks into SimCore for test rigs and benchmarks only (sim/test, sim/bench): they change what
// the physics does or step it outside the control protocol, so they are not part of SimCore's
// interface. Production code (the node, tools) has no use for them.
#pragma once

#include <Eigen/Core>

#include "ascento/sim/sim_core.hpp"

namespace ascento::sim {

class SimCoreTestAccess {
 public:
  // One physics substep (drives, closure, disturbances, Bullet) with the last applied command;
  // no sensors, no ground truth, step_count() unchanged (benchmarks of the bare physics).
  static void step_physics_only(SimCore& core) noexcept;
  // An extra force (N, world frame) on the wheel centre of `side` (0 left, 1 right), applied at
  // every physics substep until changed (test rigs: loading a wheel).
  static void set_wheel_test_force(SimCore& core, int side,
                                   const Eigen::Vector3d& force_world_n) noexcept;
};

}  // namespace ascento::sim
