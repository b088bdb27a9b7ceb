#include "products.hpp"

#include <chrono>
#include <cstdio>
#include <iostream>
#include <unistd.h>

#include "engine/control/controllers.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/model/kinematics.hpp"
#include "cli_values.hpp"
#include "report/html.hpp"
#include "report/junit.hpp"
#include "report/metrics.hpp"
#include "report/metrics_json.hpp"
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
  return r;
}

// The run's status as [extra.run] records it (logs of other programs count as completed).
void run_status(const StateLog& log, report::MetricsInput& in) {
  const MetaValue* run = log.extra.find("run");
  if (!run) return;
  const auto text = [&](const char* key) -> std::string {
    const MetaValue* v = run->find(key);
    const auto* str = v ? std::get_if<std::string>(&v->value) : nullptr;
    return str ? *str : std::string();
  };
  if (text("status") != "diverged") return;
  in.status = RunStatus::diverged;
  in.reason = text("reason");
  if (const MetaValue* at = run->find("diverged_at"))
    if (const auto* d = std::get_if<double>(&at->value)) in.diverged_at = *d;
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

}  // namespace

void check_thresholds_syntax(const std::vector<std::string>& thresholds) {
  (void)parse_cli_thresholds(thresholds);
}

// The facts of a log without a scenario: its arm, and FK of its q_ref channel as the endpoint
// reference when it has one.
RunFacts log_only_facts(const StateLog& log) {
  RunFacts f{*log.arm, nullptr, {}, std::nullopt, {}, {}, {}};
  if (const int c = log.find("q_ref"); c >= 0 && log.info(c).width == f.arm.dof()) {
    f.reference.reserve(log.frames());
    for (std::size_t k = 0; k < log.frames(); ++k)
      f.reference.push_back(endpoint_position(f.arm, log.at(c, k)));
  }
  return f;
}

RunFacts run_facts(const LoadedScenario& loaded, const StateLog& log) {
  if (loaded.log_only) return log_only_facts(log);
  const Scenario& s = loaded.scenario;
  const BuiltRun built = build_loaded(loaded);

  RunFacts f{log.arm ? *log.arm : built.plant, built.task, {}, active_target(s), {}, {}, built.ik_health};
  if (const auto* multi = std::get_if<MultiTargetReachingTaskSpec>(&s.task.settings))
    f.targets = multi->targets;
  else if (f.target)
    f.targets.push_back(*f.target);
  if (const std::vector<double> tau_max = torque_bound(s.controller); !tau_max.empty())
    f.tau_max = [&] {
      const Eigen::VectorXd v = expand_gain("tau_max", tau_max, f.arm.dof());
      return std::vector<double>(v.data(), v.data() + v.size());
    }();

  // p_r at every frame: the task reference, or FK of the joint reference for joint tasks.
  f.reference.reserve(log.frames());
  const int n = f.arm.dof();
  Eigen::VectorXd q(n), dq(n), ddq(n);
  for (double t : log.time()) {
    if (f.task) {
      f.reference.push_back(f.task->sample(t).p);
    } else if (built.joint_reference) {
      built.joint_reference->sample(t, q, dq, ddq);
      f.reference.push_back(endpoint_position(f.arm, q));
    }
  }
  return f;
}

ProductOutcome write_products(const LoadedScenario& loaded, const StateLog& log, const fs::path& dir,
                              const ProductOptions& options, std::map<std::string, double> wall,
                              const std::string& log_file) {
  ProductOutcome outcome;
  const Scenario& s = loaded.scenario;
  const RunFacts facts = run_facts(loaded, log);
  const render::RenderOptions settings = render_options(s, options);

  if (options.render) {
    const auto start = std::chrono::steady_clock::now();
    render::RenderInput in;
    in.log = &log;
    in.arm = facts.arm;
    in.reference = facts.reference;
    for (const TargetSpec& t : facts.targets) in.targets.push_back(target_mark(t));
    in.scenario_name = s.name;
    in.controller = loaded.log_only ? log.producer : to_string(s.controller.type());
    in.tau_max = facts.tau_max;
    render::RenderOptions ro = settings;
    const bool show = !options.quiet && ::isatty(STDERR_FILENO) == 1;
    if (show)
      ro.progress = [&](long k, long total) {
        if (k % 10 == 0 || k == total)
          std::fprintf(stderr, "\r%srendering %ld/%ld frames", options.progress_label.c_str(), k, total);
        if (k == total) std::fputc('\n', stderr);
      };
    const render::RenderResult r = render::render_run(in, ro, dir);
    outcome.renderer = r.renderer;
    outcome.frames = r.frames;
    char split[160];
    std::snprintf(split, sizeof split,
                  "scene %.3f s, draw %.3f s, read-back %.3f s, PNG encode %.3f CPU-s", r.scene_seconds,
                  r.canvas.draw, r.canvas.readback, r.encode_seconds);
    outcome.render_split = split;
    wall["render"] = seconds_since(start);
  }
  std::vector<double> shown_frame_times;
  if (options.render && settings.frames)
    shown_frame_times = render::frame_times(log.time(), settings.fps);

  if (options.report) {
    const auto start = std::chrono::steady_clock::now();
    const std::string toml = loaded.log_only ? std::string() : io::save_scenario(portable_scenario(loaded));
    report::MetricsInput in{log, facts.arm};
    in.task = facts.task.get();
    if (facts.target) in.target = report::ReachTarget{facts.target->pos, facts.target->tolerance};
    in.tau_max = facts.tau_max;
    if (facts.task && !uses_resolved_rate(s.task)) in.ik = facts.ik;
    run_status(log, in);
    if (loaded.log_only) {
      in.controller = log.producer;
      in.task_name = "none (the log carries no scenario)";
    } else {
      in.controller = to_string(s.controller.type());
      in.task_name = to_string(s.task.type());
      in.duration = s.task.duration;
      in.dt = s.simulator.dt;
    }
    report::ReportContext& c = in.context;
    c.scenario = s.name;
    c.scenario_toml = toml;
    c.version = SKELARM_VERSION;
    c.git_revision = SKELARM_GIT_REVISION;
    c.build_type = SKELARM_BUILD_TYPE;
    if (!outcome.renderer.empty()) c.renderer = outcome.renderer;
    c.log_file = log_file;
    for (const auto& [stage, seconds] : wall) c.wall_time_s.emplace_back(stage, seconds);

    const report::Metrics metrics = report::compute_metrics(in);
    const std::vector<report::Threshold> thresholds = report::merge_thresholds(
        report::thresholds_from_scenario(s.report), parse_cli_thresholds(options.thresholds));
    const std::vector<report::ThresholdResult> results = report::check_thresholds(metrics, thresholds);
    outcome.metrics = report::to_json(metrics, results);
    outcome.passed = report::overall_passed(metrics, results);
    for (const report::ThresholdResult& r : results)
      if (!r.passed) outcome.failures.push_back(r.message);

    io::write_file_atomically(dir / "metrics.json", outcome.metrics.dump(2) + "\n", "metrics.json");
    io::write_file_atomically(dir / "junit.xml",
                              report::junit_xml(s.name, results, report::divergence(metrics),
                                                wall.count("simulate") ? wall.at("simulate") : 0.0),
                              "junit.xml");
    report::ReportPage page;
    page.metrics = outcome.metrics;
    page.scenario_toml = toml;
    page.run_dir = options.render || options.images_dir.empty() ? dir : options.images_dir;
    page.frame_times = shown_frame_times;
    io::write_file_atomically(dir / "report.html", report::report_html(page), "report.html");
    wall["report"] = seconds_since(start);
  }
  outcome.wall = wall;
  return outcome;
}

}  // namespace skelarm::cli
