#pragma once
/// @file A complete controlled run as plain data (the scenario file's content, in the file's
/// units: degrees where the file has degrees), and building the run's parts from it.
/// Loading and saving TOML lives in engine/io; this header knows no file format.

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/control/controller.hpp"
#include "engine/plan/conversion.hpp"
#include "engine/plan/curves.hpp"
#include "engine/plan/fk_reference.hpp"
#include "engine/model/ik.hpp"
#include "engine/plan/reference.hpp"
#include "engine/sim/simulate.hpp"
#include "engine/plan/spline.hpp"
#include "engine/sim/state_log.hpp"
#include "engine/plan/trajectory.hpp"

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

enum class TaskType {
  reaching,
  multi_target_reaching,
  periodic_curve,
  trajectory_tracking,
  joint_trajectory_tracking,
  joint_reaching
};
const char* to_string(TaskType type);
/// Throws std::invalid_argument listing the valid names.
TaskType parse_task_type(std::string_view name);

enum class Conversion { ik, resolved_rate };
const char* to_string(Conversion c);
Conversion parse_conversion(std::string_view name);

enum class Interpolator { linear, cubic_spline };
const char* to_string(Interpolator i);
Interpolator parse_interpolator(std::string_view name);

struct TaskSpec {
  TaskType type{TaskType::reaching};
  double duration{2.0};
  Schedule schedule{Schedule::minimum_jerk};
  std::optional<TargetSpec> target;      ///< reaching
  std::vector<TargetSpec> targets;       ///< multi_target_reaching
  int active{0};                         ///< multi_target_reaching
  CurveParams curve;                     ///< periodic_curve (period defaults to duration)
  std::string file;                      ///< trajectory_tracking / joint_trajectory_tracking
  Interpolator interpolator{Interpolator::cubic_spline};
  std::vector<double> q_target_deg;      ///< joint_reaching
  IkMethod ik_method{IkMethod::lm_sugihara};
  double reference_dt{0.02};
  Conversion conversion{Conversion::ik};
  double damping{1e-3};                  ///< resolved_rate
  double k_task{0.0};                    ///< resolved_rate
  bool operator==(const TaskSpec&) const = default;
};

struct SimulatorSpec {
  double dt{0.002};
  bool enforce_limits{true};
  Eigen::Vector2d gravity{Eigen::Vector2d::Zero()};
  bool operator==(const SimulatorSpec&) const = default;
};

enum class ControllerType { computed_torque, inverse_dynamics_pd, joint_pd, mpc };
const char* to_string(ControllerType type);
/// Throws std::invalid_argument; the reference implementation's endpoint controllers get a
/// message saying they are not supported yet.
ControllerType parse_controller_type(std::string_view name);

struct ControllerSpec {
  ControllerType type{ControllerType::computed_torque};
  std::vector<double> kp{200.0};  ///< scalar or one per joint
  std::vector<double> kd{30.0};
  // mpc
  int horizon{6};
  std::vector<double> q_weight{10.0};
  std::vector<double> dq_weight{1.0};
  double tau_weight{1e-3};
  std::vector<double> terminal_weight{50.0};
  std::vector<double> tau_max;  ///< empty = unbounded; scalar or one per joint
  double limit_weight{0.0};
  int max_iter{20};
  bool hard_limits{false};
  double endpoint_weight{0.0};
  // [controller.model_error]
  double mass_scale{1.0};
  double inertia_scale{1.0};
  bool operator==(const ControllerSpec&) const = default;
};

/// The gains a controller type defaults to (kp, kd) per scenario-format.md.
std::pair<double, double> default_gains(ControllerType type);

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

/// One CI threshold: a metric path of metrics.json and its bound.
struct ThresholdSpec {
  std::string metric;
  double max{0.0};                 ///< numeric metrics: value <= max
  std::optional<bool> equals;      ///< boolean metrics: value == equals
  bool operator==(const ThresholdSpec&) const = default;
};

struct ReportSpec {
  std::vector<ThresholdSpec> thresholds;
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

/// Everything a run needs, built from a scenario.
struct BuiltRun {
  ArmModel plant;
  RobotState initial;
  std::shared_ptr<const TaskReference> task;          ///< null for joint-space tasks
  std::shared_ptr<const JointReference> joint_reference;
  IkReferenceHealth ik_health;
  std::unique_ptr<Controller> controller;
  ControlledOptions options;
  std::vector<std::string> warnings;
};

/// Build the run. `recording` is the log a trajectory_tracking / joint_trajectory_tracking
/// task reads (the caller loads task.file); it must carry `tip` resp. `q`. Throws
/// std::invalid_argument naming the problem.
BuiltRun build_run(const Scenario& s, const StateLog* recording = nullptr);

/// Build and simulate.
ControlledRun run_scenario(const Scenario& s, const StateLog* recording = nullptr);

}  // namespace skelarm
