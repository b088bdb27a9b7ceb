#include "report/products.hpp"

#include <algorithm>
#include <chrono>

#include "engine/base/text.hpp"
#include "engine/control/controllers.hpp"
#include "engine/io/atomic_file.hpp"
#include "engine/io/run_record.hpp"
#include "engine/model/kinematics.hpp"
#include "report/html.hpp"
#include "report/junit.hpp"
#include "report/metrics_json.hpp"
#include "report/summary_md.hpp"

namespace skelarm::report {

namespace {

/// p_r at every frame of `log`: the task reference, else FK of the joint reference.
std::vector<Eigen::Vector2d> reference_path(const RunFacts& f, const BuiltRun& built,
                                            const StateLog& log) {
  std::vector<Eigen::Vector2d> path;
  path.reserve(log.frames());
  const int n = f.arm.dof();
  Eigen::VectorXd q(n), dq(n), ddq(n);
  for (double t : log.time()) {
    if (f.task) {
      path.push_back(f.task->sample(t).p);
    } else if (built.joint_reference) {
      built.joint_reference->sample(t, q, dq, ddq);
      path.push_back(endpoint_position(f.arm, q));
    }
  }
  return path;
}

/// The plots in `images_dir`/plots as links relative to the run folder, sorted.
std::vector<std::string> plot_links(const std::filesystem::path& images_dir) {
  std::vector<std::string> links;
  std::error_code ec;
  if (images_dir.empty() || !std::filesystem::is_directory(images_dir / "plots", ec)) return links;
  for (const auto& e : std::filesystem::directory_iterator(images_dir / "plots", ec))
    if (e.is_regular_file(ec) && e.path().extension() == ".png")
      links.push_back("plots/" + e.path().filename().string());
  std::sort(links.begin(), links.end());
  return links;
}

}  // namespace

RunFacts run_facts(const Scenario& s, const BuiltRun& built, const StateLog& log) {
  RunFacts f{.arm = log.arm ? *log.arm : built.plant,
             .task = built.task,
             .target = active_target(s),
             .controller = to_string(s.controller.type()),
             .task_name = to_string(s.task.type()),
             .duration = s.task.duration,
             .dt = s.simulator.dt,
             .thresholds = thresholds_from_scenario(s.report)};
  if (const auto* multi = std::get_if<MultiTargetReachingTaskSpec>(&s.task.settings))
    f.targets = multi->targets;
  else if (f.target)
    f.targets.push_back(*f.target);
  if (const std::vector<double> tau_max = torque_bound(s.controller); !tau_max.empty()) {
    const Eigen::VectorXd v = expand_gain("tau_max", tau_max, f.arm.dof());
    f.tau_max.assign(v.data(), v.data() + v.size());
  }
  // IK health is reported for every task-space reference converted by IK, with or without
  // samples (the rule the CLI has always written to metrics.json).
  if (f.task && !uses_resolved_rate(s.task)) f.ik = built.ik_health;
  f.reference = reference_path(f, built, log);
  f.reference_note = reference_note_for(s.task, s.simulator.dt);
  return f;
}

std::string reference_note_for(const TaskSpec& task, double dt) {
  const TaskToJoints* to = task_to_joints(task);
  const auto* ik = to ? std::get_if<IkConversion>(&to->method) : nullptr;
  if (!ik || ik->interpolation != ReferenceInterpolation::linear || !(to->reference_dt > dt))
    return "";
  return "The reference is interpolated linearly between samples reference_dt = " +
         format_number(to->reference_dt) + " s apart (the simulation step is " + format_number(dt) +
         " s): the ripple in the joint error comes from that; reference_interpolation = "
         "\"cubic\" removes it.";
}

RunFacts log_only_facts(const StateLog& log) {
  RunFacts f{.arm = *log.arm,
             .controller = log.producer,
             .task_name = "none (the log carries no scenario)"};
  if (const int c = log.find("q_ref"); c >= 0 && log.info(c).width == f.arm.dof()) {
    f.reference.reserve(log.frames());
    for (std::size_t k = 0; k < log.frames(); ++k)
      f.reference.push_back(endpoint_position(f.arm, log.at(c, k)));
  }
  return f;
}

MetricsInput metrics_input(const RunFacts& facts, const StateLog& log, ReportContext context) {
  MetricsInput in{.log = log,
                  .arm = facts.arm,
                  .task = facts.task.get(),
                  .tau_max = facts.tau_max,
                  .ik = facts.ik,
                  .controller = facts.controller,
                  .task_name = facts.task_name,
                  .duration = facts.duration,
                  .dt = facts.dt,
                  .context = std::move(context)};
  if (facts.target) in.target = ReachTarget{facts.target->pos, facts.target->tolerance};
  if (const std::optional<io::RunRecord> run = io::read_run_record(log.extra);
      run && run->diverged()) {
    in.status = RunStatus::diverged;
    in.reason = run->reason.value_or("");
    in.diverged_at = run->diverged_at.value_or(0.0);
  }
  return in;
}

ReportOutcome write_report(const StateLog& log, const RunFacts& facts, const ReportRequest& request,
                           const std::filesystem::path& dir) {
  const auto start = std::chrono::steady_clock::now();
  const Metrics metrics = compute_metrics(metrics_input(facts, log, request.context));
  const std::vector<ThresholdResult> results =
      check_thresholds(metrics, merge_thresholds(facts.thresholds, request.overrides));
  std::optional<BaselineOutcome> baseline;
  if (request.baseline) {
    baseline = BaselineOutcome{.file = read_baseline(*request.baseline)};
    baseline->results = compare_with_baseline(metrics, baseline->file.doc, request.margins);
  }
  ReportOutcome outcome{.metrics = to_json(metrics, results, baseline ? &*baseline : nullptr)};
  // The metrics stage: computing the metrics, thresholds and baseline.
  outcome.metrics["context"]["wall_time_s"]["metrics"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  outcome.passed = outcome.metrics["passed"].get<bool>();
  for (const ThresholdResult& r : results)
    if (!r.passed) outcome.failures.push_back(r.message);
  outcome.junit =
      junit_suite(request.context.scenario, results, divergence(metrics), request.junit_time);
  if (baseline) {
    for (const BaselineResult& r : baseline->results)
      if (!r.passed) outcome.failures.push_back("baseline: " + r.message);
    for (JunitCase& c : baseline_cases(*baseline, request.junit_time))
      outcome.junit.cases.push_back(std::move(c));
  }
  outcome.summary_md = run_summary_md(outcome.metrics, plot_links(request.images_dir));

  const auto pages = std::chrono::steady_clock::now();
  io::write_file_atomically(dir / "junit.xml", junit_document({outcome.junit}), "junit.xml");
  const ReportPage page{.metrics = outcome.metrics,
                        .scenario_toml = request.context.scenario_toml,
                        .run_dir = request.images_dir,
                        .frame_times = request.frame_times,
                        .reference_note = facts.reference_note,
                        .svg_markup = request.svg_markup};
  io::write_file_atomically(dir / "report.html", report_html(page), "report.html");
  io::write_file_atomically(dir / "summary.md", outcome.summary_md, "summary.md");
  // metrics.json comes last, so that it holds the pages' own stage too (junit.xml, report.html
  // and summary.md, which show the stages before them).
  outcome.metrics["context"]["wall_time_s"]["report"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - pages).count();
  io::write_file_atomically(dir / "metrics.json", outcome.metrics.dump(2) + "\n", "metrics.json");
  return outcome;
}

}  // namespace skelarm::report
