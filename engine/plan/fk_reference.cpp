#include "engine/plan/fk_reference.hpp"

#include <stdexcept>
#include <utility>

#include "engine/model/kinematics.hpp"

namespace skelarm {

ForwardKinematicsTaskReference::ForwardKinematicsTaskReference(
    ArmModel arm, std::shared_ptr<const JointReference> joints)
    : arm_(std::move(arm)), joints_(std::move(joints)) {
  if (!joints_)
    throw std::invalid_argument("ForwardKinematicsTaskReference: the joint reference is null");
  check_size("ForwardKinematicsTaskReference: the joint reference", joints_->dof(), arm_.dof());
}

TaskSample ForwardKinematicsTaskReference::sample(double t) const {
  // Local workspaces instead of mutable members, so concurrent calls never share state; the price
  // is a handful of small heap allocations per call, acceptable for a reference sampled once per
  // control step.
  const int n = arm_.dof();
  Eigen::VectorXd q(n), dq(n), ddq(n);
  joints_->sample(t, q, dq, ddq);
  Kinematics kin(arm_);
  forward_kinematics(arm_, kin, q, dq);
  Eigen::Matrix2Xd jacobian(2, n), jacobian_dot(2, n);
  endpoint_jacobian(kin, jacobian);
  endpoint_jacobian_dot(kin, jacobian_dot);

  TaskSample s;
  s.p = kin.endpoint();
  s.dp.noalias() = jacobian * dq;
  s.ddp.noalias() = jacobian * ddq;
  s.ddp.noalias() += jacobian_dot * dq;
  return s;
}

}  // namespace skelarm
