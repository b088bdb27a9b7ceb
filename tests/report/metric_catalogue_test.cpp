// Tests of report/metric_catalogue.cpp: the table itself, metric_value, check_threshold_metrics,
// and the catalogue against metrics.json of real runs written by write_report (the CLI's path):
// every catalogued path is there with its kind, and every scalar leaf a threshold could name
// is catalogued.
#include "report/metric_catalogue.hpp"

#include <unistd.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <set>

#include "engine/io/input_error.hpp"
#include "engine/io/run_record.hpp"
#include "engine/io/scenario_file.hpp"
#include "reach_scenario.hpp"
#include "report/html_text.hpp"
#include "report/products.hpp"

using namespace skelarm;
using json = nlohmann::ordered_json;
namespace fs = std::filesystem;

namespace {

/// Scalar leaves of the metric blocks that are deliberately not threshold-able: integrals,
/// context figures and counts that say how much was measured rather than how well.
const std::set<std::string> kNotThresholdable = {
    "run.diverged_at",    "run.frames",         "run.duration",        "run.dt",
    "run.final_time",     "joint_error.iae",    "joint_error.ise",     "joint_error.itae",
    "endpoint_error.iae", "endpoint_error.ise", "endpoint_error.itae", "endpoint.tolerance",
    "endpoint.min_error", "ik.samples",         "mpc.solves",          "mpc.evaluations_mean",
    "mpc.max_violation",
};

/// metrics.json of scenario `s` as write_report writes it.
json metrics_json_of_run(const std::string& name, const Scenario& s) {
  BuiltRun built = build_run(s);
  ControlledRun run =
      simulate_controlled(built.plant, built.initial, *built.controller, built.options);
  run.log.extra["run"] = io::to_meta(io::run_record(built, run));
  // Per process: ctest runs the cases that share a name here in parallel processes.
  const fs::path dir =
      fs::temp_directory_path() / ("skelarm_catalogue_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const report::RunFacts facts = report::run_facts(s, built, run.log);
  report::write_report(run.log, facts,
                       {.context = {.scenario = s.name, .scenario_toml = io::save_scenario(s)}},
                       dir);
  std::ifstream in(dir / "metrics.json");
  const json j = json::parse(in);
  fs::remove_all(dir);
  return j;
}

const json& computed_torque_json() {
  static const json j = metrics_json_of_run(
      "ct", io::load_scenario(fs::path(SKELARM_SOURCE_DIR) / "scenarios" / "reach.toml"));
  return j;
}

const json& mpc_json() {
  // tau_max below the computed-torque peaks (some saturation), hard limits (a violation).
  static const json j = metrics_json_of_run(
      "mpc", test::reach_with("type = \"mpc\"\ntau_max = 0.085\nhard_limits = true", "0.05"));
  return j;
}

bool has_kind(const json& v, report::MetricKind kind) {
  switch (kind) {
    case report::MetricKind::boolean:
      return v.is_boolean();
    case report::MetricKind::count:
      return v.is_number_integer();
    case report::MetricKind::number:
      return v.is_number();
  }
  return false;
}

ThresholdSpec at_most(std::string metric, double max) {
  ThresholdSpec t;
  t.metric = std::move(metric);
  t.max = max;
  return t;
}

ThresholdSpec equal_to(std::string metric, bool value) {
  ThresholdSpec t;
  t.metric = std::move(metric);
  t.equals = value;
  return t;
}

std::string thrown_by(const Scenario& s) {
  try {
    report::check_threshold_metrics(s, "bad.toml");
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST_CASE("metric catalogue: unique dotted paths, units, descriptions, lookups", "[catalogue]") {
  std::set<std::string_view> paths;
  for (const report::MetricInfo& m : report::metric_catalogue()) {
    INFO(m.path);
    CHECK(paths.insert(m.path).second);
    CHECK(m.path.find('.') != std::string_view::npos);
    CHECK(m.value != nullptr);
    CHECK_FALSE(m.description.empty());
    CHECK((m.kind == report::MetricKind::boolean) ==
          (m.path == "endpoint.reached" || m.path == "run.diverged"));
    if (m.kind != report::MetricKind::number) CHECK(m.unit.empty());
    REQUIRE(report::find_metric(m.path) == &m);
  }
  CHECK(paths.size() == 27);
  CHECK(report::find_metric("torque") == nullptr);
  CHECK(report::catalogued_metric("torque.rms").unit == "N·m");
  CHECK_THROWS_WITH(report::catalogued_metric("torque"),
                    Catch::StartsWith("unknown metric 'torque' (known: joint_error.rms_norm, "));
  CHECK_THAT(report::metric_path_list(), Catch::EndsWith("mpc.fallbacks, run.diverged"));
}

TEST_CASE("the catalogue: unique paths, the boolean ones, lookup", "[catalogue]") {
  std::set<std::string_view> names;
  for (const report::MetricInfo& m : report::metric_catalogue()) {
    CHECK(names.insert(m.path).second);
    CHECK((m.kind == report::MetricKind::boolean) ==
          (m.path == "endpoint.reached" || m.path == "run.diverged"));
  }
  CHECK(names.size() == 27);
  REQUIRE(report::find_metric("ik.retried") != nullptr);
  CHECK(report::find_metric("ik.retried")->kind == report::MetricKind::count);
  REQUIRE(report::find_metric("torque.rms") != nullptr);
  CHECK(report::find_metric("torque.rms")->path == "torque.rms");
  CHECK(report::find_metric("torque") == nullptr);
}

TEST_CASE("a threshold on an unknown metric is located at its value in the file", "[catalogue]") {
  std::ifstream in(fs::path(SKELARM_SOURCE_DIR) / "scenarios" / "reach.toml");
  const std::string reach((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const Scenario s = io::parse_scenario(reach + "\"endpoint.final_eror\" = 1e-3\n", "t.toml");
  REQUIRE(s.report.thresholds.size() > 1);
  CHECK_THAT(thrown_by(s), Catch::Matches("t\\.toml:[0-9]+:[0-9]+: report\\.thresholds\\."
                                          "\"endpoint\\.final_eror\": unknown metric path "
                                          "\"endpoint\\.final_eror\"; did you mean "
                                          "\"endpoint\\.final_error\"\\?"));
}

TEST_CASE("every catalogued metric is in metrics.json of a real run with its kind", "[catalogue]") {
  std::set<std::string_view> seen_with_value;
  for (const json* doc : {&computed_torque_json(), &mpc_json()})
    for (const report::MetricInfo& m : report::metric_catalogue()) {
      INFO(m.path);
      const json* v = report::find_path(*doc, m.path);
      if (m.path.starts_with("mpc.") && (*doc)["mpc"].is_null()) continue;
      REQUIRE(v != nullptr);
      if (v->is_null()) {
        CHECK((*doc)["unavailable"].contains(std::string(m.path)));
        continue;
      }
      CHECK(has_kind(*v, m.kind));
      seen_with_value.insert(m.path);
    }
  // Between a computed-torque and an MPC reach every metric has a value somewhere.
  CHECK(seen_with_value.size() == report::metric_catalogue().size());
}

TEST_CASE("every scalar leaf of metrics.json a threshold could name is catalogued", "[catalogue]") {
  // Leaves by path: a leaf that is an array, object or string in either run is not a scalar
  // (tau_max is null without a bound, an array with one).
  const auto docs = {&computed_torque_json(), &mpc_json()};
  std::set<std::string> scalars, non_scalars;
  for (const json* doc : docs)
    for (const char* block :
         {"run", "joint_error", "endpoint_error", "endpoint", "torque", "limits", "ik", "mpc"}) {
      const json& b = (*doc)[block];
      if (b.is_null()) continue;
      for (const auto& [key, value] : b.items()) {
        const std::string path = std::string(block) + "." + key;
        const bool scalar = !(value.is_object() || value.is_array() || value.is_string());
        (scalar ? scalars : non_scalars).insert(path);
      }
    }
  CHECK(scalars.size() > report::metric_catalogue().size());
  for (const std::string& path : scalars) {
    if (non_scalars.count(path)) continue;
    INFO(path);
    // Catalogued, or deliberately left out: a new leaf must be put in one of the two lists.
    CHECK((report::find_metric(path) != nullptr) != (kNotThresholdable.count(path) == 1));
  }
}

TEST_CASE("check_threshold_metrics accepts the catalogue and locates what it rejects",
          "[catalogue]") {
  Scenario s = io::load_scenario(fs::path(SKELARM_SOURCE_DIR) / "scenarios" / "reach.toml");
  REQUIRE_FALSE(s.report.thresholds.empty());
  CHECK_NOTHROW(report::check_threshold_metrics(s, "reach.toml"));

  s.report.thresholds = {at_most("endpoint.final_eror", 1.0)};
  CHECK(thrown_by(s) ==
        "bad.toml: report.thresholds.\"endpoint.final_eror\": unknown metric path "
        "\"endpoint.final_eror\"; did you mean \"endpoint.final_error\"?");
  s.report.thresholds = {at_most("wobble", 1.0)};
  CHECK_THAT(thrown_by(s),
             Catch::StartsWith("bad.toml: report.thresholds.\"wobble\": unknown metric path "
                               "\"wobble\"; expected one of: joint_error.rms_norm, "));
  s.report.thresholds = {at_most("endpoint.reached", 1.0)};
  CHECK(thrown_by(s) ==
        "bad.toml: report.thresholds.\"endpoint.reached\": expected true or false "
        "(\"endpoint.reached\" is a boolean metric), got 1");
  s.report.thresholds = {equal_to("endpoint.final_error", true)};
  CHECK(thrown_by(s) ==
        "bad.toml: report.thresholds.\"endpoint.final_error\": expected a number (the largest "
        "allowed value of \"endpoint.final_error\"), got a boolean (true)");
  s.report.thresholds = {at_most("limits.contacts", 0.0), equal_to("run.diverged", false)};
  CHECK_NOTHROW(report::check_threshold_metrics(s, "ok.toml"));
}
