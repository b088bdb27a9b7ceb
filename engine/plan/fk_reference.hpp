#pragma once
/// @file The endpoint reference a joint-space reference traces through forward kinematics.

#include <memory>

#include "engine/model/arm_model.hpp"
#include "engine/plan/reference.hpp"

namespace skelarm {

/// Task reference p_r(t) = p(q_r(t)) of a joint reference q_r(t) on an arm, with
/// ṗ_r = J(q_r) q̇_r and p̈_r = J(q_r) q̈_r + J̇(q_r, q̇_r) q̇_r (m, m/s, m/s²). Before and after
/// the joint reference's span it holds exactly when the joint reference does (q̇_r = q̈_r = 0
/// gives ṗ_r = p̈_r = 0).
class ForwardKinematicsTaskReference final : public TaskReference {
 public:
  /// Throws std::invalid_argument when `joints` is null or its dof() differs from the arm's.
  ForwardKinematicsTaskReference(ArmModel arm, std::shared_ptr<const JointReference> joints);

  /// Thread-safe and allocation-free after a thread's first call: the buffers live in scratch
  /// owned by the calling thread, sized once per thread for the arm's number of joints (again
  /// only when the thread then samples an arm of another size).
  TaskSample sample(double t) const override;

  const ArmModel& arm() const { return arm_; }
  const std::shared_ptr<const JointReference>& joints() const { return joints_; }

 private:
  ArmModel arm_;
  std::shared_ptr<const JointReference> joints_;
};

}  // namespace skelarm
