#include "products.hpp"

#include <unistd.h>
#include <chrono>
#include <cstdio>

#include "cli_values.hpp"
#include "engine/io/scenario_file.hpp"
#include "render/render_run.hpp"
#include "render/scene/frame_sequence.hpp"
#include "report/baseline.hpp"
#include "report/html.hpp"
#include "report/products.hpp"
#include "report/thresholds.hpp"

namespace skelarm::cli {
namespace fs = std::filesystem;

namespace {

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

render::TargetMark target_mark(const TargetSpec& t) {
  render::TargetMark m;
  m.pos = t.pos;
  m.tolerance = t.tolerance.value_or(0.02);
  m.label = t.label;
  m.color = render::parse_color(t.color).value_or(render::colors::purple);
  return m;
}

render::RenderOptions render_options(const Scenario& s, const ProductOptions& o) {
  render::RenderOptions r;
  r.width = o.size ? o.size->first : s.render.width;
  r.height = o.size ? o.size->second : s.render.height;
  r.fps = o.fps.value_or(s.render.fps);
  r.frames = o.frames.value_or(s.render.frames);
  r.show_com = s.render.show_com;
  r.trail = s.render.trail;
  r.ghosts = s.render.ghosts;
  r.backend = o.backend;
  r.video = o.video;
  r.threads = o.encoder_threads;
  return r;
}

std::vector<report::Threshold> parse_cli_thresholds(const std::vector<std::string>& texts) {
  std::vector<report::Threshold> out;
  for (const std::string& t : texts) {
    try {
      out.push_back(report::parse_threshold(t));
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--threshold: ") + e.what());
    }
  }
  return out;
}

report::RunFacts facts_of(const LoadedScenario& loaded, const StateLog& log,
                          const BuiltRun* built) {
  if (loaded.log_only) return report::log_only_facts(log);
  if (built) return report::run_facts(loaded.scenario, *built, log);
  return report::run_facts(loaded.scenario, build_loaded(loaded), log);
}

// The PNG level of a run's pictures. report.html inlines every frame of an animation of at most
// ReportPage::max_frames frames, so those are encoded smaller (the default level, 3: the default
// run's page stays within its 1.5 MB); a longer animation, of which the page embeds only a
// sample, is bound by encoding and gets zlib level 1 (about 7 % faster, 4 % larger files).
namespace {
int picture_png_level(const StateLog& log, const render::RenderOptions& ro) {
  if (!ro.frames) return ro.png.compression_level;
  const double frames = render::planned_frame_count(log.time(), ro.fps);
  return frames <= report::ReportPage{}.max_frames ? ro.png.compression_level : 1;
}
}  // namespace

// Frames, path.png and plots/ into `dir`, with a progress line on a terminal. Returns the
// figures' SVG markup by file (relative to `dir`), for the report.
std::vector<std::pair<std::string, std::string>> render_pictures(
    const LoadedScenario& loaded, const StateLog& log, const report::RunFacts& facts,
    const render::RenderOptions& settings, const ProductOptions& options, const fs::path& dir,
    ProductOutcome& outcome) {
  render::RenderInput in;
  in.log = &log;
  in.arm = facts.arm;
  in.reference = facts.reference;
  for (const TargetSpec& t : facts.targets)
    in.targets.push_back(target_mark(t));
  in.scenario_name = loaded.scenario.name;
  in.controller = facts.controller;
  in.tau_max = facts.tau_max;
  for (const Disturbance& d : loaded.scenario.disturbances)
    in.disturbances.push_back({.start = d.start, .stop = d.stop});
  // The bounds the report checks (the scenario's with the command line's overrides), drawn on
  // the plot of their metric.
  for (const report::Threshold& t :
       report::merge_thresholds(facts.thresholds, parse_cli_thresholds(options.thresholds)))
    if (t.op == report::Threshold::Op::le)
      in.thresholds.push_back({.metric = t.metric, .bound = t.bound});
  render::RenderOptions ro = settings;
  ro.png.compression_level = picture_png_level(log, ro);
  if (ro.video && ro.video->is_relative()) {  // a relative --video lands in the run folder
    ro.video = dir / *ro.video;
    fs::create_directories(ro.video->parent_path());
  }
  const bool show = !options.quiet && ::isatty(STDERR_FILENO) == 1;
  ro.progress = [&](long k, long total) {
    throw_if_interrupted();  // after every frame: a signal stops the frame loop at once
    if (!show) return;
    if (k % 10 == 0 || k == total)
      std::fprintf(stderr, "\r%srendering %ld/%ld frames", options.progress_label.c_str(), k,
                   total);
    if (k == total) std::fputc('\n', stderr);
  };
  render::RenderResult r = render::render_run(in, ro, dir);
  outcome.renderer = r.renderer;
  outcome.frames = r.frames;
  char split[160];
  std::snprintf(split, sizeof split,
                "scene %.3f s, draw %.3f s, read-back %.3f s, PNG encode %.3f CPU-s",
                r.scene_seconds, r.canvas.draw, r.canvas.readback, r.encode_seconds);
  outcome.render_split = split;
  if (options.verbose && r.frame_split.frames > 0)
    std::fprintf(stderr, "%srender: %s\n", options.progress_label.c_str(),
                 render::frame_split_text(r.frame_split).c_str());
  std::vector<std::pair<std::string, std::string>> svgs;
  for (const render::SvgFigure& f : r.svgs)
    svgs.emplace_back(f.file.generic_string(), f.markup);
  return svgs;
}

// Where the run came from, for metrics.json's context block.
report::ReportContext report_context(const LoadedScenario& loaded, const ProductOutcome& outcome,
                                     const std::map<std::string, double>& wall,
                                     const std::string& log_file) {
  report::ReportContext c;
  c.scenario = loaded.scenario.name;
  c.scenario_toml = loaded.log_only ? std::string() : io::save_scenario(portable_scenario(loaded));
  c.version = SKELARM_VERSION;
  c.git_revision = SKELARM_GIT_REVISION;
  c.build_type = SKELARM_BUILD_TYPE;
  if (!outcome.renderer.empty()) c.renderer = outcome.renderer;
  c.log_file = log_file;
  for (const auto& [stage, seconds] : wall)
    c.wall_time_s.emplace_back(stage, seconds);
  return c;
}

/// The baseline of a run: --baseline, else [report.baseline]; margins from the scenario, then
/// each --max-regression in order. Throws UsageError for a malformed --max-regression.
void add_baseline(const LoadedScenario& loaded, const ProductOptions& options,
                  report::ReportRequest& request) {
  const std::optional<BaselineSpec>& spec = loaded.scenario.report.baseline;
  if (options.baseline)
    request.baseline = *options.baseline;
  else if (spec && !loaded.log_only)
    request.baseline = fs::path(spec->file);
  if (spec && !loaded.log_only) request.margins = report::margins_from_spec(*spec);
  for (const std::string& text : options.max_regression) {
    try {
      report::apply_max_regression(request.margins, text);
    } catch (const std::invalid_argument& e) {
      throw UsageError(std::string("--") + e.what());
    }
  }
  if (!request.baseline && !options.max_regression.empty())
    throw UsageError(
        "--max-regression needs a baseline: give --baseline OLD/metrics.json or "
        "[report.baseline] in the scenario");
}

}  // namespace

void check_baseline(const LoadedScenario& loaded, const ProductOptions& products) {
  if (!products.report) return;
  report::ReportRequest request;
  add_baseline(loaded, products, request);
  if (request.baseline) (void)report::read_baseline(*request.baseline);
}

void check_thresholds_syntax(const std::vector<std::string>& thresholds) {
  (void)parse_cli_thresholds(thresholds);
}

ProductOutcome write_products(const LoadedScenario& loaded, const StateLog& log,
                              const fs::path& dir, const ProductOptions& options,
                              std::map<std::string, double> wall, const std::string& log_file,
                              const AfterRender& after_render, const BuiltRun* built) {
  ProductOutcome outcome;
  const report::RunFacts facts = facts_of(loaded, log, built);
  const render::RenderOptions settings = render_options(loaded.scenario, options);
  std::vector<std::pair<std::string, std::string>> svgs;  // the figures, for the report
  if (options.render) {
    const auto start = std::chrono::steady_clock::now();
    svgs = render_pictures(loaded, log, facts, settings, options, dir, outcome);
    wall["render"] = seconds_since(start);
  }
  if (after_render) after_render(wall);
  throw_if_interrupted();
  if (options.report) {
    const auto start = std::chrono::steady_clock::now();
    report::ReportRequest request{
        .context = report_context(loaded, outcome, wall, log_file),
        .overrides = parse_cli_thresholds(options.thresholds),
        .images_dir = options.render || options.images_dir.empty() ? dir : options.images_dir,
        .junit_time = wall.count("simulate") ? wall.at("simulate") : 0.0,
        .svg_markup = std::move(svgs)};
    if (options.render && settings.frames)
      request.frame_times = render::frame_times(log.time(), settings.fps);
    add_baseline(loaded, options, request);
    const report::ReportOutcome r = report::write_report(log, facts, request, dir);
    outcome.metrics = r.metrics;
    outcome.passed = r.passed;
    outcome.failures = r.failures;
    outcome.junit = r.junit;
    outcome.summary_md = r.summary_md;
    wall["report"] = seconds_since(start);  // metrics and pages; metrics.json splits the two
  }
  outcome.wall = wall;
  return outcome;
}

}  // namespace skelarm::cli
