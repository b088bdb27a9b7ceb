#pragma once
/// @file Numerical inverse kinematics of the endpoint position: Newton–Raphson, (damped)
/// pseudoinverse and Levenberg–Marquardt iterations with joint-limit clipping.

#include <Eigen/Core>
#include <string>
#include <string_view>

#include "engine/model/arm_model.hpp"
#include "engine/model/kinematics.hpp"

namespace skelarm {

/// How each IK iteration turns the endpoint error e = target − p(q) into a joint step Δq.
enum class IkMethod {
  lm_sugihara,  ///< Δq = (JᵀJ + (½ eᵀe + damping) I)⁻¹ Jᵀe (Sugihara's error-damped LM)
  lm,           ///< Δq = (JᵀJ + damping I)⁻¹ Jᵀe
  sr_inverse,   ///< Δq = Jᵀ (JJᵀ + damping I)⁻¹ e (singularity-robust inverse)
  pseudoinverse,  ///< Δq = Jᵀ (JJᵀ)⁻¹ e
  nr,             ///< Δq = J⁻¹ e (Newton–Raphson; square Jacobian, i.e. 2 joints, only)
};

/// Why an IK solve stopped.
enum class IkStatus {
  converged,       ///< |e| <= position_tolerance
  stalled,         ///< the (clipped) step became <= step_tolerance before converging
  max_iterations,  ///< ran out of iterations
  singular,        ///< the step's linear system had an exactly zero pivot
};

/// Name of a method as written in scenario files and on the command line ("lm_sugihara", …).
const char* to_string(IkMethod method);
/// Name of a status ("converged", "stalled", "max_iterations", "singular").
const char* to_string(IkStatus status);
/// Inverse of to_string(IkMethod); throws std::invalid_argument listing the valid names.
IkMethod parse_ik_method(std::string_view name);

/// Parameters of one IK solve; the defaults are those of the reference implementation.
struct IkOptions {
  IkMethod method{IkMethod::lm_sugihara};  ///< step rule
  int max_iterations{100};                 ///< >= 1
  double position_tolerance{1e-6};         ///< m, >= 0: converged when |e| <= this
  double step_tolerance{1e-9};             ///< rad, >= 0: stalled when |Δq applied| <= this
  double damping{1e-3};                    ///< >= 0, added to the normal matrix diagonal
  double step_scale{1.0};                  ///< > 0, multiplies every step

  bool operator==(const IkOptions&) const = default;
};

/// Outcome of one IK solve.
struct IkResult {
  Eigen::VectorXd q;                                  ///< final joint angles (rad), within limits
  Eigen::Vector2d position{Eigen::Vector2d::Zero()};  ///< p(q) (m)
  Eigen::Vector2d residual{Eigen::Vector2d::Zero()};  ///< target − p(q) (m)
  double residual_norm{0.0};                          ///< |residual| (m)
  int iterations{0};                                  ///< iterations started (>= 1)
  IkStatus status{IkStatus::max_iterations};          ///< why the iteration stopped
  bool joint_limits_hit{false};                       ///< some step was clipped at a joint limit
  bool success{false};                                ///< residual_norm <= position_tolerance
};

/// Full-precision description, for test failure messages.
std::string to_string(const IkResult& result);

/// Throws std::invalid_argument naming the option, what was expected and what was got.
void validate(const IkOptions& options);

/// IK with a workspace sized once from the arm: solve() allocates nothing.
///
/// Iteration (the reference implementation's rule): q = clip(q0); repeat up to max_iterations:
/// e = target − p(q); stop if |e| <= position_tolerance; Δq by the method (a linear system with
/// an exactly zero pivot in LU with partial pivoting stops with `singular`); q' = clip(q +
/// step_scale·Δq); stop as `stalled` (taking q') if |q' − q| <= step_tolerance; q = q'.
class IkSolver {
 public:
  /// Keeps a copy of the model.
  explicit IkSolver(const ArmModel& model);

  /// Solve p(q) = target (m) from the seed q0 (rad). Throws std::invalid_argument on a q0 of
  /// the wrong size, non-finite input, invalid options, or `nr` on an arm without 2 joints.
  /// The returned reference stays valid (and is overwritten) until the next solve(); q0 may
  /// alias result().q.
  const IkResult& solve(const Eigen::Vector2d& target, const VecRef& q0,
                        const IkOptions& options = {});

  /// The result of the last solve().
  const IkResult& result() const { return result_; }
  /// The arm (the solver's own copy).
  const ArmModel& model() const { return model_; }

 private:
  // Δq for the error e into step_, from the Jacobian in jacobian_; false when the method's
  // linear system has an exactly zero pivot.
  bool compute_step(const Eigen::Vector2d& e, const IkOptions& options);
  // result_.q = clip(q + step_scale·Δq), noting clipped joints; returns |q' − q|.
  double take_clipped_step(const IkOptions& options);

  ArmModel model_;
  Kinematics kin_;
  Eigen::Matrix2Xd jacobian_;  // 2×n
  Eigen::MatrixXd normal_;     // n×n: JᵀJ + λI (lm, lm_sugihara)
  Eigen::VectorXd step_;       // n: Δq, also the right-hand side Jᵀe
  Eigen::VectorXd q_next_;     // n
  IkResult result_;
};

/// One IK solve without keeping a workspace (allocates; prefer IkSolver in loops).
IkResult solve_ik(const ArmModel& model, const Eigen::Vector2d& target, const VecRef& q0,
                  const IkOptions& options = {});

}  // namespace skelarm
