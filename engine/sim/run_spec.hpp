#pragma once
/// @file What the engine needs to set up one controlled run, in SI units and radians: the arm,
/// the start state, the task reference, the controller and the simulation options. Settings
/// that depend on a type are a std::variant of one struct per type; the alternatives are in
/// the order of the type enumerations (TaskType, ControllerType, Conversion), so that
/// `type()` is the variant's index. The scenario file model (engine/io) converts to this once.
///
/// Adding a task or controller type: one struct here (appended to the variant and the enum),
/// its keys and reader in the loader (FileKeys in engine/io/detail/section_reader.hpp) and its
/// builder in build_run.cpp.

#include <Eigen/Core>
#include <string_view>
#include <variant>
#include <vector>

#include "engine/control/reaching_controllers.hpp"
#include "engine/control/reference_shaping.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/model/ik.hpp"
#include "engine/plan/curves.hpp"
#include "engine/plan/filters.hpp"
#include "engine/plan/trajectory.hpp"
#include "engine/sim/integrators.hpp"
#include "engine/sim/simulate.hpp"

namespace skelarm {

// ---------------------------------------------------------------------------------------------
// Task space → joint space

/// How the joint reference is read between the IK samples reference_dt apart.
enum class ReferenceInterpolation {
  linear,  ///< q, q̇ (numpy.gradient), q̈ each linear between samples (the reference's way)
  cubic    ///< the C² not-a-knot cubic spline through the q samples, q̇ and q̈ its derivatives
};
/// The name a scenario file uses ("linear", "cubic").
const char* to_string(ReferenceInterpolation i);
/// Inverse of to_string; throws std::invalid_argument listing the valid names.
ReferenceInterpolation parse_reference_interpolation(std::string_view name);

/// Conversion by inverse kinematics at every reference sample.
struct IkConversion {
  IkMethod ik_method{IkMethod::lm_sugihara};  ///< the IK step rule
  /// Between the samples: linear (default, as the reference implementation) or cubic.
  ReferenceInterpolation interpolation{ReferenceInterpolation::linear};
  bool operator==(const IkConversion&) const = default;
};

/// Conversion by resolved-rate integration of the damped Jacobian pseudo-inverse.
struct ResolvedRateConversion {
  double damping{1e-3};  ///< > 0, damped least squares factor
  double k_task{0.0};    ///< >= 0 (1/s), task-space error feedback gain
  bool operator==(const ResolvedRateConversion&) const = default;
};

/// The conversion methods, in the order of JointConversion's alternatives.
enum class Conversion { ik, resolved_rate };
/// The name a scenario file uses ("ik", "resolved_rate").
const char* to_string(Conversion c);
/// Inverse of to_string; throws std::invalid_argument listing the valid names.
Conversion parse_conversion(std::string_view name);

/// One alternative per Conversion.
using JointConversion = std::variant<IkConversion, ResolvedRateConversion>;

/// How a task-space reference becomes the joint reference q_r(t).
struct TaskToJoints {
  JointConversion method;     ///< ik (default) or resolved_rate
  double reference_dt{0.02};  ///< s, > 0: sampling interval of the joint reference
  /// The conversion method's enumerator.
  Conversion conversion() const { return static_cast<Conversion>(method.index()); }
  bool operator==(const TaskToJoints&) const = default;
};

// ---------------------------------------------------------------------------------------------
// Tasks

/// How a recorded reference is interpolated between its samples.
enum class Interpolator { linear, cubic_spline, lagrange };
/// The name a scenario file uses ("linear", "cubic_spline", "lagrange").
const char* to_string(Interpolator i);
/// Inverse of to_string; throws std::invalid_argument listing the valid names.
Interpolator parse_interpolator(std::string_view name);

/// Endpoint point-to-point motion from the start pose to `target` (m).
struct ReachingTask {
  Eigen::Vector2d target{Eigen::Vector2d::Zero()};
  Schedule schedule{Schedule::minimum_jerk};
  TaskToJoints to_joints;
  bool operator==(const ReachingTask&) const = default;
};

/// Reaching towards one of several targets (m), the one at index `active`.
struct MultiTargetReachingTask {
  std::vector<Eigen::Vector2d> targets;
  int active{0};  ///< an index of targets
  Schedule schedule{Schedule::minimum_jerk};
  TaskToJoints to_joints;
  bool operator==(const MultiTargetReachingTask&) const = default;
};

/// A closed endpoint curve (its period defaults to the task duration in scenario files).
struct PeriodicCurveTask {
  CurveParams curve;
  TaskToJoints to_joints;
  bool operator==(const PeriodicCurveTask&) const = default;
};

/// Follow a recorded endpoint path (the recording's `tip` channel).
struct TrajectoryTrackingTask {
  Interpolator interpolator{Interpolator::cubic_spline};
  TaskToJoints to_joints;
  FilterSpec filter;  ///< zero-phase smoothing of the recording before interpolation
  bool operator==(const TrajectoryTrackingTask&) const = default;
};

/// Follow a recorded joint trajectory (the recording's `q` channel).
struct JointTrajectoryTrackingTask {
  Interpolator interpolator{Interpolator::cubic_spline};
  FilterSpec filter;  ///< zero-phase smoothing of the recording before interpolation
  bool operator==(const JointTrajectoryTrackingTask&) const = default;
};

/// Joint point-to-point motion from the start pose to `q_target` (rad, one per joint).
struct JointReachingTask {
  Eigen::VectorXd q_target;
  Schedule schedule{Schedule::minimum_jerk};
  bool operator==(const JointReachingTask&) const = default;
};

/// The task types, in the order of TaskSettings' alternatives.
enum class TaskType {
  reaching,
  multi_target_reaching,
  periodic_curve,
  trajectory_tracking,
  joint_trajectory_tracking,
  joint_reaching
};
/// The name a scenario file uses ("reaching", …).
const char* to_string(TaskType type);
/// Inverse of to_string; throws std::invalid_argument listing the valid names.
TaskType parse_task_type(std::string_view name);

/// One alternative per TaskType.
using TaskSettings =
    std::variant<ReachingTask, MultiTargetReachingTask, PeriodicCurveTask, TrajectoryTrackingTask,
                 JointTrajectoryTrackingTask, JointReachingTask>;

/// The task: how long it lasts and what it follows.
struct RunTask {
  double duration{2.0};  ///< s, > 0: the simulated time
  TaskSettings settings;
  /// The task type's enumerator.
  TaskType type() const { return static_cast<TaskType>(settings.index()); }
  bool operator==(const RunTask&) const = default;
};

// ---------------------------------------------------------------------------------------------
// Controllers. Gains are one value (for every joint) or one per joint (see expand_gain).

/// τ = H(q)(q̈_r + Kd ė + Kp e) + b(q, q̇).
struct ComputedTorqueSettings {
  std::vector<double> kp{200.0};  ///< 1/s²
  std::vector<double> kd{30.0};   ///< 1/s
  bool operator==(const ComputedTorqueSettings&) const = default;
};

/// τ = ID(q_r, q̇_r, q̈_r) + Kp e + Kd ė.
struct InverseDynamicsPdSettings {
  std::vector<double> kp{100.0};  ///< N·m/rad
  std::vector<double> kd{20.0};   ///< N·m·s/rad
  bool operator==(const InverseDynamicsPdSettings&) const = default;
};

/// τ = Kp e + Kd ė.
struct JointPdSettings {
  std::vector<double> kp{300.0};  ///< N·m/rad
  std::vector<double> kd{40.0};   ///< N·m·s/rad
  bool operator==(const JointPdSettings&) const = default;
};

/// Joint-space model predictive control (see MpcOptions; its step is the simulator's dt).
struct MpcSettings {
  int horizon{6};                             ///< steps, >= 1
  std::vector<double> q_weight{10.0};         ///< >= 0
  std::vector<double> dq_weight{1.0};         ///< >= 0
  double tau_weight{1e-3};                    ///< >= 0
  std::vector<double> terminal_weight{50.0};  ///< >= 0
  std::vector<double> tau_max;                ///< N·m, > 0; empty = unbounded
  double limit_weight{0.0};                   ///< >= 0
  int max_iter{20};                           ///< >= 1
  bool hard_limits{false};                    ///< joint limits as optimiser bounds
  double endpoint_weight{0.0};                ///< >= 0, endpoint tracking term
  bool operator==(const MpcSettings&) const = default;
};

/// The largest MPC horizon a run accepts (steps): its workspaces grow with the horizon.
inline constexpr int kMaxMpcHorizon = 10000;

// The endpoint ("reaching") controllers' settings are the engine's own structs
// (VirtualSpringDamperSettings, TimeVaryingStiffnessSettings in reaching_controllers.hpp;
// OnlineShapingSettings, PositionDependentShapingSettings, AdaptiveShapingSettings in
// reference_shaping.hpp). They drive the tip to the task's target without a joint reference.

/// The controller types, in the order of ControllerSettings' alternatives.
enum class ControllerType {
  computed_torque,
  inverse_dynamics_pd,
  joint_pd,
  mpc,
  virtual_spring_damper,
  time_varying_stiffness,
  online_shaping,
  position_dependent_shaping,
  adaptive_shaping
};
/// The name a scenario file uses ("computed_torque", …).
const char* to_string(ControllerType type);
/// Inverse of to_string; throws std::invalid_argument listing the valid names.
ControllerType parse_controller_type(std::string_view name);
/// True for the endpoint controllers (virtual_spring_damper … adaptive_shaping), which need a
/// task with a target and follow no joint reference.
bool is_endpoint_controller(ControllerType type);

/// One alternative per ControllerType.
using ControllerSettings =
    std::variant<ComputedTorqueSettings, InverseDynamicsPdSettings, JointPdSettings, MpcSettings,
                 VirtualSpringDamperSettings, TimeVaryingStiffnessSettings, OnlineShapingSettings,
                 PositionDependentShapingSettings, AdaptiveShapingSettings>;

/// The controller's own arm model differs from the plant by these factors (model-error studies).
struct ModelError {
  double mass_scale{1.0};     ///< > 0
  double inertia_scale{1.0};  ///< > 0
  bool operator==(const ModelError&) const = default;
};

/// The controller: its type's settings and the model error of its arm model.
struct ControllerSpec {
  ControllerSettings settings;
  ModelError model_error;
  /// The controller type's enumerator.
  ControllerType type() const { return static_cast<ControllerType>(settings.index()); }
  bool operator==(const ControllerSpec&) const = default;
};

// ---------------------------------------------------------------------------------------------
// The run

/// The fixed-step simulation's settings (gravity is the arm's).
struct SimulationSpec {
  double dt{0.002};           ///< s, > 0: control and integration step
  bool enforce_limits{true};  ///< joint limits are hard stops
  bool operator==(const SimulationSpec&) const = default;
};

/// Everything build_run needs, in SI units and radians.
struct RunSpec {
  ArmModel arm;        ///< the plant (with gravity)
  RobotState initial;  ///< start state, one entry per joint
  RunTask task;
  ControllerSpec controller;
  SimulationSpec simulation;
  std::vector<Disturbance> disturbances;
  bool operator==(const RunSpec&) const = default;
};

}  // namespace skelarm
