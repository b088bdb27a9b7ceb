#include "engine/plan/conversion.hpp"

#include "engine/base/cancel.hpp"
#include "engine/base/text.hpp"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>

namespace skelarm {
namespace {

// Upper bound on the samples of one reference: 10⁷ samples of a 7-joint arm are ~1.7 GB.
constexpr double kMaxIntervals = 1e7;

// Python's round(): to the nearest integer, halves to the even neighbour.
double round_half_even(double x) {
  const double r = std::round(x);  // halves away from zero
  if (std::abs(x - std::trunc(x)) == 0.5) return 2.0 * std::round(0.5 * x);
  return r;
}

void require_finite_positive(const char* function, const char* name, double value,
                             const char* unit) {
  if (std::isfinite(value) && value > 0.0) return;
  throw std::invalid_argument(std::string(function) + ": " + name + " must be finite and > 0 " +
                              unit + ", got " + format_number(value));
}

std::vector<double> sample_times(const char* function, double duration, double sample_dt) {
  require_finite_positive(function, "duration", duration, "s");
  require_finite_positive(function, "sample_dt", sample_dt, "s");
  const double intervals = round_half_even(duration / sample_dt);
  if (!(intervals >= 1.0) || !(intervals <= kMaxIntervals))
    throw std::invalid_argument(std::string(function) + ": duration / sample_dt must round to 1.." +
                                std::to_string(static_cast<long>(kMaxIntervals)) +
                                " intervals, got " + format_number(intervals) + " (duration " +
                                format_number(duration) + " s, sample_dt " +
                                format_number(sample_dt) + " s)");
  // numpy.linspace: y = arange(num)·step + start, then y[-1] = stop.
  const auto steps = static_cast<std::size_t>(intervals);
  const double step = duration / intervals;
  std::vector<double> times(steps + 1);
  for (std::size_t k = 0; k < steps; ++k)
    times[k] = static_cast<double>(k) * step + 0.0;
  times[steps] = duration;
  return times;
}

}  // namespace

std::vector<double> reference_sample_times(double duration, double sample_dt) {
  return sample_times("reference_sample_times", duration, sample_dt);
}

IkJointReference ik_joint_reference(const ArmModel& model, const TaskReference& task,
                                    const VecRef& q_start, double duration, double sample_dt,
                                    const IkOptions& options) {
  check_size("q_start", q_start.size(), model.dof());
  validate(options);
  std::vector<double> times = sample_times("ik_joint_reference", duration, sample_dt);
  const auto samples = static_cast<Eigen::Index>(times.size());

  IkSolver solver(model);
  Eigen::MatrixXd q(samples, model.dof());
  IkReferenceHealth health;
  for (Eigen::Index k = 0; k < samples; ++k) {
    if (k % 256 == 0) check_cancel();
    const Eigen::Vector2d target = task.sample(times[static_cast<std::size_t>(k)]).p;
    // q_r(t_k) = IK(p_r(t_k); q0 = q_r(t_{k−1})), the first from q_start.
    const IkResult& r = k == 0 ? solver.solve(target, q_start, options)
                               : solver.solve(target, solver.result().q, options);
    q.row(k) = r.q.transpose();
    ++health.samples;
    if (r.status != IkStatus::converged) ++health.not_converged;
    if (r.attempts > 1) ++health.retried;
    health.max_residual = std::max(health.max_residual, r.residual_norm);
  }
  return IkJointReference{
      .reference = SampledJointReference::from_positions(std::move(times), std::move(q)),
      .health = health};
}

SampledJointReference resolved_rate_joint_reference(const ArmModel& model,
                                                    const TaskReference& task,
                                                    const VecRef& q_start, double duration,
                                                    double sample_dt, double damping,
                                                    double k_task) {
  constexpr const char* kName = "resolved_rate_joint_reference";
  const int n = model.dof();
  check_size("q_start", q_start.size(), n);
  if (!q_start.allFinite())
    throw std::invalid_argument(std::string(kName) + ": q_start must be finite");
  require_finite_positive(kName, "damping", damping, "m²");
  if (!(std::isfinite(k_task) && k_task >= 0.0))
    throw std::invalid_argument(std::string(kName) + ": k_task must be finite and >= 0 1/s, got " +
                                format_number(k_task));
  std::vector<double> times = sample_times(kName, duration, sample_dt);
  const auto samples = static_cast<Eigen::Index>(times.size());

  Kinematics kin(model);
  Eigen::Matrix2Xd jac(2, n);
  Eigen::VectorXd q = q_start;
  Eigen::VectorXd dq(n);
  Eigen::MatrixXd q_samples(samples, n), dq_samples(samples, n);
  for (Eigen::Index k = 0; k < samples; ++k) {
    if (k % 256 == 0) check_cancel();
    const double t = times[static_cast<std::size_t>(k)];
    const TaskSample ref = task.sample(t);
    forward_kinematics(model, kin, q);
    endpoint_jacobian(kin, jac);
    // q̇ = Jᵀ(JJᵀ + μI)⁻¹(ṗ_r + K(p_r − p(q)))
    const Eigen::Vector2d v = ref.dp + k_task * (ref.p - kin.endpoint());
    Eigen::Matrix2d a;
    a.noalias() = jac * jac.transpose();
    a.diagonal().array() += damping;
    const Eigen::Vector2d x = a.llt().solve(v);
    dq.noalias() = jac.transpose() * x;
    q_samples.row(k) = q.transpose();
    dq_samples.row(k) = dq.transpose();
    // Explicit Euler to the next sample time.
    if (k + 1 < samples) q += (times[static_cast<std::size_t>(k + 1)] - t) * dq;
  }
  Eigen::MatrixXd ddq_samples = numpy_gradient(dq_samples, times);
  return SampledJointReference(std::move(times), std::move(q_samples), std::move(dq_samples),
                               std::move(ddq_samples));
}

}  // namespace skelarm
