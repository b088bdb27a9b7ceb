// [task] of a scenario file: the per-type readers, each type's keys, and the hints for keys
// of other types, curves or conversions.

#include <cmath>
#include <filesystem>
#include <optional>
#include <string>
#include <system_error>
#include <vector>

#include "engine/base/color_text.hpp"
#include "engine/base/text.hpp"
#include "engine/io/detail/section_reader.hpp"

namespace skelarm::io::detail {
namespace {

namespace fs = std::filesystem;

constexpr std::string_view kTargetShape =
    "[x, y] or a table { pos = [x, y], label, color, tolerance }";

/// A colour as parse_color_text reads it; an unknown one fails with the close names.
std::string color_or(TableReader& t, std::string_view key, std::string fallback) {
  const std::optional<ValueReader> v = t.optional_value(key);
  if (!v) return fallback;
  std::string text = v->string();
  if (parse_color_text(text)) return text;
  std::vector<std::string_view> names;
  for (const NamedColor& c : kNamedColors)
    names.push_back(c.name);
  std::string message = "unknown colour " + in_quotes(text) +
                        "; expected a CSS colour name, a tab10 name (\"tab:blue\" …) or "
                        "\"#rrggbb\"";
  const std::vector<std::string_view> matches = close_matches(text, names);
  if (!matches.empty()) message += "; " + did_you_mean(matches);
  v->fail(message);
}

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
  target.color = color_or(t, "color", "purple");
  target.tolerance = t.optional_number("tolerance", Rule::positive());
  t.finish();
  return target;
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

}  // namespace

fs::path resolve_file(const fs::path& base_dir, const std::string& file) {
  const fs::path p(file);
  return p.is_absolute() ? p : base_dir / p;
}

namespace {

std::string read_task_file(TableReader& t, const fs::path& base_dir, RecordingKeyPlaces& places) {
  const ValueReader v = t.value("file", "a string (the recording, a .sklog.npz)");
  places.file = v.location();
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

/// The filter keys besides kind, and the kinds that read each.
struct FilterKeyUse {
  std::string_view key;
  std::vector<std::string_view> kinds;
};

const std::vector<FilterKeyUse>& filter_key_uses() {
  static const std::vector<FilterKeyUse> uses = {
      {"cutoff_hz", {"lowpass", "butterworth"}},
      {"order", {"butterworth"}},
      {"window", {"moving_average", "savgol"}},
      {"polyorder", {"savgol"}},
  };
  return uses;
}

constexpr std::string_view kFilterShape = "a table { kind, cutoff_hz, order, window, polyorder }";

/// cutoff_hz (required, Hz > 0; the Nyquist bound is checked against the recording).
double read_cutoff(TableReader& t, RecordingKeyPlaces& places) {
  const ValueReader v = t.value("cutoff_hz", "a cutoff frequency in Hz (a number > 0)");
  places.cutoff_hz = v.location();
  return v.number(Rule::positive());
}

/// window (required, an odd number of samples >= 1).
int read_window(TableReader& t, RecordingKeyPlaces& places) {
  const char* expected = "an odd integer >= 1 (samples)";
  const ValueReader v = t.value("window", expected);
  places.window = v.location();
  if (v.kind() != ValueKind::number) v.fail_expected(expected);
  const int w = to_int(v, Rule::at_least(1));
  if (w % 2 == 0) v.fail_expected(expected);
  return w;
}

/// order (Butterworth, an integer >= 1, default 2).
int read_order(TableReader& t, RecordingKeyPlaces& places) {
  const std::optional<ValueReader> v = t.optional_value("order");
  if (!v) return ButterworthFilter{}.order;
  places.order = v->location();
  return to_int(*v, Rule::at_least(1));
}

/// polyorder (Savitzky–Golay, an integer in [0, window), default 2).
int read_polyorder(TableReader& t, int window) {
  const std::optional<ValueReader> v = t.optional_value("polyorder");
  const Rule rule = Rule::between(0.0, static_cast<double>(window - 1));
  const std::string expected =
      rule.describe(true) + " (below window = " + std::to_string(window) + ")";
  if (!v) {
    if (SavgolFilter{}.polyorder < window) return SavgolFilter{}.polyorder;
    t.fail("polyorder", "missing; the default " + std::to_string(SavgolFilter{}.polyorder) +
                            " is not below window = " + std::to_string(window) + "; expected " +
                            expected);
  }
  if (v->kind() != ValueKind::number) v->fail_expected(expected);
  try {
    return to_int(*v, rule);
  } catch (const InputError&) {
    v->fail_expected(expected);
  }
}

/// [task] filter = { kind, … }: the keys of its kind; a key of another kind gets a hint.
FilterSpec read_filter(const ValueReader& v, RecordingKeyPlaces& places) {
  if (v.kind() != ValueKind::table) v.fail_expected(std::string(kFilterShape));
  places.filter = v.location();
  TableReader t = v.table();
  const std::string kind =
      t.string_one_of("kind", {"none", "lowpass", "butterworth", "moving_average", "savgol"});
  FilterSpec spec;
  if (kind == "lowpass") {
    spec = LowpassFilter{.cutoff_hz = read_cutoff(t, places)};
  } else if (kind == "butterworth") {
    const double cutoff = read_cutoff(t, places);
    spec = ButterworthFilter{.cutoff_hz = cutoff, .order = read_order(t, places)};
  } else if (kind == "moving_average") {
    spec = MovingAverageFilter{.window = read_window(t, places)};
  } else if (kind == "savgol") {
    const int window = read_window(t, places);
    spec = SavgolFilter{.window = window, .polyorder = read_polyorder(t, window)};
  }
  std::vector<KeyHint> hints;
  for (const FilterKeyUse& u : filter_key_uses())
    if (std::find(u.kinds.begin(), u.kinds.end(), kind) == u.kinds.end())
      hints.push_back({u.key, "not used by filter kind " + in_quotes(kind) +
                                  " (it is a key of: " + joined(u.kinds, false) + ")"});
  finish_with_hints(t, hints);
  return spec;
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

/// file, interpolator and filter of a tracking task.
template <class Spec>
void read_recording_keys(TableReader& t, const TaskContext& c, Spec& task) {
  task.file = read_task_file(t, c.base_dir, task.places);
  task.interpolator = interpolators().optional(t, "interpolator", task.interpolator);
  if (std::optional<ValueReader> f = t.optional_value("filter"))
    task.filter = read_filter(*f, task.places);
}

void read_settings(TableReader& t, const TaskContext& c, TrajectoryTrackingTaskSpec& task) {
  read_recording_keys(t, c, task);
}

void read_settings(TableReader& t, const TaskContext& c, JointTrajectoryTrackingTaskSpec& task) {
  read_recording_keys(t, c, task);
}

void read_settings(TableReader& t, const TaskContext& c, JointReachingTaskSpec& task) {
  task.schedule = schedules().optional(t, "schedule", task.schedule);
  task.q_target_deg = t.numbers("q_target", c.dof, Rule::any(), kPerJoint);
}

/// conversion, ik_method and reference_interpolation / damping and k_task, reference_dt; a key
/// of the other conversion
/// gets a hint.
TaskToJoints read_to_joints(TableReader& t, double duration, std::vector<KeyHint>& hints) {
  TaskToJoints to;
  const Conversion conversion = conversions().optional(t, "conversion", to.conversion());
  const bool ik = conversion == Conversion::ik;
  if (ik)
    to.method =
        IkConversion{.ik_method = ik_methods().optional(t, "ik_method", IkConversion{}.ik_method),
                     .interpolation = reference_interpolations().optional(
                         t, "reference_interpolation", IkConversion{}.interpolation)};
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
  for (std::string_view key : {"ik_method", "reference_interpolation", "damping", "k_task"}) {
    const bool for_ik = key == "ik_method" || key == "reference_interpolation";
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

}  // namespace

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

}  // namespace skelarm::io::detail
