// metrics.json of real runs (reach.toml with computed torque and with MPC): the schema's key
// order, every catalogued metric path at its dotted place agreeing with metric_value, the
// scenario's thresholds, round trip of the text.
#include "report/metrics_json.hpp"

#include <catch2/catch.hpp>
#include <filesystem>

#include "engine/base/text.hpp"
#include "engine/io/run_record.hpp"
#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "report/html_text.hpp"
#include "report/junit.hpp"
#include "report/metric_catalogue.hpp"
#include "report/products.hpp"
#include "report/sha256.hpp"
#include "test_support.hpp"

using namespace skelarm;
using json = nlohmann::ordered_json;

namespace {

std::filesystem::path reach_file() {
  return std::filesystem::path(SKELARM_SOURCE_DIR) / "scenarios" / "reach.toml";
}

struct Ran {
  Scenario scenario;
  BuiltRun built;
  ControlledRun run;
  report::Metrics metrics;
};

Ran run_and_measure(Scenario s) {
  BuiltRun built = build_run(s);
  ControlledRun run =
      simulate_controlled(built.plant, built.initial, *built.controller, built.options);
  report::ReportContext ctx;
  ctx.scenario = s.name;
  ctx.scenario_toml = io::save_scenario(s);
  ctx.version = "0.1.0";
  ctx.git_revision = "abc123";
  ctx.build_type = "Release";
  ctx.wall_time_s = {{"load", 0.01}, {"simulate", 0.25}};
  // The CLI's path: [extra.run] on the log, the run's facts, their MetricsInput.
  run.log.extra["run"] = io::to_meta(io::run_record(built, run));
  const report::RunFacts facts = report::run_facts(s, built, run.log);
  report::Metrics m = report::compute_metrics(report::metrics_input(facts, run.log, ctx));
  return Ran{std::move(s), std::move(built), std::move(run), std::move(m)};
}

std::vector<std::string> keys(const json& j) {
  std::vector<std::string> k;
  for (const auto& [key, value] : j.items())
    k.push_back(key);
  return k;
}

void check_paths_agree(const report::Metrics& m, const json& j) {
  for (const report::MetricInfo& path : report::metric_catalogue()) {
    INFO(path.path);
    const std::optional<report::MetricValue> v = report::metric_value(m, path.path);
    const json* node = report::find_path(j, path.path);
    if (!v) {
      CHECK_FALSE(report::unavailable_reason(m, path.path).empty());
      if (node != nullptr) CHECK(node->is_null());
      continue;
    }
    REQUIRE(node != nullptr);
    if (path.kind == report::MetricKind::boolean) {
      REQUIRE(node->is_boolean());
      CHECK(node->get<bool>() == std::get<bool>(*v));
    } else {
      REQUIRE(node->is_number());
      CHECK(node->get<double>() == std::get<double>(*v));
    }
  }
}

}  // namespace

TEST_CASE("metrics.json of reach.toml: schema, every metric path, thresholds", "[metrics]") {
  const Scenario s = io::load_scenario(reach_file());
  const Ran r = run_and_measure(s);
  REQUIRE(r.run.status == RunStatus::ok);
  const std::vector<report::Threshold> thresholds = report::thresholds_from_scenario(s.report);
  REQUIRE(thresholds.size() == s.report.thresholds.size());
  const auto results = report::check_thresholds(r.metrics, thresholds);
  const json j = report::to_json(r.metrics, results);

  CHECK(keys(j) == std::vector<std::string>{"schema_version", "context", "run", "joint_error",
                                            "endpoint_error", "endpoint", "torque", "limits", "ik",
                                            "mpc", "unavailable", "thresholds", "passed"});
  CHECK(j["schema_version"] == 1);
  CHECK(keys(j["context"]) == std::vector<std::string>{"scenario", "scenario_sha256", "program",
                                                       "version", "git_revision", "build_type",
                                                       "renderer", "log_file", "producer",
                                                       "created_at", "wall_time_s"});
  CHECK(j["context"]["scenario"] == "reach");
  CHECK(j["context"]["scenario_sha256"] == report::sha256_hex(io::save_scenario(s)));
  CHECK(j["context"]["renderer"].is_null());
  CHECK(j["context"]["wall_time_s"] == json{{"load", 0.01}, {"simulate", 0.25}});
  CHECK(j["context"]["created_at"].get<std::string>().size() ==
        std::string("2026-12-13T15:06:33.252407+00:00").size());
  CHECK(keys(j["run"]) == std::vector<std::string>{"status", "diverged", "reason", "diverged_at",
                                                   "controller", "task", "frames", "duration", "dt",
                                                   "final_time"});
  CHECK(j["run"]["status"] == "ok");
  CHECK(j["run"]["frames"] == 1001);
  CHECK(j["run"]["diverged_at"].is_null());
  CHECK(j["unavailable"]["run.diverged_at"] == "the run did not diverge");
  for (const char* block : {"joint_error", "endpoint_error"})
    CHECK(keys(j[block]).size() == 8);
  CHECK(j["joint_error"]["per_joint"]["columns"] == json{"j1", "j2"});
  CHECK(j["endpoint_error"]["per_axis"]["columns"] == json{"x", "y"});
  CHECK(keys(j["endpoint"]) == std::vector<std::string>{"start", "final", "target", "final_error",
                                                        "tolerance", "reached",
                                                        "first_time_within_tolerance",
                                                        "settle_time", "overshoot", "min_error"});
  CHECK(j["endpoint"]["target"] == json{0.55, 1.21});
  CHECK(j["endpoint"]["reached"] == true);
  CHECK(j["torque"]["tau_max"].is_null());
  CHECK(j["torque"]["saturation_fraction"] == 0.0);
  CHECK(j["limits"]["contacts"] == 0);
  CHECK(j["limits"]["per_joint_contacts"] == json{0, 0});
  CHECK(j["ik"]["samples"] == 101);  // reference_dt 0.02 s over 2 s
  CHECK(j["ik"]["not_converged"] == 0);
  CHECK(j["mpc"].is_null());
  check_paths_agree(r.metrics, j);
  // A computed-torque reach has every metric except the MPC ones.
  for (const report::MetricInfo& path : report::metric_catalogue())
    if (!path.path.starts_with("mpc.")) {
      INFO(path.path);
      CHECK(report::metric_value(r.metrics, path.path).has_value());
    }

  // The thresholds scenarios/reach.toml ships pass on its own run.
  REQUIRE(j["thresholds"].size() == thresholds.size());
  for (const json& t : j["thresholds"]) {
    INFO(t.dump());
    CHECK(keys(t) == std::vector<std::string>{"metric", "op", "bound", "value", "passed", "message",
                                              "source"});
    CHECK(t["passed"] == true);
    CHECK(t["source"] == "scenario");
  }
  CHECK(j["thresholds"][0]["metric"] == "endpoint.final_error");
  CHECK(j["thresholds"][0]["op"] == "<=");
  CHECK(j["thresholds"][1]["op"] == "==");
  CHECK(j["thresholds"][1]["bound"] == true);
  CHECK(j["passed"] == true);

  // Doubles print round-trippably: the text parses back to the same document.
  CHECK(json::parse(j.dump(2)) == j);
}

TEST_CASE("metrics.json of an MPC reach has every metric path at its place", "[metrics]") {
  Scenario s = io::load_scenario(reach_file());
  // tau_max below the computed-torque peaks: some saturation.
  s.controller = ControllerSpec{.settings = MpcSettings{.tau_max = {0.085}, .hard_limits = true},
                                .model_error = {}};
  s.simulator.dt = 0.05;
  const Ran r = run_and_measure(s);
  REQUIRE(r.run.status == RunStatus::ok);
  const json j = report::to_json(r.metrics, {});
  REQUIRE(j["mpc"].is_object());
  CHECK(keys(j["mpc"]) == std::vector<std::string>{"solves", "solve_time_mean", "solve_time_p95",
                                                   "solve_time_max", "evaluations_mean",
                                                   "status_counts", "fallbacks", "max_violation"});
  CHECK(j["mpc"]["solves"] == 41);  // one per frame
  int counted = 0;
  for (const auto& [code, frames] : j["mpc"]["status_counts"].items())
    counted += frames.get<int>();
  CHECK(counted == 41);
  CHECK(j["mpc"]["solve_time_p95"].get<double>() <= j["mpc"]["solve_time_max"].get<double>());
  CHECK(j["torque"]["tau_max"] == json{0.085, 0.085});
  CHECK(j["torque"]["peak_abs"].get<double>() <= 0.085 * (1 + 1e-12));
  CHECK(j["torque"]["saturation_fraction"].get<double>() > 0);
  for (const report::MetricInfo& path : report::metric_catalogue()) {
    INFO(path.path);
    CHECK(report::find_path(j, path.path) != nullptr);
    if (path.path != "endpoint.settle_time" && path.path != "endpoint.first_time_within_tolerance")
      CHECK(report::metric_value(r.metrics, path.path).has_value());
  }
  check_paths_agree(r.metrics, j);
}

TEST_CASE("metrics.json of a diverged run", "[metrics]") {
  Scenario s = io::load_scenario(reach_file());
  // The torque overflows to infinity within a few steps (hard stops would keep it finite).
  std::get<ComputedTorqueSettings>(s.controller.settings).kp = {1e300};
  s.simulator.enforce_limits = false;
  const Ran r = run_and_measure(s);
  REQUIRE(r.run.status == RunStatus::diverged);
  const auto results =
      report::check_thresholds(r.metrics, report::thresholds_from_scenario(s.report));
  const json j = report::to_json(r.metrics, results);
  CHECK(j["run"]["status"] == "diverged");
  CHECK(j["run"]["diverged"] == true);
  CHECK(j["run"]["reason"] == r.run.reason);
  CHECK(j["run"]["diverged_at"] == r.run.diverged_at);
  CHECK(j["passed"] == false);
  // The last frame holds the non-finite torque that stopped the run.
  CHECK(j["torque"]["peak_abs"].is_null());
  CHECK_THAT(j["unavailable"]["torque.peak_abs"].get<std::string>(),
             Catch::StartsWith("channel 'tau' is not finite at frame "));
  // Whatever overflowed is null with a reason under its path.
  for (const char* block : {"joint_error", "endpoint_error", "endpoint", "torque", "limits"})
    for (const auto& [key, value] : j[block].items())
      if (value.is_null() && key != "tau_max") {
        INFO(block << "." << key);
        CHECK(j["unavailable"].contains(std::string(block) + "." + key));
      }
  const std::string junit = report::junit_xml("reach", results, report::divergence(r.metrics));
  CHECK_THAT(junit, Catch::Contains("<failure message=\"the run diverged at t = " +
                                    format_number(r.run.diverged_at) + " s: " + r.run.reason));
}
