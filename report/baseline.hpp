#pragma once
/// @file Regression gating against a baseline metrics.json: every catalogued metric with a
/// direction (lower is better) is compared with the baseline's value; one worse by more than
/// its margin (a percentage of the baseline's magnitude) fails like a threshold.
///
/// Rules: change = (value − baseline) / |baseline| in percent; a metric fails when value >
/// baseline + margin/100·|baseline| + kBaselineAbsoluteSlack (so a baseline of 0 fails only on
/// a real increase, and round-off never fails). A metric the baseline lacks (or has as null) is
/// "new" and passes; one the baseline has but this run cannot compute fails. Metrics absent
/// from both are not listed. The default margin, when only a baseline is given, is 10 %.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "engine/io/scenario.hpp"
#include "report/junit.hpp"
#include "report/metric_catalogue.hpp"
#include "report/metrics.hpp"

namespace skelarm::report {

/// The margin (percent) when a baseline is given without --max-regression or max_regression.
inline constexpr double kDefaultRegressionPercent = 10.0;
/// An absolute slack on every comparison (in the metric's unit): round-off never fails.
inline constexpr double kBaselineAbsoluteSlack = 1e-12;

/// Which way a metric improves. Wall-clock figures (mpc.solve_time_*) and counts have none.
enum class Direction { none, lower_is_better };

/// The direction of a catalogued metric.
Direction metric_direction(const MetricInfo& metric);

/// The allowed regression: one margin for all metrics and per-metric ones that replace it.
struct RegressionMargins {
  double all_percent{kDefaultRegressionPercent};
  std::vector<std::pair<std::string, double>> per_metric{};  ///< (metric path, percent)
  /// The margin (percent) of `metric`.
  double percent_for(std::string_view metric) const;
};

/// Apply one --max-regression SPEC: "10%" (all metrics) or "METRIC<=+5%" (one metric; the '+'
/// is optional). Throws std::invalid_argument naming the text for another form, a percentage
/// that is not a finite number >= 0, or a metric that is not catalogued with a direction.
void apply_max_regression(RegressionMargins& margins, std::string_view spec);

/// The margins of a scenario's [report.baseline]; throws std::invalid_argument for a
/// per_metric key that is not a catalogued metric with a direction.
RegressionMargins margins_from_spec(const BaselineSpec& spec);

/// A baseline metrics.json as read.
struct BaselineFile {
  std::string file;            ///< as given
  std::string sha256;          ///< hex SHA-256 of its bytes
  nlohmann::ordered_json doc;  ///< the parsed document
};

/// Read and check a baseline metrics.json. Throws io::InputError "FILE: reason" when it cannot
/// be read, is not JSON, is not an object or has no schema_version 1.
BaselineFile read_baseline(const std::filesystem::path& file);

/// The comparison of one metric.
struct BaselineResult {
  std::string metric;
  std::optional<double> baseline;  ///< nullopt: the baseline has no value ("new")
  std::optional<double> value;     ///< nullopt: this run has no value
  std::optional<double> change;    ///< percent; nullopt when either is missing or baseline is 0
  double margin{0.0};              ///< percent
  bool passed{true};
  bool is_new{false};   ///< the baseline lacks the metric
  std::string message;  ///< "torque.rms = 2.2 is 12 % worse than the baseline 1.96 (max +10 %)"
};

/// Compare `m` with `baseline` under `margins`, in catalogue order.
std::vector<BaselineResult> compare_with_baseline(const Metrics& m,
                                                  const nlohmann::ordered_json& baseline,
                                                  const RegressionMargins& margins);

/// Every comparison passed.
bool baseline_passed(const std::vector<BaselineResult>& results);

/// A whole baseline check: the file and its results.
struct BaselineOutcome {
  BaselineFile file;
  std::vector<BaselineResult> results;
};

/// metrics.json's "baseline" block: file, sha256, passed, metrics{path: {baseline, value,
/// change, margin, passed, status ("passed" | "failed" | "new"), message}}.
nlohmann::ordered_json baseline_json(const BaselineOutcome& outcome);

/// One JUnit case per comparison, named "baseline:METRIC", each carrying `time_s`.
std::vector<JunitCase> baseline_cases(const BaselineOutcome& outcome, double time_s);

}  // namespace skelarm::report
