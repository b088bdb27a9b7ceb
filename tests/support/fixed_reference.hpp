#pragma once
/// @file A joint reference that holds fixed values, for controller tests that need a known
/// q_r, q̇_r, q̈_r at every time.

#include <Eigen/Core>
#include <utility>

#include "engine/plan/reference.hpp"

namespace skelarm::test {

/// q_r(t) = q, q̇_r(t) = dq, q̈_r(t) = ddq for every t (ddq zero unless given).
class FixedJointReference final : public JointReference {
 public:
  /// The three values (ddq empty = zero).
  FixedJointReference(Eigen::VectorXd q, Eigen::VectorXd dq, Eigen::VectorXd ddq = {})
      : q_(std::move(q)), dq_(std::move(dq)), ddq_(std::move(ddq)) {
    if (ddq_.size() == 0) ddq_ = Eigen::VectorXd::Zero(q_.size());
  }
  /// Size of q.
  int dof() const override { return static_cast<int>(q_.size()); }
  /// The fixed values, whatever t is.
  void sample(double /*t*/, Eigen::Ref<Eigen::VectorXd> q, Eigen::Ref<Eigen::VectorXd> dq,
              Eigen::Ref<Eigen::VectorXd> ddq) const override {
    q = q_;
    dq = dq_;
    ddq = ddq_;
  }

 private:
  Eigen::VectorXd q_, dq_, ddq_;
};

}  // namespace skelarm::test
