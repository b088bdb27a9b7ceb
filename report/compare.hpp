#pragma once
/// @file Comparing runs of one task (`skelarm compare`, and batch per scenario): the check that
/// the runs share the arm and the reference, compare.json (every catalogued metric side by side,
/// the best per metric by the catalogue's direction) and compare.html. No GL, no files read.

#include <Eigen/Core>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/model/arm_model.hpp"

namespace skelarm::report {

/// What makes two runs "the same task": the plant and the reference the controllers tracked.
struct TaskSignature {
  ArmModel arm{default_two_link_arm()};  ///< the plant (the log's arm)
  std::vector<double> time{};            ///< s, the log's sample times
  /// p_r at each log sample (m); empty when the task has no task-space reference.
  std::vector<Eigen::Vector2d> task_reference{};
  /// q_ref at each log sample (rad), row k = sample k; empty (0 rows) without a q_ref channel.
  Eigen::MatrixXd joint_reference{};
};

/// Relative tolerance of "the same" value in a task signature: parameters read from the same
/// file are equal, references computed the same way agree to rounding (1e-9, as documented).
inline constexpr double kSameTaskTolerance = 1e-9;

/// The first difference between two tasks, e.g. "link 2 length 0.5 vs 0.45", "1001 log samples
/// vs 2001", "reference p_r at t = 0.5 s: (0.3, 0.2) vs (0.31, 0.2)"; nullopt when they agree
/// (arm exactly as read, times and references within kSameTaskTolerance). The task reference is
/// compared when either run has one, else the joint reference.
std::optional<std::string> task_difference(const TaskSignature& a, const TaskSignature& b);

/// The program, version, git_revision and build_type of a metrics document's context block
/// (null where one is missing), or an empty object when the document has no context: the
/// context of a page (compare.json, the batch's summary.json) made of several runs.
nlohmann::ordered_json program_context(const nlohmann::ordered_json& metrics);

/// One run of a comparison.
struct CompareRun {
  std::string label{};               ///< unique; table heading and legend text
  std::filesystem::path dir{};       ///< the run folder as given
  nlohmann::ordered_json metrics{};  ///< its metrics.json document
  /// Its report.html relative to the comparison's folder; empty = no link.
  std::filesystem::path report{};
};

/// Whether a run passed: its metrics.json says "passed": true.
bool run_passed(const CompareRun& run);

/// For each metric of the catalogue (in catalogue order), the indices of the runs holding its
/// best value by the catalogue's direction (all of them on a tie). Empty for a metric without a
/// direction or with fewer than two runs having a value.
std::vector<std::vector<std::size_t>> best_runs(const std::vector<CompareRun>& runs);

/// compare.json: schema_version 1, context (of the first run that has one), "passed" (every run
/// passed), runs [{label, dir, scenario, controller, passed}], metrics [{path, unit, direction
/// ("lower", "higher" or null), values {label: value as in its metrics.json, null when
/// unavailable}, best [labels]}] for every catalogued metric, and best {path: [labels]} for the
/// ranked ones.
nlohmann::ordered_json compare_json(const std::vector<CompareRun>& runs);

/// One overlay plot for compare.html: its caption and the PNG file's bytes.
struct ComparePlot {
  std::string caption{};            ///< shown under the picture
  std::vector<std::uint8_t> png{};  ///< embedded as a data: URI; empty = left out
  std::filesystem::path file{};     ///< relative to the comparison folder, e.g. plots/x.png
};

/// compare.html: self-contained (images embedded, nothing fetched): the runs with links to their
/// reports, the overlay plots, and one table row per catalogued metric with a value, one column
/// per run, the best values bold.
std::string compare_html(const std::vector<CompareRun>& runs, const std::vector<ComparePlot>& plots,
                         std::string_view title = "skelarm compare");

}  // namespace skelarm::report
