#pragma once
/// @file Joint-space tracking controllers: joint PD, inverse-dynamics feedforward + PD, computed
/// torque. All three are stateless and also work as simulate_robot torque callbacks.

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "engine/control/controller.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/model/dynamics.hpp"
#include "engine/plan/reference.hpp"

namespace skelarm {

/// A gain given as one value for every joint or one per joint; returns the per-joint vector.
/// Throws std::invalid_argument ("kp has 3 values but the arm has 2 joints", or a non-finite /
/// negative gain).
Eigen::VectorXd expand_gain(const char* name, const std::vector<double>& values, int dof);

/// Common part of the tracking controllers: reads q_r, q̇_r, q̈_r and records q_ref and error.
class TrackingController : public Controller {
 public:
  TrackingController(std::shared_ptr<const JointReference> reference, int dof);
  std::vector<ChannelInfo> channels() const override;
  void record(StateLog& log, int first_index) const override;
  const JointReference& reference() const { return *reference_; }

 protected:
  /// Sample the reference at t and form e = q_r − q, ė = q̇_r − q̇.
  void sample_errors(double t, const RobotState& state);

  std::shared_ptr<const JointReference> reference_;
  Eigen::VectorXd q_ref_, dq_ref_, ddq_ref_, e_, de_;
};

/// τ = K_p (q_r − q) + K_d (q̇_r − q̇).
class JointPD final : public TrackingController {
 public:
  JointPD(std::shared_ptr<const JointReference> reference, Eigen::VectorXd kp, Eigen::VectorXd kd);
  std::string name() const override { return "JointPD"; }
  void control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) override;

 private:
  Eigen::VectorXd kp_, kd_;
};

/// τ = ID_model(q_r, q̇_r, q̈_r) + K_p (q_r − q) + K_d (q̇_r − q̇), with the controller's own model.
class InverseDynamicsFeedforwardPD final : public TrackingController {
 public:
  InverseDynamicsFeedforwardPD(ArmModel model, std::shared_ptr<const JointReference> reference,
                               Eigen::VectorXd kp, Eigen::VectorXd kd);
  std::string name() const override { return "InverseDynamicsFeedforwardPD"; }
  void control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) override;

 private:
  ArmModel model_;
  Workspace ws_;
  Eigen::VectorXd kp_, kd_, tau_ff_;
};

/// v = q̈_r + K_d (q̇_r − q̇) + K_p (q_r − q);  τ = H(q) v + b(q, q̇), with the controller's model.
class ComputedTorque final : public TrackingController {
 public:
  ComputedTorque(ArmModel model, std::shared_ptr<const JointReference> reference,
                 Eigen::VectorXd kp, Eigen::VectorXd kd);
  std::string name() const override { return "ComputedTorque"; }
  void control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) override;

 private:
  ArmModel model_;
  Workspace ws_;
  Eigen::VectorXd kp_, kd_, v_;
};

}  // namespace skelarm
