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

/// Where an IK attempt started. The first attempt starts from the caller's seed; the others are
/// tried, in this order, only when it fails after a step was clipped at a joint limit.
enum class IkSeed {
  start,           ///< the caller's q0 (clipped to the limits)
  wrapped,         ///< where the first attempt stopped, each pinned joint moved by 2π into range
  mirrored_elbow,  ///< where the first attempt stopped, mirrored about the line joint 1–target
  mid_range,       ///< (q_min + q_max) / 2
};

/// Name of a method as written in scenario files and on the command line ("lm_sugihara", …).
const char* to_string(IkMethod method);
/// Name of a status ("converged", "stalled", "max_iterations", "singular").
const char* to_string(IkStatus status);
/// Name of a seed ("start", "wrapped", "mirrored_elbow", "mid_range").
const char* to_string(IkSeed seed);
/// Inverse of to_string(IkMethod); throws std::invalid_argument listing the valid names.
IkMethod parse_ik_method(std::string_view name);

/// Parameters of one IK solve; the defaults are those of the reference implementation, apart from
/// retry_at_limits (it makes one attempt only).
struct IkOptions {
  IkMethod method{IkMethod::lm_sugihara};  ///< step rule
  int max_iterations{100};                 ///< >= 1
  double position_tolerance{1e-6};         ///< m, >= 0: converged when |e| <= this
  double step_tolerance{1e-9};             ///< rad, >= 0: stalled when |Δq applied| <= this
  double damping{1e-3};                    ///< >= 0, added to the normal matrix diagonal
  double step_scale{1.0};                  ///< > 0, multiplies every step
  /// When the first attempt fails after a step was clipped at a joint limit, retry from the
  /// IkSeed alternatives (false: the reference implementation's single attempt).
  bool retry_at_limits{true};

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
  int attempts{1};                                    ///< attempts made (1 unless retried)
  IkSeed seed{IkSeed::start};                         ///< where the returned attempt started
};

/// Full-precision description, for test failure messages.
std::string to_string(const IkResult& result);

/// Throws std::invalid_argument naming the option, what was expected and what was got.
void validate(const IkOptions& options);

/// IK with a workspace sized once from the arm: solve() allocates nothing.
///
/// One attempt (the reference implementation's rule): q = clip(seed); repeat up to
/// max_iterations: e = target − p(q); stop if |e| <= position_tolerance; Δq by the method (a
/// linear system with an exactly zero pivot in LU with partial pivoting stops with `singular`);
/// q' = clip(q + step_scale·Δq); stop as `stalled` (taking q') if |q' − q| <= step_tolerance;
/// q = q'. The first attempt starts from q0. When it fails with joint_limits_hit and
/// retry_at_limits is set, the IkSeed alternatives are tried in order (a wrapped seed only when
/// some pinned joint fits in range after ±2π) until one succeeds; if none does, the attempt with
/// the smallest residual (the earliest of equals) is returned. Either way `attempts` counts them.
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
  // One attempt from seed_ into result_ (attempts and seed left to the caller).
  void run_attempt(const Eigen::Vector2d& target, const IkOptions& options);
  // seed_ = the alternative `seed` for `target` (from start_ and stopped_); false when the
  // seed does not exist (no pinned joint can be wrapped).
  bool make_seed(IkSeed seed, const Eigen::Vector2d& target);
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
  Eigen::VectorXd start_;      // n: clip(q0)
  Eigen::VectorXd stopped_;    // n: where the first attempt stopped
  Eigen::VectorXd seed_;       // n: the current attempt's seed
  IkResult result_;
  IkResult best_;  // the best failed attempt while retrying
};

/// One IK solve without keeping a workspace (allocates; prefer IkSolver in loops).
IkResult solve_ik(const ArmModel& model, const Eigen::Vector2d& target, const VecRef& q0,
                  const IkOptions& options = {});

}  // namespace skelarm
