#include "engine/io/scenario.hpp"

#include <algorithm>
#include <stdexcept>
#include <string>

#include "engine/base/text.hpp"
#include "engine/base/units.hpp"

namespace skelarm {
namespace {

Eigen::VectorXd radians(const std::vector<double>& deg) {
  Eigen::VectorXd r(static_cast<Eigen::Index>(deg.size()));
  for (std::size_t i = 0; i < deg.size(); ++i)
    r[static_cast<Eigen::Index>(i)] = deg2rad(deg[i]);
  return r;
}

/// The engine's task settings of each file alternative (degrees → radians, targets → points).
struct ToEngineTask {
  RunTask operator()(const ReachingTaskSpec& t) const {
    if (!t.target) throw std::invalid_argument("task.target: a reaching task needs a target");
    return task(
        ReachingTask{.target = t.target->pos, .schedule = t.schedule, .to_joints = t.to_joints});
  }
  RunTask operator()(const MultiTargetReachingTaskSpec& t) const {
    std::vector<Eigen::Vector2d> targets;
    for (const TargetSpec& target : t.targets)
      targets.push_back(target.pos);
    return task(MultiTargetReachingTask{.targets = std::move(targets),
                                        .active = t.active,
                                        .schedule = t.schedule,
                                        .to_joints = t.to_joints});
  }
  RunTask operator()(const PeriodicCurveTask& t) const { return task(t); }
  RunTask operator()(const TrajectoryTrackingTaskSpec& t) const {
    return task(TrajectoryTrackingTask{.interpolator = t.interpolator, .to_joints = t.to_joints});
  }
  RunTask operator()(const JointTrajectoryTrackingTaskSpec& t) const {
    return task(JointTrajectoryTrackingTask{.interpolator = t.interpolator});
  }
  RunTask operator()(const JointReachingTaskSpec& t) const {
    return task(JointReachingTask{.q_target = radians(t.q_target_deg), .schedule = t.schedule});
  }

  double duration;
  RunTask task(TaskSettings settings) const {
    return RunTask{.duration = duration, .settings = std::move(settings)};
  }
};

/// The note of a start angle clamped into its link's limits (degrees, as the file gives them).
std::string clamp_warning(const Scenario& s, int i, bool to_min) {
  const std::size_t k = static_cast<std::size_t>(i);
  const LinkSpec& l = s.skeleton.links[k];
  const double given = s.initial.q_deg.empty() ? l.q0_deg.value_or(0.0) : s.initial.q_deg[k];
  const double to = to_min ? l.limit_min_deg : l.limit_max_deg;
  return "initial.q[" + std::to_string(i) + "] = " + format_number(given) +
         " deg is outside the limits [" + format_number(l.limit_min_deg) + ", " +
         format_number(l.limit_max_deg) + "] deg; clamped to " + format_number(to);
}

}  // namespace

const std::string* recording_file(const TaskSpec& task) {
  if (const auto* t = std::get_if<TrajectoryTrackingTaskSpec>(&task.settings)) return &t->file;
  if (const auto* t = std::get_if<JointTrajectoryTrackingTaskSpec>(&task.settings)) return &t->file;
  return nullptr;
}

std::string* recording_file(TaskSpec& task) {
  return const_cast<std::string*>(recording_file(static_cast<const TaskSpec&>(task)));
}

const TaskToJoints* task_to_joints(const TaskSpec& task) {
  return std::visit(
      [](const auto& t) -> const TaskToJoints* {
        if constexpr (requires { t.to_joints; })
          return &t.to_joints;
        else
          return nullptr;
      },
      task.settings);
}

bool uses_resolved_rate(const TaskSpec& task) {
  const TaskToJoints* to = task_to_joints(task);
  return to && to->conversion() == Conversion::resolved_rate;
}

std::vector<double> torque_bound(const ControllerSpec& c) {
  if (const auto* mpc = std::get_if<MpcSettings>(&c.settings)) return mpc->tau_max;
  return {};
}

ArmModel build_arm(const Scenario& s) {
  std::vector<Link> links;
  for (const LinkSpec& l : s.skeleton.links)
    links.push_back(Link{.length = l.length,
                         .mass = l.mass,
                         .inertia = l.inertia,
                         .com = l.com,
                         .q_min = deg2rad(l.limit_min_deg),
                         .q_max = deg2rad(l.limit_max_deg)});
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
    if (clamped == st.q[i]) continue;
    if (warnings) warnings->push_back(clamp_warning(s, i, clamped == arm.q_min()[i]));
    st.q[i] = clamped;
  }
  return st;
}

std::optional<TargetSpec> active_target(const Scenario& s) {
  if (const auto* t = std::get_if<ReachingTaskSpec>(&s.task.settings)) return t->target;
  if (const auto* t = std::get_if<MultiTargetReachingTaskSpec>(&s.task.settings)) {
    if (t->active < 0 || t->active >= static_cast<int>(t->targets.size()))
      throw std::invalid_argument("task.active = " + std::to_string(t->active) +
                                  " is not an index of task.targets (" +
                                  std::to_string(t->targets.size()) + " targets)");
    return t->targets[static_cast<std::size_t>(t->active)];
  }
  return std::nullopt;
}

RunSpec to_run_spec(const Scenario& s, std::vector<std::string>* warnings) {
  ArmModel arm = build_arm(s);
  RobotState initial = build_initial_state(s, arm, warnings);
  RunTask task = std::visit(ToEngineTask{.duration = s.task.duration}, s.task.settings);
  return RunSpec{.arm = std::move(arm),
                 .initial = std::move(initial),
                 .task = std::move(task),
                 .controller = s.controller,
                 .simulation = {.dt = s.simulator.dt, .enforce_limits = s.simulator.enforce_limits},
                 .disturbances = s.disturbances};
}

BuiltRun build_run(const Scenario& s, const StateLog* recording) {
  return build_run(to_run_spec(s), recording);
}

ControlledRun run_scenario(const Scenario& s, const StateLog* recording) {
  return simulate_run(to_run_spec(s), recording);
}

}  // namespace skelarm
