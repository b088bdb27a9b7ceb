#include "engine/model/ik.hpp"
#include "engine/base/text.hpp"

#include <algorithm>
#include <array>
#include <cassert>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace skelarm {
namespace {

struct MethodName {
  IkMethod method;
  const char* name;
};

constexpr std::array<MethodName, 5> kMethods{{{IkMethod::lm_sugihara, "lm_sugihara"},
                                              {IkMethod::lm, "lm"},
                                              {IkMethod::sr_inverse, "sr_inverse"},
                                              {IkMethod::pseudoinverse, "pseudoinverse"},
                                              {IkMethod::nr, "nr"}}};

// Solves A x = b in place (x overwrites b, A its LU factors) by Gaussian elimination with
// partial pivoting in the order of LAPACK's getrf/getrs. Returns false when a pivot is exactly
// zero: the case where numpy.linalg.solve raises LinAlgError("Singular matrix").
template <typename Matrix, typename Vector>
bool lu_solve_in_place(Matrix& a, Vector& b) {
  const Eigen::Index n = a.rows();
  assert(a.cols() == n && b.size() == n);
  for (Eigen::Index k = 0; k < n; ++k) {
    // First row of largest magnitude in column k (idamax).
    Eigen::Index pivot = k;
    double largest = std::abs(a(k, k));
    for (Eigen::Index i = k + 1; i < n; ++i) {
      if (std::abs(a(i, k)) > largest) {
        largest = std::abs(a(i, k));
        pivot = i;
      }
    }
    if (a(pivot, k) == 0.0) return false;
    if (pivot != k) {
      for (Eigen::Index j = 0; j < n; ++j)
        std::swap(a(k, j), a(pivot, j));
      std::swap(b[k], b[pivot]);
    }
    // Multipliers l_ik = a_ik / a_kk, then the rank-1 update of the trailing block.
    const double inverse_pivot = 1.0 / a(k, k);
    for (Eigen::Index i = k + 1; i < n; ++i)
      a(i, k) *= inverse_pivot;
    for (Eigen::Index j = k + 1; j < n; ++j) {
      const double akj = a(k, j);
      for (Eigen::Index i = k + 1; i < n; ++i)
        a(i, j) -= a(i, k) * akj;
    }
  }
  // L y = P b (unit lower), then U x = y; column-oriented like the reference trsm.
  for (Eigen::Index k = 0; k < n; ++k)
    for (Eigen::Index i = k + 1; i < n; ++i)
      b[i] -= b[k] * a(i, k);
  for (Eigen::Index k = n - 1; k >= 0; --k) {
    b[k] /= a(k, k);
    for (Eigen::Index i = 0; i < k; ++i)
      b[i] -= b[k] * a(i, k);
  }
  return true;
}

void require_non_negative(const char* name, double value) {
  if (!(value >= 0.0))
    throw std::invalid_argument(std::string("IkOptions.") + name + " must be >= 0, got " +
                                format_number(value));
}

}  // namespace

const char* to_string(IkMethod method) {
  for (const MethodName& m : kMethods)
    if (m.method == method) return m.name;
  return "unknown";
}

const char* to_string(IkStatus status) {
  switch (status) {
    case IkStatus::converged:
      return "converged";
    case IkStatus::stalled:
      return "stalled";
    case IkStatus::max_iterations:
      return "max_iterations";
    case IkStatus::singular:
      return "singular";
  }
  return "unknown";
}

const char* to_string(IkSeed seed) {
  switch (seed) {
    case IkSeed::start:
      return "start";
    case IkSeed::wrapped:
      return "wrapped";
    case IkSeed::mirrored_elbow:
      return "mirrored_elbow";
    case IkSeed::mid_range:
      return "mid_range";
  }
  return "unknown";
}

IkMethod parse_ik_method(std::string_view name) {
  for (const MethodName& m : kMethods)
    if (name == m.name) return m.method;
  std::string expected;
  for (const MethodName& m : kMethods)
    expected += (expected.empty() ? "" : ", ") + std::string(m.name);
  throw std::invalid_argument("unknown IK method '" + std::string(name) + "' (expected one of " +
                              expected + ")");
}

std::string to_string(const IkResult& result) {
  std::ostringstream os;
  os.precision(17);
  os << "IkResult{q=[";
  for (Eigen::Index i = 0; i < result.q.size(); ++i)
    os << (i ? ", " : "") << result.q[i];
  os << "], position=[" << result.position.x() << ", " << result.position.y() << "], residual=["
     << result.residual.x() << ", " << result.residual.y()
     << "], residual_norm=" << result.residual_norm << ", iterations=" << result.iterations
     << ", status=" << to_string(result.status)
     << ", joint_limits_hit=" << (result.joint_limits_hit ? "true" : "false")
     << ", success=" << (result.success ? "true" : "false") << ", attempts=" << result.attempts
     << ", seed=" << to_string(result.seed) << "}";
  return os.str();
}

void validate(const IkOptions& options) {
  if (options.max_iterations < 1)
    throw std::invalid_argument("IkOptions.max_iterations must be >= 1, got " +
                                std::to_string(options.max_iterations));
  require_non_negative("position_tolerance", options.position_tolerance);
  require_non_negative("step_tolerance", options.step_tolerance);
  require_non_negative("damping", options.damping);
  if (!(options.step_scale > 0.0) || !std::isfinite(options.step_scale))
    throw std::invalid_argument("IkOptions.step_scale must be finite and > 0, got " +
                                format_number(options.step_scale));
  bool known = false;
  for (const MethodName& m : kMethods)
    known = known || m.method == options.method;
  if (!known)
    throw std::invalid_argument("IkOptions.method must be one of the IkMethod values, got " +
                                std::to_string(static_cast<int>(options.method)));
}

IkSolver::IkSolver(const ArmModel& model)
    : model_(model),
      kin_(model_),
      jacobian_(Eigen::Matrix2Xd::Zero(2, model_.dof())),
      normal_(Eigen::MatrixXd::Zero(model_.dof(), model_.dof())),
      step_(Eigen::VectorXd::Zero(model_.dof())),
      q_next_(Eigen::VectorXd::Zero(model_.dof())),
      start_(Eigen::VectorXd::Zero(model_.dof())),
      stopped_(Eigen::VectorXd::Zero(model_.dof())),
      seed_(Eigen::VectorXd::Zero(model_.dof())) {
  result_.q = Eigen::VectorXd::Zero(model_.dof());
  best_.q = Eigen::VectorXd::Zero(model_.dof());
}

namespace {

// Throws std::invalid_argument for a seed or target the solve cannot start from.
void check_solve_inputs(int n, const Eigen::Vector2d& target, const VecRef& q0,
                        const IkOptions& options) {
  check_size("q0", q0.size(), n);
  if (!q0.allFinite()) throw std::invalid_argument("IK: q0 must be finite");
  if (!target.allFinite())
    throw std::invalid_argument("IK: target must be finite, got (" + format_number(target.x()) +
                                ", " + format_number(target.y()) + ")");
  validate(options);
  if (options.method == IkMethod::nr && n != 2)
    throw std::invalid_argument("IK method nr needs a square Jacobian (2 joints) but the arm has " +
                                std::to_string(n) + " joints");
}

}  // namespace

bool IkSolver::compute_step(const Eigen::Vector2d& e, const IkOptions& options) {
  const Eigen::Matrix2Xd& jac = jacobian_;
  switch (options.method) {
    case IkMethod::nr: {
      // Δq = J⁻¹ e
      Eigen::Matrix2d a = jac.leftCols<2>();
      Eigen::Vector2d x = e;
      const bool regular = lu_solve_in_place(a, x);
      step_ = x;
      return regular;
    }
    case IkMethod::pseudoinverse:
    case IkMethod::sr_inverse: {
      // Δq = Jᵀ (JJᵀ + μI)⁻¹ e, μ = 0 for the plain pseudoinverse
      Eigen::Matrix2d a;
      a.noalias() = jac * jac.transpose();
      if (options.method == IkMethod::sr_inverse) a.diagonal().array() += options.damping;
      Eigen::Vector2d x = e;
      const bool regular = lu_solve_in_place(a, x);
      step_.noalias() = jac.transpose() * x;
      return regular;
    }
    case IkMethod::lm:
    case IkMethod::lm_sugihara: {
      // Δq = (JᵀJ + λI)⁻¹ Jᵀe, λ = damping (+ ½ eᵀe for Sugihara)
      const double lambda = options.method == IkMethod::lm_sugihara
                                ? 0.5 * e.dot(e) + options.damping
                                : options.damping;
      normal_.noalias() = jac.transpose() * jac;
      normal_.diagonal().array() += lambda;
      step_.noalias() = jac.transpose() * e;
      return lu_solve_in_place(normal_, step_);
    }
  }
  return true;
}

double IkSolver::take_clipped_step(const IkOptions& options) {
  const Eigen::VectorXd& q_min = model_.q_min();
  const Eigen::VectorXd& q_max = model_.q_max();
  IkResult& r = result_;
  Eigen::VectorXd& q = r.q;
  // q' = clip(q + s·Δq)
  for (int i = 0; i < model_.dof(); ++i) {
    const double unclipped = q[i] + options.step_scale * step_[i];
    const double clipped = std::min(std::max(unclipped, q_min[i]), q_max[i]);
    r.joint_limits_hit = r.joint_limits_hit || clipped != unclipped;
    q_next_[i] = clipped;
  }
  const double moved = (q_next_ - q).norm();
  q = q_next_;
  return moved;
}

void IkSolver::run_attempt(const Eigen::Vector2d& target, const IkOptions& options) {
  IkResult& r = result_;
  Eigen::VectorXd& q = r.q;
  q = seed_;
  r.iterations = 0;
  r.status = IkStatus::max_iterations;
  r.joint_limits_hit = false;

  for (int it = 0; it < options.max_iterations; ++it) {
    ++r.iterations;
    forward_kinematics(model_, kin_, q);
    const Eigen::Vector2d e = target - kin_.endpoint();
    if (e.norm() <= options.position_tolerance) {
      r.status = IkStatus::converged;
      break;
    }
    endpoint_jacobian(kin_, jacobian_);
    if (!compute_step(e, options)) {
      r.status = IkStatus::singular;
      break;
    }
    if (take_clipped_step(options) <= options.step_tolerance) {
      r.status = IkStatus::stalled;
      break;
    }
  }

  r.position = endpoint_position(model_, q);
  r.residual = target - r.position;
  r.residual_norm = r.residual.norm();
  r.success = r.residual_norm <= options.position_tolerance;
}

namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

// The angle a ± k·2π nearest to the middle of [lo, hi], if one lies inside; else a unchanged.
double wrap_into_range(double a, double lo, double hi) {
  const double shifted = a - kTwoPi * std::round((a - 0.5 * (lo + hi)) / kTwoPi);
  return shifted >= lo && shifted <= hi ? shifted : a;
}

}  // namespace

bool IkSolver::make_seed(IkSeed seed, const Eigen::Vector2d& target) {
  const Eigen::VectorXd& lo = model_.q_min();
  const Eigen::VectorXd& hi = model_.q_max();
  const int n = model_.dof();
  switch (seed) {
    case IkSeed::start:
      seed_ = start_;
      return true;
    case IkSeed::wrapped: {
      // A joint pinned at q_max continues from q_max − 2π (and q_min from q_min + 2π).
      bool moved = false;
      seed_ = stopped_;
      for (int i = 0; i < n; ++i) {
        const double q = seed_[i];
        const double wrapped = q == hi[i] ? q - kTwoPi : q == lo[i] ? q + kTwoPi : q;
        if (wrapped != q && wrapped >= lo[i] && wrapped <= hi[i]) {
          seed_[i] = wrapped;
          moved = true;
        }
      }
      return moved;
    }
    case IkSeed::mirrored_elbow: {
      // Reflection about the line from joint 1 at angle θ: absolute angles φ → 2θ − φ, so
      // q₁ → 2θ − q₁ and every relative angle changes sign; then wrapped and clipped to range.
      // The stopped pose's endpoint lies near the target, so its mirror image does too.
      const double theta = std::atan2(target.y(), target.x() - model_.base_length());
      seed_[0] = 2.0 * theta - stopped_[0];
      for (int i = 1; i < n; ++i)
        seed_[i] = -stopped_[i];
      for (int i = 0; i < n; ++i)
        seed_[i] = std::min(std::max(wrap_into_range(seed_[i], lo[i], hi[i]), lo[i]), hi[i]);
      return true;
    }
    case IkSeed::mid_range:
      seed_ = 0.5 * (lo + hi);
      return true;
  }
  return false;
}

const IkResult& IkSolver::solve(const Eigen::Vector2d& target, const VecRef& q0,
                                const IkOptions& options) {
  check_solve_inputs(model_.dof(), target, q0, options);
  // q0 may alias result_.q: copy (clipped) before the first attempt overwrites it.
  start_ = q0.cwiseMax(model_.q_min()).cwiseMin(model_.q_max());
  make_seed(IkSeed::start, target);
  run_attempt(target, options);
  result_.attempts = 1;
  result_.seed = IkSeed::start;
  if (!options.retry_at_limits || result_.success || !result_.joint_limits_hit) return result_;

  stopped_ = result_.q;
  best_ = result_;
  int attempts = 1;
  for (IkSeed seed : {IkSeed::wrapped, IkSeed::mirrored_elbow, IkSeed::mid_range}) {
    if (!make_seed(seed, target)) continue;
    run_attempt(target, options);
    ++attempts;
    result_.seed = seed;
    if (result_.success) break;
    if (result_.residual_norm < best_.residual_norm) best_ = result_;
  }
  if (!result_.success) result_ = best_;
  result_.attempts = attempts;
  return result_;
}

IkResult solve_ik(const ArmModel& model, const Eigen::Vector2d& target, const VecRef& q0,
                  const IkOptions& options) {
  IkSolver solver(model);
  return solver.solve(target, q0, options);
}

}  // namespace skelarm
