#pragma once
/// @file The products of a merged sweep, written into its batch folder: summary.json (the
/// sweep's axes and, per run, its values, verdict, folder and catalogued metrics — nothing that
/// depends on when or where a run ran, so that merging the shards of a sweep gives the same
/// bytes as the sweep run whole), one junit.xml (a test suite per run), summary.md and
/// index.html. Runs are added one at a time in index order; only a compact table is kept.

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "report/batch.hpp"

namespace skelarm::report {

/// One run added to a sweep summary.
struct SweepRunResult {
  std::size_t index{0};
  std::string name;
  nlohmann::ordered_json values;  ///< key path -> value
  std::filesystem::path folder;   ///< relative to the summary's folder
  int exit_code{0};
  bool passed{false};
};

/// Collects the runs of one sweep and writes its products.
class SweepSummary {
 public:
  /// `header`: scenario, sweep_id, mode, samples, seed, axes (as in a shard manifest);
  /// `runs_total`: the expanded run count.
  SweepSummary(nlohmann::ordered_json header, std::size_t runs_total);

  /// Add a run and its metrics.json document (read for this call only).
  void add(const SweepRunResult& run, const nlohmann::ordered_json& metrics);
  /// Record a run that is not there ("NAME (index I)").
  void add_missing(std::string description);

  /// summary.json's text.
  std::string summary_json() const;
  /// junit.xml's text.
  std::string junit_xml() const;
  /// summary.md's text.
  std::string summary_md() const;
  /// index.html's text.
  std::string index_html() const;

  /// Write the four files into `folder` (each atomically).
  void write(const std::filesystem::path& folder) const;

  /// Runs added, passed, diverged.
  std::size_t merged() const { return rows_.size(); }
  std::size_t passed() const;
  std::size_t missing() const { return missing_.size(); }

 private:
  struct Failure {
    std::string metric, op, bound, value;
  };
  nlohmann::ordered_json header_;
  std::size_t runs_total_{0};
  std::vector<std::string> run_json_;  // one line of summary.json per run
  std::vector<std::string> suites_;    // one <testsuite> per run
  std::size_t tests_{0}, failures_{0};
  std::vector<BatchRow> rows_;           // index.html rows (headline metrics only)
  std::vector<std::string> value_text_;  // "kp=100, kd=20" per row
  std::vector<std::vector<Failure>> failures_of_;
  std::vector<std::string> missing_;
  std::vector<nlohmann::ordered_json> values_;       // each row's swept values
  std::vector<nlohmann::ordered_json> thresholded_;  // each row's thresholded metric -> value
  nlohmann::ordered_json bounds_ = nlohmann::ordered_json::object();  // metric -> {op, bound}

  std::string plots_html() const;
};

/// The catalogued metrics a sweep summary keeps per run: every catalogue path except the ones
/// measured in wall-clock time (mpc.solve_time_*), which differ between machines.
const std::vector<std::string>& sweep_summary_metrics();

}  // namespace skelarm::report
