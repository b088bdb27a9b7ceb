#include "report/baseline.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "engine/base/text.hpp"
#include "engine/io/input_error.hpp"
#include "report/metrics_json.hpp"
#include "report/sha256.hpp"

namespace skelarm::report {

namespace {

using json = nlohmann::ordered_json;

/// A baseline larger than this is no metrics.json (they are a few kB).
constexpr std::uintmax_t kMaxBaselineBytes = 64u << 20;

/// The catalogued metric `path`, which must have a direction; `context` prefixes the error.
const MetricInfo& gated_metric(std::string_view path, const std::string& context) {
  const MetricInfo* info = find_metric(path);
  if (!info) throw std::invalid_argument(context + "unknown metric '" + std::string(path) + "'");
  if (metric_direction(*info) == Direction::none)
    throw std::invalid_argument(context + "'" + std::string(path) +
                                "' has no better direction (counts, booleans and wall-clock "
                                "times are not compared with a baseline)");
  return *info;
}

/// The number at a dotted path of `doc`, or nullopt when absent, null or not a number.
std::optional<double> number_at(const json& doc, std::string_view path) {
  const json* node = &doc;
  while (!path.empty()) {
    const std::size_t dot = path.find('.');
    const std::string key(path.substr(0, dot));
    if (!node->is_object() || !node->contains(key)) return std::nullopt;
    node = &(*node)[key];
    path = dot == std::string_view::npos ? std::string_view() : path.substr(dot + 1);
  }
  if (!node->is_number()) return std::nullopt;
  return node->get<double>();
}

std::string percent_text(double p) {
  return format_number(std::round(p * 100) / 100) + " %";
}

/// Compare one metric; nullopt when neither side has a value.
std::optional<BaselineResult> compare_one(const MetricInfo& info, const Metrics& m,
                                          const json& baseline, double margin) {
  BaselineResult r{.metric = std::string(info.path), .margin = margin};
  r.baseline = number_at(baseline, info.path);
  if (const std::optional<MetricValue> v = info.value(m); v && std::holds_alternative<double>(*v))
    if (std::isfinite(std::get<double>(*v))) r.value = std::get<double>(*v);
  if (!r.baseline && !r.value) return std::nullopt;
  if (!r.baseline) {
    r.is_new = true;
    r.message = r.metric + " = " + format_number(*r.value) + " is new (not in the baseline)";
    return r;
  }
  if (!r.value) {
    r.passed = false;
    r.message = r.metric + " is unavailable in this run, but the baseline has " +
                format_number(*r.baseline);
    return r;
  }
  const double scale = std::abs(*r.baseline);
  if (scale > 0) r.change = (*r.value - *r.baseline) / scale * 100.0;
  r.passed = *r.value <= *r.baseline + margin / 100.0 * scale + kBaselineAbsoluteSlack;
  const std::string change = r.change ? percent_text(*r.change) : std::string("n/a");
  r.message = r.metric + " = " + format_number(*r.value) + " vs the baseline " +
              format_number(*r.baseline) + " (change " + change + ", allowed +" +
              percent_text(margin) + ")" + (r.passed ? "" : ": worse than allowed");
  return r;
}

}  // namespace

Direction metric_direction(const MetricInfo& metric) {
  // The catalogue's direction, for continuous numbers only: counts and booleans are not
  // compared by a relative margin (the catalogue leaves the wall-clock MPC times undirected).
  if (metric.kind != MetricKind::number) return Direction::none;
  return metric.direction == MetricDirection::lower_is_better ? Direction::lower_is_better
                                                              : Direction::none;
}

double RegressionMargins::percent_for(std::string_view metric) const {
  for (const auto& [path, percent] : per_metric)
    if (path == metric) return percent;
  return all_percent;
}

void apply_max_regression(RegressionMargins& margins, std::string_view spec) {
  const std::string context = "max-regression '" + std::string(spec) + "': ";
  const std::size_t at = spec.find("<=");
  const std::string_view percent_text_part =
      at == std::string_view::npos ? spec : spec.substr(at + 2);
  const std::optional<double> percent = parse_percent(percent_text_part);
  if (!percent)
    throw std::invalid_argument(context +
                                "expected N% (all metrics) or METRIC<=+N% (one metric), N a "
                                "number >= 0");
  if (at == std::string_view::npos) {
    margins.all_percent = *percent;
    return;
  }
  std::string_view metric = spec.substr(0, at);
  while (!metric.empty() && metric.back() == ' ')
    metric.remove_suffix(1);
  while (!metric.empty() && metric.front() == ' ')
    metric.remove_prefix(1);
  const MetricInfo& info = gated_metric(metric, context);
  for (auto& [path, p] : margins.per_metric)
    if (path == info.path) {
      p = *percent;
      return;
    }
  margins.per_metric.emplace_back(std::string(info.path), *percent);
}

RegressionMargins margins_from_spec(const BaselineSpec& spec) {
  RegressionMargins margins;
  if (spec.max_regression) margins.all_percent = *spec.max_regression;
  for (std::size_t i = 0; i < spec.per_metric.size(); ++i) {
    const auto& [path, percent] = spec.per_metric[i];
    try {
      gated_metric(path, "");
    } catch (const std::invalid_argument& e) {
      if (i < spec.per_metric_where.size() && !spec.per_metric_where[i].file.empty())
        spec.per_metric_where[i].fail(e.what());
      throw std::invalid_argument(std::string("report.baseline.per_metric: ") + e.what());
    }
    margins.per_metric.emplace_back(path, percent);
  }
  return margins;
}

BaselineFile read_baseline(const std::filesystem::path& file) {
  const std::string name = file.string();
  const auto fail = [&](const std::string& why) { throw io::InputError(name, 0, 0, "", why); };
  std::error_code ec;
  const std::uintmax_t size = std::filesystem::file_size(file, ec);
  if (ec) fail("cannot read the baseline metrics.json: " + ec.message());
  if (size > kMaxBaselineBytes)
    fail("too large for a metrics.json (" + std::to_string(size) + " bytes)");
  std::ifstream in(file, std::ios::binary);
  std::ostringstream text;
  text << in.rdbuf();
  if (!in) fail("cannot read the baseline metrics.json");
  BaselineFile b{.file = name, .sha256 = sha256_hex(text.str())};
  try {
    b.doc = json::parse(text.str());
  } catch (const json::parse_error& e) {
    fail(std::string("not a JSON document: ") + e.what());
  }
  if (!b.doc.is_object()) fail("expected a metrics.json object, got another JSON value");
  if (!b.doc.contains("schema_version") || b.doc["schema_version"] != kMetricsSchemaVersion)
    fail("expected a metrics.json with \"schema_version\": " +
         std::to_string(kMetricsSchemaVersion));
  return b;
}

std::vector<BaselineResult> compare_with_baseline(const Metrics& m, const json& baseline,
                                                  const RegressionMargins& margins) {
  std::vector<BaselineResult> out;
  for (const MetricInfo& info : metric_catalogue()) {
    if (metric_direction(info) == Direction::none) continue;
    if (std::optional<BaselineResult> r =
            compare_one(info, m, baseline, margins.percent_for(info.path)))
      out.push_back(std::move(*r));
  }
  return out;
}

bool baseline_passed(const std::vector<BaselineResult>& results) {
  for (const BaselineResult& r : results)
    if (!r.passed) return false;
  return true;
}

json baseline_json(const BaselineOutcome& outcome) {
  const auto opt = [](const std::optional<double>& v) {
    return v && std::isfinite(*v) ? json(*v) : json(nullptr);
  };
  json metrics = json::object();
  for (const BaselineResult& r : outcome.results)
    metrics[r.metric] = {{"baseline", opt(r.baseline)},
                         {"value", opt(r.value)},
                         {"change", opt(r.change)},
                         {"margin", r.margin},
                         {"passed", r.passed},
                         {"status", r.is_new ? "new" : (r.passed ? "passed" : "failed")},
                         {"message", r.message}};
  return {{"file", outcome.file.file},
          {"sha256", outcome.file.sha256},
          {"passed", baseline_passed(outcome.results)},
          {"metrics", metrics}};
}

std::vector<JunitCase> baseline_cases(const BaselineOutcome& outcome, double time_s) {
  std::vector<JunitCase> cases;
  const auto text = [](const std::optional<double>& v) {
    return v ? format_number(*v) : std::string("none");
  };
  for (const BaselineResult& r : outcome.results) {
    JunitCase c{.name = "baseline:" + r.metric,
                .properties = {{"baseline", text(r.baseline)},
                               {"value", text(r.value)},
                               {"change_percent", text(r.change)},
                               {"max_regression_percent", format_number(r.margin)},
                               {"baseline_file", outcome.file.file}},
                .time_s = time_s};
    if (!r.passed) {
      c.failure = r.message;
      c.failure_type = "baseline";
      c.failure_text = r.message + "\nbaseline file: " + outcome.file.file;
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

}  // namespace skelarm::report
