#pragma once
/// @file The Gauss–Newton solver of the MPC problem: the rollout linearised along the current
/// torque sequence, the quadratic model of the cost (Gauss–Newton curvature of each squared
/// residual) minimised exactly by a Riccati recursion over the horizon, and a backtracking line
/// search on the true cost. Its workspace is sized once per problem.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <vector>

namespace skelarm {

class MpcProblem;
enum class MpcStatus : int;  // engine/control/mpc.hpp

/// Scratch of MpcProblem::gauss_newton_step for an n-joint arm over N steps, sized once.
struct GaussNewtonWorkspace {
  /// Matrices of the sizes of an n-joint arm and an N-step horizon.
  GaussNewtonWorkspace(int n, int horizon);
  std::vector<Eigen::MatrixXd> fz;           ///< ∂z_{k+1}/∂z_k per step, 2n×2n
  std::vector<Eigen::MatrixXd> fu;           ///< ∂z_{k+1}/∂τ_k per step, 2n×n
  std::vector<Eigen::MatrixXd> gain;         ///< feedback K_k per step, n×2n
  Eigen::MatrixXd feedforward;               ///< d_k as columns, n×N
  Eigen::MatrixXd value_hessian, p_fz, qzz;  ///< 2n×2n
  Eigen::MatrixXd p_fu;                      ///< 2n×n
  Eigen::MatrixXd quz;                       ///< n×2n
  Eigen::MatrixXd quu, h_inv, l_inv, did_dq, did_dv, da_dq, da_dv;  ///< n×n
  Eigen::LLT<Eigen::MatrixXd> quu_llt;                              ///< factor of Q_uu, n×n
  Eigen::VectorXd value_gradient, qz, dz, dz_next;                  ///< 2n
  Eigen::VectorXd qu, du, grad_q;                                   ///< n
  Eigen::MatrixXd stage_hessian_q;  ///< n×n, the q block of ∂²ℓ_k
  Eigen::Matrix2Xd jac;             ///< 2×n endpoint Jacobian
};

/// Outcome of solve_gauss_newton.
struct GaussNewtonOutcome {
  MpcStatus status{};  ///< ftol_reached, maxeval_reached, roundoff_limited; failure
  int evaluations{0};  ///< cost evaluations (rollouts) it made
  bool usable{false};  ///< `u` holds an improved (or converged) sequence
};

/// Minimises the MPC cost over `u` (n·N torques, τ_0 first; the problem's state and reference
/// set) from its current value by Gauss–Newton steps with backtracking, within
/// `max_evaluations` cost evaluations. `lower`/`upper` (empty = none) are torque bounds: a step
/// that would leave them ends the solve unusable, so the caller can hand the problem to a
/// bounded optimiser. `trial` is caller-owned scratch of u's size. Allocation-free.
GaussNewtonOutcome solve_gauss_newton(MpcProblem& problem, std::vector<double>& u,
                                      const std::vector<double>& lower,
                                      const std::vector<double>& upper, int max_evaluations,
                                      std::vector<double>& step, std::vector<double>& trial);

}  // namespace skelarm
