#include "engine/control/mpc.hpp"

#include <nlopt.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <stdexcept>
#include <string>

#include "engine/model/kinematics.hpp"

namespace skelarm {

MpcOptions default_mpc_options(int dof, double dt) {
  MpcOptions o;
  o.dt = dt;
  o.q_weight = Eigen::VectorXd::Constant(dof, 10.0);
  o.dq_weight = Eigen::VectorXd::Constant(dof, 1.0);
  o.terminal_weight = Eigen::VectorXd::Constant(dof, 50.0);
  return o;
}

namespace {

// hard_limits keeps predictions this far inside the limits (rad), so that the plant, which uses
// the same Euler step, stays strictly off its hard stops despite the solver's tolerance.
constexpr double kLimitMargin = 1e-6;

// The options, checked for an n-joint arm.
MpcOptions validated(MpcOptions o, int n) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("mpc: " + what); };
  if (o.horizon < 1) fail("horizon must be >= 1, got " + std::to_string(o.horizon));
  if (!(o.dt > 0) || !std::isfinite(o.dt)) fail("dt must be > 0");
  if (o.max_iter < 1) fail("max_iter must be >= 1, got " + std::to_string(o.max_iter));
  check_size("mpc q_weight", o.q_weight.size(), n);
  check_size("mpc dq_weight", o.dq_weight.size(), n);
  check_size("mpc terminal_weight", o.terminal_weight.size(), n);
  if (o.tau_max.size() != 0) {
    check_size("mpc tau_max", o.tau_max.size(), n);
    if (!(o.tau_max.array() > 0).all()) fail("tau_max must be > 0");
  }
  for (const Eigen::VectorXd* w : {&o.q_weight, &o.dq_weight, &o.terminal_weight})
    if (!w->allFinite() || (w->array() < 0).any()) fail("weights must be finite and >= 0");
  if (!(o.tau_weight >= 0) || !(o.limit_weight >= 0) || !(o.endpoint_weight >= 0) ||
      !std::isfinite(o.tau_weight + o.limit_weight + o.endpoint_weight))
    fail("tau_weight, limit_weight and endpoint_weight must be finite and >= 0");
  return o;
}

}  // namespace

MpcProblem::MpcProblem(ArmModel model, MpcOptions options)
    : model_(std::move(model)),
      options_(validated(std::move(options), model_.dof())),
      ws_(model_),
      dws_(model_),
      kin_(model_),
      gn_(model_.dof(), options_.horizon) {
  const int n = model_.dof(), N = options_.horizon;
  // Constructed in place: copying a never-computed Eigen::LLT reads its uninitialised status.
  llt_.reserve(static_cast<std::size_t>(N));
  for (int k = 0; k < N; ++k)
    llt_.emplace_back(n);
  q_ = Eigen::MatrixXd::Zero(n, N + 1);
  dq_ = Eigen::MatrixXd::Zero(n, N + 1);
  a_ = Eigen::MatrixXd::Zero(n, N);
  q_ref_ = Eigen::MatrixXd::Zero(n, N + 1);
  dq_ref_ = Eigen::MatrixXd::Zero(n, N + 1);
  p_ref_ = Eigen::Matrix2Xd::Zero(2, N + 1);
  for (Eigen::VectorXd* v : {&q0_, &dq0_, &lam_q_, &lam_dq_, &g_a_, &w_, &tmp_})
    *v = Eigen::VectorXd::Zero(n);
  for (Eigen::MatrixXd* m : {&did_dq_, &did_dv_, &da_dq_, &da_dv_})
    *m = Eigen::MatrixXd::Zero(n, n);
  sens_ = Eigen::MatrixXd::Zero(2 * n, n * N);
  sens_next_ = sens_;
  jac_ = Eigen::Matrix2Xd::Zero(2, n);
}

void MpcProblem::set_problem(const RobotState& state, const Eigen::MatrixXd& q_ref,
                             const Eigen::MatrixXd& dq_ref, const Eigen::Matrix2Xd& p_ref) {
  q0_ = state.q;
  dq0_ = state.dq;
  q_ref_ = q_ref;
  dq_ref_ = dq_ref;
  if (options_.endpoint_weight > 0) p_ref_ = p_ref;
  last_u_.clear();
}

bool MpcProblem::rollout(const double* u) {
  const int n = model_.dof(), N = options_.horizon;
  const std::size_t nu = static_cast<std::size_t>(n * N);
  // NLopt asks for the cost and the constraints at the same point: reuse that rollout.
  if (!last_u_.empty() && std::equal(u, u + nu, last_u_.begin())) return true;
  const double dt = options_.dt;
  q_.col(0) = q0_;
  dq_.col(0) = dq0_;
  bool ok = true;
  for (int k = 0; k < N && ok; ++k) {
    const Eigen::Map<const Eigen::VectorXd> tau(u + k * n, n);
    // q̈_k = FD(q_k, q̇_k, τ_k); semi-implicit Euler:
    // q̇_{k+1} = q̇_k + Δt q̈_k, q_{k+1} = q_k + Δt q̇_{k+1}
    bias_and_mass_matrix(model_, ws_, q_.col(k), dq_.col(k));
    auto& llt = llt_[static_cast<std::size_t>(k)];
    llt.compute(ws_.mass_matrix);
    if (llt.info() != Eigen::Success) {
      ok = false;
      break;
    }
    tmp_ = tau - ws_.bias;
    llt.solveInPlace(tmp_);
    a_.col(k) = tmp_;
    dq_.col(k + 1) = dq_.col(k) + dt * a_.col(k);
    q_.col(k + 1) = q_.col(k) + dt * dq_.col(k + 1);
  }
  ok = ok && q_.allFinite() && dq_.allFinite();
  if (ok)
    last_u_.assign(u, u + nu);
  else
    last_u_.clear();
  return ok;
}

double MpcProblem::cost(const double* u, double* grad) {
  const int n = model_.dof(), N = options_.horizon;
  if (!rollout(u)) return std::numeric_limits<double>::infinity();
  const MpcOptions& o = options_;
  const double dt = o.dt;
  const bool endpoint = o.endpoint_weight > 0;
  const bool limits = o.limit_weight > 0;
  const Eigen::VectorXd& qmin = model_.q_min();
  const Eigen::VectorXd& qmax = model_.q_max();

  // ∂/∂q of the q-only terms at step k (limit penalty, endpoint term) added into g; returns cost.
  auto position_terms = [&](int k, Eigen::VectorXd* g) {
    double c = 0;
    if (limits) {
      for (int i = 0; i < n; ++i) {
        const double over = std::max(0.0, q_(i, k) - qmax[i]);
        const double under = std::max(0.0, qmin[i] - q_(i, k));
        c += o.limit_weight * (over * over + under * under);
        if (g) (*g)[i] += 2.0 * o.limit_weight * (over - under);
      }
    }
    if (endpoint) {
      // (p(q_k) − p_r,k)ᵀ Q_p (p(q_k) − p_r,k)
      forward_kinematics(model_, kin_, q_.col(k));
      const Eigen::Vector2d e = kin_.endpoint() - p_ref_.col(k);
      c += o.endpoint_weight * e.squaredNorm();
      if (g) {
        endpoint_jacobian(kin_, jac_);
        g->noalias() += 2.0 * o.endpoint_weight * (jac_.transpose() * e);
      }
    }
    return c;
  };

  double J = 0;
  for (int k = 0; k < N; ++k) {
    const Eigen::Map<const Eigen::VectorXd> tau(u + k * n, n);
    J += o.tau_weight * tau.squaredNorm();
    if (k == 0) continue;  // the current state is given: its terms are constant
    const auto eq = q_.col(k) - q_ref_.col(k);
    const auto ev = dq_.col(k) - dq_ref_.col(k);
    J += eq.cwiseAbs2().dot(o.q_weight) + ev.cwiseAbs2().dot(o.dq_weight);
    J += position_terms(k, nullptr);
  }
  const auto eN = q_.col(N) - q_ref_.col(N);
  const auto evN = dq_.col(N) - dq_ref_.col(N);
  J += eN.cwiseAbs2().dot(o.terminal_weight + o.q_weight) + evN.cwiseAbs2().dot(o.dq_weight);
  J += position_terms(N, nullptr);
  if (!grad) return J;

  // Adjoint pass: λ = ∂J/∂(q_N, q̇_N), then back through each step.
  lam_q_ = 2.0 * (o.terminal_weight + o.q_weight).cwiseProduct(eN);
  position_terms(N, &lam_q_);
  lam_dq_ = 2.0 * o.dq_weight.cwiseProduct(evN);
  for (int k = N - 1; k >= 0; --k) {
    // g_a = ∂J/∂q̈_k = Δt λ_q̇' + Δt² λ_q';  w = H⁻¹ g_a = ∂J/∂τ_k (dynamics part)
    g_a_ = dt * lam_dq_ + (dt * dt) * lam_q_;
    w_ = g_a_;
    llt_[static_cast<std::size_t>(k)].solveInPlace(w_);
    Eigen::Map<Eigen::VectorXd> gk(grad + k * n, n);
    const Eigen::Map<const Eigen::VectorXd> tau(u + k * n, n);
    gk = w_ + 2.0 * o.tau_weight * tau;
    if (k == 0) break;  // the state at k = 0 is given
    inverse_dynamics_derivatives(model_, dws_, q_.col(k), dq_.col(k), a_.col(k), {}, did_dq_,
                                 did_dv_);
    // λ_q = λ_q' − (∂ID/∂q)ᵀ w + stage;  λ_q̇ = Δt λ_q' + λ_q̇' − (∂ID/∂q̇)ᵀ w + stage
    lam_dq_ += dt * lam_q_;
    lam_dq_.noalias() -= did_dv_.transpose() * w_;
    lam_dq_ += 2.0 * o.dq_weight.cwiseProduct(dq_.col(k) - dq_ref_.col(k));
    lam_q_.noalias() -= did_dq_.transpose() * w_;
    lam_q_ += 2.0 * o.q_weight.cwiseProduct(q_.col(k) - q_ref_.col(k));
    position_terms(k, &lam_q_);
  }
  return J;
}

void MpcProblem::limit_constraints(const double* u, double* c, double* grad) {
  const int n = model_.dof(), N = options_.horizon;
  const int nu = n * N;
  const bool ok = rollout(u);
  const Eigen::VectorXd& qmin = model_.q_min();
  const Eigen::VectorXd& qmax = model_.q_max();
  for (int k = 1; k <= N; ++k)
    for (int i = 0; i < n; ++i) {
      const int row = 2 * ((k - 1) * n + i);
      const double qk = ok ? q_(i, k) : std::numeric_limits<double>::infinity();
      c[row] = qk - (qmax[i] - kLimitMargin);
      c[row + 1] = (qmin[i] + kLimitMargin) - qk;
    }
  if (!grad || !ok) return;
  // Forward sensitivities S_k = ∂(q_k, q̇_k)/∂u, step by step:
  // S_v' = S_v + Δt (∂a/∂q S_q + ∂a/∂q̇ S_v + [H⁻¹ at block k]);  S_q' = S_q + Δt S_v'
  const double dt = options_.dt;
  sens_.setZero();
  for (int k = 0; k < N; ++k) {
    auto& llt = llt_[static_cast<std::size_t>(k)];
    inverse_dynamics_derivatives(model_, dws_, q_.col(k), dq_.col(k), a_.col(k), {}, did_dq_,
                                 did_dv_);
    da_dq_ = -did_dq_;
    llt.solveInPlace(da_dq_);
    da_dv_ = -did_dv_;
    llt.solveInPlace(da_dv_);
    const auto Sq = sens_.topRows(n);
    const auto Sv = sens_.bottomRows(n);
    sens_next_.bottomRows(n) = Sv;
    sens_next_.bottomRows(n).noalias() += dt * (da_dq_ * Sq);
    sens_next_.bottomRows(n).noalias() += dt * (da_dv_ * Sv);
    da_dq_.setIdentity();
    llt.solveInPlace(da_dq_);
    sens_next_.bottomRows(n).middleCols(k * n, n) += dt * da_dq_;
    sens_next_.topRows(n) = Sq + dt * sens_next_.bottomRows(n);
    sens_.swap(sens_next_);
    for (int i = 0; i < n; ++i) {
      const int row = 2 * (k * n + i);
      for (int j = 0; j < nu; ++j) {
        grad[row * nu + j] = sens_(i, j);
        grad[(row + 1) * nu + j] = -sens_(i, j);
      }
    }
  }
}

// ---------------------------------------------------------------------------------------------

// The status values are NLopt's result codes, so the mpc_status channel keeps recording them.
static_assert(static_cast<int>(MpcStatus::success) == NLOPT_SUCCESS);
static_assert(static_cast<int>(MpcStatus::stopval_reached) == NLOPT_STOPVAL_REACHED);
static_assert(static_cast<int>(MpcStatus::ftol_reached) == NLOPT_FTOL_REACHED);
static_assert(static_cast<int>(MpcStatus::xtol_reached) == NLOPT_XTOL_REACHED);
static_assert(static_cast<int>(MpcStatus::maxeval_reached) == NLOPT_MAXEVAL_REACHED);
static_assert(static_cast<int>(MpcStatus::maxtime_reached) == NLOPT_MAXTIME_REACHED);
static_assert(static_cast<int>(MpcStatus::failure) == NLOPT_FAILURE);
static_assert(static_cast<int>(MpcStatus::invalid_args) == NLOPT_INVALID_ARGS);
static_assert(static_cast<int>(MpcStatus::out_of_memory) == NLOPT_OUT_OF_MEMORY);
static_assert(static_cast<int>(MpcStatus::roundoff_limited) == NLOPT_ROUNDOFF_LIMITED);
static_assert(static_cast<int>(MpcStatus::forced_stop) == NLOPT_FORCED_STOP);

namespace {

// Name and meaning of each status.
struct StatusText {
  MpcStatus status;
  const char* name;
  const char* message;
};

constexpr std::array<StatusText, 12> kStatusTexts{{
    {MpcStatus::not_solved, "not_solved", "no MPC solve has run since the last reset"},
    {MpcStatus::success, "success", "the optimiser converged"},
    {MpcStatus::stopval_reached, "stopval_reached", "the cost reached the stop value"},
    {MpcStatus::ftol_reached, "ftol_reached",
     "the cost stopped improving (relative tolerance reached)"},
    {MpcStatus::xtol_reached, "xtol_reached", "the torques stopped changing (tolerance reached)"},
    {MpcStatus::maxeval_reached, "maxeval_reached",
     "the evaluation budget (3 x max_iter) ran out; the best point so far is applied"},
    {MpcStatus::maxtime_reached, "maxtime_reached",
     "the solve hit its time guard; the best point is applied"},
    {MpcStatus::failure, "failure",
     "the optimiser failed; the shifted previous solution is applied"},
    {MpcStatus::invalid_args, "invalid_args",
     "the optimiser rejected its arguments; the shifted previous solution is applied"},
    {MpcStatus::out_of_memory, "out_of_memory",
     "the optimiser ran out of memory; the shifted previous solution is applied"},
    {MpcStatus::roundoff_limited, "roundoff_limited",
     "rounding limited further progress; the point reached is applied"},
    {MpcStatus::forced_stop, "forced_stop",
     "the cost or constraints failed; the shifted previous solution is applied"},
}};

const StatusText* find_status_text(MpcStatus status) {
  for (const StatusText& t : kStatusTexts)
    if (t.status == status) return &t;
  return nullptr;
}

}  // namespace

const char* to_string(MpcStatus status) {
  const StatusText* t = find_status_text(status);
  return t ? t->name : "unknown";
}

const char* describe(MpcStatus status) {
  const StatusText* t = find_status_text(status);
  return t ? t->message : "unknown MPC status";
}

bool is_usable(MpcStatus status) {
  return static_cast<int>(status) > 0 || status == MpcStatus::roundoff_limited;
}

// What the NLopt callbacks share with update(). Nothing may cross NLopt's C boundary, so a
// failure stops the solve and is kept here: a std::exception's message or the non-finite value
// in `failure`, any other exception in `rethrow` (rethrown once NLopt has returned).
struct MpcNloptCallback {
  MpcProblem* problem{nullptr};
  nlopt_opt opt{nullptr};
  int evaluations{0};
  std::string failure{};
  std::exception_ptr rethrow{};
  bool failed() const { return !failure.empty() || rethrow; }
};

namespace {

void stop_solve(MpcNloptCallback& cb, const char* why) {
  // An empty what() still has to count as a failure.
  if (!cb.failed()) cb.failure = *why != '\0' ? why : "an exception with an empty message";
  nlopt_force_stop(cb.opt);
}

// Runs `body` for a callback; a thrown exception stops the solve and keeps its cause.
template <class Body>
void guarded(MpcNloptCallback& cb, Body&& body) {
  try {
    body();
  } catch (const std::exception& e) {
    stop_solve(cb, e.what());
  } catch (...) {  // not a std::exception: kept whole and rethrown after nlopt_optimize
    cb.rethrow = std::current_exception();
    nlopt_force_stop(cb.opt);
  }
}

double objective(unsigned /*n*/, const double* x, double* grad, void* data) {
  auto* cb = static_cast<MpcNloptCallback*>(data);
  ++cb->evaluations;
  double J = std::numeric_limits<double>::max();
  guarded(*cb, [&] {
    const double cost = cb->problem->cost(x, grad);
    const auto nu = static_cast<std::ptrdiff_t>(cb->problem->dof() * cb->problem->horizon());
    if (!std::isfinite(cost)) return stop_solve(*cb, "the rollout cost is not finite");
    if (grad && !std::all_of(grad, grad + nu, [](double g) { return std::isfinite(g); }))
      return stop_solve(*cb, "the cost gradient is not finite");
    J = cost;
  });
  return cb->failed() ? std::numeric_limits<double>::max() : J;
}

void constraints(unsigned /*m*/, double* result, unsigned /*n*/, const double* x, double* grad,
                 void* data) {
  auto* cb = static_cast<MpcNloptCallback*>(data);
  guarded(*cb, [&] { cb->problem->limit_constraints(x, result, grad); });
}

}  // namespace

void JointSpaceMPC::OptimiserDeleter::operator()(nlopt_opt_s* opt) const {
  nlopt_destroy(opt);
}

JointSpaceMPC::JointSpaceMPC(ArmModel model, std::shared_ptr<const JointReference> reference,
                             MpcOptions options, std::shared_ptr<const TaskReference> task)
    : TrackingController(std::move(reference), model.dof()),
      problem_(std::move(model), std::move(options)),
      task_(std::move(task)) {
  const MpcOptions& o = problem_.options();
  const int n = problem_.dof(), N = o.horizon;
  if (o.endpoint_weight > 0 && !task_)
    throw std::invalid_argument("mpc: endpoint_weight > 0 needs a task-space reference");
  const auto nu = static_cast<std::size_t>(n * N);
  u_.assign(nu, 0.0);
  u_prev_ = u_;
  q_ref_h_ = Eigen::MatrixXd::Zero(n, N + 1);
  dq_ref_h_ = Eigen::MatrixXd::Zero(n, N + 1);
  p_ref_h_ = Eigen::Matrix2Xd::Zero(2, N + 1);
  qk_ = dqk_ = ddqk_ = Eigen::VectorXd::Zero(n);
  opt_.reset(
      nlopt_create(o.hard_limits ? NLOPT_LD_SLSQP : NLOPT_LD_LBFGS, static_cast<unsigned>(nu)));
  if (!opt_) throw std::runtime_error("mpc: NLopt could not create the optimiser");
  nlopt_opt opt = opt_.get();
  if (o.tau_max.size() != 0) {
    lb_.resize(nu);
    ub_.resize(nu);
    for (std::size_t j = 0; j < nu; ++j) {
      ub_[j] = o.tau_max[static_cast<Eigen::Index>(j % static_cast<std::size_t>(n))];
      lb_[j] = -ub_[j];
    }
    nlopt_set_lower_bounds(opt, lb_.data());
    nlopt_set_upper_bounds(opt, ub_.data());
  }
  nlopt_set_maxeval(opt, 3 * o.max_iter);
  nlopt_set_ftol_rel(opt, 1e-12);
  nlopt_set_maxtime(opt, 5.0);  // a guard against a hang; never reached in normal solves
  tol_.assign(static_cast<std::size_t>(2 * n * N), 1e-9);
  // The callbacks are registered once: re-adding the constraint per solve allocates.
  callback_ =
      std::make_unique<MpcNloptCallback>(MpcNloptCallback{.problem = &problem_, .opt = opt});
  nlopt_set_min_objective(opt, objective, callback_.get());
  if (o.hard_limits)
    nlopt_add_inequality_mconstraint(opt, static_cast<unsigned>(2 * n * N), constraints,
                                     callback_.get(), tol_.data());
  gn_step_.assign(nu, 0.0);
  gn_trial_.assign(nu, 0.0);
  violation_.assign(tol_.size(), 0.0);
}

JointSpaceMPC::~JointSpaceMPC() = default;

void JointSpaceMPC::reset(double /*t*/, const RobotState& /*state*/) {
  std::fill(u_.begin(), u_.end(), 0.0);
  u_prev_ = u_;
  solves_ = fallbacks_ = infeasible_ = 0;
  info_ = {};
}

void JointSpaceMPC::shift_solution() {
  // Warm start: drop τ_0, repeat the last torque.
  const int n = problem_.dof();
  std::copy(u_.begin() + n, u_.end(), u_.begin());
  std::copy(u_.end() - 2 * n, u_.end() - n, u_.end() - n);
}

void JointSpaceMPC::update(double t, const RobotState& state) {
  const MpcOptions& o = problem_.options();
  const int N = o.horizon;
  // Reference over the horizon at t + k·Δt, k = 0..N.
  for (int k = 0; k <= N; ++k) {
    const double tk = t + k * o.dt;
    reference_->sample(tk, qk_, dqk_, ddqk_);
    q_ref_h_.col(k) = qk_;
    dq_ref_h_.col(k) = dqk_;
    if (o.endpoint_weight > 0) p_ref_h_.col(k) = task_->sample(tk).p;
  }
  problem_.set_problem(state, q_ref_h_, dq_ref_h_, p_ref_h_);
  if (solves_ > 0) shift_solution();
  if (!lb_.empty())
    for (std::size_t j = 0; j < u_.size(); ++j)
      u_[j] = std::clamp(u_[j], lb_[j], ub_[j]);
  u_prev_ = u_;

  // Gauss–Newton first (it converges in two or three rollouts from the shifted solution);
  // NLopt from the same start when it cannot finish (hard limits, a bound in the way, a failure).
  const auto start = std::chrono::steady_clock::now();
  GaussNewtonOutcome gauss_newton{};
  if (!o.hard_limits) {
    try {
      gauss_newton =
          solve_gauss_newton(problem_, u_, lb_, ub_, 3 * o.max_iter, gn_step_, gn_trial_);
    } catch (const std::exception&) {
      gauss_newton.usable = false;  // NLopt repeats the solve and keeps the cause
    }
  }
  int code = static_cast<int>(gauss_newton.status);
  std::string failure;
  int evaluations = gauss_newton.evaluations;
  if (!gauss_newton.usable) {
    u_ = u_prev_;
    code = solve_with_nlopt(failure, evaluations);
  }
  const auto stop = std::chrono::steady_clock::now();
  ++solves_;
  info_ = {};
  info_.solve_time = std::chrono::duration<double>(stop - start).count();
  info_.evaluations = evaluations;
  record_outcome(code, failure);
}

int JointSpaceMPC::solve_with_nlopt(std::string& failure, int& evaluations) {
  MpcNloptCallback& cb = *callback_;
  cb.evaluations = 0;
  cb.failure.clear();
  cb.rethrow = nullptr;
  double J = 0;
  const nlopt_result r = nlopt_optimize(opt_.get(), u_.data(), &J);
  if (cb.rethrow) std::rethrow_exception(cb.rethrow);
  evaluations += cb.evaluations;
  failure = cb.failure;
  return static_cast<int>(r);
}

// Status, fallback, applied cost and (hard_limits) violation of the solve that just ended.
void JointSpaceMPC::record_outcome(int nlopt_code, const std::string& failure) {
  const MpcOptions& o = problem_.options();
  info_.status = static_cast<MpcStatus>(nlopt_code);
  info_.failure = failure;
  const bool usable = failure.empty() && is_usable(info_.status) &&
                      std::all_of(u_.begin(), u_.end(), [](double x) { return std::isfinite(x); });
  if (!usable) {
    u_ = u_prev_;
    info_.fallback = true;
    ++fallbacks_;
  }
  info_.cost = problem_.cost(u_.data(), nullptr);
  if (o.hard_limits) {
    problem_.limit_constraints(u_.data(), violation_.data(), nullptr);
    // Violation of the limits themselves (the constraints hold kLimitMargin inside them).
    info_.max_violation =
        std::max(0.0, *std::max_element(violation_.begin(), violation_.end()) - kLimitMargin);
    info_.infeasible = info_.max_violation > 1e-6;
    if (info_.infeasible) ++infeasible_;
  }
}

void JointSpaceMPC::control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) {
  sample_errors(t, state);
  tau = Eigen::Map<const Eigen::VectorXd>(u_.data(), problem_.dof());
}

std::vector<ChannelInfo> JointSpaceMPC::channels() const {
  std::vector<ChannelInfo> c = TrackingController::channels();
  c.push_back(ChannelInfo{
      .name = "mpc_solve_time", .width = 0, .unit = "s", .label = "MPC solve wall time"});
  c.push_back(ChannelInfo{
      .name = "mpc_evaluations", .width = 0, .unit = "1", .label = "MPC cost evaluations"});
  c.push_back(
      ChannelInfo{.name = "mpc_status", .width = 0, .unit = "1", .label = "NLopt result code"});
  c.push_back(ChannelInfo{.name = "mpc_fallback",
                          .width = 0,
                          .unit = "1",
                          .label = "1 when the shifted previous solution was used"});
  c.push_back(ChannelInfo{
      .name = "mpc_cost", .width = 0, .unit = "1", .label = "MPC cost of the applied sequence"});
  if (problem_.options().hard_limits)
    c.push_back(ChannelInfo{.name = "mpc_max_violation",
                            .width = 0,
                            .unit = "rad",
                            .label = "worst predicted joint-limit violation"});
  return c;
}

void JointSpaceMPC::record(StateLog& log, int first_index) const {
  TrackingController::record(log, first_index);
  log.set(first_index + 2, info_.solve_time);
  log.set(first_index + 3, static_cast<double>(info_.evaluations));
  log.set(first_index + 4, static_cast<double>(static_cast<int>(info_.status)));
  log.set(first_index + 5, info_.fallback ? 1.0 : 0.0);
  log.set(first_index + 6, info_.cost);
  if (problem_.options().hard_limits) log.set(first_index + 7, info_.max_violation);
}

}  // namespace skelarm
