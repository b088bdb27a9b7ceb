#pragma once
/// @file summary.md: a run's (or a batch's) verdict, key metrics and failures as GitHub-flavoured
/// Markdown, with relative links to the report files, short enough for a CI job's summary page
/// ($GITHUB_STEP_SUMMARY).

#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace skelarm::report {

/// The metrics shown as a run's key metrics (summary.md, --json), in order.
const std::vector<std::string_view>& key_metric_paths();

/// A run's verdict from its metrics.json: "diverged", "pinned" (run.status), else "passed" or
/// "failed" (the document's "passed").
std::string run_verdict(const nlohmann::ordered_json& metrics);

/// Each failed check of a metrics.json as (check, value, bound): thresholds by their metric,
/// baseline comparisons as "baseline:METRIC", a diverged or pinned run as "run.status".
struct Failure {
  std::string check;
  std::string value;
  std::string bound;
  std::string message;
};

/// The failures of a metrics.json, in document order.
std::vector<Failure> run_failures(const nlohmann::ordered_json& metrics);

/// summary.md of one run: `plots` are the plot files relative to the run folder (links).
std::string run_summary_md(const nlohmann::ordered_json& metrics,
                           const std::vector<std::string>& plots);

/// One run of a batch's summary.md.
struct SummaryRow {
  std::string name{};                ///< the run's folder (relative to the batch folder)
  nlohmann::ordered_json metrics{};  ///< its metrics.json; null when it wrote none
  std::string error{};               ///< why it stopped before writing one; empty otherwise
};

/// summary.md of a batch: overall verdict, one row per run (verdict, key metrics, failures,
/// link to its report.html).
std::string batch_summary_md(const std::vector<SummaryRow>& rows);

}  // namespace skelarm::report
