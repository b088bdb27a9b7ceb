/// @file `skelarm compare` (compare_command.hpp).

#include "compare_command.hpp"

#include <algorithm>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>

#include "cli_values.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/input_error.hpp"
#include "engine/io/input_file.hpp"
#include "engine/io/output_folder.hpp"
#include "engine/io/statelog_file.hpp"
#include "render/canvas.hpp"
#include "render/png.hpp"
#include "render/scene/compare_plots.hpp"
#include "render/scene/svg.hpp"
#include "report/compare.hpp"
#include "report/html_text.hpp"
#include "report/products.hpp"
#include "run_command.hpp"

namespace skelarm::cli {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

// Size of each overlay plot (px): wide enough for a legend of five runs beside the curves.
constexpr int kPlotWidth = 900;
constexpr int kPlotHeight = 560;

/// One run folder, read.
struct LoadedRun {
  std::string label;
  fs::path dir;
  StateLog log;
  report::RunFacts facts;
  Json metrics;
};

fs::path normal(const fs::path& p) {
  fs::path n = fs::absolute(p).lexically_normal();
  return n.has_filename() ? n : n.parent_path();
}

// Whether `inner` is `outer` or lies inside it (lexically, both normalised).
bool within(const fs::path& inner, const fs::path& outer) {
  const fs::path rel = inner.lexically_relative(outer);
  return !rel.empty() && *rel.begin() != "..";
}

std::vector<std::string> labels_of(const CompareRequest& r) {
  if (r.dirs.size() < 2)
    throw UsageError("compare: needs two or more run folders, got " +
                     std::to_string(r.dirs.size()));
  std::vector<std::string> labels = r.labels;
  if (labels.empty())
    for (const fs::path& d : r.dirs)
      labels.push_back(normal(d).filename().string());
  else if (labels.size() != r.dirs.size())
    throw UsageError("compare: --labels has " + std::to_string(labels.size()) + " labels for " +
                     std::to_string(r.dirs.size()) + " runs");
  for (std::size_t i = 0; i < labels.size(); ++i)
    for (std::size_t k = 0; k < i; ++k)
      if (labels[i] == labels[k])
        throw UsageError("compare: two runs are labelled \"" + labels[i] +
                         "\" (give distinct names with --labels a,b,…)");
  return labels;
}

// --out may not be a run folder, hold one, or lie inside one: writing there would replace or mix
// with a run's own files.
void check_out(const fs::path& out, const std::vector<fs::path>& dirs) {
  const fs::path o = normal(out);
  for (const fs::path& d : dirs) {
    const fs::path n = normal(d);
    if (within(o, n) || within(n, o))
      throw UsageError("compare: --out " + out.string() + " " +
                       (within(o, n) ? "is or lies inside" : "holds") + " the run folder " +
                       d.string() + ": write the comparison elsewhere");
  }
  std::error_code ec;
  if (fs::exists(o / "run.sklog.npz", ec))
    throw UsageError("compare: --out " + out.string() +
                     " is a run folder (it holds run.sklog.npz): write the comparison elsewhere");
}

LoadedRun load_run(const fs::path& dir, const std::string& label) {
  const fs::path log_file = dir / "run.sklog.npz", metrics_file = dir / "metrics.json";
  std::error_code ec;
  if (!fs::is_regular_file(log_file, ec))
    throw io::InputError(dir.string(), 0, 0, "", "not a run folder: it has no run.sklog.npz");
  if (!fs::is_regular_file(metrics_file, ec))
    throw io::InputError(
        dir.string(), 0, 0, "",
        "the run has no metrics.json (skelarm report " + log_file.string() + " writes it)");
  Json metrics = Json::parse(io::read_input_text(metrics_file, io::kMaxTextInputBytes, "metrics"),
                             nullptr, false);
  if (!metrics.is_object())
    throw io::InputError(metrics_file.string(), 0, 0, "", "not a JSON object");
  StateLog log = io::read_state_log(log_file);
  const LoadedScenario loaded = scenario_from_log(log, log_file, true);
  report::RunFacts facts = loaded.log_only
                               ? report::log_only_facts(log)
                               : report::run_facts(loaded.scenario, build_loaded(loaded), log);
  return {.label = label,
          .dir = dir,
          .log = std::move(log),
          .facts = std::move(facts),
          .metrics = std::move(metrics)};
}

report::TaskSignature signature(const LoadedRun& r) {
  report::TaskSignature s{
      .arm = r.facts.arm, .time = r.log.time(), .task_reference = r.facts.reference};
  if (const int qi = r.log.find("q_ref"); qi >= 0) {
    const int width = std::max(r.log.info(qi).width, 1);
    s.joint_reference.resize(static_cast<Eigen::Index>(r.log.frames()), width);
    for (std::size_t k = 0; k < r.log.frames(); ++k)
      s.joint_reference.row(static_cast<Eigen::Index>(k)) = r.log.at(qi, k).transpose();
  }
  return s;
}

// Every run against the first: the first difference is an input error naming both runs.
void check_same_task(const std::vector<LoadedRun>& runs) {
  const report::TaskSignature first = signature(runs.front());
  for (std::size_t i = 1; i < runs.size(); ++i)
    if (const auto d = report::task_difference(first, signature(runs[i])))
      throw io::InputError(runs[i].dir.string(), 0, 0, "",
                           "runs " + runs.front().label + " and " + runs[i].label + ": " + *d +
                               " (compare needs runs of the same arm and reference)");
}

/// Draws `spec` and writes it to `dir / file` as PNG and beside it as SVG (the same scene);
/// returns the PNG's bytes for the page.
std::vector<std::uint8_t> write_plot(render::Canvas& canvas, const render::PlotSpec& spec,
                                     const fs::path& dir, const fs::path& file) {
  const render::Scene scene = render::plot_scene(spec, canvas.text_metrics());
  render::Image image;
  canvas.draw(scene, image);
  std::vector<std::uint8_t> png = render::encode_png(image);
  io::write_file_atomically(dir / file, png, file.generic_string());
  const fs::path svg = fs::path(file).replace_extension(".svg");
  io::write_file_atomically(dir / svg, render::scene_svg(scene, spec.width, spec.height),
                            svg.generic_string());
  return png;
}

std::string caption_of(const fs::path& file) {
  const std::string name = file.stem().string();
  if (name == "endpoint_path_compare") return "Endpoint paths against the reference (dashed)";
  if (name == "joint_error_compare") return "Joint tracking error q_ref − q";
  return "Joint torques";
}

std::vector<report::ComparePlot> draw_overlays(const std::vector<LoadedRun>& runs,
                                               render::Backend backend, const fs::path& dir) {
  std::vector<render::CompareCurve> curves;
  for (const LoadedRun& r : runs)
    curves.push_back(
        {.label = r.label, .log = &r.log, .arm = r.facts.arm, .reference = r.facts.reference});
  const std::vector<render::RunPlot> plots = render::compare_plots(curves, kPlotWidth, kPlotHeight);
  std::vector<report::ComparePlot> out;
  try {
    render::Canvas canvas(backend, kPlotWidth, kPlotHeight);
    fs::create_directories(dir / "plots");
    for (const render::RunPlot& p : plots)
      out.push_back({.caption = caption_of(p.file),
                     .png = write_plot(canvas, p.spec, dir, p.file),
                     .file = p.file});
  } catch (const render::GlUnavailable& e) {
    throw OutputError(std::string("compare: ") + e.what());
  } catch (const std::runtime_error& e) {
    throw OutputError(std::string("compare: cannot write the plots: ") + e.what());
  }
  return out;
}

std::vector<report::CompareRun> compare_runs(const std::vector<LoadedRun>& runs,
                                             const fs::path& out) {
  std::vector<report::CompareRun> list;
  const fs::path o = normal(out);
  for (const LoadedRun& r : runs) {
    std::error_code ec;
    const fs::path report = normal(r.dir) / "report.html";
    list.push_back({.label = r.label,
                    .dir = r.dir,
                    .metrics = r.metrics,
                    .report = fs::exists(report, ec) ? report.lexically_relative(o) : fs::path()});
  }
  return list;
}

}  // namespace

CompareOutcome write_comparison(const CompareRequest& request) {
  const std::vector<std::string> labels = labels_of(request);
  check_out(request.out, request.dirs);
  std::vector<LoadedRun> runs;
  for (std::size_t i = 0; i < request.dirs.size(); ++i)
    runs.push_back(load_run(request.dirs[i], labels[i]));
  check_same_task(runs);
  throw_if_interrupted();

  io::StagedFolder staging(request.out, io::FolderKind::run);
  const std::vector<report::ComparePlot> plots =
      request.plots ? draw_overlays(runs, request.backend, staging.path())
                    : std::vector<report::ComparePlot>{};
  const std::vector<report::CompareRun> list = compare_runs(runs, request.out);
  CompareOutcome outcome{.out = staging.destination(), .json = report::compare_json(list)};
  const Json* name = report::find_path(list.front().metrics, "context.scenario");
  const std::string scenario = name && name->is_string() ? name->get<std::string>() : "";
  try {
    io::write_file_atomically(staging.path() / "compare.json", outcome.json.dump(2) + "\n",
                              "compare.json");
    io::write_file_atomically(
        staging.path() / "compare.html",
        report::compare_html(
            list, plots, scenario.empty() ? "skelarm compare" : "skelarm compare — " + scenario),
        "compare.html");
  } catch (const std::exception& e) {
    throw OutputError(std::string("compare: cannot write the comparison: ") + e.what());
  }
  throw_if_interrupted();
  staging.commit();
  return outcome;
}

namespace {

struct CompareArgs {
  std::vector<std::string> dirs;
  std::string out{"out/compare"}, labels, backend{"auto"};
  bool json{false}, quiet{false}, no_render{false};
};

std::vector<std::string> split_labels(const std::string& text) {
  std::vector<std::string> labels;
  std::string item;
  std::istringstream in(text);
  while (std::getline(in, item, ','))
    labels.push_back(item);
  if (!text.empty() && text.back() == ',') labels.push_back("");
  for (const std::string& l : labels)
    if (l.empty()) throw UsageError("--labels: an empty label in \"" + text + "\"");
  return labels;
}

// The --json line: verdict, where the files are, each run's verdict, the best per metric.
Json json_line(const CompareOutcome& o) {
  Json runs = Json::array();
  for (const Json& r : o.json["runs"])
    runs.push_back({{"label", r["label"]}, {"dir", r["dir"]}, {"passed", r["passed"]}});
  return {{"verdict", o.json["passed"].get<bool>() ? "passed" : "failed"},
          {"out", o.out.generic_string()},
          {"compare_json", (o.out / "compare.json").generic_string()},
          {"runs", std::move(runs)},
          {"best", o.json["best"]}};
}

int compare_command(const CompareArgs& a) {
  CompareRequest request{.labels = split_labels(a.labels), .out = a.out, .plots = !a.no_render};
  for (const std::string& d : a.dirs)
    request.dirs.emplace_back(d);
  try {
    request.backend = render::parse_backend(a.backend);
  } catch (const std::invalid_argument& e) {
    throw UsageError(std::string("--backend: ") + e.what());
  }
  const CompareOutcome o = write_comparison(request);
  if (a.json)
    std::cout << json_line(o).dump(-1, ' ', false, Json::error_handler_t::replace) << '\n';
  if (!a.quiet)
    std::cerr << "compare: " << a.dirs.size() << " runs -> " << (o.out / "compare.html").string()
              << '\n';
  return 0;
}

}  // namespace

std::pair<CLI::App*, std::function<int()>> add_compare(CLI::App& app) {
  auto a = std::make_shared<CompareArgs>();
  CLI::App* sub = app.add_subcommand(
      "compare", "Runs of one task side by side: overlay plots and every metric, best marked");
  sub->add_option("RUN_DIR", a->dirs, "two or more run folders (run.sklog.npz + metrics.json)")
      ->type_name("DIR")
      ->required();
  sub->add_option("--out", a->out, "the comparison's folder (default out/compare)")
      ->type_name("DIR");
  sub->add_option("--labels", a->labels, "one name per run (default: the folder names)")
      ->type_name("A,B,...");
  sub->add_option("--backend", a->backend, "off-screen GL: auto (default), osmesa or egl")
      ->type_name("B");
  sub->add_flag("--no-render", a->no_render, "skip the overlay plots (compare.html has the table)");
  sub->add_flag("--json", a->json, "one JSON line on stdout: verdict, files, runs, best");
  sub->add_flag("--quiet", a->quiet, "no summary on stderr");
  sub->footer(
      "Example:\n  skelarm compare out/reach-ct out/reach-pd --labels ct,pd --out out/ct-vs-pd\n"
      "Exit 0 when written (the verdict says whether every run passed); 2 for runs of different "
      "tasks.");
  return {sub, [a] { return compare_command(*a); }};
}

}  // namespace skelarm::cli
