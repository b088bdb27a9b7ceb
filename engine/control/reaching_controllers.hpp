#pragma once
/// @file Endpoint ("reaching") controllers with a fixed spring equilibrium: the virtual
/// spring-damper and the time-varying stiffness. The shaped-equilibrium controllers build on
/// EndpointController in reference_shaping.hpp. Theory: spec/reaching-control.md.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/control/controller.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/model/kinematics.hpp"

namespace skelarm {

/// Gains of `virtual_spring_damper`: F = k_task (p* − p) − d_task ṗ, τ = Jᵀ F − c_joint q̇.
struct VirtualSpringDamperSettings {
  double k_task{150.0};  ///< task-space stiffness (N/m), >= 0
  double d_task{25.0};   ///< task-space damping (N·s/m), >= 0
  double c_joint{0.0};   ///< joint damping (N·m·s/rad), >= 0
  bool operator==(const VirtualSpringDamperSettings&) const = default;
};

/// Gains of `time_varying_stiffness`: k(t) = k0 [1 − (1 + αt + α²t²/2) e^{−αt}], damping ζ1 k0.
struct TimeVaryingStiffnessSettings {
  double k0{150.0};     ///< saturated stiffness (N/m), >= 0
  double alpha{6.0};    ///< rate of the gamma-shaped schedule (1/s), >= 0
  double zeta1{0.15};   ///< task damping as a fraction of k0 (s), >= 0
  double c_joint{0.0};  ///< joint damping (N·m·s/rad), >= 0
  bool operator==(const TimeVaryingStiffnessSettings&) const = default;
};

/// k(t) = k0 [1 − (1 + αt + α²t²/2) e^{−αt}] (N/m), t the time since onset (s).
double time_varying_stiffness(double t, double k0, double alpha);

/// Common part of the endpoint controllers: p, ṗ = J q̇ from the controller's own model and
///   F = K (p_eq − p) − D ṗ,  τ = Jᵀ F − c_joint q̇,
/// with K = stiffness(t) and p_eq = the equilibrium of the current step. Logs `endpoint` and
/// `equilibrium` (2 columns each, m). Sized at construction; control() never allocates.
class EndpointController : public Controller {
 public:
  /// Throws std::invalid_argument for a non-finite target or a negative/non-finite gain.
  EndpointController(ArmModel model, const Eigen::Vector2d& target, double damping, double c_joint);
  void control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::vector<ChannelInfo> channels() const override;
  void record(StateLog& log, int first_index) const override;

  /// Change the target p* (m) from the next step on (multi-target tasks), then retarget().
  /// Throws std::invalid_argument for a non-finite target.
  void set_target(const Eigen::Vector2d& target);
  /// Target p* (m).
  const Eigen::Vector2d& target() const { return target_; }
  /// Spring equilibrium of the last step (m).
  const Eigen::Vector2d& equilibrium() const { return equilibrium_; }
  /// Endpoint p of the last control() call (m).
  const Eigen::Vector2d& endpoint() const { return endpoint_; }

 protected:
  /// Adapt the state to a new target_: a fixed equilibrium moves to it (the default).
  virtual void retarget() { equilibrium_ = target_; }
  /// Task stiffness K at time t (N/m).
  virtual double stiffness(double t) const = 0;
  /// Endpoint position p(q) with the controller's workspace (m).
  Eigen::Vector2d endpoint_of(const RobotState& state);
  /// Endpoint and Jacobian at state.q in kinematics_endpoint_/jacobian_, reused while q is
  /// unchanged (update and control of one step see the same state).
  void kinematics_at(const RobotState& state);

  ArmModel model_;
  Eigen::Matrix2Xd jacobian_;
  Eigen::Vector2d kinematics_endpoint_{Eigen::Vector2d::Zero()};  ///< p at kinematics_q_
  Eigen::VectorXd kinematics_q_;  ///< q of kinematics_endpoint_/jacobian_
  bool kinematics_valid_{false};
  Eigen::Vector2d target_;
  Eigen::Vector2d equilibrium_;
  Eigen::Vector2d endpoint_{Eigen::Vector2d::Zero()};
  double damping_;
  double c_joint_;
};

/// Direct target spring-damper (Arimoto & Sekimoto 2006): p_eq = p*, K = k_task.
class VirtualSpringDamper final : public EndpointController {
 public:
  VirtualSpringDamper(ArmModel model, const Eigen::Vector2d& target,
                      const VirtualSpringDamperSettings& settings);
  std::string name() const override { return "VirtualSpringDamper"; }

 protected:
  double stiffness(double) const override { return settings_.k_task; }

 private:
  VirtualSpringDamperSettings settings_;
};

/// Target spring with the time-varying stiffness k(t − t_onset) (Sekimoto & Arimoto 2006) and
/// damping ζ1 k0; logs `stiffness` (scalar, N/m) after the common channels. The schedule starts
/// at reset() and keeps running across set_target().
class TimeVaryingStiffness final : public EndpointController {
 public:
  TimeVaryingStiffness(ArmModel model, const Eigen::Vector2d& target,
                       const TimeVaryingStiffnessSettings& settings);
  std::string name() const override { return "TimeVaryingStiffness"; }
  void reset(double t, const RobotState& state) override;
  void control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::vector<ChannelInfo> channels() const override;
  void record(StateLog& log, int first_index) const override;

 protected:
  double stiffness(double t) const override;

 private:
  TimeVaryingStiffnessSettings settings_;
  double onset_{0.0};
  double last_stiffness_{0.0};
};

/// Throws std::invalid_argument("<controller>: <name> must be finite and >= 0, got <v>").
void check_nonnegative(const char* controller, const char* name, double value);

}  // namespace skelarm
