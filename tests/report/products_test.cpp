// Tests of report/products.cpp, the one path from a run to its report files that the CLI
// takes: the facts rebuilt from a scenario (torque bound and IK health by the CLI's rules),
// the facts of a bare recording, the status read from [extra.run], and the files written.
#include "report/products.hpp"

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine/io/run_record.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/model/kinematics.hpp"
#include "reach_scenario.hpp"
#include "report/metrics_json.hpp"

using namespace skelarm;
using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

Scenario reach() {
  return io::load_scenario(fs::path(SKELARM_SOURCE_DIR) / "scenarios" / "reach.toml");
}

/// A simulated run with [extra.run] on its log, as `skelarm run` records it.
struct Simulated {
  BuiltRun built;
  ControlledRun run;
};

Simulated simulate(const Scenario& s) {
  BuiltRun built = build_run(s);
  ControlledRun run =
      simulate_controlled(built.plant, built.initial, *built.controller, built.options);
  run.log.extra["run"] = io::to_meta(io::run_record(built, run));
  return Simulated{.built = std::move(built), .run = std::move(run)};
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream os;
  os << in.rdbuf();
  return os.str();
}

}  // namespace

TEST_CASE("run_facts: the torque bound, one value for every joint", "[products]") {
  const Scenario s = test::reach_with("type = \"mpc\"\ntau_max = 0.085", "0.05");
  const Simulated r = simulate(s);
  const report::RunFacts facts = report::run_facts(s, r.built, r.run.log);
  CHECK(facts.tau_max == std::vector<double>{0.085, 0.085});
  const report::Metrics m = report::compute_metrics(report::metrics_input(facts, r.run.log, {}));
  CHECK(m.torque.tau_max == facts.tau_max);
  REQUIRE(m.torque.saturation_fraction.has_value());
  CHECK(*m.torque.saturation_fraction > 0);
}

TEST_CASE("run_facts: reference, targets, IK health, names of a reach", "[products]") {
  const Scenario s = reach();
  const Simulated r = simulate(s);
  const report::RunFacts f = report::run_facts(s, r.built, r.run.log);
  REQUIRE(f.task != nullptr);
  REQUIRE(f.reference.size() == r.run.log.frames());
  CHECK(f.reference.back().isApprox(f.task->sample(r.run.log.time().back()).p));
  REQUIRE(f.target.has_value());
  CHECK(f.targets.size() == 1);
  CHECK(f.tau_max.empty());
  // A task-space reference converted by IK reports its health.
  REQUIRE(f.ik.has_value());
  CHECK(f.ik->samples == r.built.ik_health.samples);
  CHECK(f.controller == "computed_torque");
  CHECK(f.task_name == "reaching");
  CHECK(f.duration == s.task.duration);
  CHECK(f.thresholds.size() == s.report.thresholds.size());
}

TEST_CASE("log_only_facts: the logged arm, its producer, FK of q_ref", "[products]") {
  const Simulated r = simulate(reach());
  StateLog log = r.run.log;
  log.producer = "SomeRecorder";
  const report::RunFacts f = report::log_only_facts(log);
  CHECK(f.controller == "SomeRecorder");
  CHECK(f.task_name == "none (the log carries no scenario)");
  CHECK(f.task == nullptr);
  CHECK_FALSE(f.duration.has_value());
  CHECK(f.thresholds.empty());
  const int q_ref = log.index("q_ref");
  REQUIRE(f.reference.size() == log.frames());
  CHECK(f.reference[7].isApprox(endpoint_position(f.arm, log.at(q_ref, 7))));
}

TEST_CASE("metrics_input: the status comes from the log's [extra.run]", "[products]") {
  const Scenario s = reach();
  Simulated r = simulate(s);
  const report::RunFacts f = report::run_facts(s, r.built, r.run.log);
  CHECK(report::metrics_input(f, r.run.log, {}).status == RunStatus::ok);
  io::RunRecord record = *io::read_run_record(r.run.log.extra);
  record.status = RunStatus::diverged;
  record.diverged_at = 1.5;
  record.reason = "a test says so";
  r.run.log.extra["run"] = io::to_meta(record);
  const report::MetricsInput in = report::metrics_input(f, r.run.log, {});
  CHECK(in.status == RunStatus::diverged);
  CHECK(in.diverged_at == 1.5);
  CHECK(in.reason == "a test says so");
  r.run.log.extra = MetaValue();  // a log of another program: completed
  CHECK(report::metrics_input(f, r.run.log, {}).status == RunStatus::ok);
}

TEST_CASE("write_report: metrics.json, junit.xml and report.html of one computation",
          "[products]") {
  const Scenario s = reach();
  const Simulated r = simulate(s);
  const report::RunFacts facts = report::run_facts(s, r.built, r.run.log);
  const fs::path dir = fs::temp_directory_path() / "skelarm_products_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const report::ReportRequest request{
      .context = {.scenario = s.name, .created_at = "2026-01-01T00:00:00.000000+00:00"},
      .overrides = {report::parse_threshold("endpoint.final_error<=1e-9")},
      .images_dir = dir};
  const report::ReportOutcome out = report::write_report(r.run.log, facts, request, dir);

  // The file is the document of the same computation, and the command-line bound overrides
  // the scenario's on the same metric.
  CHECK(json::parse(read_text(dir / "metrics.json")) == out.metrics);
  const report::Metrics m =
      report::compute_metrics(report::metrics_input(facts, r.run.log, request.context));
  const auto results = report::check_thresholds(
      m, report::merge_thresholds(report::thresholds_from_scenario(s.report), request.overrides));
  // The same document, but for the report's own wall times (stages "metrics" and "report"),
  // added after.
  json expected = report::to_json(m, results);
  for (const char* stage : {"metrics", "report"}) {
    INFO("stage " << stage);
    REQUIRE(out.metrics["context"]["wall_time_s"].contains(stage));
    CHECK(out.metrics["context"]["wall_time_s"][stage].get<double>() >= 0.0);
    expected["context"]["wall_time_s"][stage] = out.metrics["context"]["wall_time_s"][stage];
  }
  CHECK(expected == out.metrics);
  // report.html shows the stages before it: the metrics stage, not its own.
  CHECK_THAT(read_text(dir / "report.html"), !Catch::Contains("<tr><td>report</td>"));
  CHECK_FALSE(out.passed);
  REQUIRE(out.failures.size() == 1);
  CHECK_THAT(out.failures[0], Catch::StartsWith("endpoint.final_error = "));
  CHECK(out.metrics["thresholds"][0]["source"] == "command line");
  CHECK_THAT(read_text(dir / "junit.xml"), Catch::Contains("failures=\"1\""));
  CHECK_THAT(read_text(dir / "report.html"), Catch::Contains("<!DOCTYPE html>"));
  fs::remove_all(dir);
}

TEST_CASE("reference_note: why the joint error ripples, for a linear IK reference only",
          "[products]") {
  Scenario s = reach();
  auto& to = std::get<ReachingTaskSpec>(s.task.settings).to_joints;
  CHECK(report::reference_note_for(s.task, 0.001) ==
        "The reference is interpolated linearly between samples reference_dt = 0.02 s apart (the "
        "simulation step is 0.001 s): the ripple in the joint error comes from that; "
        "reference_interpolation = \"cubic\" removes it.");
  CHECK(report::reference_note_for(s.task, 0.02).empty());  // a sample every step: no ripple
  std::get<IkConversion>(to.method).interpolation = ReferenceInterpolation::cubic;
  CHECK(report::reference_note_for(s.task, 0.001).empty());
  to.method = ResolvedRateConversion{};
  CHECK(report::reference_note_for(s.task, 0.001).empty());
  s.task.settings = JointReachingTaskSpec{.q_target_deg = {10.0, 20.0}};
  CHECK(report::reference_note_for(s.task, 0.001).empty());
  // run_facts carries it for the scenario's own step.
  const Scenario r = reach();
  const Simulated sim = simulate(r);
  CHECK(report::run_facts(r, sim.built, sim.run.log).reference_note ==
        report::reference_note_for(r.task, r.simulator.dt));
  CHECK_FALSE(report::run_facts(r, sim.built, sim.run.log).reference_note.empty());
}
