#include "engine/io/scenario.hpp"

#include <cmath>
#include <stdexcept>
#include <string>

#include "engine/control/controllers.hpp"
#include "engine/model/kinematics.hpp"
#include "engine/control/mpc.hpp"
#include "engine/base/text.hpp"
#include "engine/base/units.hpp"

namespace skelarm {
namespace {

template <class E, std::size_t N>
E parse_enum(std::string_view name, const char* what, const std::pair<const char*, E> (&table)[N]) {
  std::string valid;
  for (const auto& [n, e] : table) {
    if (name == n) return e;
    valid += (valid.empty() ? "" : ", ") + std::string(n);
  }
  throw std::invalid_argument("unknown " + std::string(what) + " '" + std::string(name) +
                              "' (expected one of " + valid + ")");
}

template <class E, std::size_t N>
const char* enum_name(E e, const std::pair<const char*, E> (&table)[N]) {
  for (const auto& [n, v] : table)
    if (v == e) return n;
  return "?";
}

constexpr std::pair<const char*, TaskType> kTaskTypes[] = {
    {"reaching", TaskType::reaching},
    {"multi_target_reaching", TaskType::multi_target_reaching},
    {"periodic_curve", TaskType::periodic_curve},
    {"trajectory_tracking", TaskType::trajectory_tracking},
    {"joint_trajectory_tracking", TaskType::joint_trajectory_tracking},
    {"joint_reaching", TaskType::joint_reaching}};
constexpr std::pair<const char*, Conversion> kConversions[] = {
    {"ik", Conversion::ik}, {"resolved_rate", Conversion::resolved_rate}};
constexpr std::pair<const char*, Interpolator> kInterpolators[] = {
    {"linear", Interpolator::linear}, {"cubic_spline", Interpolator::cubic_spline}};
constexpr std::pair<const char*, ControllerType> kControllers[] = {
    {"computed_torque", ControllerType::computed_torque},
    {"inverse_dynamics_pd", ControllerType::inverse_dynamics_pd},
    {"joint_pd", ControllerType::joint_pd},
    {"mpc", ControllerType::mpc}};
constexpr const char* kEndpointControllers[] = {"virtual_spring_damper", "time_varying_stiffness",
                                                "online_shaping", "position_dependent_shaping",
                                                "adaptive_shaping"};

Eigen::VectorXd radians(const std::vector<double>& deg) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(deg.size()));
  for (std::size_t i = 0; i < deg.size(); ++i) r[static_cast<Eigen::Index>(i)] = deg2rad(deg[i]);
  return r;
}

std::vector<double> channel_times(const StateLog& log) { return log.time(); }

Eigen::MatrixXd channel_matrix(const StateLog& log, const std::string& name, int width) {
  const int c = log.find(name);
  if (c < 0)
    throw std::invalid_argument("the recording has no '" + name + "' channel");
  if (std::max(log.info(c).width, 1) != width)
    throw std::invalid_argument("the recording's '" + name + "' channel has " +
                                std::to_string(std::max(log.info(c).width, 1)) +
                                " columns, expected " + std::to_string(width));
  return log.data(c);
}

}  // namespace

const char* to_string(TaskType type) { return enum_name(type, kTaskTypes); }
TaskType parse_task_type(std::string_view name) {
  return parse_enum(name, "task type", kTaskTypes);
}
const char* to_string(Conversion c) { return enum_name(c, kConversions); }
Conversion parse_conversion(std::string_view name) {
  return parse_enum(name, "conversion", kConversions);
}
const char* to_string(Interpolator i) { return enum_name(i, kInterpolators); }
Interpolator parse_interpolator(std::string_view name) {
  return parse_enum(name, "interpolator", kInterpolators);
}
const char* to_string(ControllerType type) { return enum_name(type, kControllers); }
ControllerType parse_controller_type(std::string_view name) {
  for (const char* e : kEndpointControllers)
    if (name == e)
      throw std::invalid_argument("controller type '" + std::string(name) +
                                  "' is an endpoint (reaching) controller of the reference "
                                  "implementation and is not supported yet (supported: "
                                  "computed_torque, inverse_dynamics_pd, joint_pd, mpc)");
  return parse_enum(name, "controller type", kControllers);
}

std::pair<double, double> default_gains(ControllerType type) {
  switch (type) {
    case ControllerType::computed_torque:
      return {200.0, 30.0};
    case ControllerType::inverse_dynamics_pd:
      return {100.0, 20.0};
    case ControllerType::joint_pd:
      return {300.0, 40.0};
    case ControllerType::mpc:
      return {0.0, 0.0};
  }
  return {0.0, 0.0};
}

ArmModel build_arm(const Scenario& s) {
  std::vector<Link> links;
  for (const LinkSpec& l : s.skeleton.links)
    links.push_back(Link{l.length, l.mass, l.inertia, l.com, deg2rad(l.limit_min_deg),
                         deg2rad(l.limit_max_deg)});
  return ArmModel(s.skeleton.base_length, std::move(links), s.simulator.gravity);
}

RobotState build_initial_state(const Scenario& s, const ArmModel& arm,
                               std::vector<std::string>* warnings) {
  const int n = arm.dof();
  RobotState st{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Zero(n)};
  if (!s.initial.q_deg.empty()) {
    check_size("initial.q", static_cast<Eigen::Index>(s.initial.q_deg.size()), n);
    st.q = radians(s.initial.q_deg);
  } else {
    for (int i = 0; i < n; ++i)
      st.q[i] = deg2rad(s.skeleton.links[static_cast<std::size_t>(i)].q0_deg.value_or(0.0));
  }
  if (!s.initial.dq_deg.empty()) {
    check_size("initial.dq", static_cast<Eigen::Index>(s.initial.dq_deg.size()), n);
    st.dq = radians(s.initial.dq_deg);
  }
  for (int i = 0; i < n; ++i) {
    const double clamped = std::clamp(st.q[i], arm.q_min()[i], arm.q_max()[i]);
    if (clamped != st.q[i]) {
      if (warnings) {
        const LinkSpec& l = s.skeleton.links[static_cast<std::size_t>(i)];
        const double given = s.initial.q_deg.empty() ? l.q0_deg.value_or(0.0)
                                                     : s.initial.q_deg[static_cast<std::size_t>(i)];
        const double to = clamped == arm.q_min()[i] ? l.limit_min_deg : l.limit_max_deg;
        warnings->push_back("initial.q[" + std::to_string(i) + "] = " + format_number(given) +
                            " deg is outside the limits [" + format_number(l.limit_min_deg) +
                            ", " + format_number(l.limit_max_deg) + "] deg; clamped to " +
                            format_number(to));
      }
      st.q[i] = clamped;
    }
  }
  return st;
}

std::optional<TargetSpec> active_target(const Scenario& s) {
  if (s.task.type == TaskType::reaching) return s.task.target;
  if (s.task.type == TaskType::multi_target_reaching) {
    if (s.task.active < 0 || s.task.active >= static_cast<int>(s.task.targets.size()))
      throw std::invalid_argument("task.active = " + std::to_string(s.task.active) +
                                  " is not an index of task.targets (" +
                                  std::to_string(s.task.targets.size()) + " targets)");
    return s.task.targets[static_cast<std::size_t>(s.task.active)];
  }
  return std::nullopt;
}

namespace {

std::shared_ptr<const JointReference> convert(const Scenario& s, const ArmModel& arm,
                                              const TaskReference& task, const RobotState& start,
                                              IkReferenceHealth& health) {
  if (s.task.conversion == Conversion::resolved_rate)
    return std::make_shared<SampledJointReference>(resolved_rate_joint_reference(
        arm, task, start.q, s.task.duration, s.task.reference_dt, s.task.damping, s.task.k_task));
  IkOptions ik;
  ik.method = s.task.ik_method;
  IkJointReference r =
      ik_joint_reference(arm, task, start.q, s.task.duration, s.task.reference_dt, ik);
  health = r.health;
  return std::make_shared<SampledJointReference>(std::move(r.reference));
}

}  // namespace

BuiltRun build_run(const Scenario& s, const StateLog* recording) {
  ArmModel plant = build_arm(s);
  std::vector<std::string> warnings;
  RobotState start = build_initial_state(s, plant, &warnings);
  const int n = plant.dof();
  std::shared_ptr<const TaskReference> task;
  std::shared_ptr<const JointReference> joints;
  IkReferenceHealth health;

  switch (s.task.type) {
    case TaskType::reaching:
    case TaskType::multi_target_reaching: {
      const std::optional<TargetSpec> target = active_target(s);
      if (!target) throw std::invalid_argument("task.target: a reaching task needs a target");
      task = std::make_shared<PointToPointTaskReference>(endpoint_position(plant, start.q),
                                                         target->pos, s.task.duration,
                                                         s.task.schedule);
      break;
    }
    case TaskType::periodic_curve:
      task = std::make_shared<PeriodicCurve>(s.task.curve);
      break;
    case TaskType::trajectory_tracking: {
      if (!recording) throw std::invalid_argument("task.file: no recording was loaded");
      const Eigen::MatrixXd tip = channel_matrix(*recording, "tip", 2);
      if (s.task.interpolator == Interpolator::cubic_spline)
        task = std::make_shared<SplineTaskReference>(channel_times(*recording), tip);
      else
        task = std::make_shared<SampledTaskReference>(
            SampledTaskReference::from_positions(channel_times(*recording), tip));
      break;
    }
    case TaskType::joint_trajectory_tracking: {
      if (!recording) throw std::invalid_argument("task.file: no recording was loaded");
      const Eigen::MatrixXd q = channel_matrix(*recording, "q", n);
      if (s.task.interpolator == Interpolator::cubic_spline)
        joints = std::make_shared<SplineJointReference>(channel_times(*recording), q);
      else
        joints = std::make_shared<SampledJointReference>(
            SampledJointReference::from_positions(channel_times(*recording), q));
      break;
    }
    case TaskType::joint_reaching:
      check_size("task.q_target", static_cast<Eigen::Index>(s.task.q_target_deg.size()), n);
      joints = std::make_shared<PointToPointJointReference>(start.q, radians(s.task.q_target_deg),
                                                            s.task.duration, s.task.schedule);
      break;
  }
  if (task) joints = convert(s, plant, *task, start, health);

  // The controller's model may differ from the plant (model-error studies).
  const ControllerSpec& c = s.controller;
  ArmModel model = plant.scaled(c.mass_scale, c.inertia_scale);
  std::unique_ptr<Controller> controller;
  switch (c.type) {
    case ControllerType::computed_torque:
      controller = std::make_unique<ComputedTorque>(model, joints, expand_gain("kp", c.kp, n),
                                                    expand_gain("kd", c.kd, n));
      break;
    case ControllerType::inverse_dynamics_pd:
      controller = std::make_unique<InverseDynamicsFeedforwardPD>(
          model, joints, expand_gain("kp", c.kp, n), expand_gain("kd", c.kd, n));
      break;
    case ControllerType::joint_pd:
      controller = std::make_unique<JointPD>(joints, expand_gain("kp", c.kp, n),
                                             expand_gain("kd", c.kd, n));
      break;
    case ControllerType::mpc: {
      MpcOptions m;
      m.horizon = c.horizon;
      m.dt = s.simulator.dt;
      m.q_weight = expand_gain("q_weight", c.q_weight, n);
      m.dq_weight = expand_gain("dq_weight", c.dq_weight, n);
      m.terminal_weight = expand_gain("terminal_weight", c.terminal_weight, n);
      m.tau_weight = c.tau_weight;
      if (!c.tau_max.empty()) m.tau_max = expand_gain("tau_max", c.tau_max, n);
      m.limit_weight = c.limit_weight;
      m.max_iter = c.max_iter;
      m.hard_limits = c.hard_limits;
      m.endpoint_weight = c.endpoint_weight;
      if (m.endpoint_weight > 0 && !task) {
        // Joint-space tasks: the endpoint reference is the forward kinematics of q_r.
        task = std::make_shared<ForwardKinematicsTaskReference>(plant, joints);
      }
      controller = std::make_unique<JointSpaceMPC>(model, joints, m, task);
      break;
    }
  }

  ControlledOptions o;
  o.duration = s.task.duration;
  o.dt = s.simulator.dt;
  o.enforce_limits = s.simulator.enforce_limits;
  o.disturbances = s.disturbances;
  return BuiltRun{std::move(plant), std::move(start), std::move(task), std::move(joints),
                  health,           std::move(controller), std::move(o), std::move(warnings)};
}

ControlledRun run_scenario(const Scenario& s, const StateLog* recording) {
  BuiltRun b = build_run(s, recording);
  return simulate_controlled(b.plant, b.initial, *b.controller, b.options);
}

}  // namespace skelarm
