#include "engine/control/mpc_gauss_newton.hpp"

#include <cmath>

#include "engine/control/mpc.hpp"
#include "engine/model/kinematics.hpp"

namespace skelarm {

GaussNewtonWorkspace::GaussNewtonWorkspace(int n, int horizon)
    : fz(static_cast<std::size_t>(horizon), Eigen::MatrixXd::Zero(2 * n, 2 * n)),
      fu(static_cast<std::size_t>(horizon), Eigen::MatrixXd::Zero(2 * n, n)),
      gain(static_cast<std::size_t>(horizon), Eigen::MatrixXd::Zero(n, 2 * n)),
      feedforward(Eigen::MatrixXd::Zero(n, horizon)),
      value_hessian(Eigen::MatrixXd::Zero(2 * n, 2 * n)),
      p_fz(value_hessian),
      qzz(value_hessian),
      p_fu(Eigen::MatrixXd::Zero(2 * n, n)),
      quz(Eigen::MatrixXd::Zero(n, 2 * n)),
      quu(Eigen::MatrixXd::Zero(n, n)),
      h_inv(quu),
      l_inv(quu),
      did_dq(quu),
      did_dv(quu),
      da_dq(quu),
      da_dv(quu),
      quu_llt(n),
      value_gradient(Eigen::VectorXd::Zero(2 * n)),
      qz(value_gradient),
      dz(value_gradient),
      dz_next(value_gradient),
      qu(Eigen::VectorXd::Zero(n)),
      du(qu),
      grad_q(qu),
      stage_hessian_q(quu),
      jac(Eigen::Matrix2Xd::Zero(2, n)) {}

namespace {

// H⁻¹ = L⁻ᵀL⁻¹ from the lower Cholesky factor L of H (lower triangle of `factor`), by plain
// loops: for the few joints of an arm they beat a triangular solve against the identity.
void inverse_from_cholesky(const Eigen::MatrixXd& factor, Eigen::MatrixXd& l_inv,
                           Eigen::MatrixXd& inverse) {
  const Eigen::Index n = factor.rows();
  for (Eigen::Index j = 0; j < n; ++j) {
    l_inv(j, j) = 1.0 / factor(j, j);
    for (Eigen::Index i = j + 1; i < n; ++i) {
      double sum = 0;
      for (Eigen::Index k = j; k < i; ++k)
        sum += factor(i, k) * l_inv(k, j);
      l_inv(i, j) = -sum / factor(i, i);
    }
  }
  for (Eigen::Index i = 0; i < n; ++i)
    for (Eigen::Index j = 0; j <= i; ++j) {
      double sum = 0;
      for (Eigen::Index k = i; k < n; ++k)
        sum += l_inv(k, i) * l_inv(k, j);
      inverse(i, j) = inverse(j, i) = sum;
    }
}

}  // namespace

void MpcProblem::add_stage_model(int k, Eigen::VectorXd& gz, Eigen::MatrixXd& hzz) {
  const int n = model_.dof();
  const MpcOptions& o = options_;
  const bool terminal = k == o.horizon;
  const Eigen::VectorXd& qmin = model_.q_min();
  const Eigen::VectorXd& qmax = model_.q_max();
  for (int i = 0; i < n; ++i) {
    const double wq = o.q_weight[i] + (terminal ? o.terminal_weight[i] : 0.0);
    gz[i] += 2.0 * wq * (q_(i, k) - q_ref_(i, k));
    hzz(i, i) += 2.0 * wq;
    gz[n + i] += 2.0 * o.dq_weight[i] * (dq_(i, k) - dq_ref_(i, k));
    hzz(n + i, n + i) += 2.0 * o.dq_weight[i];
    if (o.limit_weight > 0) {
      const double over = std::max(0.0, q_(i, k) - qmax[i]);
      const double under = std::max(0.0, qmin[i] - q_(i, k));
      gz[i] += 2.0 * o.limit_weight * (over - under);
      if (over > 0 || under > 0) hzz(i, i) += 2.0 * o.limit_weight;
    }
  }
  if (o.endpoint_weight > 0) {
    forward_kinematics(model_, kin_, q_.col(k));
    const Eigen::Vector2d e = kin_.endpoint() - p_ref_.col(k);
    endpoint_jacobian(kin_, gn_.jac);
    gz.head(n).noalias() += (2.0 * o.endpoint_weight) * (gn_.jac.transpose() * e);
    hzz.topLeftCorner(n, n).noalias() += (2.0 * o.endpoint_weight) * gn_.jac.transpose() * gn_.jac;
  }
}

// z_{k+1} = f(z_k, τ_k) linearised at step k: with ∂q̈/∂q = −H⁻¹∂ID/∂q, ∂q̈/∂q̇ = −H⁻¹∂ID/∂q̇
// and ∂q̈/∂τ = H⁻¹, the Euler step gives F_z = [I + Δt²A_q, ΔtI + Δt²A_q̇; ΔtA_q, I + ΔtA_q̇]
// and F_u = [Δt²H⁻¹; ΔtH⁻¹]. F_z is not needed at k = 0 (the state there is given).
void MpcProblem::linearise_step(int k) {
  const int n = model_.dof();
  const double dt = options_.dt;
  GaussNewtonWorkspace& w = gn_;
  const auto& llt = llt_[static_cast<std::size_t>(k)];
  inverse_from_cholesky(llt.matrixLLT(), w.l_inv, w.h_inv);
  Eigen::MatrixXd& fu = w.fu[static_cast<std::size_t>(k)];
  fu.topRows(n) = (dt * dt) * w.h_inv;
  fu.bottomRows(n) = dt * w.h_inv;
  if (k == 0) return;
  inverse_dynamics_derivatives(model_, dws_, q_.col(k), dq_.col(k), a_.col(k), {}, w.did_dq,
                               w.did_dv);
  w.da_dq.noalias() = -w.h_inv * w.did_dq;
  w.da_dv.noalias() = -w.h_inv * w.did_dv;
  Eigen::MatrixXd& fz = w.fz[static_cast<std::size_t>(k)];
  fz.setIdentity();
  fz.topLeftCorner(n, n) += (dt * dt) * w.da_dq;
  fz.topRightCorner(n, n) = (dt * dt) * w.da_dv;
  fz.topRightCorner(n, n).diagonal().array() += dt;
  fz.bottomLeftCorner(n, n) = dt * w.da_dq;
  fz.bottomRightCorner(n, n) += dt * w.da_dv;
}

bool MpcProblem::gauss_newton_step(const double* u, double* step, double* predicted_decrease) {
  if (!rollout(u)) return false;
  const int n = model_.dof(), N = options_.horizon;
  const double two_r = 2.0 * options_.tau_weight;
  GaussNewtonWorkspace& w = gn_;
  // Value function V_{k+1}(δz) = ½δzᵀPδz + pᵀδz of the quadratic model, from the terminal stage.
  Eigen::MatrixXd& P = w.value_hessian;
  Eigen::VectorXd& p = w.value_gradient;
  P.setZero();
  p.setZero();
  add_stage_model(N, p, P);
  double dv = 0;  // the model's change of cost, Σ ½ d_kᵀ Q_u,k (<= 0)
  for (int k = N - 1; k >= 0; --k) {
    linearise_step(k);
    const Eigen::MatrixXd& fu = w.fu[static_cast<std::size_t>(k)];
    const Eigen::MatrixXd& fz = w.fz[static_cast<std::size_t>(k)];
    const Eigen::Map<const Eigen::VectorXd> tau(u + k * n, n);
    w.p_fu.noalias() = P * fu;
    w.quu.noalias() = fu.transpose() * w.p_fu;
    w.quu.diagonal().array() += two_r;
    w.qu.noalias() = fu.transpose() * p;
    w.qu += two_r * tau;
    w.quu_llt.compute(w.quu);
    if (w.quu_llt.info() != Eigen::Success) return false;
    // d_k = −Q_uu⁻¹Q_u, K_k = −Q_uu⁻¹Q_uz; then V_k: p = Q_z + Q_uzᵀd, P = Q_zz + Q_uzᵀK.
    w.du = -w.qu;
    w.quu_llt.solveInPlace(w.du);
    w.feedforward.col(k) = w.du;
    dv += 0.5 * w.du.dot(w.qu);
    if (k == 0) break;
    Eigen::MatrixXd& gain = w.gain[static_cast<std::size_t>(k)];
    w.quz.noalias() = w.p_fu.transpose() * fz;
    gain = -w.quz;
    w.quu_llt.solveInPlace(gain);
    w.p_fz.noalias() = P * fz;
    w.qzz.noalias() = fz.transpose() * w.p_fz;
    w.qz.noalias() = fz.transpose() * p;
    add_stage_model(k, w.qz, w.qzz);
    p = w.qz;
    p.noalias() += w.quz.transpose() * w.du;
    P = w.qzz;
    P.noalias() += w.quz.transpose() * gain;
    for (int i = 0; i < 2 * n; ++i)
      for (int j = i + 1; j < 2 * n; ++j)
        P(i, j) = P(j, i) = 0.5 * (P(i, j) + P(j, i));
  }
  // The open-loop step: δτ_k = d_k + K_k δz_k along the linearised rollout from δz_0 = 0.
  w.dz.setZero();
  for (int k = 0; k < N; ++k) {
    Eigen::Map<Eigen::VectorXd> dtau(step + k * n, n);
    dtau = w.feedforward.col(k);
    if (k > 0) {
      dtau.noalias() += w.gain[static_cast<std::size_t>(k)] * w.dz;
      w.dz_next.noalias() = w.fz[static_cast<std::size_t>(k)] * w.dz;
    } else {
      w.dz_next.setZero();
    }
    w.dz_next.noalias() += w.fu[static_cast<std::size_t>(k)] * dtau;
    w.dz.swap(w.dz_next);
  }
  *predicted_decrease = -dv;
  return std::isfinite(dv);
}

namespace {

// The model's predicted decrease below this fraction of the cost ends the solve as converged.
constexpr double kRelativeTolerance = 1e-10;
// Armijo constant of the line search and its smallest step fraction.
constexpr double kSufficientDecrease = 1e-4;
constexpr double kSmallestStep = 1.0 / 1024.0;

bool within(const std::vector<double>& x, const std::vector<double>& lower,
            const std::vector<double>& upper) {
  for (std::size_t j = 0; j < lower.size(); ++j)
    if (x[j] < lower[j] || x[j] > upper[j]) return false;
  return true;
}

}  // namespace

GaussNewtonOutcome solve_gauss_newton(MpcProblem& problem, std::vector<double>& u,
                                      const std::vector<double>& lower,
                                      const std::vector<double>& upper, int max_evaluations,
                                      std::vector<double>& step, std::vector<double>& trial) {
  GaussNewtonOutcome out{.status = MpcStatus::failure};
  double cost = problem.cost(u.data(), nullptr);
  ++out.evaluations;
  if (!std::isfinite(cost)) return out;
  while (true) {
    double predicted = 0;
    if (!problem.gauss_newton_step(u.data(), step.data(), &predicted) || !(predicted >= 0))
      return out;
    if (predicted <= kRelativeTolerance * cost) {
      out.status = MpcStatus::ftol_reached;
      break;
    }
    // Backtracking: the step fraction α is accepted once J(u + αδ) <= J(u) − 2cα·predicted
    // (the model's slope along δ is −2·predicted).
    bool accepted = false;
    for (double alpha = 1.0; alpha >= kSmallestStep && out.evaluations < max_evaluations;
         alpha *= 0.5) {
      for (std::size_t j = 0; j < u.size(); ++j)
        trial[j] = u[j] + alpha * step[j];
      if (!lower.empty() && !within(trial, lower, upper)) return out;
      const double trial_cost = problem.cost(trial.data(), nullptr);
      ++out.evaluations;
      if (trial_cost <= cost - 2.0 * kSufficientDecrease * alpha * predicted) {
        u.swap(trial);
        cost = trial_cost;
        accepted = true;
        break;
      }
    }
    if (out.evaluations >= max_evaluations) {
      out.status = MpcStatus::maxeval_reached;
      break;
    }
    if (!accepted) {
      out.status = MpcStatus::roundoff_limited;
      break;
    }
  }
  out.usable = true;
  return out;
}

}  // namespace skelarm
