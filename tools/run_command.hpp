#pragma once
/// @file `skelarm run`, `rerun`, `batch`, `export`, `export-config`: load → simulate → write the
/// run's folder atomically.

#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/sim/simulate.hpp"
#include "engine/sim/state_log.hpp"
#include "render/canvas.hpp"
#include "report/junit.hpp"

namespace skelarm::cli {

/// A run stopped by SIGINT or SIGTERM (exit code 128 + the signal: 130, 143); nothing of it is
/// left on disk and any previous output stays as it was.
class Interrupted : public std::runtime_error {
 public:
  /// `sig` is the signal received.
  explicit Interrupted(int sig);
  /// The signal received (SIGINT, SIGTERM).
  int signal() const noexcept { return signal_; }

 private:
  int signal_;
};

/// The SIGINT/SIGTERM received since install_interrupt_handlers, or 0.
int interrupt_signal() noexcept;

/// Throws Interrupted when a signal was received: called at every stage boundary and from the
/// progress callbacks of the simulation and the frame loop.
void throw_if_interrupted();

/// The built-in default scenario (scenarios/reach.toml, compiled in).
std::string_view default_scenario_text();

/// A scenario with where it came from (for messages and relative task files).
struct LoadedScenario {
  Scenario scenario;
  std::filesystem::path directory;  ///< folder relative task files are resolved against
  std::string source;               ///< file name for messages
  /// The log carries no scenario ([extra.source_config]): only its arm and channels are known
  /// (render and report a bare recording); `scenario` then holds the defaults and the name.
  bool log_only{false};
};

/// The resolved scenario as it is written out (scenario.toml, [extra.source_config]): a relative
/// recording path made absolute, so the copy runs from wherever it is.
Scenario portable_scenario(const LoadedScenario& loaded);

/// Load SCENARIO (or the built-in default when empty) and apply the overrides.
LoadedScenario load_for_run(const std::optional<std::filesystem::path>& file,
                            const io::ScenarioOverrides& overrides);

/// The scenario embedded in a log ([extra.source_config]); throws UsageError when there is none.
/// With `allow_log_only`, a log without one but with its arm ([skeleton]) gives a log_only
/// LoadedScenario instead.
LoadedScenario scenario_from_log(const StateLog& log, const std::filesystem::path& log_file,
                                 bool allow_log_only = false);

/// Command-line choices about the products.
struct ProductOptions {
  bool render{true};                        ///< frames, path.png, plots/
  bool report{true};                        ///< metrics.json, junit.xml, report.html
  std::optional<double> fps;                ///< overrides [render].fps
  std::optional<std::pair<int, int>> size;  ///< overrides [render].size
  std::optional<bool> frames;               ///< overrides [render].frames
  render::Backend backend{render::Backend::automatic};
  std::optional<std::filesystem::path> video;
  std::vector<std::string> thresholds;  ///< "metric<=value" from the command line
  /// --baseline: replaces [report.baseline].file (an absolute path)
  std::optional<std::filesystem::path> baseline;
  std::vector<std::string> max_regression;  ///< --max-regression SPECs, applied in order
  int encoder_threads{0};  ///< PNG encoder threads; 0 = one per core (a batch sets its share)
  bool quiet{false};
  bool verbose{false};  ///< --verbose: print the render's per-image split on stderr
  std::string progress_label;
  /// Where report.html finds path.png, plots/ and frames/ when this call does not render them
  /// (`report LOG` into a folder rendered earlier); empty = the output folder itself.
  std::filesystem::path images_dir;
};

struct RunOptions {
  std::filesystem::path out;   ///< the run's own folder
  bool quiet{false};           ///< no progress on stderr
  ProductOptions products;     ///< pictures and report
  double load_seconds{0.0};    ///< time spent loading the scenario (s), for the report
  std::string progress_label;  ///< prefix of the progress line
  /// Append summary.md to $GITHUB_STEP_SUMMARY when set (a batch appends its own instead).
  bool step_summary{true};
};

/// What a finished run reports.
struct RunOutcome {
  RunStatus status{RunStatus::ok};
  std::string summary;             ///< one line: frames, final error, wall time
  int exit_code{0};                ///< 0 ok, 1 diverged or a threshold failed
  bool passed{true};               ///< every threshold passed (and not diverged)
  nlohmann::ordered_json metrics;  ///< the metrics.json document (null without a report)
  std::filesystem::path run_dir;   ///< the folder written
  std::filesystem::path log_file;  ///< the run's log (run_dir/run.sklog.npz, or the one reported)
  bool has_junit{false};           ///< a report was written: `junit` holds its suite
  report::JunitSuite junit;        ///< junit.xml's suite (a batch combines them)
};

/// Append `text` to the file named by $GITHUB_STEP_SUMMARY when that variable is set and not
/// empty (never truncating it); a file that cannot be opened is a warning on stderr.
void append_step_summary(const std::string& text);

/// The --json line of a run: {verdict ("passed" | "failed" | "diverged" | "pinned"), run_dir,
/// files{metrics, report, junit, summary, log} (null for a file not written), metrics{key
/// metrics}, failures[{check, value, bound, message}]}.
nlohmann::ordered_json run_json(const RunOutcome& r);

/// `j` as one line on stdout (compact), flushed.
void print_json_line(const nlohmann::ordered_json& j);

/// Simulate and write run.sklog.npz and scenario.toml into `options.out`, through a temporary
/// folder beside it that is renamed into place (a failed or interrupted run leaves nothing).
RunOutcome run_and_write(const LoadedScenario& loaded, const RunOptions& options);

/// Render and/or report a saved log into `out` (created when missing; the products replace
/// earlier ones of the same name, other files stay). Staged like run_and_write.
RunOutcome products_for_log(const std::filesystem::path& log_file, const std::filesystem::path& out,
                            const ProductOptions& products);

/// build_run of a loaded scenario, reading the recording a tracking task names (relative to the
/// scenario's folder). The notes of its conversion (start angles clamped into their limits)
/// go to `warnings` when given.
BuiltRun build_loaded(const LoadedScenario& loaded, std::vector<std::string>* warnings = nullptr);

/// The log of one simulated scenario with its metadata ([extra.source_config], [extra.run],
/// [extra.provenance]) filled in. The run it built and simulated is moved into `built` when
/// given (its reference and IK health serve the report; its controller has run).
StateLog simulate_with_metadata(const LoadedScenario& loaded, const RunOptions& options,
                                RunStatus* status, std::string* reason,
                                std::optional<BuiltRun>* built = nullptr);

/// Install SIGINT/SIGTERM handlers that make the next progress callback or stage boundary abort
/// the run (throw_if_interrupted).
void install_interrupt_handlers();

}  // namespace skelarm::cli
