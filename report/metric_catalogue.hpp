#pragma once
/// @file The one metric catalogue: every metric of metrics.json that a threshold may name, with
/// its unit, kind, where its value lives in Metrics and what it means. Thresholds (scenario and
/// command line), metrics.json, JUnit and the HTML headline read this table; adding a metric is
/// one line here plus its computation in compute_metrics.

#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "engine/io/scenario.hpp"
#include "report/metrics.hpp"

namespace skelarm::report {

/// How a metric reads: numbers take an inclusive maximum, booleans a value they must equal.
/// Counts are numbers that metrics.json writes as integers.
enum class MetricKind { number, count, boolean };

/// Which way a metric is better, for ranking runs against each other; `none` for metrics that
/// are not a quality (wall-clock solve times, counts of retries): those are never ranked.
/// Booleans rank true above false.
enum class MetricDirection { none, lower_is_better, higher_is_better };

/// A metric's value: numbers (counts included) as double, booleans as bool.
using MetricValue = std::variant<double, bool>;

/// One catalogued metric.
struct MetricInfo {
  std::string_view path;  ///< dotted metrics.json path, e.g. "endpoint.final_error"
  std::string_view unit;  ///< SI unit as the report prints it ("m", "rad", "N·m"); "" for none
  MetricKind kind{MetricKind::number};
  /// The value in `m`, or nullopt when it is unavailable (unavailable_reason says why).
  std::optional<MetricValue> (*value)(const Metrics& m){nullptr};
  std::string_view description;                      ///< one line: what the number measures
  MetricDirection direction{MetricDirection::none};  ///< which way is better (compare ranks)
};

/// Every catalogued metric, grouped and ordered as in metrics.json (joint_error,
/// endpoint_error, endpoint, torque, limits, ik, mpc, run).
const std::vector<MetricInfo>& metric_catalogue();

/// The catalogue entry at `path`, or nullptr.
const MetricInfo* find_metric(std::string_view path);

/// The catalogue entry at `path`; throws std::invalid_argument "unknown metric 'PATH' (known:
/// …)" for a path that is not in the catalogue.
const MetricInfo& catalogued_metric(std::string_view path);

/// The catalogue's paths joined with ", " in catalogue order (for messages).
std::string metric_path_list();

/// True for the numeric kinds (number, count).
inline bool is_numeric(MetricKind kind) {
  return kind != MetricKind::boolean;
}

/// The metric at a catalogued path, or nullopt when it is unavailable (unavailable_reason says
/// why). Throws std::invalid_argument "unknown metric 'PATH' (known: …)" for a path that is
/// not in the catalogue.
std::optional<MetricValue> metric_value(const Metrics& m, std::string_view path);

/// Check every [report.thresholds] entry of `s` against the catalogue: the metric must exist
/// and the bound's type must fit its kind. Throws io::InputError located at the threshold's key
/// in `file` ("unknown metric path \"x\"; expected one of: …", "expected true or false (\"x\"
/// is a boolean metric), got …", "expected a number (the largest allowed value of \"x\"), got
/// …"). Call it right after a scenario is loaded for a run.
void check_threshold_metrics(const Scenario& s, const std::string& file);

}  // namespace skelarm::report
