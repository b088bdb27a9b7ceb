#include "run_command.hpp"

#include <nlopt.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <future>
#include <iostream>
#include <sstream>
#include <stdexcept>
#include <system_error>

#include "cli_values.hpp"
#include "engine/base/cancel.hpp"
#include "engine/base/text.hpp"
#include "engine/io/meta_toml.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/io/run_record.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/io/work_limits.hpp"
#include "engine/model/kinematics.hpp"
#include "products.hpp"
#include "render/scene/frame_sequence.hpp"
#include "report/metric_catalogue.hpp"
#include "report/summary_md.hpp"

namespace skelarm::cli {
namespace fs = std::filesystem;

namespace {

std::atomic<int> g_interrupted{0};

// The first signal asks for a clean stop at the next check. A second one ends the process at
// once (the default action): the way out of a call that never returns, such as a write through
// to a FIFO whose reader stopped reading.
extern "C" void on_signal(int sig) {
  if (g_interrupted.exchange(sig) != 0) {
    std::signal(sig, SIG_DFL);  // both async-signal-safe
    std::raise(sig);
  }
}

MetaValue provenance() {
  MetaValue p;
  p["program"] = "skelarm";
  p["skelarm"] = SKELARM_VERSION;
  p["git_revision"] = SKELARM_GIT_REVISION;
  p["build_type"] = SKELARM_BUILD_TYPE;
  int major = 0, minor = 0, bugfix = 0;
  nlopt_version(&major, &minor, &bugfix);
  p["eigen"] = std::to_string(EIGEN_WORLD_VERSION) + "." + std::to_string(EIGEN_MAJOR_VERSION) +
               "." + std::to_string(EIGEN_MINOR_VERSION);
  p["nlopt"] = std::to_string(major) + "." + std::to_string(minor) + "." + std::to_string(bugfix);
  return p;
}

bool stderr_is_terminal() {
  return ::isatty(STDERR_FILENO) == 1;
}

}  // namespace

Interrupted::Interrupted(int sig)
    : std::runtime_error(std::string("interrupted by ") +
                         (sig == SIGINT    ? "SIGINT"
                          : sig == SIGTERM ? "SIGTERM"
                                           : "a signal") +
                         ": the unfinished output was removed"),
      signal_(sig) {}

int interrupt_signal() noexcept {
  return g_interrupted.load();
}

void throw_if_interrupted() {
  if (const int sig = g_interrupted.load()) throw Interrupted(sig);
}

void install_interrupt_handlers() {
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  // Compressing a long run's log takes seconds: a signal abandons it too.
  io::set_log_write_cancel_check([] { return interrupt_signal() != 0; });
  // So does the task → joint conversion of a long reference (before the simulation starts).
  set_cancel_check(&throw_if_interrupted);
}

// The resolved scenario as it is written out (scenario.toml, [extra.source_config]): a relative
// recording path made absolute, so the copy runs from wherever it is.
Scenario portable_scenario(const LoadedScenario& loaded) {
  Scenario s = loaded.scenario;
  io::make_task_file_absolute(
      s, loaded.directory.empty() ? fs::current_path() : fs::absolute(loaded.directory));
  return s;
}

namespace {

/// The loader checks only a threshold's syntax; its metric is checked right after load,
/// located at its value (until report::check_threshold_metrics takes this over).
}  // namespace

LoadedScenario load_for_run(const std::optional<fs::path>& file,
                            const io::ScenarioOverrides& overrides) {
  LoadedScenario l;
  if (file) {
    l.scenario = io::load_scenario(*file);
    l.directory = file->parent_path();
    l.source = file->string();
  } else {
    l.scenario = io::parse_scenario(default_scenario_text(), "reach.toml");
    l.source = "built-in reach.toml";
  }
  l.scenario = io::apply_overrides(std::move(l.scenario), overrides);
  report::check_threshold_metrics(l.scenario, l.source);
  return l;
}

LoadedScenario scenario_from_log(const StateLog& log, const fs::path& log_file,
                                 bool allow_log_only) {
  const MetaValue* config = log.extra.find("source_config");
  const bool has_config = config && config->is_table() && !config->table().empty();
  LoadedScenario l;
  l.directory = log_file.parent_path();
  if (has_config) {
    l.source = log_file.string() + " [extra.source_config]";
    l.scenario = io::parse_scenario(io::meta_to_toml(*config), l.source, l.directory);
    report::check_threshold_metrics(l.scenario, l.source);
  } else if (allow_log_only && log.arm) {
    l.source = log_file.string();
    l.log_only = true;
  } else {
    throw UsageError(log_file.string() + ": the log has no [extra.source_config] scenario" +
                     (allow_log_only ? " and no [skeleton] arm" : ""));
  }
  // The name: the folder of a run.sklog.npz, else the log file's stem.
  std::string stem = log_file.filename().string();
  for (const char* ext : {".sklog.npz", ".npz"})
    if (stem.size() > std::string(ext).size() && stem.ends_with(ext)) {
      stem.resize(stem.size() - std::string(ext).size());
      break;
    }
  const std::string folder = fs::absolute(log_file).parent_path().filename().string();
  l.scenario.name = stem == "run" && !folder.empty() ? folder : stem;
  return l;
}

BuiltRun build_loaded(const LoadedScenario& loaded, std::vector<std::string>* warnings) {
  const Scenario& s = loaded.scenario;
  std::optional<StateLog> recording;
  if (recording_file(s.task)) {
    recording = io::read_state_log(io::resolve_task_file(s, loaded.directory));
    check_recording(s, *recording);
  }
  const RunSpec spec = to_run_spec(s, warnings);
  return build_run(spec, recording ? &*recording : nullptr);
}

StateLog simulate_with_metadata(const LoadedScenario& loaded, const RunOptions& options,
                                RunStatus* status, std::string* reason,
                                std::optional<BuiltRun>* built_out) {
  std::vector<std::string> warnings;
  BuiltRun built = build_loaded(loaded, &warnings);
  for (const std::string& w : warnings)
    std::cerr << "skelarm: warning: " << w << '\n';

  const bool show = !options.quiet && stderr_is_terminal();
  const auto start = std::chrono::steady_clock::now();
  double shown = 0.0;  // when the progress line was last written (s since start)
  built.options.progress = [&](long k, long steps) {
    throw_if_interrupted();
    if (!show) return;
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    if (elapsed < 0.5 && k < steps) return;          // short runs stay quiet
    if (elapsed - shown < 0.1 && k < steps) return;  // ten lines a second at most
    shown = elapsed;
    std::fprintf(stderr, "\r%s%5.1f %%  (%ld/%ld steps, %.1f s)", options.progress_label.c_str(),
                 100.0 * static_cast<double>(k) / static_cast<double>(steps), k, steps, elapsed);
    if (k == steps) std::fputc('\n', stderr);
  };
  ControlledRun run =
      simulate_controlled(built.plant, built.initial, *built.controller, built.options);
  *status = run.status;
  *reason = run.reason;

  StateLog& log = run.log;
  log.extra["source_config"] =
      io::meta_from_toml(io::save_scenario(portable_scenario(loaded)), "scenario");
  log.extra["run"] = io::to_meta(io::run_record(built, run));
  log.extra["provenance"] = provenance();
  if (built_out) built_out->emplace(std::move(built));
  return std::move(log);
}

namespace {

// Run write_products inside the staging folder, turning its failures into CLI errors.
ProductOutcome staged_products(const LoadedScenario& loaded, const StateLog& log,
                               const fs::path& dir, const ProductOptions& products,
                               std::map<std::string, double> wall, const std::string& log_file,
                               const AfterRender& after_render = {},
                               const BuiltRun* built = nullptr) {
  try {
    return write_products(loaded, log, dir, products, std::move(wall), log_file, after_render,
                          built);
  } catch (const render::GlUnavailable& e) {
    throw OutputError(std::string(e.what()) + " (--no-render skips the pictures)");
  } catch (const std::invalid_argument&) {
    throw;
  } catch (const io::InputError&) {  // bad input found late, e.g. a malformed [extra.run]
    throw;
  } catch (const Interrupted&) {
    throw;
  } catch (const std::runtime_error& e) {  // a file, ffmpeg, GL: the output could not be written
    throw_if_interrupted();                // e.g. ffmpeg stopped by the same Ctrl-C
    throw OutputError(e.what());
  }  // anything else (bad_alloc, a logic_error) is an internal error: exit 4
}

// " (N thresholds FAILED)" and one line per failure; empty when no threshold failed (a run
// that fails only by diverging says so by its "DIVERGED" note alone).
std::string failed_thresholds_text(const ProductOutcome& p) {
  if (p.failures.empty()) return {};
  std::string text = " (" + std::to_string(p.failures.size()) + " threshold" +
                     (p.failures.size() == 1 ? "" : "s") + " FAILED)";
  for (const std::string& f : p.failures)
    text += "\n  FAILED " + f;
  return text;
}

// " (PINNED: reason)" when the report found the run pinned at its stops; empty otherwise.
std::string pinned_text(const ProductOutcome& p) {
  if (!p.metrics.is_object() || p.metrics["run"]["status"] != "pinned") return {};
  return " (PINNED: " + p.metrics["run"]["reason"].get<std::string>() + ")";
}

// The report's junit suite, for a batch's combined junit.xml.
void keep_report(const ProductOutcome& p, RunOutcome& outcome) {
  outcome.has_junit = !p.summary_md.empty();
  outcome.junit = p.junit;
}

}  // namespace

void append_step_summary(const std::string& text) {
  const char* file = std::getenv("GITHUB_STEP_SUMMARY");
  if (file == nullptr || *file == '\0' || text.empty()) return;
  std::ofstream out(file, std::ios::binary | std::ios::app);
  out << text << '\n';
  if (!out)
    std::cerr << "skelarm: warning: cannot append the summary to $GITHUB_STEP_SUMMARY (" << file
              << ")\n";
}

nlohmann::ordered_json run_json(const RunOutcome& r) {
  using json = nlohmann::ordered_json;
  const bool report = r.metrics.is_object();
  std::string verdict = r.exit_code == 0 ? "passed" : "failed";
  if (r.status == RunStatus::diverged) verdict = "diverged";
  if (report) verdict = report::run_verdict(r.metrics);
  const auto file = [&](const char* name) {
    return report ? json((r.run_dir / name).string()) : json(nullptr);
  };
  json metrics = json::object(), failures = json::array();
  if (report) {
    for (std::string_view path : report::key_metric_paths()) {
      std::string pointer = "/" + std::string(path);
      std::replace(pointer.begin(), pointer.end(), '.', '/');
      const json::json_pointer at(pointer);
      metrics[std::string(path)] = r.metrics.contains(at) ? r.metrics.at(at) : json(nullptr);
    }
    for (const report::Failure& f : report::run_failures(r.metrics))
      failures.push_back(
          {{"check", f.check}, {"value", f.value}, {"bound", f.bound}, {"message", f.message}});
  }
  return {{"verdict", verdict},
          {"run_dir", r.run_dir.string()},
          {"files",
           {{"metrics", file("metrics.json")},
            {"report", file("report.html")},
            {"junit", file("junit.xml")},
            {"summary", file("summary.md")},
            {"log", r.log_file.empty() ? json(nullptr) : json(r.log_file.string())}}},
          {"metrics", metrics},
          {"failures", failures}};
}

void print_json_line(const nlohmann::ordered_json& j) {
  std::cout << j.dump() << '\n';
  std::cout.flush();
}

namespace {

// run.sklog.npz and scenario.toml into `dir`; returns the wall time it took. Throws OutputError
// (naming `out`) when they cannot be written.
double write_run_files(const LoadedScenario& loaded, const StateLog& log, const fs::path& dir,
                       const fs::path& out) {
  const auto start = std::chrono::steady_clock::now();
  try {
    io::write_state_log(log, dir / "run.sklog.npz");
    io::save_scenario(portable_scenario(loaded), dir / "scenario.toml");
  } catch (const std::bad_alloc&) {
    throw;  // out of memory is no output error: exit 4, "internal error"
  } catch (const std::exception& e) {
    throw OutputError(out.string() + ": cannot write the run's files: " + e.what());
  }
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

RunOutcome run_and_write(const LoadedScenario& loaded, const RunOptions& options) {
  check_baseline(loaded, options.products);  // a bad baseline: exit 2, nothing made
  // The output is checked (and its staging folder made) before any work.
  io::StagedFolder staging(options.out, io::FolderKind::run);
  const auto start = std::chrono::steady_clock::now();
  RunOutcome outcome;
  std::string reason;
  std::optional<BuiltRun> built;
  StateLog log = simulate_with_metadata(loaded, options, &outcome.status, &reason, &built);
  throw_if_interrupted();
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();

  // The log and scenario.toml are written on a thread of their own while the pictures are
  // drawn; write_products waits for it before the report (which records its wall time). The
  // future joins the thread on every way out, before the staging folder is removed. Without
  // pictures there is nothing to overlap: the log is written first, as it always was.
  std::future<double> log_written;
  double log_wall = 0.0;
  if (options.products.render)
    log_written = std::async(std::launch::async, [&] {
      return write_run_files(loaded, log, staging.path(), options.out);
    });
  else
    log_wall = write_run_files(loaded, log, staging.path(), options.out);
  ProductOptions products = options.products;
  products.quiet = options.quiet;
  products.progress_label = options.progress_label;
  const ProductOutcome p = staged_products(
      loaded, log, staging.path(), products, {{"load", options.load_seconds}, {"simulate", wall}},
      "run.sklog.npz",
      [&](std::map<std::string, double>& stages) {
        stages["log"] = log_written.valid() ? log_written.get() : log_wall;
      },
      built ? &*built : nullptr);
  throw_if_interrupted();  // the last moment a signal keeps the previous folder
  staging.commit();

  std::ostringstream os;
  os << loaded.scenario.name << ": " << log.frames() << " log samples";
  if (const int tip = log.find("tip"); tip >= 0 && log.frames() > 0) {
    if (const auto target = active_target(loaded.scenario)) {
      const double err = (Eigen::Vector2d(log.at(tip, log.frames() - 1)) - target->pos).norm();
      char buf[64];
      std::snprintf(buf, sizeof buf, ", final endpoint error %.3g m", err);
      os << buf;
    }
  }
  char wall_text[64];
  std::snprintf(wall_text, sizeof wall_text, ", simulated in %.1f ms", wall * 1e3);
  os << wall_text;
  if (p.wall.count("render")) {
    if (p.frames > 0)
      std::snprintf(wall_text, sizeof wall_text, ", %ld frames + plots rendered in %.2f s",
                    p.frames, p.wall.at("render"));
    else
      std::snprintf(wall_text, sizeof wall_text, ", plots rendered in %.2f s", p.wall.at("render"));
    os << wall_text;
  }
  os << " -> " << options.out.string();
  if (outcome.status == RunStatus::diverged) {
    os << " (DIVERGED: " << reason << ")";
    outcome.exit_code = 1;
  }
  os << pinned_text(p);
  if (!p.passed) {
    os << failed_thresholds_text(p);  // a diverged run fails without a failed threshold
    outcome.exit_code = 1;
  }
  outcome.summary = os.str();
  outcome.metrics = p.metrics;
  outcome.passed = p.passed;
  outcome.run_dir = options.out;
  outcome.log_file = options.out / "run.sklog.npz";
  keep_report(p, outcome);
  if (options.step_summary) append_step_summary(p.summary_md);
  return outcome;
}

namespace {

/// The frames `render LOG` would draw (from the log's times, which a hostile log can make span
/// centuries) are within the work limits; checked before any folder is made.
void check_log_frames(const StateLog& log, const LoadedScenario& loaded, const fs::path& log_file,
                      const ProductOptions& products) {
  if (!products.render || !products.frames.value_or(loaded.scenario.render.frames)) return;
  const double fps = products.fps.value_or(loaded.scenario.render.fps);
  if (const std::optional<std::string> why =
          io::log_frames_problem(render::planned_frame_count(log.time(), fps), fps))
    throw io::InputError(log_file.string(), 0, 0, "", *why);
}

}  // namespace

RunOutcome products_for_log(const fs::path& log_file, const fs::path& out,
                            const ProductOptions& products) {
  const auto start = std::chrono::steady_clock::now();
  const StateLog log = io::read_state_log(log_file);
  const LoadedScenario loaded = scenario_from_log(log, log_file, true);
  const std::optional<io::RunRecord> run = io::read_run_record(log.extra, log_file.string());
  check_baseline(loaded, products);
  if (loaded.log_only && !products.quiet)
    std::cerr << "skelarm: " << log_file.string()
              << ": no embedded scenario: drawing and measuring the logged arm and channels only "
                 "(no task reference, target or thresholds)\n";
  check_log_frames(log, loaded, log_file, products);
  const double load =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  io::StagedFolder staging(out, io::FolderKind::run, io::CommitMode::merge);
  ProductOptions options = products;
  options.images_dir = out;
  const ProductOutcome p =
      staged_products(loaded, log, staging.path(), options, {{"load", load}}, log_file.string());
  throw_if_interrupted();
  staging.commit_into();

  RunOutcome outcome;
  std::ostringstream os;
  os << log_file.string() << ":";
  if (products.render)
    os << " " << p.frames << " frames, path.png and plots in "
       << format_number(std::round(p.wall.at("render") * 1000) / 1000) << " s (" << p.render_split
       << ")";
  if (products.report)
    os << (products.render ? ", " : " ") << "metrics.json, junit.xml, report.html";
  os << " -> " << out.string();
  if (run && run->diverged()) {
    os << " (the run DIVERGED)";
    outcome.status = RunStatus::diverged;
    if (products.report) outcome.exit_code = 1;
  }
  if (products.report) os << pinned_text(p);
  if (products.report && !p.passed) {
    os << failed_thresholds_text(p);
    outcome.exit_code = 1;
  }
  outcome.summary = os.str();
  outcome.metrics = p.metrics;
  outcome.passed = !products.report || p.passed;
  outcome.run_dir = out;
  outcome.log_file = log_file;
  keep_report(p, outcome);
  append_step_summary(p.summary_md);
  return outcome;
}

}  // namespace skelarm::cli
