#pragma once
/// @file The batch comparison: index.html (one sortable row per run, best value of each metric
/// among the runs of the same scenario marked, a thumbnail of and a link to each run's
/// report.html, the thresholds it failed) and summary.json.

#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <vector>

namespace skelarm::report {

/// One run of a batch.
struct BatchRow {
  std::string name;        ///< the run's name (its output folder)
  std::string scenario;    ///< scenario name
  std::string controller;  ///< e.g. "computed_torque"
  bool passed{false};      ///< all thresholds passed and the run did not diverge
  bool diverged{false};
  std::filesystem::path report;    ///< the run's report.html relative to the index page
  nlohmann::ordered_json metrics;  ///< the run's metrics.json document (null when it has none)
  std::vector<std::uint8_t> thumbnail_png{};  ///< a small path picture (PNG); empty = none
  std::filesystem::path compare{};  ///< its scenario's compare.html relative to the index; or empty
};

/// A metric compared across runs; lower is better for all of them.
struct BatchColumn {
  std::string_view path;   ///< dotted metric path in metrics.json
  std::string_view label;  ///< column heading
  std::string_view unit;   ///< SI unit shown in the heading
  std::string_view group;  ///< heading of the column group it belongs to
};

/// The compared metrics in column order: endpoint.final_error, endpoint_error.rms_norm,
/// joint_error.rms_norm, torque.peak_abs, torque.integral_squared, endpoint.settle_time,
/// mpc.solve_time_mean.
const std::vector<BatchColumn>& batch_columns();

/// For each column, the indices of the rows holding the lowest value among the rows of their
/// scenario (all of them on a tie): runs of different scenarios are never ranked against each
/// other. A scenario with fewer than two numeric values in a column has no best there: one run
/// is not a comparison.
std::vector<std::vector<std::size_t>> best_rows(const std::vector<BatchRow>& rows);

/// The files a batch folder holds beside its runs' folders: index.html, summary.json, junit.xml
/// and summary.md.
const std::vector<std::string_view>& batch_product_names();

/// Whether a run folder called `name` would be taken for one of batch_product_names() (compared
/// without regard to case, as on a case-insensitive file system).
bool is_batch_product_name(std::string_view name);

/// summary.json: schema_version 1, a context block (program, version, git revision, build type
/// of the first run that has one), counts, "passed" (every run passed), one entry per run with
/// its headline metrics (exact values; null when unavailable) and the names of its failed
/// thresholds, and for each metric the names of the runs with the best value within their
/// scenario.
nlohmann::ordered_json batch_summary(const std::vector<BatchRow>& rows);

/// index.html: self-contained like report.html; the table sorts by a click on a heading
/// (numbers numerically, missing values last in both directions).
std::string batch_index_html(const std::vector<BatchRow>& rows,
                             std::string_view title = "skelarm batch");

}  // namespace skelarm::report
