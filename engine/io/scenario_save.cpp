// save_scenario: the fully resolved scenario as TOML (see scenario_file.hpp). Every key is
// written with the name the loader reads, so that load(save(s)) == s.

#include <charconv>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/io/atomic_file.hpp"
#include "engine/io/meta_toml.hpp"
#include "engine/io/scenario_file.hpp"

namespace skelarm::io {
namespace {

namespace fs = std::filesystem;

/// A double that TOML reads back as exactly `v`: the shortest round-trip digits, with ".0"
/// added when they would otherwise read as an integer ("200" → "200.0").
std::string number(double v) {
  return toml_double(v);
}

std::string integer(long long v) {
  return std::to_string(v);
}

std::string boolean(bool v) {
  return v ? "true" : "false";
}

/// A TOML basic string. `what` names the value in the error for a string that is not UTF-8.
std::string string(std::string_view s, std::string_view what) {
  try {
    return toml_string(s);
  } catch (const std::invalid_argument&) {
    throw std::invalid_argument("save_scenario: " + std::string(what) +
                                " is not valid UTF-8, which TOML cannot hold");
  }
}

std::string list(const std::vector<double>& v) {
  std::string out = "[";
  for (std::size_t i = 0; i < v.size(); ++i)
    out += (i ? ", " : "") + number(v[i]);
  return out + "]";
}

std::string vec2(const Eigen::Vector2d& v) {
  return list({v.x(), v.y()});
}

/// A gain: one value is written as a scalar, several as an array.
std::string gain(const std::vector<double>& v) {
  return v.size() == 1 ? number(v[0]) : list(v);
}

class Writer {
 public:
  void section(std::string_view header) {
    if (!out_.empty()) out_ += '\n';
    out_ += header;
    out_ += '\n';
  }
  void key(std::string_view k, const std::string& value) {
    out_ += k;
    out_ += " = ";
    out_ += value;
    out_ += '\n';
  }
  void line(const std::string& text) { out_ += text + '\n'; }
  std::string take() { return std::move(out_); }

 private:
  std::string out_;
};

std::string target_table(const TargetSpec& t, const std::string& what) {
  std::string out = "{ pos = " + vec2(t.pos) + ", label = " + string(t.label, what + ".label") +
                    ", color = " + string(t.color, what + ".color");
  if (t.tolerance) out += ", tolerance = " + number(*t.tolerance);
  return out + " }";
}

void write_skeleton(Writer& w, const SkeletonSpec& sk) {
  w.section("[skeleton]");
  w.key("base_length", number(sk.base_length));
  for (const LinkSpec& l : sk.links) {
    w.section("[[skeleton.link]]");
    w.key("length", number(l.length));
    w.key("mass", number(l.mass));
    w.key("inertia", number(l.inertia));
    w.key("com", vec2(l.com));
    w.key("limits", list({l.limit_min_deg, l.limit_max_deg}));
    if (l.q0_deg) w.key("q0", number(*l.q0_deg));
  }
}

void write_initial(Writer& w, const Scenario& s) {
  // The resolved defaults, when the scenario was built by hand without them.
  std::vector<double> q = s.initial.q_deg, dq = s.initial.dq_deg;
  if (q.empty())
    for (const LinkSpec& l : s.skeleton.links)
      q.push_back(l.q0_deg.value_or(0.0));
  if (dq.empty()) dq.assign(s.skeleton.links.size(), 0.0);
  w.section("[initial]");
  w.key("q", list(q));
  w.key("dq", list(dq));
}

void write_curve(Writer& w, const CurveParams& c) {
  w.key("curve", string(to_string(c.type), "task.curve"));
  w.key("center", vec2(c.center));
  switch (c.type) {
    case CurveType::circle:
      w.key("radius", number(c.radius));
      w.key("phase", number(c.phase));
      break;
    case CurveType::ellipse:
      w.key("a", number(c.a));
      w.key("b", number(c.b));
      w.key("phase", number(c.phase));
      break;
    case CurveType::lemniscate:
      w.key("a", number(c.a));
      break;
    case CurveType::vertical_lemniscate:
      w.key("a", number(c.a));
      w.key("b", number(c.b));
      break;
    case CurveType::rose:
      w.key("a", number(c.a));
      w.key("k", number(c.k));
      break;
  }
  w.key("period", number(c.period));
}

void write_schedule(Writer& w, Schedule schedule) {
  w.key("schedule", string(to_string(schedule), "task.schedule"));
}

/// A filter as an inline table with its kind's keys: { kind = "butterworth", cutoff_hz = 8.0,
/// order = 4 }.
std::string filter_table(const FilterSpec& f) {
  std::string out = "{ kind = " + string(filter_kind(f), "task.filter.kind");
  if (const auto* l = std::get_if<LowpassFilter>(&f))
    out += ", cutoff_hz = " + number(l->cutoff_hz);
  if (const auto* b = std::get_if<ButterworthFilter>(&f))
    out += ", cutoff_hz = " + number(b->cutoff_hz) + ", order = " + integer(b->order);
  if (const auto* m = std::get_if<MovingAverageFilter>(&f))
    out += ", window = " + integer(m->window);
  if (const auto* g = std::get_if<SavgolFilter>(&f))
    out += ", window = " + integer(g->window) + ", polyorder = " + integer(g->polyorder);
  return out + " }";
}

/// file, interpolator and (when there is one) filter: no filter writes no key, as the file
/// without one read.
template <class Spec>
void write_recording(Writer& w, const Spec& t) {
  w.key("file", string(t.file, "task.file"));
  w.key("interpolator", string(to_string(t.interpolator), "task.interpolator"));
  if (!std::holds_alternative<NoFilter>(t.filter)) w.key("filter", filter_table(t.filter));
}

/// The keys of each task type, after type and duration.
struct TaskWriter {
  Writer& w;
  void operator()(const ReachingTaskSpec& t) const {
    write_schedule(w, t.schedule);
    if (t.target) w.key("target", target_table(*t.target, "task.target"));
  }
  void operator()(const MultiTargetReachingTaskSpec& t) const {
    write_schedule(w, t.schedule);
    w.line("targets = [");
    for (std::size_t i = 0; i < t.targets.size(); ++i)
      w.line("  " + target_table(t.targets[i], "task.targets[" + std::to_string(i) + "]") + ",");
    w.line("]");
    w.key("active", integer(t.active));
  }
  void operator()(const PeriodicCurveTask& t) const { write_curve(w, t.curve); }
  void operator()(const TrajectoryTrackingTaskSpec& t) const { write_recording(w, t); }
  void operator()(const JointTrajectoryTrackingTaskSpec& t) const { write_recording(w, t); }
  void operator()(const JointReachingTaskSpec& t) const {
    write_schedule(w, t.schedule);
    w.key("q_target", list(t.q_target_deg));
  }
};

void write_to_joints(Writer& w, const TaskToJoints& to) {
  w.key("conversion", string(to_string(to.conversion()), "task.conversion"));
  const auto* ik = std::get_if<IkConversion>(&to.method);
  if (ik) w.key("ik_method", string(to_string(ik->ik_method), "task.ik_method"));
  w.key("reference_dt", number(to.reference_dt));
  // Written only when not the default, so that the saved scenarios of earlier runs stay as
  // they were.
  if (ik && ik->interpolation != ReferenceInterpolation::linear)
    w.key("reference_interpolation",
          string(to_string(ik->interpolation), "task.reference_interpolation"));
  if (const auto* rr = std::get_if<ResolvedRateConversion>(&to.method)) {
    w.key("damping", number(rr->damping));
    w.key("k_task", number(rr->k_task));
  }
}

void write_task(Writer& w, const TaskSpec& t) {
  w.section("[task]");
  w.key("type", string(to_string(t.type()), "task.type"));
  w.key("duration", number(t.duration));
  std::visit(TaskWriter{w}, t.settings);
  if (const TaskToJoints* to = task_to_joints(t)) write_to_joints(w, *to);
}

/// The keys of each controller type, after type.
struct ControllerWriter {
  Writer& w;
  template <class Gains>
  requires requires(const Gains& g) { g.kp; }
  void operator()(const Gains& c) const {
    w.key("kp", gain(c.kp));
    w.key("kd", gain(c.kd));
  }
  void operator()(const MpcSettings& c) const {
    w.key("horizon", integer(c.horizon));
    w.key("q_weight", gain(c.q_weight));
    w.key("dq_weight", gain(c.dq_weight));
    w.key("tau_weight", number(c.tau_weight));
    w.key("terminal_weight", gain(c.terminal_weight));
    if (!c.tau_max.empty()) w.key("tau_max", gain(c.tau_max));
    w.key("limit_weight", number(c.limit_weight));
    w.key("max_iter", integer(c.max_iter));
    w.key("hard_limits", boolean(c.hard_limits));
    w.key("endpoint_weight", number(c.endpoint_weight));
  }
  /// k_task, d_task, c_joint of the task-space spring-damper.
  template <class Spring>
  void spring(const Spring& c) const {
    w.key("k_task", number(c.k_task));
    w.key("d_task", number(c.d_task));
    w.key("c_joint", number(c.c_joint));
  }
  void operator()(const VirtualSpringDamperSettings& c) const { spring(c); }
  void operator()(const TimeVaryingStiffnessSettings& c) const {
    w.key("k0", number(c.k0));
    w.key("alpha", number(c.alpha));
    w.key("zeta1", number(c.zeta1));
    w.key("c_joint", number(c.c_joint));
  }
  /// k_task, d_task, c_joint, t1, t2 of the shaping controllers.
  template <class Shaping>
  void spring_and_lags(const Shaping& c) const {
    spring(c);
    w.key("t1", number(c.t1));
    w.key("t2", number(c.t2));
  }
  void operator()(const OnlineShapingSettings& c) const {
    spring_and_lags(c);
    w.key("r", number(c.r));
  }
  void operator()(const PositionDependentShapingSettings& c) const {
    spring_and_lags(c);
    w.key("a", number(c.a));
  }
  void operator()(const AdaptiveShapingSettings& c) const {
    spring_and_lags(c);
    w.key("epsilon", number(c.epsilon));
    w.key("t_adapt", number(c.t_adapt));
  }
};

void write_controller(Writer& w, const ControllerSpec& c) {
  w.section("[controller]");
  w.key("type", string(to_string(c.type()), "controller.type"));
  std::visit(ControllerWriter{w}, c.settings);
  w.section("[controller.model_error]");
  w.key("mass_scale", number(c.model_error.mass_scale));
  w.key("inertia_scale", number(c.model_error.inertia_scale));
}

/// [report.baseline], written only when the scenario has one (margins as "N%").
void write_baseline(Writer& w, const BaselineSpec& b) {
  const auto percent = [](double p) { return string(number(p) + "%", "a margin"); };
  w.section("[report.baseline]");
  w.key("file", string(b.file, "the baseline file"));
  if (b.max_regression) w.key("max_regression", percent(*b.max_regression));
  if (b.per_metric.empty()) return;
  std::string table = "{ ";
  for (std::size_t i = 0; i < b.per_metric.size(); ++i)
    table += (i ? ", " : "") + string(b.per_metric[i].first, "a metric") + " = " +
             percent(b.per_metric[i].second);
  w.key("per_metric", table + " }");
}

}  // namespace

std::string save_scenario(const Scenario& s) {
  Writer w;
  write_skeleton(w, s.skeleton);
  write_initial(w, s);
  write_task(w, s.task);

  w.section("[simulator]");
  w.key("dt", number(s.simulator.dt));
  w.key("enforce_limits", boolean(s.simulator.enforce_limits));
  w.key("gravity", vec2(s.simulator.gravity));

  write_controller(w, s.controller);

  for (const Disturbance& d : s.disturbances) {
    w.section("[[disturbance]]");
    w.key("start", number(d.start));
    w.key("stop", number(d.stop));
    w.key("force", vec2(d.force));
  }

  const RenderSpec& r = s.render;
  w.section("[render]");
  w.key("size", "[" + integer(r.width) + ", " + integer(r.height) + "]");
  w.key("fps", number(r.fps));
  w.key("frames", boolean(r.frames));
  w.key("show_com", boolean(r.show_com));
  w.key("trail", boolean(r.trail));
  w.key("ghosts", integer(r.ghosts));

  w.section("[report.thresholds]");
  for (const ThresholdSpec& th : s.report.thresholds)
    w.key(string(th.metric, "a report threshold's metric"),
          th.equals ? boolean(*th.equals) : number(th.max));
  if (s.report.baseline) write_baseline(w, *s.report.baseline);
  return w.take();
}

void save_scenario(const Scenario& s, const fs::path& file) {
  write_file_atomically(file, save_scenario(s), "scenario");
}

}  // namespace skelarm::io
