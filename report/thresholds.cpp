#include "report/thresholds.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "engine/base/text.hpp"

namespace skelarm::report {

namespace {

std::string_view trim(std::string_view s) {
  const auto space = [](char c) { return c == ' ' || c == '\t'; };
  while (!s.empty() && space(s.front()))
    s.remove_prefix(1);
  while (!s.empty() && space(s.back()))
    s.remove_suffix(1);
  return s;
}

void check_kind(const MetricInfo& metric, Threshold::Op op, const std::string& context) {
  const std::string name(metric.path);
  if (metric.kind == MetricKind::boolean && op != Threshold::Op::eq)
    throw std::invalid_argument(context + "'" + name + "' is a boolean metric: use " + name +
                                "==true or " + name + "==false");
  if (is_numeric(metric.kind) && op != Threshold::Op::le)
    throw std::invalid_argument(context + "'" + name + "' is a numeric metric: use " + name +
                                "<=NUMBER (an inclusive maximum)");
}

std::string value_text(const MetricValue& v) {
  if (const bool* b = std::get_if<bool>(&v)) return *b ? "true" : "false";
  return format_number(std::get<double>(v));
}

}  // namespace

const char* to_string(Threshold::Op op) {
  return op == Threshold::Op::le ? "<=" : "==";
}

std::string describe(const Threshold& t) {
  return t.metric + " " + to_string(t.op) + " " +
         (t.op == Threshold::Op::le ? format_number(t.bound)
                                    : std::string(t.bool_bound ? "true" : "false"));
}

Threshold parse_threshold(std::string_view text) {
  const std::string context = "threshold '" + std::string(text) + "': ";
  std::size_t at = text.find("<=");
  Threshold::Op op = Threshold::Op::le;
  if (at == std::string_view::npos) {
    at = text.find("==");
    op = Threshold::Op::eq;
  }
  if (at == std::string_view::npos) {
    const std::size_t other = text.find_first_of("<>=!");
    if (other != std::string_view::npos)
      throw std::invalid_argument(
          context +
          "unsupported comparison; use METRIC<=NUMBER (an inclusive maximum) or "
          "METRIC==true|false");
    throw std::invalid_argument(context + "expected METRIC<=NUMBER or METRIC==true|false");
  }
  Threshold t;
  t.op = op;
  t.source = std::string(kSourceCommandLine);
  t.metric = std::string(trim(text.substr(0, at)));
  const MetricInfo& metric = catalogued_metric(t.metric);
  check_kind(metric, op, context);
  std::string_view value = trim(text.substr(at + 2));
  if (op == Threshold::Op::eq) {
    if (value == "true")
      t.bool_bound = true;
    else if (value == "false")
      t.bool_bound = false;
    else
      throw std::invalid_argument(context + "'" + std::string(value) + "' is not true or false");
    return t;
  }
  std::string_view digits = value;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  double bound = 0;
  const auto [end, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), bound);
  if (digits.empty() || ec != std::errc() || end != digits.data() + digits.size() ||
      !std::isfinite(bound))
    throw std::invalid_argument(context + "'" + std::string(value) + "' is not a finite number");
  t.bound = bound;
  return t;
}

Threshold threshold_from_spec(const ThresholdSpec& spec) {
  const MetricInfo& metric = catalogued_metric(spec.metric);
  Threshold t;
  t.metric = spec.metric;
  t.source = std::string(kSourceScenario);
  if (spec.equals) {
    t.op = Threshold::Op::eq;
    t.bool_bound = *spec.equals;
  } else {
    t.op = Threshold::Op::le;
    t.bound = spec.max;
  }
  check_kind(metric, t.op, "report.thresholds: ");
  return t;
}

std::vector<Threshold> thresholds_from_scenario(const ReportSpec& report) {
  std::vector<Threshold> out;
  out.reserve(report.thresholds.size());
  for (const ThresholdSpec& spec : report.thresholds)
    out.push_back(threshold_from_spec(spec));
  return out;
}

std::vector<Threshold> merge_thresholds(std::vector<Threshold> base,
                                        const std::vector<Threshold>& overrides) {
  for (const Threshold& o : overrides) {
    bool replaced = false;
    for (Threshold& b : base)
      if (b.metric == o.metric) {
        b = o;
        replaced = true;
      }
    if (!replaced) base.push_back(o);
  }
  return base;
}

std::vector<ThresholdResult> check_thresholds(const Metrics& m,
                                              const std::vector<Threshold>& thresholds) {
  std::vector<ThresholdResult> results;
  results.reserve(thresholds.size());
  for (const Threshold& t : thresholds) {
    check_kind(catalogued_metric(t.metric), t.op, "threshold '" + describe(t) + "': ");
    ThresholdResult r;
    r.threshold = t;
    r.value = metric_value(m, t.metric);
    if (!r.value) {
      std::string why = unavailable_reason(m, t.metric);
      if (why.empty()) why = "no value";
      r.passed = false;
      r.message =
          t.metric + " is unavailable (" + why + "), so " + describe(t) + " cannot be checked";
    } else if (t.op == Threshold::Op::le) {
      const double v = std::get<double>(*r.value);
      r.passed = v <= t.bound;
      r.message = t.metric + " = " + format_number(v) +
                  (r.passed ? " <= " + format_number(t.bound)
                            : " exceeds the bound " + format_number(t.bound));
    } else {
      const bool v = std::get<bool>(*r.value);
      r.passed = v == t.bool_bound;
      r.message = t.metric + " = " + value_text(*r.value) +
                  (r.passed ? std::string()
                            : std::string(", expected ") + (t.bool_bound ? "true" : "false"));
    }
    results.push_back(std::move(r));
  }
  return results;
}

bool overall_passed(const Metrics& m, const std::vector<ThresholdResult>& results) {
  if (m.run.failed()) return false;
  for (const ThresholdResult& r : results)
    if (!r.passed) return false;
  return true;
}

}  // namespace skelarm::report
