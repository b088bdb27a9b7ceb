/// @file Reading a `[sweep]` table into a SweepSpec (see sweep.hpp), with located errors.

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <set>
#include <string>
#include <vector>

#include "engine/base/text.hpp"
#include "engine/io/detail/table_reader.hpp"
#include "engine/io/sweep.hpp"

namespace skelarm::io {

using detail::NumberRule;
using detail::TableReader;
using detail::ValueKind;
using detail::ValueReader;

namespace {

/// At most this many runs in one sweep (the expansion is lazy, but names, listings and the
/// merge of a larger one are not what the tool is for).
constexpr std::size_t kMaxRuns = 10'000'000;

/// The keys of the inline tables that describe an axis rather than a nested key path.
bool is_axis_table(const std::vector<std::string>& keys) {
  for (const std::string& k : keys)
    if (k == "from" || k == "to" || k == "count" || k == "uniform" || k == "normal") return true;
  return false;
}

SweepValue scalar_of(const ValueReader& v) {
  switch (v.kind()) {
    case ValueKind::boolean:
      return v.boolean();
    case ValueKind::string:
      return v.string();
    case ValueKind::number:
      if (v.is_integer()) return v.integer();
      return v.number();
    default:
      v.fail_expected("a number, a boolean or a string");
  }
}

void read_list(const ValueReader& v, SweepAxis& axis) {
  for (const ValueReader& e : v.elements())
    axis.values.push_back(scalar_of(e));
  if (axis.values.empty()) v.fail("an empty list sweeps nothing; give at least one value");
  std::set<std::string> seen;
  for (const SweepValue& x : axis.values)
    if (!seen.insert(sweep_value_text(x)).second)
      v.fail("the value " + sweep_value_text(x) + " appears twice");
}

/// `x` rounded to 15 significant digits, so that a range's steps are the decimals a user
/// expects (0.8 + 0.1 → 0.9, not 0.9000000000000001).
double to_15_digits(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.15g", x);
  return std::strtod(buf, nullptr);
}

void read_range(TableReader& t, SweepAxis& axis) {
  const ValueReader from = t.value("from", "a number");
  const ValueReader to = t.value("to", "a number");
  const std::int64_t count = t.integer("count", NumberRule::between(1, 1e6));
  const double lo = from.number();
  const double hi = to.number();
  const bool integral = from.is_integer() && to.is_integer() &&
                        (count == 1 || std::fmod(hi - lo, double(count - 1)) == 0.0);
  if (count > 1 && lo == hi) t.fail("to", "from and to are equal; give count = 1 or another to");
  const double step = count > 1 ? (hi - lo) / double(count - 1) : 0.0;
  for (std::int64_t k = 0; k < count; ++k) {
    const double x = k + 1 == count ? (count > 1 ? hi : lo) : to_15_digits(lo + step * double(k));
    if (integral)
      axis.values.push_back(static_cast<std::int64_t>(std::llround(x)));
    else
      axis.values.push_back(x);
  }
  axis.kind = SweepAxisKind::range;
}

void read_draw(TableReader& t, SweepAxis& axis) {
  const bool uniform = t.has("uniform");
  const std::string key = uniform ? "uniform" : "normal";
  const std::vector<double> ab =
      t.numbers(key, 2, NumberRule::any(), uniform ? "[low, high]" : "[mean, standard deviation]");
  if (uniform && !(ab[0] < ab[1]))
    t.fail(key,
           "expected low < high, got " + format_number(ab[0]) + " and " + format_number(ab[1]));
  if (!uniform && !(ab[1] > 0.0))
    t.fail(key, "expected a standard deviation > 0, got " + format_number(ab[1]));
  axis.kind = uniform ? SweepAxisKind::uniform : SweepAxisKind::normal;
  axis.a = ab[0];
  axis.b = ab[1];
}

void read_axis_table(TableReader t, SweepAxis& axis) {
  if (t.has("uniform") || t.has("normal")) {
    if (t.has("uniform") && t.has("normal")) t.fail("normal", "give uniform or normal, not both");
    read_draw(t, axis);
  } else {
    read_range(t, axis);
  }
  t.finish();
}

void read_axes(TableReader& t, const std::string& prefix, std::vector<SweepAxis>& out);

void read_entry(TableReader& t, const std::string& key, const std::string& path,
                std::vector<SweepAxis>& out) {
  ValueReader v = *t.optional_value(key);
  SweepAxis axis;
  axis.key_path = path;
  axis.where = v.location();
  axis.where.key_path = t.child_path(key);
  if (v.kind() == ValueKind::array) {
    read_list(v, axis);
  } else if (v.kind() == ValueKind::table) {
    TableReader sub = v.table();
    if (!is_axis_table(sub.keys())) {
      read_axes(sub, path + ".", out);
      sub.finish();
      return;
    }
    read_axis_table(std::move(sub), axis);
  } else {
    v.fail_expected(
        "a list of values, a range { from, to, count } or a draw { uniform = [a, b] } "
        "or { normal = [mean, sd] }");
  }
  out.push_back(std::move(axis));
}

void read_axes(TableReader& t, const std::string& prefix, std::vector<SweepAxis>& out) {
  for (const std::string& key : t.keys()) {
    if (prefix.empty() && (key == "mode" || key == "samples" || key == "seed")) continue;
    read_entry(t, key, prefix + key, out);
  }
}

/// The runs' count rules of sweep.hpp; fails at the offending key.
void check_counts(TableReader& t, SweepSpec& spec) {
  std::size_t random = 0;
  std::size_t product = 1;
  std::optional<std::size_t> zip_length;
  for (const SweepAxis& a : spec.axes) {
    if (!a.deterministic()) {
      ++random;
      continue;
    }
    const std::size_t n = a.values.size();
    if (spec.mode == SweepMode::zip && zip_length && *zip_length != n)
      a.where.fail("under mode = \"zip\" every list and range has the same length; this one has " +
                   std::to_string(n) + " values, an earlier one " + std::to_string(*zip_length));
    zip_length = n;
    product = product > kMaxRuns / n ? kMaxRuns + 1 : product * n;
  }
  if (random > 0 && spec.samples == 0 && !(spec.mode == SweepMode::zip && zip_length))
    t.fail("samples", "random draws need samples = N (the number of draws)");
  if (random == 0 && spec.samples > 0)
    t.fail("samples", "samples counts random draws, and no key is drawn at random");
  if (spec.mode == SweepMode::zip && zip_length && random > 0) {
    if (spec.samples == 0) spec.samples = *zip_length;
    if (spec.samples != *zip_length)
      t.fail("samples", "under mode = \"zip\" samples equals the lists' length (" +
                            std::to_string(*zip_length) + ")");
  }
  const std::size_t runs = spec.mode == SweepMode::zip ? (zip_length ? *zip_length : spec.samples)
                                                       : product * (random > 0 ? spec.samples : 1);
  if (runs > kMaxRuns ||
      (spec.mode == SweepMode::grid && random > 0 && product > kMaxRuns / spec.samples))
    t.fail("expands to more than " + std::to_string(kMaxRuns) + " runs");
}

/// The last component of a key path without its index ("skeleton.link[1].mass" → "mass"), or
/// the last `parts` components joined by "_" with indices kept ("link1_mass").
std::string label_of(const std::string& key_path, std::size_t parts) {
  std::vector<std::string> comps;
  std::string cur;
  for (char c : key_path) {
    if (c == '.') {
      comps.push_back(cur);
      cur.clear();
    } else if (c != '[' && c != ']' && c != '"') {
      cur += c;
    }
  }
  comps.push_back(cur);
  std::string out;
  for (std::size_t i = comps.size() > parts ? comps.size() - parts : 0; i < comps.size(); ++i)
    out += (out.empty() ? "" : "_") + comps[i];
  return out;
}

/// Shortest unique labels: the last component, lengthened where two axes would share one.
void assign_labels(std::vector<SweepAxis>& axes) {
  std::vector<std::size_t> parts(axes.size(), 1);
  for (std::size_t round = 0; round < 16; ++round) {
    bool clash = false;
    for (std::size_t i = 0; i < axes.size(); ++i)
      axes[i].label = label_of(axes[i].key_path, parts[i]);
    for (std::size_t i = 0; i < axes.size(); ++i)
      for (std::size_t j = i + 1; j < axes.size(); ++j)
        if (axes[i].label == axes[j].label) {
          ++parts[i];
          ++parts[j];
          clash = true;
        }
    if (!clash) return;
  }
}

}  // namespace

std::string sweep_value_text(const SweepValue& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return std::to_string(*i);
  if (const auto* d = std::get_if<double>(&v)) return format_number(*d);
  if (const auto* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return std::get<std::string>(v);
}

SweepSpec parse_sweep_table(std::string_view toml_text, const std::string& source_name) {
  TableReader root = TableReader::parse(toml_text, source_name);
  std::optional<TableReader> t = root.optional_table("sweep");
  root.ignore_rest();
  if (!t) throw InputError(source_name, 0, 0, "sweep", "no [sweep] table");
  SweepSpec spec;
  spec.where = {.file = source_name, .key_path = "sweep"};
  const std::string mode = t->string_one_of_or("mode", "grid", {"grid", "zip"});
  spec.mode = mode == "zip" ? SweepMode::zip : SweepMode::grid;
  spec.samples = static_cast<std::size_t>(
      t->integer_or("samples", 0, NumberRule::between(1, double(kMaxRuns))));
  spec.seed = static_cast<std::uint64_t>(t->integer_or("seed", 0, NumberRule::non_negative()));
  read_axes(*t, "", spec.axes);
  if (spec.axes.empty()) t->fail("an empty sweep: name at least one key path and its values");
  check_counts(*t, spec);
  assign_labels(spec.axes);
  t->finish();
  return spec;
}

}  // namespace skelarm::io
