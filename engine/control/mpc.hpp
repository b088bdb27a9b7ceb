#pragma once
/// @file Joint-space model predictive control: a finite-horizon torque sequence optimised by
/// NLopt with the exact (adjoint) gradient of the rollout cost, first torque applied, shifted
/// warm start.

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "engine/control/controllers.hpp"
#include "engine/control/mpc_gauss_newton.hpp"
#include "engine/model/dynamics.hpp"
#include "engine/model/dynamics_derivatives.hpp"
#include "engine/plan/reference.hpp"

struct nlopt_opt_s;  // NLopt's optimiser (nlopt.h's nlopt_opt is a pointer to it)

namespace skelarm {

struct MpcNloptCallback;  // what NLopt's callbacks share with JointSpaceMPC (mpc.cpp)

/// Outcome of one MPC solve. The values are NLopt's result codes, which the `mpc_status` log
/// channel records; `not_solved` (0) is the state before the first solve.
enum class MpcStatus : int {
  not_solved = 0,       ///< no solve yet since the last reset
  success = 1,          ///< NLOPT_SUCCESS
  stopval_reached = 2,  ///< NLOPT_STOPVAL_REACHED
  ftol_reached = 3,     ///< NLOPT_FTOL_REACHED: the cost stopped improving (the usual end)
  xtol_reached = 4,     ///< NLOPT_XTOL_REACHED
  maxeval_reached = 5,  ///< NLOPT_MAXEVAL_REACHED: the 3·max_iter evaluation budget ran out
  maxtime_reached = 6,  ///< NLOPT_MAXTIME_REACHED: the hang guard stopped the solve
  failure = -1,         ///< NLOPT_FAILURE
  invalid_args = -2,    ///< NLOPT_INVALID_ARGS
  out_of_memory = -3,   ///< NLOPT_OUT_OF_MEMORY
  roundoff_limited =
      -4,            ///< NLOPT_ROUNDOFF_LIMITED: usable, the point is as good as rounding allows
  forced_stop = -5,  ///< NLOPT_FORCED_STOP: the cost or constraints failed (see the message)
};

/// The status's name ("ftol_reached").
const char* to_string(MpcStatus status);
/// One sentence saying what the status means for the applied torques.
const char* describe(MpcStatus status);
/// True when the optimiser's point may be applied: a positive status or roundoff_limited.
bool is_usable(MpcStatus status);

/// Settings of JointSpaceMPC. Weight vectors have one entry per joint (see expand_gain).
struct MpcOptions {
  int horizon{6};                   ///< prediction steps N
  double dt{0.002};                 ///< prediction step (s): the simulator's control step
  Eigen::VectorXd q_weight;         ///< Q_q diagonal (1/rad²)
  Eigen::VectorXd dq_weight;        ///< Q_q̇ diagonal
  Eigen::VectorXd terminal_weight;  ///< Q_f diagonal on e_q,N
  double tau_weight{1e-3};          ///< R = tau_weight·I (1/(N·m)²)
  Eigen::VectorXd tau_max;          ///< symmetric torque bound per joint (N·m); empty = none
  double limit_weight{0.0};         ///< soft penalty on squared joint-limit violation
  int max_iter{20};                 ///< optimiser budget (see JointSpaceMPC)
  bool hard_limits{false};          ///< q_min <= q_k <= q_max as constraints (SLSQP)
  double endpoint_weight{0.0};      ///< Q_p = endpoint_weight·I on p(q_k) − p_r,k (1/m²)
};

/// MpcOptions with the scenario-format defaults for an n-joint arm.
MpcOptions default_mpc_options(int dof, double dt);

/// Statistics of the last solve.
struct MpcSolveInfo {
  double solve_time{0};                     ///< wall-clock seconds of the optimisation
  int evaluations{0};                       ///< cost evaluations
  MpcStatus status{MpcStatus::not_solved};  ///< how the optimiser ended
  std::string failure;      ///< why the cost or constraints failed (forced_stop); else empty
  bool fallback{false};     ///< the solve failed and the shifted previous solution was used
  double cost{0};           ///< cost of the applied sequence
  double max_violation{0};  ///< hard_limits: worst predicted limit violation (rad)
  bool infeasible{false};   ///< hard_limits: violation above 1e-6 after the solve
};

/// The rollout cost and its exact gradient, separated from the optimiser so it can be tested.
/// With z_0 the measured state and z_1..z_N predicted by semi-implicit Euler over FD,
///   J = Σ_{k=1..N} (e_q,kᵀQ_q e_q,k + e_q̇,kᵀQ_q̇ e_q̇,k + L(q_k) + E(q_k)) + Σ_{k=0..N−1} τ_kᵀRτ_k
///       + e_q,Nᵀ Q_f e_q,N,
/// L the soft limit penalty limit_weight·Σ(violation²), E the endpoint term. The spec's sum runs
/// over k = 0..N−1; its k = 0 state terms are constant, so the sum is taken over the predicted
/// states instead, which also penalises the final velocity error.
class MpcProblem {
 public:
  MpcProblem(ArmModel model, MpcOptions options);
  int dof() const { return model_.dof(); }
  int horizon() const { return options_.horizon; }
  const MpcOptions& options() const { return options_; }
  const ArmModel& model() const { return model_; }

  /// Set the current state and the reference over the horizon: columns k = 0..N of q_r, q̇_r
  /// (n×(N+1)) and, when endpoint_weight > 0, p_r (2×(N+1)).
  void set_problem(const RobotState& state, const Eigen::MatrixXd& q_ref,
                   const Eigen::MatrixXd& dq_ref, const Eigen::Matrix2Xd& p_ref);
  /// Cost of the torque sequence u (n·N, τ_0 first); writes its gradient when grad != nullptr.
  /// Returns +inf when the rollout fails (singular mass matrix or non-finite state).
  double cost(const double* u, double* grad);
  /// Predicted joint angles q_1..q_N of the last rollout, as limit constraints
  /// c = [q_k − q_max; q_min − q_k] (2·n·N values, <= 0 when feasible) with their gradient
  /// (row-major, (2nN)×(nN)) when grad != nullptr.
  void limit_constraints(const double* u, double* c, double* grad);
  /// The Gauss–Newton step at u (n·N values into `step`): the minimiser of the cost's quadratic
  /// model on the rollout linearised at u (each squared residual's Gauss–Newton curvature, exact
  /// gradient), by a Riccati recursion over the horizon; `predicted_decrease` (>= 0) is the
  /// model's decrease of the cost. False when the rollout fails or the model's torque curvature
  /// is not positive definite (tau_weight = 0 with a rank-deficient prediction).
  bool gauss_newton_step(const double* u, double* step, double* predicted_decrease);
  /// Predicted states of the last rollout: q_k, q̇_k as columns k = 0..N.
  const Eigen::MatrixXd& predicted_q() const { return q_; }
  const Eigen::MatrixXd& predicted_dq() const { return dq_; }

 private:
  bool rollout(const double* u);
  /// Adds stage k's cost gradient (2n, over q_k, q̇_k) and Gauss–Newton Hessian to gz, hzz.
  void add_stage_model(int k, Eigen::VectorXd& gz, Eigen::MatrixXd& hzz);
  /// Fills gn_.fz[k], gn_.fu[k] from the last rollout.
  void linearise_step(int k);
  ArmModel model_;
  MpcOptions options_;
  Workspace ws_;
  DerivativeWorkspace dws_;
  Kinematics kin_;
  // H(q_k) factorisation per step. Eigen's LLT, not the engine's cholesky_factor: its matrix
  // solves (the constraint sensitivities) multiply by reciprocal pivots, and switching changes
  // the hard-limits MPC logs in the last bits (measured on the mpc_hard_limits example).
  std::vector<Eigen::LLT<Eigen::MatrixXd>> llt_;
  Eigen::MatrixXd q_, dq_, a_;  // n×(N+1), n×(N+1), n×N
  Eigen::MatrixXd q_ref_, dq_ref_;
  Eigen::Matrix2Xd p_ref_;
  Eigen::VectorXd q0_, dq0_, lam_q_, lam_dq_, g_a_, w_, tmp_;
  Eigen::MatrixXd did_dq_, did_dv_, da_dq_, da_dv_;  // n×n
  Eigen::MatrixXd sens_, sens_next_;                 // 2n×nN forward sensitivities
  Eigen::Matrix2Xd jac_;
  std::vector<double> last_u_;
  GaussNewtonWorkspace gn_;
};

/// Joint-space MPC tracker. Per control step (update): sample q_r, q̇_r at t + k·dt, optimise
/// τ_0..τ_{N−1} from the shifted previous solution by Gauss–Newton steps (solve_gauss_newton),
/// apply τ_0. With hard_limits, or when Gauss–Newton cannot finish (a torque bound in the way, a
/// failed rollout), NLopt solves from the same start instead: L-BFGS (SLSQP with hard_limits).
/// max_iter bounds the cost evaluations at 3·max_iter (NLopt counts evaluations, not
/// iterations); a failed solve falls back to the shifted previous solution and is counted.
class JointSpaceMPC final : public TrackingController {
 public:
  /// `task` is needed only when endpoint_weight > 0.
  JointSpaceMPC(ArmModel model, std::shared_ptr<const JointReference> reference, MpcOptions options,
                std::shared_ptr<const TaskReference> task = nullptr);
  JointSpaceMPC(const JointSpaceMPC&) = delete;
  JointSpaceMPC& operator=(const JointSpaceMPC&) = delete;
  ~JointSpaceMPC() override;

  /// "JointSpaceMPC".
  std::string name() const override { return "JointSpaceMPC"; }
  void reset(double t, const RobotState& state) override;
  void update(double t, const RobotState& state) override;
  void control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) override;
  std::vector<ChannelInfo> channels() const override;
  void record(StateLog& log, int first_index) const override;

  const MpcSolveInfo& last_solve() const { return info_; }
  int solves() const { return solves_; }
  int fallbacks() const { return fallbacks_; }
  int infeasible_solves() const { return infeasible_; }
  MpcProblem& problem() { return problem_; }
  /// The current (optimised) torque sequence, τ_0 first.
  const std::vector<double>& solution() const { return u_; }

 private:
  /// Frees the NLopt optimiser.
  struct OptimiserDeleter {
    void operator()(nlopt_opt_s* opt) const;
  };
  void shift_solution();
  void record_outcome(int nlopt_code, const std::string& failure);
  /// NLopt's solve from u_; returns its result code, keeps a failure's cause in `failure` and
  /// adds its cost evaluations to `evaluations`.
  int solve_with_nlopt(std::string& failure, int& evaluations);
  MpcProblem problem_;
  std::shared_ptr<const TaskReference> task_;
  std::unique_ptr<nlopt_opt_s, OptimiserDeleter> opt_;
  std::unique_ptr<MpcNloptCallback> callback_;
  std::vector<double> u_, u_prev_, lb_, ub_, tol_, violation_, gn_step_, gn_trial_;
  Eigen::MatrixXd q_ref_h_, dq_ref_h_;
  Eigen::Matrix2Xd p_ref_h_;
  Eigen::VectorXd qk_, dqk_, ddqk_;
  MpcSolveInfo info_;
  int solves_{0}, fallbacks_{0}, infeasible_{0};
};

}  // namespace skelarm
