#include "engine/io/scenario_file.hpp"

#include "engine/base/text.hpp"

#include <algorithm>
#include <charconv>
#include <climits>
#include <cmath>
#include <cstdint>
#include <initializer_list>
#include <stdexcept>
#include <system_error>
#include <utility>

#include "engine/io/detail/robot_reader.hpp"
#include "engine/io/detail/section_reader.hpp"
#include "engine/io/detail/table_reader.hpp"
#include "engine/io/suggest.hpp"
#include "engine/io/work_limits.hpp"

namespace skelarm::io {
namespace {

namespace fs = std::filesystem;
using detail::NumberRule;
using detail::TableReader;
using detail::ValueKind;
using detail::ValueReader;
using Rule = NumberRule;
using namespace detail;  // the section readers' shared helpers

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
// [simulator], [[disturbance]], [render], [report] ([controller]: controller_section.cpp)

SimulatorSpec read_simulator(TableReader* t) {
  SimulatorSpec sim;
  if (t == nullptr) return sim;
  sim.dt = t->number_or("dt", sim.dt, Rule::positive());
  sim.enforce_limits = t->boolean_or("enforce_limits", sim.enforce_limits);
  if (auto g = t->optional_vec2("gravity")) sim.gravity = *g;
  finish_with_hints(*t, {{"duration", belongs_in("task", "simulator")}});
  return sim;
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
    for (const auto& [side, v] : {std::pair{r.width, &wh[0]}, std::pair{r.height, &wh[1]}})
      if (side > kMaxFrameSide)
        v->fail("expected at most " + std::to_string(kMaxFrameSide) + " pixels, got " +
                std::to_string(side) + " (the largest frame side skelarm draws)");
  }
  r.fps = t->number_or("fps", r.fps, Rule::positive());
  r.frames = t->boolean_or("frames", r.frames);
  r.show_com = t->boolean_or("show_com", r.show_com);
  r.trail = t->boolean_or("trail", r.trail);
  r.ghosts = int_or(*t, "ghosts", r.ghosts, Rule::non_negative());
  if (const int cap = work_limits().max_ghosts; r.ghosts > cap)
    t->fail("ghosts", "expected at most " + std::to_string(cap) + " ghosts, got " +
                          std::to_string(r.ghosts) + raise_hint("--max-ghosts"));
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
    ThresholdSpec th{.metric = name, .max = 0.0, .equals = std::nullopt, .where = v.location()};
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

/// A margin of [report.baseline]: a string such as "10%".
double read_percent(const ValueReader& v) {
  const std::string expected = "a percentage such as \"10%\" (a number >= 0 followed by %)";
  if (v.kind() != ValueKind::string) v.fail_expected(expected);
  const std::optional<double> p = parse_percent(v.string());
  if (!p) v.fail_expected(expected);
  return *p;
}

/// per_metric margins below `prefix` (dotted keys make nested tables, as in read_thresholds).
void read_per_metric(TableReader& t, const std::string& prefix, BaselineSpec& b) {
  for (const std::string& key : t.keys()) {
    const ValueReader v = *t.optional_value(key);
    const std::string name = prefix.empty() ? key : prefix + "." + key;
    if (v.kind() == ValueKind::table) {
      TableReader group = v.table();
      read_per_metric(group, name, b);
      group.finish();
      continue;
    }
    b.per_metric.emplace_back(name, read_percent(v));
    b.per_metric_where.push_back(v.location());
  }
}

BaselineSpec read_baseline(TableReader& t) {
  BaselineSpec b;
  const ValueReader file = t.value("file", "a string: the baseline metrics.json");
  if (file.kind() != ValueKind::string || file.string().empty())
    file.fail_expected("a non-empty string: the baseline metrics.json (relative to the scenario)");
  b.file = file.string();
  b.where = file.location();
  if (std::optional<ValueReader> v = t.optional_value("max_regression"))
    b.max_regression = read_percent(*v);
  if (std::optional<TableReader> pm = t.optional_table("per_metric")) {
    read_per_metric(*pm, "", b);
    pm->finish();
  }
  t.finish();
  return b;
}

ReportSpec read_report(TableReader* t) {
  ReportSpec r;
  if (t == nullptr) return r;
  if (std::optional<TableReader> th = t->optional_table("thresholds")) {
    read_thresholds(*th, "", r.thresholds);
    th->finish();
  }
  if (std::optional<TableReader> b = t->optional_table("baseline")) r.baseline = read_baseline(*b);
  t->finish();
  return r;
}

/// A relative [report.baseline] file is relative to the scenario's folder: stored absolute.
void store_absolute_baseline_file(ReportSpec& report, const fs::path& base_dir) {
  if (!report.baseline || base_dir.empty() || fs::path(report.baseline->file).is_absolute()) return;
  std::error_code ec;
  fs::path p = fs::absolute(base_dir / report.baseline->file, ec);
  if (ec) p = base_dir / report.baseline->file;
  report.baseline->file = p.lexically_normal().string();
}

// ---------------------------------------------------------------------------------------------
// Work limits: the steps and frames a scenario plans, checked before any work

/// Throws `message` at `section.key` of `root` when the file has it (no section: skip), else at
/// task.duration, else at [task] (which a scenario always has), else at the document.
[[noreturn]] void fail_at(TableReader& root, std::string_view section, std::string_view key,
                          const std::string& message) {
  const std::pair<std::string_view, std::string_view> places[] = {
      {section, key}, {"task", "duration"}, {"task", ""}};
  for (const auto& [s, k] : places) {
    if (s.empty() || !root.has(s)) continue;
    std::optional<ValueReader> v = root.optional_value(s);
    if (v->kind() != ValueKind::table) continue;
    TableReader t = v->table();
    if (k.empty()) t.fail(message);
    if (t.has(k)) t.fail(k, message);
    t.ignore_rest();
  }
  root.fail(message);
}

/// The animation's frames (duration × fps, or the --fps that replaces it) within the limit.
void check_frame_limit(TableReader& root, const Scenario& s, const WorkLimits& limits) {
  if (!limits.frames || !s.render.frames) return;
  const double duration = s.task.duration;
  const double fps = limits.fps_override.value_or(s.render.fps);
  const double frames = planned_frames(duration, s.simulator.dt, fps);
  if (frames <= limits.max_frames) return;
  const std::string fps_name = limits.fps_override ? "--fps " : "render.fps ";
  fail_at(root, limits.fps_override ? "" : "render", "fps",
          "the animation would have " + count_text(frames) + " frames (task.duration " +
              format_number(duration) + " s at " + fps_name + format_number(fps) +
              "), more than the limit of " + count_text(limits.max_frames) +
              "; lower the fps, set [render] frames = false or pass --no-frames" +
              raise_hint("--max-frames"));
}

/// Steps, frames and the log's memory within the limits (in that order: the frames are what a
/// long duration usually runs into first).
void check_work_limits(TableReader& root, const Scenario& s) {
  const WorkLimits& limits = work_limits();
  const double duration = s.task.duration, dt = s.simulator.dt;
  const double steps = planned_steps(duration, dt);
  if (steps > limits.max_steps)
    fail_at(root, "simulator", "dt",
            "the run would take " + count_text(steps) + " simulation steps (task.duration " +
                format_number(duration) + " s / simulator.dt " + format_number(dt) +
                " s), more than the limit of " + count_text(limits.max_steps) +
                "; use a larger dt or a shorter duration" + raise_hint("--max-steps"));
  check_frame_limit(root, s, limits);
  const double log_bytes = planned_log_bytes(steps, s.skeleton.links.size());
  if (log_bytes > limits.max_log_gib * 1073741824.0)
    fail_at(root, "simulator", "dt",
            "the run's log would take at least " + count_text(std::round(log_bytes / 1e6)) +
                " MB of memory (" + count_text(steps) + " steps of task.duration " +
                format_number(duration) + " s / simulator.dt " + format_number(dt) +
                " s), more than the limit of " + format_number(limits.max_log_gib) +
                " GiB; use a larger dt or a shorter duration" + raise_hint("--max-log-gib"));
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
    if (key == "sweep")
      root.fail(key,
                "a [sweep] expands into many runs: run it with `skelarm sweep FILE` (or "
                "list them with `skelarm sweep FILE --list`)");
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
    s.controller = read_controller(t, n, s.task.type());
  }
  s.disturbances = read_disturbances(root);
  s.render = with_optional_table(root, "render", &read_render);
  s.report = with_optional_table(root, "report", &read_report);
  store_absolute_baseline_file(s.report, base_dir);
  root.finish();
  check_work_limits(root, s);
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
    s.controller = read_controller(t, n, s.task.type());
  } else if (section == "disturbance") {
    s.disturbances = read_disturbances(root);
  } else if (section == "render") {
    TableReader t = root.table(section);
    s.render = read_render(&t);
  } else if (section == "report") {
    TableReader t = root.table(section);
    s.report = read_report(&t);
    store_absolute_baseline_file(s.report, base_dir);
  }
  root.finish();
  check_work_limits(root, s);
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

namespace skelarm {

std::optional<double> parse_percent(std::string_view text) {
  while (!text.empty() && text.front() == ' ')
    text.remove_prefix(1);
  while (!text.empty() && text.back() == ' ')
    text.remove_suffix(1);
  if (text.size() < 2 || text.back() != '%') return std::nullopt;
  text.remove_suffix(1);
  while (!text.empty() && text.back() == ' ')
    text.remove_suffix(1);
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  double v = 0;
  const auto [end, ec] = std::from_chars(text.data(), text.data() + text.size(), v);
  if (text.empty() || ec != std::errc() || end != text.data() + text.size() || !std::isfinite(v) ||
      v < 0)
    return std::nullopt;
  return v;
}

}  // namespace skelarm
