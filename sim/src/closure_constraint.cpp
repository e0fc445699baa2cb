#include "closure_constraint.hpp"

#include <BulletDynamics/Featherstone/btMultiBodyLinkCollider.h>

namespace ascento::sim::detail {

JointCouplingConstraint::JointCouplingConstraint(btMultiBody* body, int leader_link,
                                                 int follower_link, btScalar max_impulse)
    : btMultiBodyConstraint(body, body, leader_link, follower_link, 1, false,
                            MULTIBODY_CONSTRAINT_GEAR) {
  m_maxAppliedImpulse = max_impulse;
  finalizeMultiDof();
}

void JointCouplingConstraint::finalizeMultiDof() {
  allocateJacobiansMultiDof();
  // Both coefficients go into body A's block and body B's stays zero: the solver's effective
  // mass sums the two blocks without their cross terms, which is exact only if one is empty.
  for (int i = 0; i < m_jacSizeBoth; ++i) jacobianA(0)[i] = 0;
  leader_offset_ = 6 + m_bodyA->getLink(m_linkA).m_dofOffset;
  follower_offset_ = 6 + m_bodyA->getLink(m_linkB).m_dofOffset;
  m_numDofsFinalized = m_jacSizeBoth;
}

int JointCouplingConstraint::getIslandIdA() const {
  const btMultiBodyLinkCollider* c = m_bodyA->getLink(m_linkA).m_collider;
  if (c) return c->getIslandTag();
  return m_bodyA->getBaseCollider() ? m_bodyA->getBaseCollider()->getIslandTag() : -1;
}

int JointCouplingConstraint::getIslandIdB() const { return getIslandIdA(); }

btScalar JointCouplingConstraint::residual() const {
  return m_bodyA->getJointPos(m_linkB) - target_;
}

void JointCouplingConstraint::createConstraintRows(btMultiBodyConstraintArray& rows,
                                                   btMultiBodyJacobianData& data,
                                                   const btContactSolverInfo& info) {
  if (m_numDofsFinalized != m_jacSizeBoth) finalizeMultiDof();
  btScalar* jac = jacobianA(0);
  jac[leader_offset_] = -slope_;
  jac[follower_offset_] = 1;

  btMultiBodySolverConstraint& row = rows.expandNonInitializing();
  row.m_orgConstraint = this;
  row.m_orgDofIndex = 0;
  row.m_multiBodyA = m_bodyA;
  row.m_multiBodyB = m_bodyB;
  row.m_solverBodyIdA = data.m_fixedBodyId;
  row.m_solverBodyIdB = data.m_fixedBodyId;
  const btVector3 zero(0, 0, 0);
  // fillMultiBodyConstraint turns posError into -m_erp * posError / dt; scale it so that our
  // own erp applies whatever the world's contact erp is.
  const btScalar pos_error = info.m_erp > 0 ? residual() * erp_ / info.m_erp : 0;
  fillMultiBodyConstraint(row, data, jac, jacobianB(0), zero, zero, zero, zero, pos_error, info,
                          -m_maxAppliedImpulse, m_maxAppliedImpulse, false, 1, false, 0);
  row.m_relpos1CrossNormal.setZero();
  row.m_relpos2CrossNormal.setZero();
  row.m_contactNormal1.setZero();
  row.m_contactNormal2.setZero();
}

}  // namespace ascento::sim::detail
