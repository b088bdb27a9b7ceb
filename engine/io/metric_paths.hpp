#pragma once
/// @file The metric paths of metrics.json that a scenario's [report.thresholds] may bound: one
/// list shared by the scenario loader (which validates threshold keys) and the report (which
/// writes and checks the metrics). Paths are the nested keys of metrics.json joined with dots.

#include <string_view>
#include <vector>

namespace skelarm {

/// How a threshold on a metric reads: numeric metrics take a maximum, boolean ones a value
/// they must equal.
enum class MetricKind { number, boolean };

/// One metric of metrics.json that a threshold can name.
struct MetricPath {
  std::string_view name;  ///< dotted path, e.g. "endpoint.final_error"
  MetricKind kind{MetricKind::number};
};

/// Every metric path a threshold may name, grouped as in metrics.json (joint_error,
/// endpoint_error, endpoint, torque, limits, ik, mpc, run).
const std::vector<MetricPath>& known_metrics();

/// The entry of known_metrics() named `name`, or nullptr.
const MetricPath* find_metric(std::string_view name);

}  // namespace skelarm
