#include "engine/sim/build_run.hpp"

#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

#include "engine/control/controllers.hpp"
#include "engine/control/mpc.hpp"
#include "engine/control/reaching_controllers.hpp"
#include "engine/control/reference_shaping.hpp"
#include "engine/model/kinematics.hpp"
#include "engine/plan/filters.hpp"
#include "engine/plan/fk_reference.hpp"
#include "engine/plan/natural_spline.hpp"
#include "engine/plan/spline.hpp"
#include "engine/plan/trajectory.hpp"

namespace skelarm {
namespace {

/// The `name` channel of a recording, checked to have `width` columns.
Eigen::MatrixXd channel_matrix(const StateLog& log, const std::string& name, int width) {
  const int c = log.find(name);
  if (c < 0) throw std::invalid_argument("the recording has no '" + name + "' channel");
  if (std::max(log.info(c).width, 1) != width)
    throw std::invalid_argument("the recording's '" + name + "' channel has " +
                                std::to_string(std::max(log.info(c).width, 1)) +
                                " columns, expected " + std::to_string(width));
  return log.data(c);
}

const StateLog& required(const StateLog* recording) {
  if (!recording) throw std::invalid_argument("task.file: no recording was loaded");
  return *recording;
}

/// The active target of a multi-target task; throws when `active` is out of range.
const Eigen::Vector2d& active_target(const MultiTargetReachingTask& t) {
  if (t.active < 0 || t.active >= static_cast<int>(t.targets.size()))
    throw std::invalid_argument("task.active = " + std::to_string(t.active) +
                                " is not an index of task.targets (" +
                                std::to_string(t.targets.size()) + " targets)");
  return t.targets[static_cast<std::size_t>(t.active)];
}

/// The reference of a recorded channel (Base = JointReference or TaskReference, with its
/// not-a-knot Spline and linear Sampled forms). Without a filter, as before issue 13:
/// cubic_spline = the not-a-knot spline through every sample, read at every time. With a filter
/// the samples are first smoothed with zero phase at the recording's mean spacing, and read as
/// the reference implementation read a smoothed recording: cubic_spline = the smoothed samples
/// and the natural spline's first and second derivatives at the recording times, each read
/// linearly between. linear and lagrange = the samples with derivatives by numpy.gradient: the
/// Lagrange polynomial evaluated at its own nodes is the data, and its derivatives there (which
/// explode for many equispaced nodes) were not used by the reference.
template <class Base, class Spline, class Sampled>
std::shared_ptr<const Base> recorded_reference(const std::vector<double>& times,
                                               Eigen::MatrixXd values, Interpolator interpolator,
                                               const FilterSpec& filter) {
  const bool filtered = !std::holds_alternative<NoFilter>(filter);
  if (filtered) values = apply_zero_phase(filter, mean_sample_spacing(times), values);
  if (interpolator == Interpolator::cubic_spline && !filtered)
    return std::make_shared<Spline>(times, values);
  if (interpolator == Interpolator::cubic_spline) {
    KnotDerivatives d = natural_spline_knot_derivatives(times, values);
    return std::make_shared<Sampled>(times, std::move(values), std::move(d.first),
                                     std::move(d.second));
  }
  return std::make_shared<Sampled>(Sampled::from_positions(times, std::move(values)));
}

/// The references of a task: the task-space one (null for joint-space tasks), and the joint
/// one when the task gives it directly (else it is converted from the task-space one).
struct References {
  std::shared_ptr<const TaskReference> task;
  std::shared_ptr<const JointReference> joints;
  const TaskToJoints* to_joints{nullptr};
};

struct ReferenceBuilder {
  const ArmModel& arm;
  const RobotState& start;
  double duration;
  const StateLog* recording;

  std::shared_ptr<const TaskReference> reach(const Eigen::Vector2d& target, Schedule s) const {
    return std::make_shared<PointToPointTaskReference>(endpoint_position(arm, start.q), target,
                                                       duration, s);
  }
  References operator()(const ReachingTask& t) const {
    return {reach(t.target, t.schedule), nullptr, &t.to_joints};
  }
  References operator()(const MultiTargetReachingTask& t) const {
    return {reach(active_target(t), t.schedule), nullptr, &t.to_joints};
  }
  References operator()(const PeriodicCurveTask& t) const {
    return {std::make_shared<PeriodicCurve>(t.curve), nullptr, &t.to_joints};
  }
  References operator()(const TrajectoryTrackingTask& t) const {
    const StateLog& log = required(recording);
    return {recorded_reference<TaskReference, SplineTaskReference, SampledTaskReference>(
                log.time(), channel_matrix(log, "tip", 2), t.interpolator, t.filter),
            nullptr, &t.to_joints};
  }
  References operator()(const JointTrajectoryTrackingTask& t) const {
    const StateLog& log = required(recording);
    return {nullptr,
            recorded_reference<JointReference, SplineJointReference, SampledJointReference>(
                log.time(), channel_matrix(log, "q", arm.dof()), t.interpolator, t.filter)};
  }
  References operator()(const JointReachingTask& t) const {
    check_size("task.q_target", t.q_target.size(), arm.dof());
    return {nullptr, std::make_shared<PointToPointJointReference>(start.q, t.q_target, duration,
                                                                  t.schedule)};
  }
};

/// q_r(t) of a task-space reference, by IK (recording its health) or resolved rate.
std::shared_ptr<const JointReference> convert(const ArmModel& arm, const TaskReference& task,
                                              const RobotState& start, double duration,
                                              const TaskToJoints& to, IkReferenceHealth& health) {
  if (const auto* rr = std::get_if<ResolvedRateConversion>(&to.method))
    return std::make_shared<SampledJointReference>(resolved_rate_joint_reference(
        arm, task, start.q, duration, to.reference_dt, rr->damping, rr->k_task));
  IkOptions ik;
  ik.method = std::get<IkConversion>(to.method).ik_method;
  IkJointReference r = ik_joint_reference(arm, task, start.q, duration, to.reference_dt, ik);
  health = r.health;
  if (std::get<IkConversion>(to.method).interpolation == ReferenceInterpolation::cubic)
    return std::make_shared<SplineJointReference>(r.reference.times(), r.reference.q());
  return std::make_shared<SampledJointReference>(std::move(r.reference));
}

/// The target p* an endpoint controller drives the tip to: the task's (active) target.
/// Throws for a task without one.
Eigen::Vector2d endpoint_target(const RunTask& task, ControllerType controller) {
  if (const auto* reach = std::get_if<ReachingTask>(&task.settings)) return reach->target;
  if (const auto* multi = std::get_if<MultiTargetReachingTask>(&task.settings))
    return active_target(*multi);
  throw std::invalid_argument(std::string("controller type '") + to_string(controller) +
                              "' is an endpoint (reaching) controller and needs a task with a "
                              "target (reaching, multi_target_reaching), got task type '" +
                              to_string(task.type()) + "'");
}

/// Builds the controller of one ControllerSettings alternative. `task` is the run's task
/// reference; MPC's endpoint term sets it for joint-space tasks. The endpoint controllers use
/// `target` and `timing` instead of the references.
struct ControllerBuilder {
  const ArmModel& plant;
  const ArmModel& model;  // the controller's own model (model error applied)
  const std::shared_ptr<const JointReference>& joints;
  std::shared_ptr<const TaskReference>& task;
  double dt;
  Eigen::Vector2d target;
  ReachingTiming timing;

  Eigen::VectorXd gain(const char* name, const std::vector<double>& v) const {
    return expand_gain(name, v, plant.dof());
  }
  std::unique_ptr<Controller> operator()(const ComputedTorqueSettings& c) const {
    return std::make_unique<ComputedTorque>(model, joints, gain("kp", c.kp), gain("kd", c.kd));
  }
  std::unique_ptr<Controller> operator()(const InverseDynamicsPdSettings& c) const {
    return std::make_unique<InverseDynamicsFeedforwardPD>(model, joints, gain("kp", c.kp),
                                                          gain("kd", c.kd));
  }
  std::unique_ptr<Controller> operator()(const JointPdSettings& c) const {
    return std::make_unique<JointPD>(joints, gain("kp", c.kp), gain("kd", c.kd));
  }
  std::unique_ptr<Controller> operator()(const MpcSettings& c) const {
    MpcOptions m;
    m.horizon = c.horizon;
    m.dt = dt;
    m.q_weight = gain("q_weight", c.q_weight);
    m.dq_weight = gain("dq_weight", c.dq_weight);
    m.terminal_weight = gain("terminal_weight", c.terminal_weight);
    m.tau_weight = c.tau_weight;
    if (!c.tau_max.empty()) m.tau_max = gain("tau_max", c.tau_max);
    m.limit_weight = c.limit_weight;
    m.max_iter = c.max_iter;
    m.hard_limits = c.hard_limits;
    m.endpoint_weight = c.endpoint_weight;
    // Joint-space tasks: the endpoint reference is the forward kinematics of q_r.
    if (m.endpoint_weight > 0 && !task)
      task = std::make_shared<ForwardKinematicsTaskReference>(plant, joints);
    return std::make_unique<JointSpaceMPC>(model, joints, m, task);
  }
  std::unique_ptr<Controller> operator()(const VirtualSpringDamperSettings& c) const {
    return std::make_unique<VirtualSpringDamper>(model, target, c);
  }
  std::unique_ptr<Controller> operator()(const TimeVaryingStiffnessSettings& c) const {
    return std::make_unique<TimeVaryingStiffness>(model, target, c);
  }
  std::unique_ptr<Controller> operator()(const OnlineShapingSettings& c) const {
    return std::make_unique<OnlineShaping>(model, target, c, timing);
  }
  std::unique_ptr<Controller> operator()(const PositionDependentShapingSettings& c) const {
    return std::make_unique<PositionDependentShaping>(model, target, c, timing);
  }
  std::unique_ptr<Controller> operator()(const AdaptiveShapingSettings& c) const {
    return std::make_unique<AdaptiveShaping>(model, target, c, timing);
  }
};

}  // namespace

BuiltRun build_run(const RunSpec& spec, const StateLog* recording) {
  const int n = spec.arm.dof();
  check_size("initial.q", spec.initial.q.size(), n);
  check_size("initial.dq", spec.initial.dq.size(), n);
  const double duration = spec.task.duration;
  const ControllerType type = spec.controller.type();
  // The endpoint controllers follow no planned reference: neither is built (no IK).
  const bool endpoint = is_endpoint_controller(type);
  References refs;
  Eigen::Vector2d target = Eigen::Vector2d::Zero();
  if (endpoint)
    target = endpoint_target(spec.task, type);
  else
    refs = std::visit(ReferenceBuilder{spec.arm, spec.initial, duration, recording},
                      spec.task.settings);
  IkReferenceHealth health;
  if (refs.task)
    refs.joints = convert(spec.arm, *refs.task, spec.initial, duration, *refs.to_joints, health);

  // The controller's model may differ from the plant (model-error studies).
  const ModelError& e = spec.controller.model_error;
  const ArmModel model = spec.arm.scaled(e.mass_scale, e.inertia_scale);
  const ReachingTiming timing{.dt = spec.simulation.dt,
                              .steps = std::lround(duration / spec.simulation.dt)};
  std::unique_ptr<Controller> controller =
      std::visit(ControllerBuilder{spec.arm, model, refs.joints, refs.task, spec.simulation.dt,
                                   target, timing},
                 spec.controller.settings);

  auto* const endpoint_controller = dynamic_cast<EndpointController*>(controller.get());

  ControlledOptions options;
  options.duration = duration;
  options.dt = spec.simulation.dt;
  options.enforce_limits = spec.simulation.enforce_limits;
  options.disturbances = spec.disturbances;
  return BuiltRun{.plant = spec.arm,
                  .initial = spec.initial,
                  .task = std::move(refs.task),
                  .joint_reference = std::move(refs.joints),
                  .ik_health = health,
                  .controller = std::move(controller),
                  .endpoint = endpoint_controller,
                  .options = std::move(options)};
}

void select_target(BuiltRun& run, const RunSpec& spec, int active) {
  const auto* multi = std::get_if<MultiTargetReachingTask>(&spec.task.settings);
  if (!run.endpoint || !multi)
    throw std::invalid_argument(
        "select_target: needs an endpoint controller and a multi_target_reaching task");
  MultiTargetReachingTask chosen = *multi;
  chosen.active = active;
  run.endpoint->set_target(active_target(chosen));
}

ControlledRun simulate_run(const RunSpec& spec, const StateLog* recording) {
  BuiltRun b = build_run(spec, recording);
  return simulate_controlled(b.plant, b.initial, *b.controller, b.options);
}

}  // namespace skelarm
