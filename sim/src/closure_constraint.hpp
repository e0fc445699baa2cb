// A bilateral joint-space constraint of one multibody: q_follower = target, linearised at the
// current configuration as  qd_follower - slope * qd_leader = -erp * (q_follower - target) / dt.
// The caller updates target and slope = d(target)/d(q_leader) before every physics step, which
// makes it an exact velocity-level form of the holonomic closure q_f = f(q_l) with Baumgarte
// correction of the residual. Used to close each leg's four-bar loop in joint space.
#pragma once

#include <BulletDynamics/Featherstone/btMultiBody.h>
#include <BulletDynamics/Featherstone/btMultiBodyConstraint.h>

namespace ascento::sim::detail {

class JointCouplingConstraint : public btMultiBodyConstraint {
 public:
  JointCouplingConstraint(btMultiBody* body, int leader_link, int follower_link,
                          btScalar max_impulse);

  void set_target(btScalar target, btScalar slope, btScalar erp) {
    target_ = target;
    slope_ = slope;
    erp_ = erp;
  }
  btScalar residual() const;  // q_follower - target (rad)

  void finalizeMultiDof() override;
  int getIslandIdA() const override;
  int getIslandIdB() const override;
  void createConstraintRows(btMultiBodyConstraintArray& rows, btMultiBodyJacobianData& data,
                            const btContactSolverInfo& info) override;
  void debugDraw(class btIDebugDraw*) override {}

 private:
  int leader_offset_ = 0, follower_offset_ = 0;
  btScalar target_ = 0, slope_ = 0, erp_ = 0.2;
};

}  // namespace ascento::sim::detail
