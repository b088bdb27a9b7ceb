#include "engine/io/scenario_file.hpp"

#include "engine/base/text.hpp"

#include <algorithm>
#include <climits>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "engine/io/detail/robot_reader.hpp"
#include "engine/io/detail/table_reader.hpp"
#include "engine/io/suggest.hpp"

namespace skelarm::io {
namespace {

namespace fs = std::filesystem;
using detail::NumberRule;
using detail::TableReader;
using detail::ValueKind;
using detail::ValueReader;
using Rule = NumberRule;

constexpr std::string_view kPerJoint = "(one per joint)";

template <class Names>
std::string joined(const Names& names, bool quote_each) {
  std::string out;
  for (std::string_view n : names)
    out += (out.empty() ? "" : ", ") + (quote_each ? in_quotes(n) : std::string(n));
  return out;
}

// ---------------------------------------------------------------------------------------------
// Enumerations: the engine parses the names; messages list them.

/// The names of enumeration E, in declaration order (to_string of 0, 1, … until it has none).
template <class E, class NameOf>
std::vector<std::string_view> enum_names(NameOf name_of) {
  std::vector<std::string_view> out;
  for (int i = 0; i < 64; ++i) {
    const std::string_view n = name_of(static_cast<E>(i));
    if (n == "?" || n == "unknown") break;
    out.push_back(n);
  }
  return out;
}

/// An enumeration key: its names (for messages) and the engine's parser.
template <class E>
struct EnumKey {
  std::vector<std::string_view> names;
  E (*parse)(std::string_view);

  std::string expected() const { return "one of " + joined(names, true); }

  /// The engine prefixes some messages with the key's own name ("schedule: …"); the location
  /// already names it.
  static std::string without_prefix(const std::string& message, const std::string& key_path) {
    const std::size_t dot = key_path.rfind('.');
    const std::string last = dot == std::string::npos ? key_path : key_path.substr(dot + 1);
    const std::string prefix = last + ": ";
    return message.rfind(prefix, 0) == 0 ? message.substr(prefix.size()) : message;
  }

  E read(const ValueReader& v) const {
    if (v.kind() != ValueKind::string) v.fail_expected(expected());
    const std::string name = v.string();
    try {
      return parse(name);
    } catch (const std::invalid_argument& e) {
      v.fail(without_prefix(e.what(), v.key_path()));
    }
  }
  E required(TableReader& t, std::string_view key) const { return read(t.value(key, expected())); }
  E optional(TableReader& t, std::string_view key, E fallback) const {
    if (std::optional<ValueReader> v = t.optional_value(key)) return read(*v);
    return fallback;
  }
};

template <class E, class NameOf>
EnumKey<E> enum_key(NameOf name_of, E (*parse)(std::string_view)) {
  return EnumKey<E>{enum_names<E>(name_of), parse};
}

const EnumKey<TaskType>& task_types() {
  static const EnumKey<TaskType> k = enum_key<TaskType>(
      [](TaskType e) { return std::string_view(to_string(e)); }, &parse_task_type);
  return k;
}
const EnumKey<ControllerType>& controller_types() {
  static const EnumKey<ControllerType> k = enum_key<ControllerType>(
      [](ControllerType e) { return std::string_view(to_string(e)); }, &parse_controller_type);
  return k;
}
const EnumKey<Schedule>& schedules() {
  static const EnumKey<Schedule> k = enum_key<Schedule>(
      [](Schedule e) { return std::string_view(to_string(e)); }, &parse_schedule);
  return k;
}
const EnumKey<IkMethod>& ik_methods() {
  static const EnumKey<IkMethod> k = enum_key<IkMethod>(
      [](IkMethod e) { return std::string_view(to_string(e)); }, &parse_ik_method);
  return k;
}
const EnumKey<CurveType>& curve_types() {
  static const EnumKey<CurveType> k = enum_key<CurveType>(
      [](CurveType e) { return std::string_view(to_string(e)); }, &parse_curve_type);
  return k;
}
const EnumKey<Conversion>& conversions() {
  static const EnumKey<Conversion> k = enum_key<Conversion>(
      [](Conversion e) { return std::string_view(to_string(e)); }, &parse_conversion);
  return k;
}
const EnumKey<Interpolator>& interpolators() {
  static const EnumKey<Interpolator> k = enum_key<Interpolator>(
      [](Interpolator e) { return std::string_view(to_string(e)); }, &parse_interpolator);
  return k;
}

// ---------------------------------------------------------------------------------------------
// Small readers

/// A TOML integer satisfying `rule` that fits in an int.
int to_int(const ValueReader& v, const Rule& rule) {
  const std::int64_t x = v.integer(rule);
  if (x > INT_MAX || x < INT_MIN)
    v.fail("expected " + rule.describe(true) + " that fits in 32 bits, got " + v.describe());
  return static_cast<int>(x);
}

int int_or(TableReader& t, std::string_view key, int fallback, const Rule& rule) {
  if (std::optional<ValueReader> v = t.optional_value(key)) return to_int(*v, rule);
  return fallback;
}

/// A scalar or one value per joint, `fallback` when absent.
std::vector<double> gains_or(TableReader& t, std::string_view key, std::vector<double> fallback,
                             std::size_t dof, const Rule& rule) {
  if (std::optional<ValueReader> v = t.optional_value(key))
    return v->scalar_or_numbers(dof, rule, kPerJoint);
  return fallback;
}

/// A key present here that belongs elsewhere, with the message that says where.
struct KeyHint {
  std::string_view key;
  std::string message;
};

/// finish(), but a leftover key with a hint fails with the hint's message.
void finish_with_hints(TableReader& t, const std::vector<KeyHint>& hints) {
  const std::vector<std::string> left = t.unconsumed_keys();
  if (!left.empty())
    for (const KeyHint& h : hints)
      if (h.key == left.front()) t.fail(h.key, h.message);
  t.finish();
}

std::string belongs_in(std::string_view section, std::string_view here) {
  return "this key belongs in [" + std::string(section) + "], not in [" + std::string(here) + "]";
}

// ---------------------------------------------------------------------------------------------
// [initial]

InitialSpec read_initial(TableReader* t, const SkeletonSpec& skeleton) {
  const std::size_t n = skeleton.links.size();
  InitialSpec init;
  if (t != nullptr) {
    if (auto q = t->optional_numbers("q", n, Rule::any(), kPerJoint)) init.q_deg = *q;
    if (auto dq = t->optional_numbers("dq", n, Rule::any(), kPerJoint)) init.dq_deg = *dq;
    t->finish();
  }
  if (init.q_deg.empty())
    for (const LinkSpec& l : skeleton.links)
      init.q_deg.push_back(l.q0_deg.value_or(0.0));
  if (init.dq_deg.empty()) init.dq_deg.assign(n, 0.0);
  return init;
}

// ---------------------------------------------------------------------------------------------
// [task]

constexpr std::string_view kTargetShape =
    "[x, y] or a table { pos = [x, y], label, color, tolerance }";

TargetSpec read_target(const ValueReader& v) {
  TargetSpec target;
  if (v.kind() == ValueKind::array) {
    target.pos = v.vec2();
    return target;
  }
  if (v.kind() != ValueKind::table) v.fail_expected(std::string(kTargetShape));
  TableReader t = v.table();
  target.pos = t.vec2("pos");
  target.label = t.string_or("label", "");
  target.color = t.string_or("color", "purple");
  target.tolerance = t.optional_number("tolerance", Rule::positive());
  t.finish();
  return target;
}

// ---------------------------------------------------------------------------------------------
// Which keys each task / controller type reads: one list per alternative of the variants;
// the hints for a key of another type are built from these lists.

/// The keys of one variant alternative, besides `type` (and [task] duration, [controller]
/// model_error, which every type has).
template <class T>
struct FileKeys;

template <>
struct FileKeys<ReachingTaskSpec> {
  static constexpr std::string_view keys[] = {"target", "schedule"};
};
template <>
struct FileKeys<MultiTargetReachingTaskSpec> {
  static constexpr std::string_view keys[] = {"targets", "active", "schedule"};
};
template <>
struct FileKeys<PeriodicCurveTask> {
  static constexpr std::string_view keys[] = {"curve", "center", "radius", "a",
                                              "b",     "phase",  "k",      "period"};
};
template <>
struct FileKeys<TrajectoryTrackingTaskSpec> {
  static constexpr std::string_view keys[] = {"file", "interpolator"};
};
template <>
struct FileKeys<JointTrajectoryTrackingTaskSpec> {
  static constexpr std::string_view keys[] = {"file", "interpolator"};
};
template <>
struct FileKeys<JointReachingTaskSpec> {
  static constexpr std::string_view keys[] = {"q_target", "schedule"};
};
template <>
struct FileKeys<ComputedTorqueSettings> {
  static constexpr std::string_view keys[] = {"kp", "kd"};
};
template <>
struct FileKeys<InverseDynamicsPdSettings> {
  static constexpr std::string_view keys[] = {"kp", "kd"};
};
template <>
struct FileKeys<JointPdSettings> {
  static constexpr std::string_view keys[] = {"kp", "kd"};
};
template <>
struct FileKeys<MpcSettings> {
  static constexpr std::string_view keys[] = {
      "horizon", "q_weight",     "dq_weight", "tau_weight",  "terminal_weight",
      "tau_max", "limit_weight", "max_iter",  "hard_limits", "endpoint_weight"};
};

/// The keys of a task-space task's conversion to joint space (TaskToJoints).
constexpr std::string_view kConversionKeys[] = {"conversion", "ik_method", "reference_dt",
                                                "damping", "k_task"};

template <class T>
concept ConvertsToJoints = requires(T t) {
  t.to_joints;
};

/// Every key alternative T reads.
template <class T>
std::vector<std::string_view> keys_of() {
  std::vector<std::string_view> out(std::begin(FileKeys<T>::keys), std::end(FileKeys<T>::keys));
  if constexpr (ConvertsToJoints<T>)
    out.insert(out.end(), std::begin(kConversionKeys), std::end(kConversionKeys));
  return out;
}

/// keys_of each alternative of Variant, in order.
template <class Variant>
std::vector<std::vector<std::string_view>> keys_by_alternative() {
  return []<std::size_t... I>(std::index_sequence<I...>) {
    return std::vector<std::vector<std::string_view>>{
        keys_of<std::variant_alternative_t<I, Variant>>()...};
  }
  (std::make_index_sequence<std::variant_size_v<Variant>>{});
}

/// The default-constructed alternative number `index` of Variant.
template <class Variant>
Variant default_alternative(std::size_t index) {
  return [index]<std::size_t... I>(std::index_sequence<I...>) {
    Variant v;
    ((I == index ? (void)v.template emplace<I>() : void()), ...);
    return v;
  }
  (std::make_index_sequence<std::variant_size_v<Variant>>{});
}

bool contains(const std::vector<std::string_view>& keys, std::string_view key) {
  return std::find(keys.begin(), keys.end(), key) != keys.end();
}

/// For each key that another alternative of Variant reads and `chosen` does not: "not used
/// by <what> "<chosen>" (it is a key of: <the types that read it>)".
template <class Variant, class Enum>
std::vector<KeyHint> other_type_hints(Enum chosen, std::string_view what) {
  const std::vector<std::vector<std::string_view>> keys = keys_by_alternative<Variant>();
  const std::vector<std::string_view>& own = keys[static_cast<std::size_t>(chosen)];
  const std::string here = "not used by " + std::string(what) + " " + in_quotes(to_string(chosen)) +
                           " (it is a key of: ";
  std::vector<KeyHint> hints;
  std::vector<std::string_view> done;
  for (const std::vector<std::string_view>& type_keys : keys)
    for (std::string_view key : type_keys) {
      if (contains(own, key) || contains(done, key)) continue;
      done.push_back(key);
      std::vector<std::string_view> names;
      for (std::size_t i = 0; i < keys.size(); ++i)
        if (contains(keys[i], key)) names.push_back(to_string(static_cast<Enum>(i)));
      hints.push_back({key, here + joined(names, false) + ")"});
    }
  return hints;
}

struct CurveKeyUse {
  std::string_view key;
  std::vector<CurveType> curves;
};

using CT = CurveType;

const std::vector<CurveKeyUse>& curve_key_uses() {
  static const std::vector<CurveKeyUse> uses = {
      {"radius", {CT::circle}},
      {"a", {CT::ellipse, CT::lemniscate, CT::vertical_lemniscate, CT::rose}},
      {"b", {CT::ellipse, CT::vertical_lemniscate}},
      {"phase", {CT::circle, CT::ellipse}},
      {"k", {CT::rose}},
  };
  return uses;
}

bool curve_uses(CurveType type, std::string_view key) {
  for (const CurveKeyUse& u : curve_key_uses())
    if (u.key == key) return std::find(u.curves.begin(), u.curves.end(), type) != u.curves.end();
  return true;  // center, period
}

CurveParams read_curve(TableReader& t, double duration) {
  const CurveType type = curve_types().required(t, "curve");
  CurveParams p = default_curve_params(type);
  if (auto c = t.optional_vec2("center")) p.center = *c;
  if (curve_uses(type, "radius")) p.radius = t.number_or("radius", p.radius, Rule::positive());
  if (curve_uses(type, "a")) p.a = t.number_or("a", p.a, Rule::positive());
  if (curve_uses(type, "b")) p.b = t.number_or("b", p.b, Rule::positive());
  if (curve_uses(type, "phase")) p.phase = t.number_or("phase", p.phase);
  if (curve_uses(type, "k")) {
    if (std::optional<ValueReader> v = t.optional_value("k")) {
      const char* expected = "a positive integer";
      if (v->kind() != ValueKind::number) v->fail_expected(expected);
      const double k = v->number();
      if (!(k >= 1) || std::floor(k) != k) v->fail_expected(expected);
      p.k = k;
    }
  }
  p.period = t.number_or("period", duration, Rule::positive());
  try {
    (void)PeriodicCurve(p);
  } catch (const std::invalid_argument& e) {
    t.fail(std::string("curve: ") + e.what());
  }
  return p;
}

fs::path resolve_file(const fs::path& base_dir, const std::string& file) {
  const fs::path p(file);
  return p.is_absolute() ? p : base_dir / p;
}

std::string read_task_file(TableReader& t, const fs::path& base_dir) {
  const ValueReader v = t.value("file", "a string (the recording, a .sklog.npz)");
  const std::string file = v.string();
  if (file.empty()) v.fail_expected("the path of a recording (a .sklog.npz)");
  if (!base_dir.empty()) {
    const fs::path p = resolve_file(base_dir, file);
    std::error_code ec;
    if (!fs::is_regular_file(p, ec))
      v.fail("expected an existing recording file, got " + in_quotes(file) + " (" + p.string() +
             (fs::exists(p, ec) ? " is not a regular file)" : " does not exist)"));
  }
  return file;
}

/// What the per-type task readers need besides the table.
struct TaskContext {
  std::size_t dof;
  double duration;
  const fs::path& base_dir;
};

void read_settings(TableReader& t, const TaskContext&, ReachingTaskSpec& task) {
  task.schedule = schedules().optional(t, "schedule", task.schedule);
  task.target = read_target(
      t.value("target", std::string(kTargetShape) + " (a reaching task needs a target)"));
}

void read_settings(TableReader& t, const TaskContext&, MultiTargetReachingTaskSpec& task) {
  task.schedule = schedules().optional(t, "schedule", task.schedule);
  const std::string expected =
      "a non-empty array of targets (each " + std::string(kTargetShape) + ")";
  const ValueReader v = t.value("targets", expected);
  if (v.kind() != ValueKind::array) v.fail_expected(expected);
  for (const ValueReader& e : v.elements())
    task.targets.push_back(read_target(e));
  if (task.targets.empty()) v.fail_expected(expected);
  if (std::optional<ValueReader> a = t.optional_value("active")) {
    const Rule index = Rule::between(0.0, static_cast<double>(task.targets.size() - 1));
    const std::string expected_index = index.describe(true) + " (an index into the " +
                                       std::to_string(task.targets.size()) + " targets)";
    try {
      task.active = static_cast<int>(a->integer(index));
    } catch (const InputError&) {
      a->fail_expected(expected_index);
    }
  }
}

void read_settings(TableReader& t, const TaskContext& c, PeriodicCurveTask& task) {
  task.curve = read_curve(t, c.duration);
}

void read_settings(TableReader& t, const TaskContext& c, TrajectoryTrackingTaskSpec& task) {
  task.file = read_task_file(t, c.base_dir);
  task.interpolator = interpolators().optional(t, "interpolator", task.interpolator);
}

void read_settings(TableReader& t, const TaskContext& c, JointTrajectoryTrackingTaskSpec& task) {
  task.file = read_task_file(t, c.base_dir);
  task.interpolator = interpolators().optional(t, "interpolator", task.interpolator);
}

void read_settings(TableReader& t, const TaskContext& c, JointReachingTaskSpec& task) {
  task.schedule = schedules().optional(t, "schedule", task.schedule);
  task.q_target_deg = t.numbers("q_target", c.dof, Rule::any(), kPerJoint);
}

/// conversion, ik_method / damping and k_task, reference_dt; a key of the other conversion
/// gets a hint.
TaskToJoints read_to_joints(TableReader& t, double duration, std::vector<KeyHint>& hints) {
  TaskToJoints to;
  const Conversion conversion = conversions().optional(t, "conversion", to.conversion());
  const bool ik = conversion == Conversion::ik;
  if (ik)
    to.method =
        IkConversion{.ik_method = ik_methods().optional(t, "ik_method", IkConversion{}.ik_method)};
  to.reference_dt = t.number_or("reference_dt", to.reference_dt, Rule::positive());
  // The reference is sampled at round(duration / reference_dt) + 1 times: at least 2.
  if (std::llround(duration / to.reference_dt) < 1)
    t.fail("reference_dt", "expected a sampling interval of at most twice task.duration (" +
                               format_number(duration) + " s), got " +
                               format_number(to.reference_dt));
  if (!ik) {
    ResolvedRateConversion rr;
    rr.damping = t.number_or("damping", rr.damping, Rule::positive());
    rr.k_task = t.number_or("k_task", rr.k_task, Rule::non_negative());
    to.method = rr;
  }
  const std::string other = ik ? "ik" : "resolved_rate";
  for (std::string_view key : {"ik_method", "damping", "k_task"}) {
    const bool for_ik = key == "ik_method";
    if (for_ik != ik)
      hints.push_back(
          {key, "only used with conversion = " + in_quotes(for_ik ? "ik" : "resolved_rate") +
                    ", not " + in_quotes(other)});
  }
  return to;
}

/// Hints for the curve keys the task's curve does not read.
void add_curve_hints(const CurveParams& curve, std::vector<KeyHint>& hints) {
  for (const CurveKeyUse& u : curve_key_uses())
    if (!curve_uses(curve.type, u.key)) {
      std::vector<std::string_view> names;
      for (CurveType c : u.curves)
        names.push_back(to_string(c));
      hints.push_back({u.key, "not used by curve " + in_quotes(to_string(curve.type)) +
                                  " (it is a key of: " + joined(names, false) + ")"});
    }
}

TaskSpec read_task(TableReader& t, const SkeletonSpec& skeleton, const fs::path& base_dir) {
  TaskSpec task;
  const TaskType type = task_types().required(t, "type");
  task.duration = t.number_or("duration", task.duration, Rule::positive());
  task.settings = default_alternative<TaskFileSettings>(static_cast<std::size_t>(type));
  const TaskContext context{skeleton.links.size(), task.duration, base_dir};
  std::vector<KeyHint> hints;
  std::visit(
      [&](auto& settings) {
        read_settings(t, context, settings);
        if constexpr (ConvertsToJoints<std::decay_t<decltype(settings)>>)
          settings.to_joints = read_to_joints(t, task.duration, hints);
      },
      task.settings);
  if (const auto* curve = std::get_if<PeriodicCurveTask>(&task.settings))
    add_curve_hints(curve->curve, hints);
  for (KeyHint& h : other_type_hints<TaskFileSettings>(type, "task type"))
    hints.push_back(std::move(h));
  for (std::string_view key : {"dt", "enforce_limits", "gravity"})
    hints.push_back({key, belongs_in("simulator", "task")});
  finish_with_hints(t, hints);
  return task;
}

// ---------------------------------------------------------------------------------------------
// [simulator], [controller], [[disturbance]], [render], [report]

SimulatorSpec read_simulator(TableReader* t) {
  SimulatorSpec sim;
  if (t == nullptr) return sim;
  sim.dt = t->number_or("dt", sim.dt, Rule::positive());
  sim.enforce_limits = t->boolean_or("enforce_limits", sim.enforce_limits);
  if (auto g = t->optional_vec2("gravity")) sim.gravity = *g;
  finish_with_hints(*t, {{"duration", belongs_in("task", "simulator")}});
  return sim;
}

/// kp and kd of the PD-type controllers (their defaults are the struct's).
template <class Gains>
void read_settings(TableReader& t, std::size_t n, Gains& c) {
  c.kp = gains_or(t, "kp", c.kp, n, Rule::non_negative());
  c.kd = gains_or(t, "kd", c.kd, n, Rule::non_negative());
}

void read_settings(TableReader& t, std::size_t n, MpcSettings& c) {
  c.horizon = int_or(t, "horizon", c.horizon, Rule::at_least(1));
  c.q_weight = gains_or(t, "q_weight", c.q_weight, n, Rule::non_negative());
  c.dq_weight = gains_or(t, "dq_weight", c.dq_weight, n, Rule::non_negative());
  c.tau_weight = t.number_or("tau_weight", c.tau_weight, Rule::non_negative());
  c.terminal_weight = gains_or(t, "terminal_weight", c.terminal_weight, n, Rule::non_negative());
  c.tau_max = gains_or(t, "tau_max", c.tau_max, n, Rule::positive());
  c.limit_weight = t.number_or("limit_weight", c.limit_weight, Rule::non_negative());
  c.max_iter = int_or(t, "max_iter", c.max_iter, Rule::at_least(1));
  c.hard_limits = t.boolean_or("hard_limits", c.hard_limits);
  c.endpoint_weight = t.number_or("endpoint_weight", c.endpoint_weight, Rule::non_negative());
}

ControllerSpec read_controller(TableReader& t, std::size_t n) {
  ControllerSpec c;
  const ControllerType type = controller_types().required(t, "type");
  c.settings = default_alternative<ControllerSettings>(static_cast<std::size_t>(type));
  std::visit([&](auto& settings) { read_settings(t, n, settings); }, c.settings);
  if (std::optional<TableReader> m = t.optional_table("model_error")) {
    ModelError& e = c.model_error;
    e.mass_scale = m->number_or("mass_scale", e.mass_scale, Rule::positive());
    e.inertia_scale = m->number_or("inertia_scale", e.inertia_scale, Rule::positive());
    m->finish();
  }
  finish_with_hints(t, other_type_hints<ControllerSettings>(type, "controller type"));
  return c;
}

std::vector<Disturbance> read_disturbances(TableReader& root) {
  std::vector<Disturbance> out;
  for (TableReader& d : root.array_of_tables("disturbance")) {
    Disturbance dist;
    dist.start = d.number("start");
    dist.stop = d.number("stop");
    if (!(dist.start <= dist.stop))
      d.fail("stop", "expected stop >= start, got start = " + format_number(dist.start) +
                         " and stop = " + format_number(dist.stop));
    dist.force = d.vec2("force");
    d.finish();
    out.push_back(dist);
  }
  return out;
}

RenderSpec read_render(TableReader* t) {
  RenderSpec r;
  if (t == nullptr) return r;
  if (std::optional<ValueReader> size = t->optional_value("size")) {
    const Rule positive = Rule::at_least(1);
    (void)size->integers(2, positive, "[width, height]");  // the shape and each value's rule
    const std::vector<ValueReader> wh = size->elements();
    r.width = to_int(wh[0], positive);
    r.height = to_int(wh[1], positive);
  }
  r.fps = t->number_or("fps", r.fps, Rule::positive());
  r.frames = t->boolean_or("frames", r.frames);
  r.show_com = t->boolean_or("show_com", r.show_com);
  r.trail = t->boolean_or("trail", r.trail);
  r.ghosts = int_or(*t, "ghosts", r.ghosts, Rule::non_negative());
  t->finish();
  return r;
}

/// The thresholds of `t`, whose keys are metric paths below `prefix` (dotted keys make nested
/// tables: `endpoint.final_error = 1` is the table endpoint with the key final_error). Only
/// the syntax is checked here; report::check_threshold_metrics checks the paths and kinds.
void read_thresholds(TableReader& t, const std::string& prefix, std::vector<ThresholdSpec>& out) {
  for (const std::string& key : t.keys()) {
    const ValueReader v = *t.optional_value(key);
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (v.kind() == ValueKind::table) {
      TableReader group = v.table();
      if (group.keys().empty())
        v.fail("expected thresholds of the metrics " + in_quotes(name + ".*") +
               ", got an empty table");
      read_thresholds(group, name, out);
      group.finish();
      continue;
    }
    for (const ThresholdSpec& other : out)
      if (other.metric == name)
        v.fail("a second threshold for metric " + in_quotes(name) + "; give each metric one");
    ThresholdSpec th{.metric = name, .where = v.location()};
    if (v.kind() == ValueKind::boolean)
      th.equals = v.boolean();
    else if (v.kind() == ValueKind::number)
      th.max = v.number();
    else
      v.fail_expected("a number (the largest allowed value of " + in_quotes(name) +
                      ") or true or false (for a boolean metric)");
    out.push_back(std::move(th));
  }
}

ReportSpec read_report(TableReader* t) {
  ReportSpec r;
  if (t == nullptr) return r;
  if (std::optional<TableReader> th = t->optional_table("thresholds")) {
    read_thresholds(*th, "", r.thresholds);
    th->finish();
  }
  t->finish();
  return r;
}

// ---------------------------------------------------------------------------------------------
// The document

constexpr std::string_view kSections[] = {"skeleton",   "initial",     "task",   "simulator",
                                          "controller", "disturbance", "render", "report"};

/// Fails at the first top-level key that is neither a section nor the legacy robot layout —
/// before the sections are read, so that a misspelt [contoller] is reported as itself rather
/// than as a missing [controller].
void check_top_level(TableReader& root) {
  for (const std::string& key : root.keys()) {
    if (std::find(std::begin(kSections), std::end(kSections), key) != std::end(kSections) ||
        key == "link" || key == "base_length")
      continue;
    const std::vector<std::string_view> sections(std::begin(kSections), std::end(kSections));
    for (std::string_view k : {"dt", "enforce_limits", "gravity"})
      if (key == k) root.fail(key, belongs_in("simulator", "the top level"));
    if (key == "duration") root.fail(key, belongs_in("task", "the top level"));
    const ValueKind kind = root.optional_value(key)->kind();
    std::string message = kind == ValueKind::table || kind == ValueKind::array
                              ? "unknown section; expected one of: "
                              : "unknown key; expected one of the sections: ";
    message += joined(sections, false);
    const std::vector<std::string_view> matches = close_matches(key, sections);
    if (!matches.empty()) message += "; " + did_you_mean(matches);
    root.fail(key, message);
  }
}

template <class Read>
auto with_optional_table(TableReader& root, std::string_view key, Read read) {
  std::optional<TableReader> t = root.optional_table(key);
  return read(t ? &*t : nullptr);
}

TableReader required_section(TableReader& root, std::string_view key, const std::string& what) {
  if (!root.has(key))
    root.fail(key, "missing required section; expected a [" + std::string(key) + "] table " + what);
  return root.table(key);
}

std::string task_section_shape() {
  return "with type = " + task_types().expected();
}
std::string controller_section_shape() {
  return "with type = " + controller_types().expected();
}

Scenario read_scenario(TableReader& root, const std::string& source_name,
                       const fs::path& base_dir) {
  check_top_level(root);
  Scenario s;
  const std::string stem = fs::path(source_name).stem().string();
  if (!stem.empty()) s.name = stem;
  s.skeleton = detail::read_skeleton(root);
  const std::size_t n = s.skeleton.links.size();
  s.initial = with_optional_table(root, "initial",
                                  [&](TableReader* t) { return read_initial(t, s.skeleton); });
  {
    TableReader t = required_section(root, "task", task_section_shape());
    s.task = read_task(t, s.skeleton, base_dir);
  }
  s.simulator = with_optional_table(root, "simulator", &read_simulator);
  {
    TableReader t = required_section(root, "controller", controller_section_shape());
    s.controller = read_controller(t, n);
  }
  s.disturbances = read_disturbances(root);
  s.render = with_optional_table(root, "render", &read_render);
  s.report = with_optional_table(root, "report", &read_report);
  root.finish();
  return s;
}

/// Runs `f`; a std::invalid_argument that escaped the located checks (an engine constructor's
/// own validation) becomes an InputError naming the source.
template <class F>
auto located(const std::string& source_name, F f) {
  try {
    return f();
  } catch (const std::invalid_argument& e) {
    throw InputError(source_name, 0, 0, "", e.what());
  }
}

void store_absolute_task_file(TaskSpec& task, const fs::path& base_dir) {
  std::string* file = recording_file(task);
  if (!file || file->empty() || base_dir.empty() || fs::path(*file).is_absolute()) return;
  std::error_code ec;
  fs::path p = fs::absolute(base_dir / *file, ec);
  if (ec) p = base_dir / *file;
  *file = p.lexically_normal().string();
}

void read_override(TableReader& root, Scenario& s, std::string_view section,
                   const fs::path& base_dir) {
  const std::string header =
      section == "disturbance" ? "[[disturbance]]" : "[" + std::string(section) + "]";
  for (const std::string& key : root.keys())
    if (key != section)
      root.fail(key, "unexpected section in an override file for " + header +
                         "; it may hold only " + header);
  if (!root.has(section))
    root.fail(section, "missing required section; expected " + header +
                           " (the section this file overrides)");
  const std::size_t n = s.skeleton.links.size();
  if (section == "initial") {
    TableReader t = root.table(section);
    s.initial = read_initial(&t, s.skeleton);
  } else if (section == "task") {
    TableReader t = root.table(section);
    s.task = read_task(t, s.skeleton, base_dir);
    store_absolute_task_file(s.task, base_dir);
  } else if (section == "simulator") {
    TableReader t = root.table(section);
    s.simulator = read_simulator(&t);
  } else if (section == "controller") {
    TableReader t = root.table(section);
    s.controller = read_controller(t, n);
  } else if (section == "disturbance") {
    s.disturbances = read_disturbances(root);
  } else if (section == "render") {
    TableReader t = root.table(section);
    s.render = read_render(&t);
  } else if (section == "report") {
    TableReader t = root.table(section);
    s.report = read_report(&t);
  }
  root.finish();
}

void check_overridable(std::string_view section) {
  for (std::string_view k : kOverridableSections)
    if (k == section) return;
  throw std::invalid_argument("override_section: cannot override section \"" +
                              std::string(section) + "\" (expected one of " +
                              joined(kOverridableSections, false) + ")");
}

}  // namespace

Scenario parse_scenario(std::string_view toml, const std::string& source_name,
                        const fs::path& base_dir) {
  return located(source_name, [&] {
    TableReader root = TableReader::parse(toml, source_name);
    return read_scenario(root, source_name, base_dir);
  });
}

Scenario load_scenario(const fs::path& file) {
  const std::string name = file.string();
  return located(name, [&] {
    TableReader root = TableReader::load(file);
    fs::path dir = file.parent_path();
    if (dir.empty()) dir = ".";
    return read_scenario(root, name, dir);
  });
}

fs::path resolve_task_file(const Scenario& s, const fs::path& scenario_dir) {
  const std::string* file = recording_file(s.task);
  return file ? resolve_file(scenario_dir, *file) : fs::path();
}

void make_task_file_absolute(Scenario& s, const fs::path& scenario_dir) {
  store_absolute_task_file(s.task, scenario_dir.empty() ? fs::path(".") : scenario_dir);
}

void override_section_text(Scenario& s, std::string_view section, std::string_view toml,
                           const std::string& source_name, const fs::path& base_dir) {
  check_overridable(section);
  Scenario copy = s;  // s is untouched when the override fails
  located(source_name, [&] {
    TableReader root = TableReader::parse(toml, source_name);
    read_override(root, copy, section, base_dir);
    return 0;
  });
  s = std::move(copy);
}

void override_section(Scenario& s, std::string_view section, const fs::path& file) {
  check_overridable(section);
  const std::string name = file.string();
  Scenario copy = s;
  located(name, [&] {
    TableReader root = TableReader::load(file);
    fs::path dir = file.parent_path();
    if (dir.empty()) dir = ".";
    read_override(root, copy, section, dir);
    return 0;
  });
  s = std::move(copy);
}

void override_pose(Scenario& s, const std::vector<double>& q_deg) {
  const std::size_t n = s.skeleton.links.size();
  if (q_deg.size() != n)
    throw std::invalid_argument("--pose: expected " + std::to_string(n) +
                                (n == 1 ? " value" : " values") + " (one per joint), got " +
                                std::to_string(q_deg.size()));
  for (std::size_t i = 0; i < n; ++i)
    if (!std::isfinite(q_deg[i]))
      throw std::invalid_argument("--pose: expected finite angles (degrees), got " +
                                  format_number(q_deg[i]) + " for joint " + std::to_string(i + 1));
  s.initial.q_deg = q_deg;
}

Scenario apply_overrides(Scenario base, const ScenarioOverrides& o) {
  if (o.initial) override_section(base, "initial", *o.initial);
  if (o.task) override_section(base, "task", *o.task);
  if (o.controller) override_section(base, "controller", *o.controller);
  if (o.pose_deg) override_pose(base, *o.pose_deg);
  return base;
}

}  // namespace skelarm::io
