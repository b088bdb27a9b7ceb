#pragma once
/// @file The scenario file model: a complete controlled run as the file says it (in the
/// file's units: degrees where the file has degrees), with what only render and report read,
/// and its one conversion to the engine's SI RunSpec. Loading and saving TOML is in
/// scenario_file.hpp; this header knows no file format.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "engine/control/controller.hpp"
#include "engine/io/input_error.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/model/ik.hpp"
#include "engine/plan/conversion.hpp"
#include "engine/plan/curves.hpp"
#include "engine/plan/fk_reference.hpp"
#include "engine/plan/reference.hpp"
#include "engine/plan/spline.hpp"
#include "engine/plan/trajectory.hpp"
#include "engine/sim/build_run.hpp"
#include "engine/sim/run_spec.hpp"
#include "engine/sim/simulate.hpp"
#include "engine/sim/state_log.hpp"

namespace skelarm {

/// One link as a scenario file gives it (SI, limits and q0 in degrees).
struct LinkSpec {
  double length{1.0};
  double mass{1.0};
  double inertia{0.0};
  Eigen::Vector2d com{Eigen::Vector2d::Zero()};
  double limit_min_deg{-180.0};
  double limit_max_deg{180.0};
  std::optional<double> q0_deg;  ///< legacy per-link start angle
  bool operator==(const LinkSpec&) const = default;
};

struct SkeletonSpec {
  double base_length{0.0};
  std::vector<LinkSpec> links;
  bool operator==(const SkeletonSpec&) const = default;
};

/// Start state; empty vectors mean "not given" (q: each link's q0, else 0; dq: 0).
struct InitialSpec {
  std::vector<double> q_deg;
  std::vector<double> dq_deg;
  bool operator==(const InitialSpec&) const = default;
};

/// A reaching target (m).
struct TargetSpec {
  Eigen::Vector2d pos{Eigen::Vector2d::Zero()};
  std::string label;
  std::string color{"purple"};
  std::optional<double> tolerance;  ///< m; the metrics default it to 0.02 when absent
  bool operator==(const TargetSpec&) const = default;
};

/// A reaching task as the file gives it.
struct ReachingTaskSpec {
  std::optional<TargetSpec> target;  ///< required by the loader; build_run fails without it
  Schedule schedule{Schedule::minimum_jerk};
  TaskToJoints to_joints;
  bool operator==(const ReachingTaskSpec&) const = default;
};

/// Several targets, one of them (`active`) reached.
struct MultiTargetReachingTaskSpec {
  std::vector<TargetSpec> targets;
  int active{0};  ///< an index of targets
  Schedule schedule{Schedule::minimum_jerk};
  TaskToJoints to_joints;
  bool operator==(const MultiTargetReachingTaskSpec&) const = default;
};

/// Where a tracking task's recording-dependent keys were read, for the checks made once the
/// recording is loaded (check_recording). Empty places when built in code; never compared.
struct RecordingKeyPlaces {
  io::SourceLocation file;       ///< task.file
  io::SourceLocation filter;     ///< task.filter (the table)
  io::SourceLocation cutoff_hz;  ///< task.filter.cutoff_hz
  io::SourceLocation order;      ///< task.filter.order
  io::SourceLocation window;     ///< task.filter.window
  /// Places are not part of the scenario: two specs read from different files compare equal.
  bool operator==(const RecordingKeyPlaces&) const { return true; }
};

/// Follow the endpoint path of a recording (a .sklog.npz).
struct TrajectoryTrackingTaskSpec {
  std::string file;  ///< as written; relative to the scenario file's folder
  Interpolator interpolator{Interpolator::cubic_spline};
  TaskToJoints to_joints;
  FilterSpec filter;  ///< smoothing of the recording (NoFilter: none, the file has no filter)
  RecordingKeyPlaces places;
  bool operator==(const TrajectoryTrackingTaskSpec&) const = default;
};

/// Follow the joint trajectory of a recording (a .sklog.npz).
struct JointTrajectoryTrackingTaskSpec {
  std::string file;  ///< as written; relative to the scenario file's folder
  Interpolator interpolator{Interpolator::cubic_spline};
  FilterSpec filter;  ///< smoothing of the recording (NoFilter: none, the file has no filter)
  RecordingKeyPlaces places;
  bool operator==(const JointTrajectoryTrackingTaskSpec&) const = default;
};

/// Joint point-to-point motion to q_target (degrees, one per joint).
struct JointReachingTaskSpec {
  std::vector<double> q_target_deg;
  Schedule schedule{Schedule::minimum_jerk};
  bool operator==(const JointReachingTaskSpec&) const = default;
};

/// One alternative per TaskType, in its order (periodic_curve holds no file units, so the
/// engine's struct serves).
using TaskFileSettings = std::variant<ReachingTaskSpec, MultiTargetReachingTaskSpec,
                                      PeriodicCurveTask, TrajectoryTrackingTaskSpec,
                                      JointTrajectoryTrackingTaskSpec, JointReachingTaskSpec>;

/// [task]: its duration and its type's settings.
struct TaskSpec {
  double duration{2.0};  ///< s
  TaskFileSettings settings;
  /// The task type's enumerator.
  TaskType type() const { return static_cast<TaskType>(settings.index()); }
  bool operator==(const TaskSpec&) const = default;
};

/// The recording a trajectory_tracking / joint_trajectory_tracking task names, or null.
const std::string* recording_file(const TaskSpec& task);
/// As above, for changing it.
std::string* recording_file(TaskSpec& task);
/// The conversion to joint space of a task-space task, or null for a joint-space task.
const TaskToJoints* task_to_joints(const TaskSpec& task);
/// Whether the task is converted to joint space by resolved rate (false for IK and for
/// joint-space tasks).
bool uses_resolved_rate(const TaskSpec& task);

struct SimulatorSpec {
  double dt{0.002};
  bool enforce_limits{true};
  Eigen::Vector2d gravity{Eigen::Vector2d::Zero()};
  bool operator==(const SimulatorSpec&) const = default;
};

/// MPC's torque bound (one value or one per joint), empty for other controllers and when
/// unbounded.
std::vector<double> torque_bound(const ControllerSpec& c);

struct RenderSpec {
  int width{640};
  int height{480};
  double fps{30.0};
  bool frames{true};
  bool show_com{false};
  bool trail{true};
  int ghosts{5};
  bool operator==(const RenderSpec&) const = default;
};

/// One CI threshold: a metric path of metrics.json and its bound. The loader checks only
/// the syntax (a number or a boolean); report::check_threshold_metrics checks the path.
struct ThresholdSpec {
  std::string metric;
  double max{0.0};             ///< a number was given: value <= max
  std::optional<bool> equals;  ///< a boolean was given: value == equals
  io::SourceLocation where;    ///< the value's place in its file; empty when built in code
  /// Compares the threshold, not where it was read.
  bool operator==(const ThresholdSpec& o) const {
    return metric == o.metric && max == o.max && equals == o.equals;
  }
};

/// "10%" → 10: a regression margin as the file writes it (a finite number >= 0 followed by
/// '%', spaces allowed around it); nullopt for any other text.
std::optional<double> parse_percent(std::string_view text);

/// [report.baseline]: gate on regressions against an earlier run's metrics.json.
struct BaselineSpec {
  std::string file;  ///< the baseline metrics.json; absolute once loaded from a scenario file
  std::optional<double> max_regression;  ///< percent for every metric; nullopt: the default
  std::vector<std::pair<std::string, double>> per_metric;  ///< (metric path, percent)
  io::SourceLocation where;  ///< the file key's place; empty when built in code
  std::vector<io::SourceLocation> per_metric_where;  ///< each per_metric key's place
  /// Compares the settings, not where they were read.
  bool operator==(const BaselineSpec& o) const {
    return file == o.file && max_regression == o.max_regression && per_metric == o.per_metric;
  }
};

struct ReportSpec {
  std::vector<ThresholdSpec> thresholds;
  std::optional<BaselineSpec> baseline;  ///< [report.baseline]; nullopt when absent
  bool operator==(const ReportSpec&) const = default;
};

/// A whole scenario (what a TOML file says, every default filled in by the loader).
struct Scenario {
  std::string name{"scenario"};  ///< output folder name: the file's stem
  SkeletonSpec skeleton;
  InitialSpec initial;
  TaskSpec task;
  SimulatorSpec simulator;
  ControllerSpec controller;
  std::vector<Disturbance> disturbances;
  RenderSpec render;
  ReportSpec report;
  bool operator==(const Scenario&) const = default;
};

/// The arm of a scenario (radians, with the simulator's gravity). Throws std::invalid_argument.
ArmModel build_arm(const Scenario& s);
/// The start state (radians); angles outside the limits are clamped and listed in `warnings`.
RobotState build_initial_state(const Scenario& s, const ArmModel& arm,
                               std::vector<std::string>* warnings = nullptr);
/// The reaching target of a reaching / multi-target task, or nullopt.
std::optional<TargetSpec> active_target(const Scenario& s);

/// The engine's spec of the run (the one place where degrees become radians): the arm with
/// the simulator's gravity, the start state (angles outside the limits clamped, each clamp
/// noted in `warnings`), the task, controller and simulation settings. Throws
/// std::invalid_argument naming the problem.
RunSpec to_run_spec(const Scenario& s, std::vector<std::string>* warnings = nullptr);

/// Checks the recording a tracking task names against the scenario, failing at the key that
/// cannot hold (InputError "file:line:column: key: reason"): at task.file, fewer than 2 samples
/// or a missing channel or one whose column count is not 2 (tip) / the arm's joints (q); at
/// task.filter's keys, a cutoff at or above the Nyquist frequency of the recording's mean
/// spacing, a window longer than the recording or a Butterworth padding (3·order) not shorter
/// than it. Does nothing for other tasks.
void check_recording(const Scenario& s, const StateLog& recording);

/// build_run(to_run_spec(s), recording); `recording` is the log task.file names (the caller
/// loads it).
BuiltRun build_run(const Scenario& s, const StateLog* recording = nullptr);

/// Build and simulate.
ControlledRun run_scenario(const Scenario& s, const StateLog* recording = nullptr);

}  // namespace skelarm
