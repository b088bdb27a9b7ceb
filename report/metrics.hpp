#pragma once
/// @file Tracking-error, reaching, effort, limit, IK and MPC metrics of one run (DESIGN.md
/// "Metrics"), computed from its StateLog as plain values. metrics_json.hpp writes them as
/// metrics.json; thresholds.hpp checks them against bounds; metric_catalogue.hpp names the
/// ones a threshold may read.
///
/// Conventions (all over the N recorded frames k = 0..N−1 at the log's times t_k):
/// - integrals (IAE, ISE, ITAE, ∫|τ|² dt) use the trapezoid rule over the frame times;
/// - the endpoint p_k is the forward kinematics of the logged q (not the `tip` channel, so logs
///   of the reference implementation, which have none, work the same);
/// - time at a joint limit holds each frame's state for the step after it (sample and hold);
/// - the MPC solve-time p95 is the nearest-rank percentile: the ⌈0.95·n⌉-th smallest of n.
/// A value that cannot be computed (a missing channel, a non-finite sample, no target) is
/// nullopt, and `Metrics::unavailable` says why under its metrics.json path.

#include <Eigen/Core>
#include <cstddef>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/plan/conversion.hpp"
#include "engine/plan/reference.hpp"
#include "engine/sim/simulate.hpp"
#include "engine/sim/state_log.hpp"

namespace skelarm::report {

/// Reaching tolerance (m) when the scenario's target gives none (scenario-format.md).
inline constexpr double kDefaultTolerance = 0.02;

/// The reaching goal: target position (m) and its tolerance (m; kDefaultTolerance if absent).
struct ReachTarget {
  Eigen::Vector2d pos{Eigen::Vector2d::Zero()};
  std::optional<double> tolerance;
};

/// Where a run came from, copied into metrics.json's "context" block.
struct ReportContext {
  std::string scenario{};                 ///< scenario name (the file's stem)
  std::string scenario_toml{};            ///< resolved scenario TOML text; its SHA-256 is written
  std::string version{};                  ///< program version, e.g. "0.1.0"
  std::string git_revision{};             ///< commit the program was built from
  std::string build_type{};               ///< CMake build type
  std::optional<std::string> renderer{};  ///< GL renderer string; nullopt when nothing rendered
  std::optional<std::string> log_file{};  ///< the run's .sklog.npz; nullopt when none was written
  std::string producer{"skelarm"};        ///< what wrote metrics.json
  std::string created_at{};  ///< ISO-8601 UTC; empty: compute_metrics stamps the current time
  std::vector<std::pair<std::string, double>> wall_time_s{};  ///< (stage, s) in stage order
};

/// Everything compute_metrics reads. The references must outlive the call.
struct MetricsInput {
  const StateLog& log;  ///< needs q (width = arm.dof()); uses error, q_ref, tau, mpc_* if present
  const ArmModel& arm;  ///< the plant: forward kinematics and joint limits
  /// Task-space reference p_r(t); null for joint-space tasks, whose endpoint reference is then
  /// the forward kinematics of the log's q_ref channel.
  const TaskReference* task{nullptr};
  std::optional<ReachTarget> target{};    ///< reaching tasks only
  std::vector<double> tau_max{};          ///< N·m, one per joint or one for all; empty = unbounded
  std::optional<IkReferenceHealth> ik{};  ///< nullopt when the reference was not converted by IK
  RunStatus status{RunStatus::ok};
  std::string reason{};              ///< why the run diverged; empty when ok
  double diverged_at{0.0};           ///< s; read only when diverged
  std::string controller{};          ///< controller type name, e.g. "computed_torque"
  std::string task_name{};           ///< task type name, e.g. "reaching"
  std::optional<double> duration{};  ///< s, the scenario's; nullopt: the log's final time
  std::optional<double> dt{};        ///< s, the step; nullopt: the log's first frame interval
  ReportContext context{};
};

/// Statistics of an error signal e_k (joint: rad, endpoint: m).
struct ErrorStatistics {
  double rms_norm{0};             ///< sqrt(mean_k |e_k|²)
  double max_norm{0};             ///< max_k |e_k|
  double mean_norm{0};            ///< mean_k |e_k|
  double final_norm{0};           ///< |e_{N−1}|
  double iae{0};                  ///< ∫|e| dt (unit·s)
  double ise{0};                  ///< ∫|e|² dt (unit²·s)
  double itae{0};                 ///< ∫ t|e| dt (unit·s²)
  std::vector<double> rms{};      ///< per component sqrt(mean_k e_k,j²)
  std::vector<double> max_abs{};  ///< per component max_k |e_k,j|
  bool operator==(const ErrorStatistics&) const = default;
};

/// A tracking error block: component names and the statistics, or nullopt (see unavailable).
struct TrackingError {
  std::vector<std::string> columns{};  ///< "j1".. or "x", "y"
  std::optional<ErrorStatistics> stats{};
};

/// Reaching figures (m, s).
struct EndpointMetrics {
  std::optional<Eigen::Vector2d> start{};  ///< p(q_0)
  std::optional<Eigen::Vector2d> final{};  ///< p(q_{N−1})
  std::optional<Eigen::Vector2d> target{};
  std::optional<double> final_error{};  ///< |p(q_{N−1}) − target|
  std::optional<double> tolerance{};
  std::optional<bool> reached{};                        ///< final_error <= tolerance
  std::optional<double> first_time_within_tolerance{};  ///< first t_k with |p_k − target| <= tol
  std::optional<double> settle_time{};  ///< t_k starting the final stretch within the tolerance
  /// max_k max(0, (p_k − target)·u), u the unit vector from start to target
  std::optional<double> overshoot{};
  std::optional<double> min_error{};  ///< min_k |p_k − target|
};

/// Effort figures (N·m).
struct TorqueMetrics {
  std::vector<std::string> columns{};
  std::optional<double> peak_abs{};             ///< max over joints and frames of |τ|
  std::optional<double> rms{};                  ///< sqrt(mean_k |τ_k|²)
  std::optional<double> integral_squared{};     ///< ∫|τ|² dt (N²·m²·s)
  std::optional<double> saturation_fraction{};  ///< frames with a joint at its bound / N
  std::vector<double> tau_max{};                ///< per joint; empty = unbounded
  std::vector<double> peak_abs_per_joint{};     ///< empty when unavailable
  std::vector<double> rms_per_joint{};          ///< empty when unavailable
};

/// Joint-limit contacts from the logged q.
struct LimitMetrics {
  std::optional<int> contacts{};          ///< transitions of a joint into a limit (frame 0 counts)
  std::optional<double> time_at_limit{};  ///< s with any joint at a limit
  std::vector<int> per_joint_contacts{};
};

/// Health of the IK conversion of the reference.
struct IkMetrics {
  std::optional<int> samples{};  ///< nullopt when the reference was not converted by IK
  int not_converged{0};
  std::optional<double> max_residual{};  ///< m
  int retried{0};  ///< samples whose IK retried from an alternative seed after a joint limit
};

/// MPC solver statistics over the frames with a solve (mpc_status finite and non-zero).
struct MpcMetrics {
  int solves{0};
  std::optional<double> solve_time_mean{};  ///< s
  std::optional<double> solve_time_p95{};   ///< s, nearest rank
  std::optional<double> solve_time_max{};   ///< s
  std::optional<double> evaluations_mean{};
  std::map<int, int> status_counts{};  ///< NLopt result code → frames
  int fallbacks{0};
  std::optional<double> max_violation{};  ///< rad; nullopt without the mpc_max_violation channel
};

/// The run itself.
struct RunMetrics {
  RunStatus status{RunStatus::ok};
  std::string reason;
  std::optional<double> diverged_at;  ///< s; nullopt when ok
  std::string controller;
  std::string task;
  std::size_t frames{0};
  double duration{0};    ///< s
  double dt{0};          ///< s
  double final_time{0};  ///< s, the last frame's time
  /// The arm ended pinned at a joint stop under a torque far above the model's scale (see
  /// pinned_rule below); status stays `ok`, metrics.json writes "pinned".
  bool pinned{false};
  bool diverged() const { return status == RunStatus::diverged; }
  /// Diverged or pinned: the run fails its gate whatever the thresholds say.
  bool failed() const { return diverged() || pinned; }
  /// "ok", "diverged" or "pinned", as metrics.json's run.status writes it.
  const char* status_name() const { return pinned ? "pinned" : to_string(status); }
};

/// The pinned rule: over the last kPinnedWindowFraction of the run's frames (at least one) a
/// joint stays within kPinnedLimitDistance of one of its limits and every |τ_j| there exceeds
/// kPinnedTorqueFactor × Σ m_i g l_i (g = |gravity| of the model, 9.81 m/s² when it has none).
inline constexpr double kPinnedWindowFraction = 0.1;
inline constexpr double kPinnedLimitDistance = 1e-3;  ///< rad
inline constexpr double kPinnedTorqueFactor = 100.0;
/// The gravity torque scale Σ m_i g l_i (N·m) of `arm` used by the pinned rule.
double gravity_torque_scale(const ArmModel& arm);

/// All metrics of a run.
struct Metrics {
  ReportContext context{};
  std::string scenario_sha256{};  ///< hex SHA-256 of context.scenario_toml
  RunMetrics run{};
  TrackingError joint_error{};
  TrackingError endpoint_error{};
  EndpointMetrics endpoint{};
  TorqueMetrics torque{};
  LimitMetrics limits{};
  IkMetrics ik{};
  std::optional<MpcMetrics> mpc{};  ///< nullopt when the log has no mpc_* channels
  /// (metrics.json path, reason) for every value that is null, in metrics.json order.
  std::vector<std::pair<std::string, std::string>> unavailable{};
};

/// Compute every metric. Throws std::invalid_argument when the log has no frames, no q channel
/// of the arm's width, a channel of the wrong width, non-finite or decreasing times, or a
/// tau_max that is neither one value nor one per joint or not > 0.
Metrics compute_metrics(const MetricsInput& in);

/// Why the metric at `path` is null: its own entry in m.unavailable, else the entry of the
/// nearest enclosing block ("mpc" for "mpc.fallbacks"); empty when it is available.
std::string unavailable_reason(const Metrics& m, std::string_view path);

}  // namespace skelarm::report
