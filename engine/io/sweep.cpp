/// @file Expanding a sweep (sweep.hpp): run i from i alone, deterministic draws, and each run's
/// scenario as the base TOML with the run's values substituted.

#include "engine/io/sweep.hpp"

#include <toml++/toml.h>
#include <cmath>
#include <numbers>

#include "engine/io/input_file.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/sweep_toml.hpp"

namespace skelarm::io {

namespace fs = std::filesystem;

namespace {

/// SplitMix64's finaliser: a bijective 64-bit mix with good avalanche.
std::uint64_t mix(std::uint64_t x) {
  x += 0x9e3779b97f4a7c15ULL;
  x = (x ^ (x >> 30)) * 0xbf58476d1ce4e5b9ULL;
  x = (x ^ (x >> 27)) * 0x94d049bb133111ebULL;
  return x ^ (x >> 31);
}

/// A uniform double in [0, 1) that depends only on (seed, sample, axis, k).
double uniform01(std::uint64_t seed, std::size_t sample, std::size_t axis, unsigned k) {
  const std::uint64_t bits = mix(mix(mix(seed) ^ sample) ^ (std::uint64_t{axis} << 1 | k));
  return static_cast<double>(bits >> 11) * 0x1.0p-53;
}

/// A run's name part of a value: the characters a folder name keeps, others as '_'.
std::string name_part(const SweepValue& v) {
  std::string out;
  for (char c : sweep_value_text(v)) {
    const bool keep =
        std::isalnum(static_cast<unsigned char>(c)) || c == '.' || c == '-' || c == '+' || c == '_';
    out += keep ? c : '_';
  }
  return out;
}

std::size_t run_count(const SweepSpec& spec) {
  std::size_t product = 1;
  bool random = false;
  for (const SweepAxis& a : spec.axes) {
    if (!a.deterministic())
      random = true;
    else if (spec.mode == SweepMode::grid)
      product *= a.values.size();
    else
      product = a.values.size();
  }
  if (spec.mode == SweepMode::zip) return product > 1 || !random ? product : spec.samples;
  return random ? product * spec.samples : product;
}

/// Whether the random draws index the runs of a zip (one draw per run).
bool zip_with_lists(const SweepSpec& spec) {
  if (spec.mode != SweepMode::zip) return false;
  for (const SweepAxis& a : spec.axes)
    if (a.deterministic()) return true;
  return false;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Runs

SweepValue Sweep::value_of(const SweepAxis& axis, std::size_t axis_number, std::size_t index,
                           std::size_t sample) const {
  if (axis.deterministic()) {
    const std::size_t n = axis.values.size();
    const std::size_t k =
        spec_.mode == SweepMode::zip ? index : (index / strides_[axis_number]) % n;
    return axis.values[k];
  }
  const double u = uniform01(spec_.seed, sample, axis_number, 0);
  if (axis.kind == SweepAxisKind::uniform) return axis.a + (axis.b - axis.a) * u;
  // Box–Muller: u1 in (0, 1] so that the logarithm is finite.
  const double u1 = 1.0 - u;
  const double u2 = uniform01(spec_.seed, sample, axis_number, 1);
  const double z = std::sqrt(-2.0 * std::log(u1)) * std::cos(2.0 * std::numbers::pi * u2);
  return axis.a + axis.b * z;
}

std::string Sweep::name_of(const SweepRun& run, std::size_t sample) const {
  std::string name;
  bool random = false;
  for (std::size_t i = 0; i < spec_.axes.size(); ++i) {
    if (!spec_.axes[i].deterministic()) {
      random = true;
      continue;
    }
    name += (name.empty() ? "" : "__") + spec_.axes[i].label + "-" + name_part(run.values[i]);
  }
  if (random && !zip_with_lists(spec_)) {
    std::string digits = std::to_string(sample);
    const std::size_t width = std::to_string(spec_.samples - 1).size();
    digits.insert(0, width - std::min(width, digits.size()), '0');
    name += (name.empty() ? "" : "__") + std::string("sample-") + digits;
  }
  // Folder names stay well under the file system's 255 bytes; the index keeps them unique.
  if (name.size() > 160) name = name.substr(0, 140) + "__run-" + std::to_string(run.index);
  return safe_component(name, "run-" + std::to_string(run.index));
}

SweepRun Sweep::run(std::size_t index) const {
  if (index >= size_) throw std::out_of_range("Sweep::run: index " + std::to_string(index));
  const bool random_per_run = zip_with_lists(spec_) || spec_.samples == 0;
  std::size_t sample = index;
  if (!random_per_run && spec_.mode == SweepMode::grid) sample = index % spec_.samples;
  SweepRun r;
  r.index = index;
  for (std::size_t i = 0; i < spec_.axes.size(); ++i)
    r.values.push_back(value_of(spec_.axes[i], i, index, sample));
  r.name = name_of(r, sample);
  return r;
}

// ---------------------------------------------------------------------------------------------
// Scenarios

namespace {

/// Rewriting the TOML sorts table keys; thresholds are read in source order, so put them back
/// in the base's order, with their places in the original file.
void keep_source_order(std::vector<ThresholdSpec>& ts, const std::vector<ThresholdSpec>& base) {
  std::vector<ThresholdSpec> ordered;
  for (const ThresholdSpec& b : base)
    for (ThresholdSpec& t : ts)
      if (t.metric == b.metric) {
        ordered.push_back(std::move(t));
        ordered.back().where = b.where;
        t.metric.clear();
      }
  for (ThresholdSpec& t : ts)
    if (!t.metric.empty()) ordered.push_back(std::move(t));
  ts = std::move(ordered);
}

}  // namespace

Scenario Sweep::scenario(const SweepRun& run) const {
  std::vector<SweepAssignment> assignments;
  for (std::size_t i = 0; i < spec_.axes.size(); ++i)
    assignments.push_back({&spec_.axes[i], &run.values[i]});
  Scenario s = scenario_with(base_text_, source_name_, base_dir_, assignments);
  s.name = run.name;
  keep_source_order(s.report.thresholds, base_.report.thresholds);
  return s;
}

/// The values of an axis worth checking alone: the smallest and largest number (over every
/// draw, for a random axis) and every boolean or string.
std::vector<SweepValue> Sweep::extremes(std::size_t axis_number) const {
  const SweepAxis& axis = spec_.axes[axis_number];
  std::vector<SweepValue> out;
  std::optional<SweepValue> lo, hi;
  const auto number = [](const SweepValue& v) {
    if (const auto* i = std::get_if<std::int64_t>(&v)) return std::optional<double>(double(*i));
    if (const auto* d = std::get_if<double>(&v)) return std::optional<double>(*d);
    return std::optional<double>();
  };
  const auto visit = [&](const SweepValue& v) {
    const std::optional<double> x = number(v);
    if (!x) {
      out.push_back(v);
      return;
    }
    if (!lo || *x < *number(*lo)) lo = v;
    if (!hi || *x > *number(*hi)) hi = v;
  };
  if (axis.deterministic())
    for (const SweepValue& v : axis.values)
      visit(v);
  else
    for (std::size_t s = 0; s < spec_.samples; ++s)
      visit(value_of(axis, axis_number, s, s));
  if (lo) out.push_back(*lo);
  if (hi && sweep_value_text(*hi) != sweep_value_text(*lo)) out.push_back(*hi);
  return out;
}

void Sweep::check_extremes() const {
  for (std::size_t i = 0; i < spec_.axes.size(); ++i)
    for (const SweepValue& v : extremes(i))
      scenario_with(base_text_, source_name_, base_dir_, {{&spec_.axes[i], &v}});
}

Sweep Sweep::load(const fs::path& scenario_file, const std::optional<fs::path>& sweep_file) {
  Texts t{.scenario = read_input_text(scenario_file, kMaxTextInputBytes, "scenario"),
          .source_name = scenario_file.string(),
          .sweep = std::nullopt,
          .sweep_source_name = {},
          .base_dir =
              scenario_file.parent_path().empty() ? fs::path(".") : scenario_file.parent_path()};
  if (sweep_file) {
    t.sweep = read_input_text(*sweep_file, kMaxTextInputBytes, "sweep");
    t.sweep_source_name = sweep_file->string();
  }
  return from_texts(t);
}

Sweep Sweep::from_texts(const Texts& t) {
  Sweep w;
  w.source_name_ = t.source_name;
  w.base_dir_ = t.base_dir;
  const std::string& text = t.scenario;
  const std::optional<SourceLocation> own = sweep_table_location(text, w.source_name_);
  if (t.sweep) {
    if (own) own->fail("the scenario has its own [sweep] and --sweep names another; give one");
    w.spec_ = parse_sweep_table(*t.sweep, t.sweep_source_name);
    check_only_sweep(*t.sweep, t.sweep_source_name);
    w.base_text_ = text;
  } else {
    if (!own)
      throw InputError(w.source_name_, 0, 0, "sweep",
                       "no [sweep] table (add one, or give a sweep file with --sweep)");
    w.spec_ = parse_sweep_table(text, w.source_name_);
    w.base_text_ = without_sweep_lines(text, w.source_name_);
  }
  w.base_ = parse_scenario(w.base_text_, w.source_name_, w.base_dir_);
  w.size_ = run_count(w.spec_);
  w.strides_.assign(w.spec_.axes.size(), 1);
  std::size_t stride = w.spec_.mode == SweepMode::grid && w.spec_.samples > 0 ? w.spec_.samples : 1;
  for (std::size_t i = w.spec_.axes.size(); i-- > 0;)
    if (w.spec_.axes[i].deterministic()) {
      w.strides_[i] = stride;
      stride *= w.spec_.axes[i].values.size();
    }
  w.check_extremes();
  return w;
}

}  // namespace skelarm::io
