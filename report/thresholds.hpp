#pragma once
/// @file CI thresholds on metrics: the command-line form ("endpoint.final_error<=1e-4",
/// "endpoint.reached==true"), the scenario's [report.thresholds], and checking them.
///
/// A numeric threshold is an inclusive maximum (value <= bound passes), exactly as in the
/// scenario file; "<" is rejected rather than read as "<=" so the two forms cannot disagree.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/io/scenario.hpp"
#include "report/metric_catalogue.hpp"
#include "report/metrics.hpp"

namespace skelarm::report {

/// Where a threshold came from, as written to metrics.json ("source").
inline constexpr std::string_view kSourceScenario = "scenario";
inline constexpr std::string_view kSourceCommandLine = "command line";

/// One bound on a metric of metric_catalogue().
struct Threshold {
  enum class Op { le, eq };
  std::string metric;      ///< dotted metrics.json path
  Op op{Op::le};           ///< le for numeric metrics, eq for boolean ones
  double bound{0.0};       ///< le: the largest value that passes
  bool bool_bound{false};  ///< eq: the value that passes
  std::string source{kSourceCommandLine};
  bool operator==(const Threshold&) const = default;
};

/// "<=" or "==".
const char* to_string(Threshold::Op op);

/// "metric <= bound" / "metric == true": the threshold as text (JUnit test-case names).
std::string describe(const Threshold& t);

/// Parse "METRIC<=NUMBER" or "METRIC==true|false" (spaces around the parts allowed). Throws
/// std::invalid_argument naming the text: unknown metric ("unknown metric 'foo.bar' (known:
/// ...)"), a boolean metric with "<=", a numeric one with "==", "<" or another operator, or a
/// value that is not a finite number resp. true/false.
Threshold parse_threshold(std::string_view text);

/// A threshold of the scenario's [report.thresholds] (source "scenario").
Threshold threshold_from_spec(const ThresholdSpec& spec);

/// All thresholds of a scenario, in file order.
std::vector<Threshold> thresholds_from_scenario(const ReportSpec& report);

/// `base` with each of `overrides` replacing the threshold on the same metric (kept in its
/// place) or appended: command-line thresholds override the scenario's.
std::vector<Threshold> merge_thresholds(std::vector<Threshold> base,
                                        const std::vector<Threshold>& overrides);

/// The outcome of one threshold.
struct ThresholdResult {
  Threshold threshold;
  std::optional<MetricValue> value;  ///< nullopt when the metric is unavailable
  bool passed{false};
  std::string message;  ///< "endpoint.final_error = 0.003 exceeds the bound 0.001", ...
};

/// Check each threshold against `m`. A threshold on an unavailable metric fails, and its
/// message says why the metric is unavailable. Throws std::invalid_argument for a metric
/// that is not in metric_catalogue() or a threshold whose op does not fit the metric's kind.
std::vector<ThresholdResult> check_thresholds(const Metrics& m,
                                              const std::vector<Threshold>& thresholds);

/// The run's overall verdict: every threshold passed and the run neither diverged nor ended
/// pinned (metrics.hpp, the pinned rule).
bool overall_passed(const Metrics& m, const std::vector<ThresholdResult>& results);

}  // namespace skelarm::report
