#pragma once
/// @file What a run's folder holds besides the log: the pictures (render/) and the report
/// files (report::write_report). Used by run, rerun, batch, render and report, so a saved log
/// gets exactly the products of a fresh run.

#include <filesystem>
#include <functional>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "engine/sim/state_log.hpp"
#include "run_command.hpp"

namespace skelarm::cli {

/// Throws UsageError when a --threshold text is malformed or names an unknown metric.
void check_thresholds_syntax(const std::vector<std::string>& thresholds);

/// What writing the products found.
struct ProductOutcome {
  bool passed{true};                  ///< every threshold passed and the run did not diverge
  std::vector<std::string> failures;  ///< one line per failed threshold
  std::string renderer;               ///< GL_RENDERER etc., empty without rendering
  long frames{0};                     ///< animation frames written
  std::string render_split;  ///< "scene … s, draw … s, read-back … s, encode … CPU-s"
  std::map<std::string, double> wall;  ///< seconds per stage (render, report)
  nlohmann::ordered_json metrics;      ///< the metrics.json document (null without a report)
  report::JunitSuite junit;            ///< junit.xml's suite (empty without a report)
  std::string summary_md;              ///< summary.md as written (empty without a report)
};

/// Throws io::InputError (exit 2) when the baseline the run would gate against (--baseline, else
/// the scenario's [report.baseline]) cannot be read or is no metrics.json, or a --max-regression
/// is given without any baseline (UsageError). Called before any work.
void check_baseline(const LoadedScenario& loaded, const ProductOptions& products);

/// Called by write_products after the pictures and before the report: waits for work done
/// beside the render (a run's log write) and adds its wall time to the stages; may throw.
using AfterRender = std::function<void(std::map<std::string, double>& wall)>;

/// Write the products of `log` into `dir`. `wall` holds the stage times so far (load,
/// simulate); `log_file` names the log in the report; `after_render` (when set) runs between
/// the pictures and the report; `built` (when given) is the run that made `log`, whose
/// reference the report uses instead of building the run again. Throws render::GlUnavailable,
/// std::invalid_argument for a bad threshold, std::runtime_error when a file cannot be written.
ProductOutcome write_products(const LoadedScenario& loaded, const StateLog& log,
                              const std::filesystem::path& dir, const ProductOptions& options,
                              std::map<std::string, double> wall, const std::string& log_file,
                              const AfterRender& after_render = {},
                              const BuiltRun* built = nullptr);

}  // namespace skelarm::cli
