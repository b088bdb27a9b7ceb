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
    return task(TrajectoryTrackingTask{
        .interpolator = t.interpolator, .to_joints = t.to_joints, .filter = t.filter});
  }
  RunTask operator()(const JointTrajectoryTrackingTaskSpec& t) const {
    return task(JointTrajectoryTrackingTask{.interpolator = t.interpolator, .filter = t.filter});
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

namespace {

/// Fails at `place`, or names `key` when the place is empty (a scenario built in code).
[[noreturn]] void fail_at(const io::SourceLocation& place, const char* key,
                          const std::string& why) {
  if (place.key_path.empty()) throw io::InputError("", 0, 0, key, why);
  place.fail(why);
}

/// The checks of check_recording for one tracking task, `channel` having `width` columns.
void check_recorded_channel(const StateLog& log, const char* channel, std::size_t width,
                            const char* what, const RecordingKeyPlaces& at) {
  const std::size_t n = log.frames();
  if (n < 2)
    fail_at(at.file, "task.file",
            "the recording has " + std::to_string(n) + (n == 1 ? " sample" : " samples") +
                "; a tracking task needs at least 2");
  const int c = log.find(channel);
  if (c < 0)
    fail_at(at.file, "task.file", "the recording has no '" + std::string(channel) + "' channel");
  const auto columns = static_cast<std::size_t>(std::max(log.info(c).width, 1));
  if (columns != width)
    fail_at(at.file, "task.file",
            "the recording's '" + std::string(channel) + "' channel has " +
                std::to_string(columns) + " columns, expected " + std::to_string(width) + " (" +
                what + ")");
}

/// The filter against the recording's length and mean spacing (s).
void check_filter(const FilterSpec& filter, std::size_t samples, double spacing,
                  const RecordingKeyPlaces& at) {
  const double nyquist = 0.5 / spacing;
  const auto cutoff = [&](double hz) {
    if (!(hz < nyquist))
      fail_at(at.cutoff_hz, "task.filter.cutoff_hz",
              "expected a cutoff below the recording's Nyquist frequency " +
                  format_number(nyquist) + " Hz (a sample every " + format_number(spacing) +
                  " s), got " + format_number(hz));
  };
  const auto window = [&](int w) {
    if (static_cast<std::size_t>(w) > samples)
      fail_at(at.window, "task.filter.window",
              "expected a window of at most the recording's " + std::to_string(samples) +
                  " samples, got " + std::to_string(w));
  };
  if (const auto* f = std::get_if<LowpassFilter>(&filter)) cutoff(f->cutoff_hz);
  if (const auto* f = std::get_if<ButterworthFilter>(&filter)) {
    cutoff(f->cutoff_hz);
    if (3 * static_cast<long long>(f->order) >= static_cast<long long>(samples))
      fail_at(at.order.key_path.empty() ? at.filter : at.order, "task.filter.order",
              "expected an order below a third of the recording's " + std::to_string(samples) +
                  " samples (3·order are padded at each end), got " + std::to_string(f->order));
  }
  if (const auto* f = std::get_if<MovingAverageFilter>(&filter)) window(f->window);
  if (const auto* f = std::get_if<SavgolFilter>(&filter)) window(f->window);
  try {
    validate(filter, spacing, static_cast<Eigen::Index>(samples));
  } catch (const std::invalid_argument& e) {
    fail_at(at.filter, "task.filter", e.what());
  }
}

}  // namespace

void check_recording(const Scenario& s, const StateLog& recording) {
  const std::size_t dof = s.skeleton.links.size();
  const auto check = [&](const char* channel, std::size_t width, const char* what,
                         const FilterSpec& filter, const RecordingKeyPlaces& at) {
    check_recorded_channel(recording, channel, width, what, at);
    check_filter(filter, recording.frames(), mean_sample_spacing(recording.time()), at);
  };
  if (const auto* t = std::get_if<TrajectoryTrackingTaskSpec>(&s.task.settings))
    check("tip", 2, "x, y", t->filter, t->places);
  if (const auto* t = std::get_if<JointTrajectoryTrackingTaskSpec>(&s.task.settings))
    check("q", dof, "one per joint of the arm", t->filter, t->places);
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
  if (recording) check_recording(s, *recording);
  return build_run(to_run_spec(s), recording);
}

ControlledRun run_scenario(const Scenario& s, const StateLog* recording) {
  if (recording) check_recording(s, *recording);
  return simulate_run(to_run_spec(s), recording);
}

}  // namespace skelarm
