#include "run_subcommands.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <mutex>
#include <optional>
#include <set>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "batch_schedule.hpp"
#include "batch_thumbnail.hpp"
#include "cli_validators.hpp"
#include "cli_values.hpp"
#include "compare_command.hpp"
#include "engine/base/text.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/input_error.hpp"
#include "engine/io/log_export.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/io/work_limits.hpp"
#include "exit_codes.hpp"
#include "merge_command.hpp"
#include "products.hpp"
#include "render/render_run.hpp"
#include "report/batch.hpp"
#include "report/junit.hpp"
#include "report/summary_md.hpp"
#include "run_command.hpp"
#include "run_pool.hpp"
#include "sweep_command.hpp"

namespace skelarm::cli {
namespace fs = std::filesystem;

namespace {

// Options about the products shared by run, rerun, batch, render and report.
struct ProductArgs {
  bool no_render{false}, no_frames{false};
  double fps{0.0};
  io::WorkLimits limits{};
  std::string size, backend{"auto"}, video;
  std::vector<std::string> thresholds;
  std::string baseline;                     ///< --baseline OLD/metrics.json
  std::vector<std::string> max_regression;  ///< --max-regression SPEC (repeatable)
  bool json{false};                         ///< --json: one JSON line on stdout
  bool verbose{false};                      ///< --verbose: the per-frame render split
};

struct RunArgs {
  std::string scenario, out, controller, task, initial, pose;
  bool quiet{false};
  ProductArgs products;
};

struct LogArgs {
  std::string log, out, format, file, channels;
  int stride{1};
  bool quiet{false};
  ProductArgs products;
};

struct BatchArgs {
  std::vector<std::string> scenarios, controllers;
  std::string out{"out/batch"};
  int jobs{0};
  bool quiet{false};
  ProductArgs products;
};

std::pair<int, int> parse_size(const std::string& text) {
  int w = 0, h = 0;
  char x = 0, extra = 0;
  if (std::sscanf(text.c_str(), "%d%c%d%c", &w, &x, &h, &extra) != 3 || (x != 'x' && x != 'X') ||
      w < 16 || h < 16 || w > 8192 || h > 8192)
    throw UsageError(
        "--size: expected WIDTHxHEIGHT in pixels (16..8192 each), e.g. 1280x720, got \"" + text +
        "\"");
  return {w, h};
}

ProductOptions products_of(const ProductArgs& a) {
  ProductOptions p;
  p.render = !a.no_render;
  if (a.no_frames) p.frames = false;
  if (a.fps > 0) p.fps = a.fps;
  if (!a.size.empty()) p.size = parse_size(a.size);
  try {
    p.backend = render::parse_backend(a.backend);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--backend: ") + e.what());
  }
  if (!a.video.empty()) {
    if (a.no_render)
      throw UsageError("--video needs the frames: it cannot be combined with --no-render");
    if (!render::video_format_of(a.video))
      throw UsageError(std::string("--video: ") + render::kVideoFormatsText + ", got \"" + a.video +
                       "\"");
    // Relative to the run folder (write_products resolves it there); absolute as given.
    p.video = fs::path(a.video);
  }
  p.thresholds = a.thresholds;
  check_thresholds_syntax(p.thresholds);
  if (!a.baseline.empty()) p.baseline = fs::absolute(a.baseline);
  p.max_regression = a.max_regression;
  p.verbose = a.verbose;
  return p;
}

constexpr double kNoCap = std::numeric_limits<double>::infinity();

/// Whether a command simulates (run, rerun, batch) or only reads a log that exists.
enum class Work { simulate, read_log };

/// Installs the work limits the loader checks: the caps from --max-steps, --max-log-gib,
/// --max-frames and --max-ghosts, and the frames `p` draws. A command that only reads a log
/// plans no steps: the step cap does not apply to the scenario embedded in it (a run made with
/// --max-steps raised can still be rendered and reported); the log-memory cap does, as it bounds
/// the log being read too. Call before
/// loading anything.
void install_work_limits(const ProductArgs& a, const ProductOptions& p, Work work) {
  io::WorkLimits limits = a.limits;
  if (work == Work::read_log) limits.max_steps = kNoCap;
  limits.fps_override = p.fps;
  limits.frames = p.render && (p.frames.value_or(true) || p.video.has_value());
  io::set_work_limits(limits);
}

/// The limits of export and export-config, which plan no work at all.
void install_no_work_limits() {
  io::set_work_limits({.max_steps = kNoCap, .max_frames = kNoCap, .max_log_gib = kNoCap});
}

/// A positive finite number of frames per second; CLI11's PositiveNumber lets nan and inf by.
const CLI::Validator kFramesPerSecond(
    [](std::string& text) -> std::string {
      char* end = nullptr;
      const double v = std::strtod(text.c_str(), &end);
      if (text.empty() || *end != '\0' || !std::isfinite(v) || !(v > 0.0))
        return "expected a positive finite number of frames per second, got \"" + text + "\"";
      return {};
    },
    "");

std::vector<double> parse_pose(const std::string& text) {
  std::vector<double> v;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ',')) {
    try {
      std::size_t used = 0;
      const double x = std::stod(item, &used);
      if (used != item.size()) throw std::invalid_argument(item);
      v.push_back(x);
    } catch (const std::exception&) {
      throw UsageError("--pose: expected comma-separated angles in degrees, got \"" + text + "\"");
    }
  }
  return v;
}

io::ScenarioOverrides overrides_of(const RunArgs& a) {
  io::ScenarioOverrides o;
  if (!a.controller.empty()) o.controller = a.controller;
  if (!a.task.empty()) o.task = a.task;
  if (!a.initial.empty()) o.initial = a.initial;
  if (!a.pose.empty()) o.pose_deg = parse_pose(a.pose);
  return o;
}

int finish(const RunOutcome& r, bool quiet) {
  if (!quiet || r.exit_code != 0) std::cerr << r.summary << '\n';
  return r.exit_code;
}

/// finish, and with --json the outcome as one JSON line on stdout.
int finish(const RunOutcome& r, bool quiet, const ProductArgs& a) {
  const int code = finish(r, quiet);
  if (a.json) print_json_line(run_json(r));
  return code;
}

int run_command(const RunArgs& a) {
  const std::optional<fs::path> file =
      a.scenario.empty() ? std::nullopt : std::optional<fs::path>(a.scenario);
  const auto start = std::chrono::steady_clock::now();
  const ProductOptions products = products_of(a.products);
  install_work_limits(a.products, products, Work::simulate);
  const LoadedScenario loaded = load_for_run(file, overrides_of(a));
  RunOptions o;
  o.out = a.out.empty() ? fs::path("out") / io::safe_component(loaded.scenario.name, "scenario")
                        : fs::path(a.out);
  o.quiet = a.quiet;
  o.products = products;
  o.load_seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  return finish(run_and_write(loaded, o), a.quiet, a.products);
}

StateLog read_log(const std::string& path) {
  return io::read_state_log(path);
}

int rerun_command(const LogArgs& a) {
  const ProductOptions products = products_of(a.products);
  install_work_limits(a.products, products, Work::simulate);
  const StateLog log = read_log(a.log);
  const LoadedScenario loaded = scenario_from_log(log, a.log);
  RunOptions o;
  o.out = a.out.empty()
              ? fs::path("out") / io::safe_component(loaded.scenario.name + "-rerun", "rerun")
              : fs::path(a.out);
  o.quiet = a.quiet;
  o.products = products;
  return finish(run_and_write(loaded, o), a.quiet, a.products);
}

int export_config_command(const LogArgs& a) {
  install_no_work_limits();
  const StateLog log = read_log(a.log);
  const LoadedScenario loaded = scenario_from_log(log, a.log);
  throw_if_interrupted();  // a signal while reading: nothing written
  try {
    io::save_scenario(loaded.scenario, a.file);
  } catch (const std::exception& e) {
    throw OutputError(a.file + ": cannot write the scenario: " + e.what());
  }
  return 0;
}

std::vector<std::string> split_names(const std::string& text) {
  std::vector<std::string> names;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ','))
    if (!item.empty()) names.push_back(item);
  return names;
}

int export_command(const LogArgs& a) {
  install_no_work_limits();
  StateLog log = read_log(a.log);
  if (a.stride != 1 || !a.channels.empty()) {
    try {
      log = decimate(log, a.stride, split_names(a.channels));
    } catch (const std::exception& e) {
      throw UsageError(a.log + ": " + e.what());
    }
  }
  throw_if_interrupted();  // a signal while reading: nothing written
  if (a.format == "sklog") {
    if (a.file.empty() || a.file == "-")
      throw UsageError("export --format sklog needs -o FILE.sklog.npz");
    log.created_at.clear();  // stamped anew: this is a new file
    try {
      io::write_state_log(log, a.file);
    } catch (const std::exception& e) {
      throw OutputError(a.file + ": " + e.what());
    }
    return 0;
  }
  auto write = [&](std::ostream& out) {
    if (a.format == "csv")
      io::export_csv(log, out);
    else
      io::export_json(log, out);
  };
  if (a.file.empty() || a.file == "-") {
    write(std::cout);
    std::cout.flush();
    if (!std::cout) throw OutputError("cannot write to standard output");
    return 0;
  }
  std::ostringstream text;
  write(text);
  throw_if_interrupted();  // a signal while formatting: nothing written
  try {
    io::write_file_atomically(a.file, text.str(), "the export");
  } catch (const std::exception& e) {
    throw OutputError(e.what());
  }
  return 0;
}

// Where `render LOG` / `report LOG` write by default: the folder of a run's own log, else
// out/<log name>/.
fs::path default_products_dir(const std::string& log) {
  const fs::path p(log);
  if (p.filename() == "run.sklog.npz")
    return p.parent_path().empty() ? fs::path(".") : p.parent_path();
  std::string stem = p.filename().string();
  for (const std::string ext : {".sklog.npz", ".npz"})
    if (stem.size() > ext.size() && stem.ends_with(ext)) {
      stem.resize(stem.size() - ext.size());
      break;
    }
  return fs::path("out") / io::safe_component(stem, "log");
}

int render_command(const LogArgs& a) {
  ProductOptions p = products_of(a.products);
  p.render = true;
  p.report = false;
  p.quiet = a.quiet;
  install_work_limits(a.products, p, Work::read_log);
  const fs::path out = a.out.empty() ? default_products_dir(a.log) : fs::path(a.out);
  return finish(products_for_log(a.log, out, p), a.quiet);
}

int report_command(const LogArgs& a) {
  ProductOptions p = products_of(a.products);
  p.render = false;
  p.report = true;
  p.quiet = a.quiet;
  install_work_limits(a.products, p, Work::read_log);
  const fs::path out = a.out.empty() ? default_products_dir(a.log) : fs::path(a.out);
  return finish(products_for_log(a.log, out, p), a.quiet, a.products);
}

// One job of a batch: a scenario file with an optional controller override.
struct BatchJob {
  fs::path scenario;
  std::optional<fs::path> controller;
  std::string folder;
  std::string comparison{};  ///< with --controller: the scenario's comparison folder (its stem)
  std::string label{};       ///< with --controller: the run's label there (the controller's stem)
};

/// One job per scenario, or per scenario and controller file.
std::vector<BatchJob> batch_jobs(const BatchArgs& a) {
  std::vector<BatchJob> jobs;
  for (const std::string& s : a.scenarios) {
    const std::string stem = io::safe_component(fs::path(s).stem().string(), "scenario");
    if (a.controllers.empty()) {
      jobs.push_back({s, std::nullopt, stem});
      continue;
    }
    for (const std::string& c : a.controllers) {
      const std::string controller = io::safe_component(fs::path(c).stem().string(), "controller");
      jobs.push_back({s, fs::path(c), stem + "-" + controller, stem, controller});
    }
  }
  return jobs;
}

/// With --controller each scenario's comparison goes to a folder named by its stem, which no run
/// folder and no batch product may take.
void check_comparison_folders(const std::vector<BatchJob>& jobs, const fs::path& out) {
  for (const BatchJob& j : jobs) {
    if (j.comparison.empty()) continue;
    if (report::is_batch_product_name(j.comparison))
      throw UsageError("batch: the comparison " + j.comparison + " (from " +
                       j.scenario.filename().string() +
                       ") would have the name of the batch's own " + j.comparison +
                       " (rename the scenario file)");
    for (const BatchJob& k : jobs)
      if (k.folder == j.comparison)
        throw UsageError("batch: the run " + k.folder + " and the comparison of " +
                         j.scenario.filename().string() + " would both write " +
                         (out / k.folder).string() + " (rename a scenario or controller file)");
  }
}

/// Every job's scenario, loaded first: a bad input stops the batch before anything runs or is
/// written. Two jobs may not share a folder.
std::vector<LoadedScenario> load_batch(const std::vector<BatchJob>& jobs, const fs::path& out) {
  std::vector<LoadedScenario> loaded;
  for (const BatchJob& j : jobs) {
    io::ScenarioOverrides o;
    o.controller = j.controller;
    loaded.push_back(load_for_run(j.scenario, o));
  }
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (report::is_batch_product_name(jobs[i].folder))
      throw UsageError("batch: the run " + jobs[i].folder + " (from " +
                       jobs[i].scenario.filename().string() +
                       ") would have the name of the batch's own " + jobs[i].folder +
                       " (rename the scenario file)");
  }
  for (std::size_t i = 0; i < jobs.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (jobs[i].folder == jobs[k].folder)
        throw UsageError("batch: two runs would write " + (out / jobs[i].folder).string() +
                         " (give each scenario a distinct file name)");
  check_comparison_folders(jobs, out);
  return loaded;
}

/// What each job of a batch came to: its exit code, its outcome, or the error that stopped it.
struct BatchResults {
  std::vector<int> codes;
  std::vector<RunOutcome> outcomes;
  std::vector<std::string> errors;
};

/// Concurrent jobs: --jobs (default one per core), at most one per job.
unsigned batch_workers(int jobs_option, std::size_t jobs) {
  return pool_workers(jobs_option, jobs, std::thread::hardware_concurrency());
}

/// The order the jobs start in: longest first by their estimated cost with the command line's
/// picture overrides applied.
std::vector<std::size_t> batch_order(const std::vector<LoadedScenario>& loaded,
                                     const ProductOptions& p) {
  std::vector<double> costs;
  for (const LoadedScenario& l : loaded) {
    const RenderSpec& r = l.scenario.render;
    const JobPictures pictures{.render = p.render,
                               .frames = p.frames.value_or(r.frames),
                               .fps = p.fps.value_or(r.fps),
                               .width = p.size ? p.size->first : r.width,
                               .height = p.size ? p.size->second : r.height};
    costs.push_back(estimated_job_cost(l.scenario, pictures));
  }
  return longest_first(costs);
}

/// A batch's --baseline: a metrics.json for every run, or an earlier batch's folder, whose
/// FOLDER/metrics.json is run FOLDER's baseline (a run it lacks has no baseline).
std::optional<fs::path> job_baseline(const std::optional<fs::path>& baseline,
                                     const std::string& folder) {
  std::error_code ec;
  if (!baseline || !fs::is_directory(*baseline, ec)) return baseline;
  const fs::path file = *baseline / folder / "metrics.json";
  if (fs::exists(file, ec)) return file;
  return std::nullopt;
}

/// The jobs, started in `order` by a pool of `workers` threads; results by job index.
BatchResults run_batch(const BatchArgs& a, const std::vector<BatchJob>& jobs,
                       const std::vector<LoadedScenario>& loaded, const ProductOptions& products,
                       const std::vector<std::size_t>& order, unsigned workers) {
  std::atomic<std::size_t> done{0};
  BatchResults res{.codes = std::vector<int>(jobs.size(), 0),
                   .outcomes = std::vector<RunOutcome>(jobs.size()),
                   .errors = std::vector<std::string>(jobs.size())};
  std::mutex print;
  const auto job = [&](std::size_t i) {
    RunOptions o;
    o.out = fs::path(a.out) / jobs[i].folder;
    o.quiet = true;
    o.products = products;
    o.step_summary = false;  // the batch appends its own summary
    o.products.baseline = job_baseline(products.baseline, jobs[i].folder);
    if (products.baseline && !o.products.baseline) o.products.max_regression.clear();
    try {
      const RunOutcome r = run_and_write(loaded[i], o);
      res.codes[i] = r.exit_code;
      res.outcomes[i] = r;
      std::lock_guard lock(print);
      ++done;
      if (!a.quiet || r.exit_code != 0)
        std::cerr << "[" << done << "/" << jobs.size() << "] " << r.summary << '\n';
    } catch (...) {
      const ExitReport failure = exit_report(std::current_exception());
      res.codes[i] = failure.code;
      res.errors[i] = failure.message;
    }
  };
  run_pool(order, workers, job, [] { return interrupt_signal() != 0; });
  return res;
}

/// The comparison page: one row per run, linking to its report (runs that failed to write
/// have no metrics and show as such), as summary.json and index.html.
void write_batch_index(const BatchArgs& a, const std::vector<BatchJob>& jobs,
                       const std::vector<LoadedScenario>& loaded, const BatchResults& res,
                       const std::set<std::string>& compared) {
  std::vector<report::BatchRow> rows;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    report::BatchRow row;
    row.name = jobs[i].folder;
    row.scenario = loaded[i].scenario.name;
    row.controller = to_string(loaded[i].scenario.controller.type());
    row.passed = res.errors[i].empty() && res.outcomes[i].passed && res.codes[i] == 0;
    row.diverged = res.outcomes[i].status == RunStatus::diverged;
    row.report = fs::path(jobs[i].folder) / "report.html";
    row.metrics = res.outcomes[i].metrics;
    row.thumbnail_png = thumbnail_png(fs::path(a.out) / jobs[i].folder / "path.png");
    if (compared.count(jobs[i].comparison))
      row.compare = fs::path(jobs[i].comparison) / "compare.html";
    rows.push_back(std::move(row));
  }
  try {
    io::write_file_atomically(fs::path(a.out) / "summary.json",
                              report::batch_summary(rows).dump(2) + "\n", "summary.json");
    io::write_file_atomically(fs::path(a.out) / "index.html", report::batch_index_html(rows),
                              "index.html");
  } catch (const std::exception& e) {
    throw OutputError(std::string("batch: cannot write the index: ") + e.what());
  }
  if (!a.quiet)
    std::cerr << "batch: " << jobs.size() << " runs compared in "
              << (fs::path(a.out) / "index.html").string() << '\n';
}

/// With --controller: for each scenario, the comparison of its runs that finished with a report
/// (two or more) in out/<scenario stem>/. A comparison that cannot be made is a warning; the
/// runs' own results decide the exit code. Returns the comparison folders written.
std::set<std::string> write_batch_comparisons(const BatchArgs& a, const std::vector<BatchJob>& jobs,
                                              const BatchResults& res,
                                              const ProductOptions& products) {
  std::set<std::string> written;
  if (!products.report) return written;
  for (std::size_t first = 0; first < jobs.size(); ++first) {
    const std::string& name = jobs[first].comparison;
    if (name.empty() || written.count(name)) continue;
    CompareRequest request{
        .out = fs::path(a.out) / name, .backend = products.backend, .plots = products.render};
    for (std::size_t i = first; i < jobs.size(); ++i)
      if (jobs[i].comparison == name && res.errors[i].empty() &&
          res.outcomes[i].metrics.is_object()) {
        request.dirs.push_back(fs::path(a.out) / jobs[i].folder);
        request.labels.push_back(jobs[i].label);
      }
    if (request.dirs.size() < 2) continue;
    try {
      write_comparison(request);
      written.insert(name);
    } catch (const Interrupted&) {
      throw;
    } catch (const std::exception& e) {
      std::cerr << "skelarm: warning: batch: no comparison of " << name << ": " << e.what() << '\n';
    }
  }
  return written;
}

/// The JUnit classname of a batch run: the scenario, with ".controller-file" when the batch
/// was given controller files.
std::string batch_classname(const BatchJob& job, const LoadedScenario& loaded) {
  if (!job.controller) return loaded.scenario.name;
  return loaded.scenario.name + "." + job.controller->stem().string();
}

/// The batch's combined junit.xml (one suite per run that wrote a report) and summary.md (one
/// row per run, appended to $GITHUB_STEP_SUMMARY); returns the --json line of the batch.
nlohmann::ordered_json write_batch_ci_files(const BatchArgs& a, const std::vector<BatchJob>& jobs,
                                            const std::vector<LoadedScenario>& loaded,
                                            const BatchResults& res) {
  std::vector<report::JunitSuite> suites;
  std::vector<report::SummaryRow> rows;
  nlohmann::ordered_json runs = nlohmann::ordered_json::array();
  bool passed = true;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    const RunOutcome& r = res.outcomes[i];
    passed = passed && res.errors[i].empty() && res.codes[i] == 0;
    rows.push_back({.name = jobs[i].folder, .metrics = r.metrics, .error = res.errors[i]});
    if (!res.errors[i].empty()) continue;
    runs.push_back(run_json(r));
    if (!r.has_junit) continue;
    report::JunitSuite suite = r.junit;
    suite.name = jobs[i].folder;
    suite.classname = batch_classname(jobs[i], loaded[i]);
    suites.push_back(std::move(suite));
  }
  const std::string summary = report::batch_summary_md(rows);
  const fs::path out(a.out);
  try {
    io::write_file_atomically(out / "junit.xml", report::junit_document(suites), "junit.xml");
    io::write_file_atomically(out / "summary.md", summary, "summary.md");
  } catch (const std::exception& e) {
    throw OutputError(std::string("batch: cannot write junit.xml or summary.md: ") + e.what());
  }
  append_step_summary(summary);
  nlohmann::ordered_json failures = nlohmann::ordered_json::array();
  for (std::size_t i = 0; i < jobs.size(); ++i)
    if (!res.errors[i].empty() || res.codes[i] != 0)
      failures.push_back(
          {{"run", jobs[i].folder},
           {"message", res.errors[i].empty() ? res.outcomes[i].summary : res.errors[i]}});
  return {{"verdict", passed ? "passed" : "failed"},
          {"run_dir", out.string()},
          {"files",
           {{"junit", (out / "junit.xml").string()},
            {"summary", (out / "summary.md").string()},
            {"index", (out / "index.html").string()},
            {"summary_json", (out / "summary.json").string()}}},
          {"runs", runs},
          {"failures", failures}};
}

int batch_command(const BatchArgs& a) {
  ProductOptions products = products_of(a.products);
  install_work_limits(a.products, products, Work::simulate);
  if (products.video) throw UsageError("--video is for one run; batch does not take it");
  const std::vector<BatchJob> jobs = batch_jobs(a);
  const std::vector<LoadedScenario> loaded = load_batch(jobs, a.out);
  // One thread budget for the process: llvmpipe's one rasteriser gets the cores, each concurrent
  // job its share of them for PNG encoders (set before any worker or canvas exists).
  const unsigned workers = batch_workers(a.jobs, jobs.size());
  const JobThreads threads =
      job_threads(std::max(1u, std::thread::hardware_concurrency()), workers);
  products.encoder_threads = threads.encoder;
  if (products.render) render::limit_gl_threads(threads.raster);
  for (std::size_t i = 0; i < jobs.size(); ++i) {  // a bad baseline stops the batch first
    ProductOptions p = products;
    p.baseline = job_baseline(products.baseline, jobs[i].folder);
    if (products.baseline && !p.baseline) p.max_regression.clear();
    check_baseline(loaded[i], p);
  }
  io::claim_folder(a.out, io::FolderKind::batch);
  const BatchResults res =
      run_batch(a, jobs, loaded, products, batch_order(loaded, products), workers);
  throw_if_interrupted();  // an interrupted batch keeps its previous index.html and summary.json
  int code = 0;
  for (std::size_t i = 0; i < jobs.size(); ++i) {
    if (!res.errors[i].empty())
      std::cerr << "skelarm: " << jobs[i].folder << ": " << res.errors[i] << '\n';
    code = std::max(code, res.codes[i]);
  }
  const std::set<std::string> compared = write_batch_comparisons(a, jobs, res, products);
  throw_if_interrupted();
  if (products.report) {
    write_batch_index(a, jobs, loaded, res, compared);
    const nlohmann::ordered_json line = write_batch_ci_files(a, jobs, loaded, res);
    if (a.products.json) print_json_line(line);
  }
  return code;
}

/// "TEXT (default N)", N being the cap a fresh io::WorkLimits holds, so the help states the
/// limit the loader really enforces.
std::string with_default_limit(const std::string& text, double cap) {
  const bool whole = cap == std::floor(cap) && std::abs(cap) < 1e15;
  return text + " (default " +
         (whole ? std::to_string(static_cast<long long>(cap)) : format_number(cap)) + ")";
}

void add_product_options(CLI::App* sub, ProductArgs& a, bool pictures, bool report,
                         bool optional_pictures = true) {
  if (pictures) {
    if (optional_pictures)
      sub->add_flag("--no-render", a.no_render, "skip the pictures (frames, path.png, plots)");
    sub->add_flag("--no-frames", a.no_frames, "skip the animation frames only");
    sub->add_option("--fps", a.fps,
                    "animation frames per simulated second (overrides [render].fps)")
        ->type_name("N")
        ->check(kFramesPerSecond);
    sub->add_option("--max-frames", a.limits.max_frames,
                    with_default_limit("refuse a run planning more animation frames",
                                       io::WorkLimits{}.max_frames))
        ->type_name("N")
        ->check(untagged(CLI::PositiveNumber));
    sub->add_option(
           "--max-ghosts", a.limits.max_ghosts,
           with_default_limit("refuse a [render].ghosts above this", io::WorkLimits{}.max_ghosts))
        ->type_name("N")
        ->check(untagged(CLI::NonNegativeNumber));
    sub->add_option("--size", a.size, "frame size in pixels (overrides [render].size)")
        ->type_name("WxH");
    sub->add_option("--backend", a.backend, "off-screen GL: auto (default), osmesa or egl")
        ->type_name("B");
    sub->add_option("--video", a.video,
                    "also encode the frames into this .mp4, .webm, .gif or animated .png (needs "
                    "ffmpeg; a relative path is inside the run folder; works with --no-frames)")
        ->type_name("FILE");
  }
  if (report)
    sub->add_option("--threshold", a.thresholds,
                    "gate on a metric, e.g. endpoint.final_error<=0.002 or endpoint.reached==true "
                    "(repeatable; adds to [report.thresholds])")
        ->type_name("METRIC<=VALUE");
  if (report) {
    sub->add_option("--baseline", a.baseline,
                    "gate on regressions against an earlier run's metrics.json (replaces "
                    "[report.baseline].file; default margin 10%)")
        ->type_name("OLD/metrics.json");
    sub->add_option("--max-regression", a.max_regression,
                    "allowed regression against the baseline: 10% (all metrics) or "
                    "METRIC<=+5% (one metric); repeatable")
        ->type_name("SPEC");
    sub->add_flag("--json", a.json,
                  "print one JSON line on stdout (verdict, paths, key metrics, failures); "
                  "human text stays on stderr");
  }
}

/// --verbose, for the subcommands that render one run (run, rerun, render).
void add_verbose(CLI::App* sub, ProductArgs& a) {
  sub->add_flag("--verbose", a.verbose,
                "also print the render's split per image (scene, draw, read-back, PNG encode in "
                "ms) and the fraction of the machine's frame-rate limit reached");
}

/// --max-steps, for the subcommands that simulate.
void add_step_limit(CLI::App* sub, ProductArgs& a) {
  sub->add_option(
         "--max-steps", a.limits.max_steps,
         with_default_limit("refuse a run of more simulation steps, task.duration / simulator.dt",
                            io::WorkLimits{}.max_steps))
      ->type_name("N")
      ->check(untagged(CLI::PositiveNumber));
  sub->add_option("--max-log-gib", a.limits.max_log_gib,
                  with_default_limit("refuse a run whose log would need more memory, GiB",
                                     io::WorkLimits{}.max_log_gib))
      ->type_name("N")
      ->check(untagged(CLI::PositiveNumber));
}

void add_run_options(CLI::App* sub, RunArgs& a) {
  sub->add_option("--out", a.out, "the run's own folder (default out/<scenario name>/)")
      ->type_name("DIR");
  sub->add_option("--controller", a.controller,
                  "TOML file whose [controller] replaces the scenario's")
      ->type_name("FILE");
  sub->add_option("--task", a.task, "TOML file whose [task] replaces the scenario's")
      ->type_name("FILE");
  sub->add_option("--initial", a.initial, "TOML file whose [initial] replaces the scenario's")
      ->type_name("FILE");
  sub->add_option("--pose", a.pose, "initial joint angles in degrees, comma-separated")
      ->type_name("A1,...,An");
  sub->add_flag("--quiet", a.quiet, "no progress or summary on stderr");
  add_product_options(sub, a.products, true, true);
  add_step_limit(sub, a.products);
  add_verbose(sub, a.products);
}

}  // namespace

int run_default() {
  install_interrupt_handlers();
  return run_command(RunArgs{});
}

namespace {

/// A subcommand and what it does when it was the one parsed.
struct Dispatch {
  CLI::App* sub;
  std::function<int()> command;
};

Dispatch add_run(CLI::App& app) {
  auto ra = std::make_shared<RunArgs>();
  CLI::App* run = app.add_subcommand(
      "run",
      "Simulate a scenario and write its folder: log, scenario, pictures, metrics and report");
  run->add_option("SCENARIO", ra->scenario, "scenario TOML file (default: the built-in reach.toml)")
      ->type_name("FILE");
  add_run_options(run, *ra);
  run->footer(
      "Example:\n  skelarm run scenarios/reach.toml --controller my_gains.toml --pose=30,60 "
      "--out out/try1\nOutput goes to a temporary folder beside DIR and is renamed into place.");
  return {run, [ra] { return run_command(*ra); }};
}

Dispatch add_rerun(CLI::App& app) {
  auto rr = std::make_shared<LogArgs>();
  CLI::App* rerun = app.add_subcommand(
      "rerun", "Run again the scenario embedded in a .sklog.npz ([extra.source_config])");
  rerun->add_option("LOG", rr->log, ".sklog.npz file")->type_name("FILE")->required();
  rerun->add_option("--out", rr->out, "the run's folder (default out/<name>-rerun/)")
      ->type_name("DIR");
  rerun->add_flag("--quiet", rr->quiet, "no progress or summary on stderr");
  add_product_options(rerun, rr->products, true, true);
  add_step_limit(rerun, rr->products);
  add_verbose(rerun, rr->products);
  rerun->footer("Example:\n  skelarm rerun out/reach/run.sklog.npz --out out/reach-again");
  return {rerun, [rr] { return rerun_command(*rr); }};
}

Dispatch add_export_config(CLI::App& app) {
  auto ec = std::make_shared<LogArgs>();
  CLI::App* export_config = app.add_subcommand(
      "export-config", "Write the scenario embedded in a log as an editable TOML file");
  export_config->add_option("LOG", ec->log, ".sklog.npz file")->type_name("FILE")->required();
  export_config->add_option("-o,--output", ec->file, "TOML file to write")
      ->type_name("FILE")
      ->required();
  export_config->footer("Example:\n  skelarm export-config out/reach/run.sklog.npz -o mine.toml");
  return {export_config, [ec] { return export_config_command(*ec); }};
}

Dispatch add_export(CLI::App& app) {
  auto ex = std::make_shared<LogArgs>();
  ex->format = "csv";
  CLI::App* exp = app.add_subcommand(
      "export", "A log's channels as CSV or JSON, or a decimated log (e.g. a demonstration)");
  exp->add_option("LOG", ex->log, ".sklog.npz file")->type_name("FILE")->required();
  exp->add_option("--format", ex->format, "csv (default), json, or sklog (a .sklog.npz)")
      ->type_name("FORMAT")
      ->check(CLI::IsMember({"csv", "json", "sklog"}));
  exp->add_option("-o,--output", ex->file, "file to write (default: standard output)")
      ->type_name("FILE");
  exp->add_option("--stride", ex->stride, "keep every N-th log sample (and the last)")
      ->type_name("N")
      ->check(untagged(CLI::PositiveNumber));
  exp->add_option("--channels", ex->channels, "keep only these channels")->type_name("A,B,...");
  exp->footer(
      "Examples:\n  skelarm export out/reach/run.sklog.npz --format csv -o reach.csv\n"
      "  skelarm export out/reach/run.sklog.npz --format sklog --stride 10 --channels q,tip "
      "-o demo.sklog.npz");
  return {exp, [ex] { return export_command(*ex); }};
}

Dispatch add_batch(CLI::App& app) {
  auto ba = std::make_shared<BatchArgs>();
  CLI::App* batch = app.add_subcommand(
      "batch", "Run many scenarios (or one scenario x several controllers) in parallel");
  batch->add_option("SCENARIO", ba->scenarios, "scenario TOML files")
      ->type_name("FILE")
      ->required();
  batch->add_option("--out", ba->out, "parent folder: one subfolder per run (default out/batch)")
      ->type_name("DIR");
  batch->add_option("--jobs", ba->jobs, "parallel runs (default: one per core)")
      ->type_name("N")
      ->check(untagged(CLI::PositiveNumber));
  batch
      ->add_option("--controller", ba->controllers,
                   "controller files; each scenario runs once with each (repeatable)")
      ->type_name("FILE");
  batch->add_flag("--quiet", ba->quiet, "only failures on stderr");
  add_product_options(batch, ba->products, true, true);
  batch->get_option("--video")->group("");  // refused with a reason: one video per run
  add_step_limit(batch, ba->products);
  batch->footer(
      "Example:\n  skelarm batch scenarios/reach.toml --controller "
      "scenarios/controllers/computed_torque.toml --controller scenarios/controllers/mpc.toml "
      "--jobs 2 --out out/compare");
  return {batch, [ba] { return batch_command(*ba); }};
}

Dispatch add_render(CLI::App& app) {
  auto rd = std::make_shared<LogArgs>();
  CLI::App* rend = app.add_subcommand(
      "render", "Draw a saved log: frames/, path.png, plots/ (no re-simulation)");
  rend->add_option("LOG", rd->log, ".sklog.npz file (ours or the reference implementation's)")
      ->type_name("FILE")
      ->required();
  rend->add_option("--out", rd->out,
                   "folder to write into (default: the log's folder for a run.sklog.npz, else "
                   "out/<log name>/)")
      ->type_name("DIR");
  rend->add_flag("--quiet", rd->quiet, "no progress or summary on stderr");
  add_product_options(rend, rd->products, true, false, false);
  add_verbose(rend, rd->products);
  rend->footer("Example:\n  skelarm render out/reach/run.sklog.npz --fps 60 --size 1280x960");
  return {rend, [rd] { return render_command(*rd); }};
}

Dispatch add_report(CLI::App& app) {
  auto rp = std::make_shared<LogArgs>();
  CLI::App* rep = app.add_subcommand("report",
                                     "Metrics of a saved log: metrics.json, junit.xml, report.html "
                                     "(exit 1 on a failed threshold)");
  rep->add_option("LOG", rp->log, ".sklog.npz file (ours or the reference implementation's)")
      ->type_name("FILE")
      ->required();
  rep->add_option("--out", rp->out,
                  "folder to write into (default: the log's folder for a run.sklog.npz, else "
                  "out/<log name>/)")
      ->type_name("DIR");
  rep->add_flag("--quiet", rp->quiet, "no summary on stderr");
  add_product_options(rep, rp->products, false, true);
  rep->footer(
      "Example:\n  skelarm report out/reach/run.sklog.npz --threshold "
      "'endpoint.final_error<=0.001'");
  return {rep, [rp] { return report_command(*rp); }};
}

}  // namespace

std::function<int()> add_run_subcommands(CLI::App& app) {
  // In the order `skelarm --help` lists them.
  const std::vector<Dispatch> subcommands = {
      add_run(app),   add_rerun(app),  add_export_config(app), add_export(app),
      add_batch(app), add_render(app), add_report(app)};
  const auto [sweep, sweep_command] = add_sweep(app);
  std::vector<Dispatch> all = subcommands;
  all.push_back({sweep, sweep_command});
  all.push_back(std::apply([](auto* m, auto c) { return Dispatch{m, c}; }, add_merge(app)));
  all.push_back(std::apply([](auto* m, auto c) { return Dispatch{m, c}; }, add_compare(app)));
  return [all]() -> int {
    install_interrupt_handlers();
    for (const Dispatch& d : all)
      if (d.sub->parsed()) return d.command();
    return -1;
  };
}

}  // namespace skelarm::cli
