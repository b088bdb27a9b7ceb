#include "engine/control/reaching_controllers.hpp"

#include <cmath>
#include <stdexcept>

#include "engine/base/text.hpp"

namespace skelarm {

void check_nonnegative(const char* controller, const char* name, double value) {
  if (!std::isfinite(value) || value < 0)
    throw std::invalid_argument(std::string(controller) + ": " + name +
                                " must be finite and >= 0, got " + format_number(value));
}

namespace {

void check_target(const Eigen::Vector2d& target) {
  if (!target.allFinite())
    throw std::invalid_argument("endpoint controller: the target must be finite, got (" +
                                format_number(target.x()) + ", " + format_number(target.y()) + ")");
}

}  // namespace

double time_varying_stiffness(double t, double k0, double alpha) {
  const double at = alpha * t;
  return k0 * (1.0 - (1.0 + at + at * at / 2.0) * std::exp(-at));
}

EndpointController::EndpointController(ArmModel model, const Eigen::Vector2d& target,
                                       double damping, double c_joint)
    : model_(std::move(model)),
      jacobian_(Eigen::Matrix2Xd::Zero(2, model_.dof())),
      kinematics_q_(Eigen::VectorXd::Zero(model_.dof())),
      target_(target),
      equilibrium_(target),
      damping_(damping),
      c_joint_(c_joint) {
  check_target(target);
}

void EndpointController::set_target(const Eigen::Vector2d& target) {
  check_target(target);
  target_ = target;
  retarget();
}

void EndpointController::kinematics_at(const RobotState& state) {
  if (kinematics_valid_ && state.q == kinematics_q_) return;
  kinematics_endpoint_ = endpoint_and_jacobian(model_, state.q, jacobian_);
  kinematics_q_ = state.q;
  kinematics_valid_ = true;
}

Eigen::Vector2d EndpointController::endpoint_of(const RobotState& state) {
  kinematics_at(state);
  return kinematics_endpoint_;
}

void EndpointController::control(double t, const RobotState& state,
                                 Eigen::Ref<Eigen::VectorXd> tau) {
  kinematics_at(state);
  endpoint_ = kinematics_endpoint_;
  // F = K (p_eq − p) − D J q̇;  τ = Jᵀ F − c q̇
  const Eigen::Vector2d velocity = jacobian_ * state.dq;
  const Eigen::Vector2d force = stiffness(t) * (equilibrium_ - endpoint_) - damping_ * velocity;
  tau.noalias() = jacobian_.transpose() * force;
  tau -= c_joint_ * state.dq;
}

std::vector<ChannelInfo> EndpointController::channels() const {
  return {ChannelInfo{"endpoint", 2, "m", "endpoint position", {"x", "y"}},
          ChannelInfo{"equilibrium", 2, "m", "virtual spring equilibrium", {"x", "y"}}};
}

void EndpointController::record(StateLog& log, int first_index) const {
  log.set(first_index, endpoint_);
  log.set(first_index + 1, equilibrium_);
}

VirtualSpringDamper::VirtualSpringDamper(ArmModel model, const Eigen::Vector2d& target,
                                         const VirtualSpringDamperSettings& settings)
    : EndpointController(std::move(model), target, settings.d_task, settings.c_joint),
      settings_(settings) {
  check_nonnegative("virtual_spring_damper", "k_task", settings.k_task);
  check_nonnegative("virtual_spring_damper", "d_task", settings.d_task);
  check_nonnegative("virtual_spring_damper", "c_joint", settings.c_joint);
}

TimeVaryingStiffness::TimeVaryingStiffness(ArmModel model, const Eigen::Vector2d& target,
                                           const TimeVaryingStiffnessSettings& settings)
    : EndpointController(std::move(model), target, settings.zeta1 * settings.k0, settings.c_joint),
      settings_(settings) {
  check_nonnegative("time_varying_stiffness", "k0", settings.k0);
  check_nonnegative("time_varying_stiffness", "alpha", settings.alpha);
  check_nonnegative("time_varying_stiffness", "zeta1", settings.zeta1);
  check_nonnegative("time_varying_stiffness", "c_joint", settings.c_joint);
}

void TimeVaryingStiffness::reset(double t, const RobotState& /*state*/) {
  onset_ = t;
}

double TimeVaryingStiffness::stiffness(double t) const {
  return time_varying_stiffness(t - onset_, settings_.k0, settings_.alpha);
}

void TimeVaryingStiffness::control(double t, const RobotState& state,
                                   Eigen::Ref<Eigen::VectorXd> tau) {
  last_stiffness_ = stiffness(t);
  EndpointController::control(t, state, tau);
}

std::vector<ChannelInfo> TimeVaryingStiffness::channels() const {
  std::vector<ChannelInfo> out = EndpointController::channels();
  out.push_back(ChannelInfo{"stiffness", 0, "N/m", "task-space stiffness k(t)", {}});
  return out;
}

void TimeVaryingStiffness::record(StateLog& log, int first_index) const {
  EndpointController::record(log, first_index);
  log.set(first_index + 2, last_stiffness_);
}

}  // namespace skelarm
