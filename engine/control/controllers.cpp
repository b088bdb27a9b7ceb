#include "engine/control/controllers.hpp"

#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skelarm {

Eigen::VectorXd expand_gain(const char* name, const std::vector<double>& values, int dof) {
  if (values.size() != 1 && values.size() != static_cast<std::size_t>(dof))
    throw std::invalid_argument(std::string(name) + " has " + std::to_string(values.size()) +
                                " values but the arm has " + std::to_string(dof) + " joints");
  Eigen::VectorXd g(dof);
  for (int i = 0; i < dof; ++i) {
    const double v = values.size() == 1 ? values[0] : values[static_cast<std::size_t>(i)];
    if (!std::isfinite(v) || v < 0) {
      std::ostringstream os;
      os.precision(17);
      os << name << ": expected finite gains >= 0, got " << v;
      throw std::invalid_argument(os.str());
    }
    g[i] = v;
  }
  return g;
}

TrackingController::TrackingController(std::shared_ptr<const JointReference> reference, int dof)
    : reference_(std::move(reference)),
      q_ref_(Eigen::VectorXd::Zero(dof)),
      dq_ref_(Eigen::VectorXd::Zero(dof)),
      ddq_ref_(Eigen::VectorXd::Zero(dof)),
      e_(Eigen::VectorXd::Zero(dof)),
      de_(Eigen::VectorXd::Zero(dof)) {
  if (!reference_) throw std::invalid_argument("tracking controller: no joint reference given");
  check_size("joint reference", reference_->dof(), dof);
}

std::vector<ChannelInfo> TrackingController::channels() const {
  const int n = static_cast<int>(q_ref_.size());
  return {ChannelInfo{.name = "q_ref",
                      .width = n,
                      .unit = "rad",
                      .label = "joint reference",
                      .columns = joint_columns(n)},
          ChannelInfo{.name = "error",
                      .width = n,
                      .unit = "rad",
                      .label = "joint tracking error q_ref - q",
                      .columns = joint_columns(n)}};
}

void TrackingController::record(StateLog& log, int first_index) const {
  log.set(first_index, q_ref_);
  log.set(first_index + 1, e_);
}

void TrackingController::sample_errors(double t, const RobotState& state) {
  reference_->sample(t, q_ref_, dq_ref_, ddq_ref_);
  e_ = q_ref_ - state.q;
  de_ = dq_ref_ - state.dq;
}

JointPD::JointPD(std::shared_ptr<const JointReference> reference, Eigen::VectorXd kp,
                 Eigen::VectorXd kd)
    : TrackingController(std::move(reference), static_cast<int>(kp.size())),
      kp_(std::move(kp)),
      kd_(std::move(kd)) {
  check_size("kd", kd_.size(), static_cast<int>(kp_.size()));
}

void JointPD::control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) {
  sample_errors(t, state);
  // τ = K_p e + K_d ė
  tau = kp_.cwiseProduct(e_) + kd_.cwiseProduct(de_);
}

InverseDynamicsFeedforwardPD::InverseDynamicsFeedforwardPD(
    ArmModel model, std::shared_ptr<const JointReference> reference, Eigen::VectorXd kp,
    Eigen::VectorXd kd)
    : TrackingController(std::move(reference), model.dof()),
      model_(std::move(model)),
      ws_(model_),
      kp_(std::move(kp)),
      kd_(std::move(kd)),
      tau_ff_(Eigen::VectorXd::Zero(model_.dof())) {
  check_size("kp", kp_.size(), model_.dof());
  check_size("kd", kd_.size(), model_.dof());
}

void InverseDynamicsFeedforwardPD::control(double t, const RobotState& state,
                                           Eigen::Ref<Eigen::VectorXd> tau) {
  sample_errors(t, state);
  // τ_ff = H(q_r) q̈_r + b(q_r, q̇_r), by RNEA at the reference state
  inverse_dynamics(model_, ws_, q_ref_, dq_ref_, ddq_ref_, {}, tau_ff_);
  tau = tau_ff_ + kp_.cwiseProduct(e_) + kd_.cwiseProduct(de_);
}

ComputedTorque::ComputedTorque(ArmModel model, std::shared_ptr<const JointReference> reference,
                               Eigen::VectorXd kp, Eigen::VectorXd kd)
    : TrackingController(std::move(reference), model.dof()),
      model_(std::move(model)),
      ws_(model_),
      kp_(std::move(kp)),
      kd_(std::move(kd)),
      v_(Eigen::VectorXd::Zero(model_.dof())) {
  check_size("kp", kp_.size(), model_.dof());
  check_size("kd", kd_.size(), model_.dof());
}

void ComputedTorque::control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) {
  sample_errors(t, state);
  // v = q̈_r + K_d ė + K_p e;  τ = H(q) v + b(q, q̇)
  v_ = ddq_ref_ + kd_.cwiseProduct(de_) + kp_.cwiseProduct(e_);
  bias_and_mass_matrix(model_, ws_, state.q, state.dq);
  tau.noalias() = ws_.mass_matrix * v_;
  tau += ws_.bias;
}

}  // namespace skelarm
