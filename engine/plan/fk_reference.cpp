#include "engine/plan/fk_reference.hpp"

#include <optional>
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

namespace {

// One thread's buffers for ForwardKinematicsTaskReference::sample, sized for `dof` joints.
struct FkSampleScratch {
  int dof{-1};
  Eigen::VectorXd q, dq, ddq;
  Eigen::Matrix2Xd jacobian, jacobian_dot;
  std::optional<Kinematics> kin;

  // Resizes (allocating) only when the arm has another number of joints than the last one;
  // forward_kinematics fills every field from the model, so arms of one size share it.
  void size_for(const ArmModel& arm) {
    if (dof == arm.dof()) return;
    dof = arm.dof();
    q.resize(dof);
    dq.resize(dof);
    ddq.resize(dof);
    jacobian.resize(2, dof);
    jacobian_dot.resize(2, dof);
    kin.emplace(arm);
  }
};

}  // namespace

TaskSample ForwardKinematicsTaskReference::sample(double t) const {
  // Per-thread scratch instead of mutable members, so concurrent calls never share state and
  // the control loop (N + 1 samples per MPC step) allocates nothing.
  thread_local FkSampleScratch scratch;
  scratch.size_for(arm_);
  joints_->sample(t, scratch.q, scratch.dq, scratch.ddq);
  Kinematics& kin = *scratch.kin;
  forward_kinematics(arm_, kin, scratch.q, scratch.dq);
  endpoint_jacobian(kin, scratch.jacobian);
  endpoint_jacobian_dot(kin, scratch.jacobian_dot);

  TaskSample s;
  s.p = kin.endpoint();
  s.dp.noalias() = scratch.jacobian * scratch.dq;
  s.ddp.noalias() = scratch.jacobian * scratch.ddq;
  s.ddp.noalias() += scratch.jacobian_dot * scratch.dq;
  return s;
}

}  // namespace skelarm
