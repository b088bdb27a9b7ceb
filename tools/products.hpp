#pragma once
/// @file What a run's folder holds besides the log: the pictures (render/) and the report
/// files (report/): metrics.json, junit.xml, report.html. Used by run, rerun, batch, render and
/// report, so a saved log gets exactly the products of a fresh run.

#include <Eigen/Core>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/plan/conversion.hpp"
#include "engine/plan/reference.hpp"
#include "engine/io/scenario.hpp"
#include "engine/sim/state_log.hpp"
#include "render/render_run.hpp"
#include "run_command.hpp"

namespace skelarm::cli {

/// The facts of a run that pictures and metrics need, rebuilt from its scenario: the task
/// reference, targets, torque bound and IK health.
struct RunFacts {
  ArmModel arm;
  std::shared_ptr<const TaskReference> task;  ///< null for joint-space tasks
  std::vector<Eigen::Vector2d> reference;     ///< p_r at each log frame (FK of q_ref for joint tasks)
  std::optional<TargetSpec> target;           ///< the active reaching target
  std::vector<TargetSpec> targets;            ///< every target drawn
  std::vector<double> tau_max;                ///< per joint, empty = unbounded
  IkReferenceHealth ik;
};

/// Rebuild the facts for `log`, which was recorded from `loaded`. Throws std::invalid_argument.
RunFacts run_facts(const LoadedScenario& loaded, const StateLog& log);

/// Throws UsageError when a --threshold text is malformed or names an unknown metric.
void check_thresholds_syntax(const std::vector<std::string>& thresholds);

/// What writing the products found.
struct ProductOutcome {
  bool passed{true};                  ///< every threshold passed and the run did not diverge
  std::vector<std::string> failures;  ///< one line per failed threshold
  std::string renderer;               ///< GL_RENDERER etc., empty without rendering
  long frames{0};                     ///< animation frames written
  std::string render_split;           ///< "scene … s, draw … s, read-back … s, encode … CPU-s"
  std::map<std::string, double> wall; ///< seconds per stage (render, report)
  nlohmann::ordered_json metrics;     ///< the metrics.json document (null without a report)
};

/// Write the products of `log` into `dir`. `wall` holds the stage times so far (load,
/// simulate); `log_file` names the log in the report. Throws render::GlUnavailable,
/// std::invalid_argument for a bad threshold, std::runtime_error when a file cannot be written.
ProductOutcome write_products(const LoadedScenario& loaded, const StateLog& log,
                              const std::filesystem::path& dir, const ProductOptions& options,
                              std::map<std::string, double> wall, const std::string& log_file);

}  // namespace skelarm::cli
