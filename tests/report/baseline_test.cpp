// Regression gating against a baseline metrics.json: the --max-regression forms, the comparison
// rules (worse by more than the margin fails, "new" metrics pass, a lost metric fails, a zero
// baseline), a bad baseline file, the metrics.json block and the JUnit cases.
#include "report/baseline.hpp"

#include <unistd.h>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "engine/io/input_error.hpp"
#include "report/metrics_json.hpp"

using namespace skelarm;
using Catch::Contains;
using json = nlohmann::ordered_json;

namespace {

/// Metrics with a few catalogued values set (the rest unavailable).
report::Metrics sample_metrics(double final_error, double torque_rms) {
  report::Metrics m;
  m.endpoint.final_error = final_error;
  m.torque.rms = torque_rms;
  m.limits.time_at_limit = 0.0;
  return m;
}

json baseline_doc(double final_error, double torque_rms) {
  return {{"schema_version", 1},
          {"endpoint", {{"final_error", final_error}}},
          {"torque", {{"rms", torque_rms}}},
          {"limits", {{"time_at_limit", 0.0}}}};
}

const report::BaselineResult& find(const std::vector<report::BaselineResult>& results,
                                   const std::string& metric) {
  for (const report::BaselineResult& r : results)
    if (r.metric == metric) return r;
  FAIL("no comparison of " << metric);
  throw;
}

std::filesystem::path scratch(const std::string& name, const std::string& text) {
  const auto dir =
      std::filesystem::temp_directory_path() / ("skelarm_baseline_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::ofstream(dir / name, std::ios::binary) << text;
  return dir / name;
}

}  // namespace

TEST_CASE("apply_max_regression: N% for all metrics, METRIC<=+N% for one", "[baseline]") {
  report::RegressionMargins m;
  CHECK(m.all_percent == 10.0);  // the documented default
  report::apply_max_regression(m, "25%");
  CHECK(m.all_percent == 25.0);
  report::apply_max_regression(m, "endpoint.final_error<=+5%");
  report::apply_max_regression(m, " torque.rms <= 2.5 % ");
  CHECK(m.percent_for("endpoint.final_error") == 5.0);
  CHECK(m.percent_for("torque.rms") == 2.5);
  CHECK(m.percent_for("joint_error.rms_norm") == 25.0);
  report::apply_max_regression(m, "endpoint.final_error<=7%");  // replaces, not appends
  CHECK(m.percent_for("endpoint.final_error") == 7.0);
  CHECK(m.per_metric.size() == 2);

  CHECK_THROWS_WITH(report::apply_max_regression(m, "10"), Contains("expected N%"));
  CHECK_THROWS_WITH(report::apply_max_regression(m, "-5%"), Contains("expected N%"));
  CHECK_THROWS_WITH(report::apply_max_regression(m, "nan%"), Contains("expected N%"));
  CHECK_THROWS_WITH(report::apply_max_regression(m, "foo.bar<=5%"),
                    Contains("unknown metric 'foo.bar'"));
  CHECK_THROWS_WITH(report::apply_max_regression(m, "limits.contacts<=5%"),
                    Contains("has no better direction"));
  CHECK_THROWS_WITH(report::apply_max_regression(m, "mpc.solve_time_max<=5%"),
                    Contains("has no better direction"));
}

TEST_CASE("compare_with_baseline: worse by more than the margin fails, within it passes",
          "[baseline]") {
  report::RegressionMargins margins;
  report::apply_max_regression(margins, "torque.rms<=+50%");
  const auto results =
      report::compare_with_baseline(sample_metrics(1.2e-3, 1.4), baseline_doc(1e-3, 1.0), margins);
  const report::BaselineResult& e = find(results, "endpoint.final_error");
  CHECK_FALSE(e.passed);  // +20 % against the default 10 %
  CHECK(e.change == Approx(20.0));
  CHECK(e.margin == 10.0);
  CHECK_THAT(e.message, Contains("worse than allowed"));
  const report::BaselineResult& t = find(results, "torque.rms");
  CHECK(t.passed);  // +40 % within its own 50 %
  CHECK(t.change == Approx(40.0));
  CHECK_FALSE(report::baseline_passed(results));

  // Better is always fine, and exactly at the margin passes (inclusive like a threshold).
  const auto better =
      report::compare_with_baseline(sample_metrics(0.5e-3, 1.1), baseline_doc(1e-3, 1.0), {});
  CHECK(report::baseline_passed(better));
}

TEST_CASE("compare_with_baseline: new, lost and zero-baseline metrics", "[baseline]") {
  json old = baseline_doc(1e-3, 1.0);
  old["torque"]["rms"] = nullptr;               // the baseline could not compute it
  old["endpoint_error"] = {{"rms_norm", 0.5}};  // this run cannot
  old["limits"]["time_at_limit"] = 0.0;
  report::Metrics m = sample_metrics(1e-3, 1.0);
  m.limits.time_at_limit = 0.004;  // 0 → 0.004 s: a real increase over a zero baseline
  const auto results = report::compare_with_baseline(m, old, {});
  const report::BaselineResult& t = find(results, "torque.rms");
  CHECK(t.is_new);
  CHECK(t.passed);
  const report::BaselineResult& lost = find(results, "endpoint_error.rms_norm");
  CHECK_FALSE(lost.passed);
  CHECK_THAT(lost.message, Contains("unavailable in this run"));
  const report::BaselineResult& zero = find(results, "limits.time_at_limit");
  CHECK_FALSE(zero.passed);
  CHECK_FALSE(zero.change.has_value());
  // Metrics neither side has are not listed.
  for (const report::BaselineResult& r : results)
    CHECK(r.metric != "mpc.fallbacks");

  m.limits.time_at_limit = 0.0;  // 0 → 0: passes
  CHECK(find(report::compare_with_baseline(m, old, {}), "limits.time_at_limit").passed);
}

TEST_CASE("read_baseline: a bad file is an InputError naming it", "[baseline]") {
  CHECK_THROWS_AS(report::read_baseline("/nonexistent/metrics.json"), io::InputError);
  CHECK_THROWS_WITH(report::read_baseline(scratch("bad.json", "{ not json")),
                    Contains("bad.json: not a JSON document"));
  CHECK_THROWS_WITH(report::read_baseline(scratch("array.json", "[1, 2]")),
                    Contains("array.json: expected a metrics.json object"));
  CHECK_THROWS_WITH(report::read_baseline(scratch("v2.json", "{\"schema_version\": 2}")),
                    Contains("\"schema_version\": 1"));
  const report::BaselineFile ok =
      report::read_baseline(scratch("ok.json", baseline_doc(1e-3, 1.0).dump()));
  CHECK(ok.sha256.size() == 64);
  CHECK(ok.doc["torque"]["rms"] == 1.0);
}

TEST_CASE("the baseline block of metrics.json and its JUnit cases", "[baseline][junit]") {
  const report::Metrics m = sample_metrics(2e-3, 1.0);
  report::BaselineOutcome b{.file = {.file = "old/metrics.json", .sha256 = "ab"}};
  b.results = report::compare_with_baseline(m, baseline_doc(1e-3, 1.0), {});
  const json j = report::to_json(m, {}, &b);
  CHECK(j["passed"] == false);
  const json& block = j["baseline"];
  CHECK(block["file"] == "old/metrics.json");
  CHECK(block["passed"] == false);
  const json& e = block["metrics"]["endpoint.final_error"];
  CHECK(e["baseline"] == 1e-3);
  CHECK(e["value"] == 2e-3);
  CHECK(e["change"].get<double>() == Approx(100.0));
  CHECK(e["margin"] == 10.0);
  CHECK(e["status"] == "failed");
  CHECK(block["metrics"]["torque.rms"]["status"] == "passed");

  const std::vector<report::JunitCase> cases = report::baseline_cases(b, 0.3);
  REQUIRE_FALSE(cases.empty());
  bool seen = false;
  for (const report::JunitCase& c : cases) {
    CHECK(c.time_s == 0.3);
    if (c.name != "baseline:endpoint.final_error") continue;
    seen = true;
    REQUIRE(c.failure);
    CHECK(c.failure_type == "baseline");
  }
  CHECK(seen);
  // Without a baseline metrics.json has no such block.
  CHECK_FALSE(report::to_json(m, {}).contains("baseline"));
}
