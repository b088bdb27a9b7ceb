#pragma once
/// @file One run → its report files: the facts of a run rebuilt from its scenario and log, the
/// MetricsInput they give, and metrics.json, junit.xml and report.html written from them. The
/// CLI (run, rerun, batch, render, report) and the tests take this one path.

#include <Eigen/Core>
#include <filesystem>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/io/scenario.hpp"
#include "engine/sim/state_log.hpp"
#include "report/baseline.hpp"
#include "report/junit.hpp"
#include "report/metrics.hpp"
#include "report/thresholds.hpp"

namespace skelarm::report {

/// The facts of a run that its pictures and metrics need, rebuilt from its scenario (or, for a
/// bare recording, from the log alone).
struct RunFacts {
  ArmModel arm;                                 ///< the log's arm, else the scenario's plant
  std::shared_ptr<const TaskReference> task{};  ///< null for joint-space tasks and bare logs
  /// p_r at each log frame: the task reference, or FK of the joint reference (of q_ref for a
  /// bare log); empty when there is none.
  std::vector<Eigen::Vector2d> reference{};
  std::optional<TargetSpec> target{};  ///< the active reaching target
  std::vector<TargetSpec> targets{};   ///< every target drawn
  std::vector<double> tau_max{};       ///< N·m per joint; empty = unbounded
  /// Health of the IK conversion; set when a task-space reference was converted by IK.
  std::optional<IkReferenceHealth> ik{};
  std::string controller{};             ///< controller type name; a bare log's producer
  std::string task_name{};              ///< task type name
  std::optional<double> duration{};     ///< s, the scenario's; nullopt for a bare log
  std::optional<double> dt{};           ///< s, the scenario's; nullopt for a bare log
  std::vector<Threshold> thresholds{};  ///< the scenario's [report.thresholds], in file order
  /// Why the joint error ripples, for an IK-converted reference read linearly between samples
  /// farther apart than the simulation step (reference_note_for); empty otherwise.
  std::string reference_note{};
};

/// The sentence explaining the ripple of a linearly interpolated IK reference ("The reference is
/// interpolated linearly between samples reference_dt = 0.02 s apart (the simulation step is
/// 0.001 s): …"), when the task is converted by IK with reference_interpolation = "linear" and
/// reference_dt > dt; empty otherwise.
std::string reference_note_for(const TaskSpec& task, double dt);

/// The facts of `log`, recorded from scenario `s`, which build_run turned into `built`.
/// Throws std::invalid_argument for a tau_max that does not fit the arm.
RunFacts run_facts(const Scenario& s, const BuiltRun& built, const StateLog& log);

/// The facts of a log that carries no scenario: its arm, its producer, FK of its q_ref.
RunFacts log_only_facts(const StateLog& log);

/// The MetricsInput of `log` with `facts`; the run's status comes from the log's [extra.run]
/// (a log without one counts as completed). References `log` and `facts`.
MetricsInput metrics_input(const RunFacts& facts, const StateLog& log, ReportContext context);

/// What write_report needs besides the log and its facts.
struct ReportRequest {
  ReportContext context{};  ///< scenario name and TOML, program, renderer, wall times
  /// Command-line thresholds: each replaces the scenario's on the same metric or is appended.
  std::vector<Threshold> overrides{};
  std::filesystem::path images_dir{};  ///< where report.html finds path.png, plots/, frames/
  std::vector<double> frame_times{};   ///< s, of the frames rendered (see ReportPage)
  double junit_time{0.0};              ///< s, junit.xml's suite time (the simulation's)
  /// The baseline metrics.json to gate against (baseline.hpp); nullopt: no baseline check.
  std::optional<std::filesystem::path> baseline{};
  RegressionMargins margins{};  ///< the allowed regression per metric (with a baseline)
  /// Figures just rendered, in memory (ReportPage::svg_markup): not read back from images_dir.
  std::vector<std::pair<std::string, std::string>> svg_markup{};
};

/// What write_report found.
struct ReportOutcome {
  nlohmann::ordered_json metrics{};     ///< the metrics.json document
  bool passed{true};                    ///< every threshold passed and the run did not diverge
  std::vector<std::string> failures{};  ///< the message of each failed threshold or comparison
  JunitSuite junit{};                   ///< junit.xml's one suite (a batch combines them)
  std::string summary_md{};             ///< summary.md as written
};

/// Compute the metrics of `log`, check the thresholds (the facts' with the overrides) and the
/// baseline, and write metrics.json, junit.xml, report.html and summary.md into `dir` (each
/// atomically). summary.md links the plots found in `request.images_dir`/plots. Throws
/// std::invalid_argument for a bad threshold or input, std::runtime_error when a file cannot be
/// written.
ReportOutcome write_report(const StateLog& log, const RunFacts& facts, const ReportRequest& request,
                           const std::filesystem::path& dir);

}  // namespace skelarm::report
