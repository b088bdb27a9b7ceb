// Thresholds: the command-line form, the scenario form, checking (pass, fail, equal bound,
// boolean, unavailable metric) with the messages, and the overall verdict.
#include "report/thresholds.hpp"

#include <catch2/catch.hpp>

#include "report/metric_catalogue.hpp"

using namespace skelarm;
using report::Threshold;

namespace {

// Every message that names a threshold's text starts with it.
std::string thrown_by(std::string_view text) {
  try {
    report::parse_threshold(text);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "(no exception)";
}

}  // namespace

TEST_CASE("parse_threshold reads the command-line forms", "[metrics]") {
  const Threshold a = report::parse_threshold("endpoint.final_error<=1e-4");
  CHECK(a.metric == "endpoint.final_error");
  CHECK(a.op == Threshold::Op::le);
  CHECK(a.bound == 1e-4);
  CHECK(a.source == "command line");
  const Threshold b = report::parse_threshold("  joint_error.rms_norm <= +2.5 ");
  CHECK(b.metric == "joint_error.rms_norm");
  CHECK(b.bound == 2.5);
  const Threshold c = report::parse_threshold("endpoint.reached==true");
  CHECK(c.op == Threshold::Op::eq);
  CHECK(c.bool_bound);
  const Threshold d = report::parse_threshold("run.diverged == false");
  CHECK(d.metric == "run.diverged");
  CHECK_FALSE(d.bool_bound);
  CHECK(report::describe(a) == "endpoint.final_error <= 1e-04");
  CHECK(report::describe(c) == "endpoint.reached == true");
  // Every known metric parses in the form its kind takes.
  for (const report::MetricInfo& m : report::metric_catalogue()) {
    const std::string text =
        std::string(m.path) + (m.kind == report::MetricKind::boolean ? "==true" : "<=1");
    CHECK(report::parse_threshold(text).metric == m.path);
  }
}

TEST_CASE("parse_threshold rejects bad text with a message naming it", "[metrics]") {
  CHECK_THAT(thrown_by("foo.bar<=1"),
             Catch::StartsWith("unknown metric 'foo.bar' (known: joint_error.rms_norm, "
                               "joint_error.max_norm, ") &&
                 Catch::EndsWith("mpc.fallbacks, run.diverged)"));
  CHECK(thrown_by("endpoint.reached<=1") ==
        "threshold 'endpoint.reached<=1': 'endpoint.reached' is a boolean metric: use "
        "endpoint.reached==true or endpoint.reached==false");
  CHECK(thrown_by("joint_error.rms_norm==true") ==
        "threshold 'joint_error.rms_norm==true': 'joint_error.rms_norm' is a numeric metric: "
        "use joint_error.rms_norm<=NUMBER (an inclusive maximum)");
  CHECK(thrown_by("joint_error.rms_norm<=abc") ==
        "threshold 'joint_error.rms_norm<=abc': 'abc' is not a finite number");
  CHECK(thrown_by("joint_error.rms_norm<=1e-4x") ==
        "threshold 'joint_error.rms_norm<=1e-4x': '1e-4x' is not a finite number");
  CHECK(thrown_by("joint_error.rms_norm<=inf") ==
        "threshold 'joint_error.rms_norm<=inf': 'inf' is not a finite number");
  CHECK(thrown_by("joint_error.rms_norm<=") ==
        "threshold 'joint_error.rms_norm<=': '' is not a finite number");
  CHECK(thrown_by("endpoint.reached==yes") ==
        "threshold 'endpoint.reached==yes': 'yes' is not true or false");
  CHECK(thrown_by("joint_error.rms_norm<0.1") ==
        "threshold 'joint_error.rms_norm<0.1': unsupported comparison; use METRIC<=NUMBER (an "
        "inclusive maximum) or METRIC==true|false");
  CHECK(thrown_by("joint_error.rms_norm>=0.1") ==
        "threshold 'joint_error.rms_norm>=0.1': unsupported comparison; use METRIC<=NUMBER (an "
        "inclusive maximum) or METRIC==true|false");
  CHECK(thrown_by("joint_error.rms_norm") ==
        "threshold 'joint_error.rms_norm': expected METRIC<=NUMBER or METRIC==true|false");
}

TEST_CASE("thresholds from the scenario and merging with the command line", "[metrics]") {
  ReportSpec spec;
  spec.thresholds.push_back({.metric = "endpoint.final_error", .max = 1e-3});
  spec.thresholds.push_back({.metric = "endpoint.reached", .equals = true});
  const std::vector<Threshold> from_file = report::thresholds_from_scenario(spec);
  REQUIRE(from_file.size() == 2);
  CHECK(from_file[0] ==
        Threshold{"endpoint.final_error", Threshold::Op::le, 1e-3, false, "scenario"});
  CHECK(from_file[1] == Threshold{"endpoint.reached", Threshold::Op::eq, 0.0, true, "scenario"});
  CHECK_THROWS_WITH(report::threshold_from_spec({"endpoint.reached", 1.0, std::nullopt}),
                    "report.thresholds: 'endpoint.reached' is a boolean metric: use "
                    "endpoint.reached==true or endpoint.reached==false");

  const std::vector<Threshold> merged =
      report::merge_thresholds(from_file, {report::parse_threshold("endpoint.final_error<=5e-4"),
                                           report::parse_threshold("torque.peak_abs<=1")});
  REQUIRE(merged.size() == 3);
  CHECK(merged[0].bound == 5e-4);
  CHECK(merged[0].source == "command line");
  CHECK(merged[1].metric == "endpoint.reached");
  CHECK(merged[2].metric == "torque.peak_abs");
}

TEST_CASE("check_thresholds: pass, fail, equal bound, boolean, unavailable", "[metrics]") {
  report::Metrics m;
  m.endpoint.final_error = 1e-4;
  m.endpoint.reached = false;
  m.unavailable.emplace_back("endpoint.settle_time",
                             "the final endpoint is outside the tolerance 0.02 m");
  m.unavailable.emplace_back("mpc", "the run has no MPC solver (no 'mpc_status' channel)");
  m.limits.contacts = 0;

  const auto results =
      report::check_thresholds(m, {report::parse_threshold("endpoint.final_error<=1e-4"),
                                   report::parse_threshold("endpoint.final_error<=5e-5"),
                                   report::parse_threshold("endpoint.reached==true"),
                                   report::parse_threshold("endpoint.reached==false"),
                                   report::parse_threshold("endpoint.settle_time<=2"),
                                   report::parse_threshold("mpc.fallbacks<=0"),
                                   report::parse_threshold("limits.contacts<=0"),
                                   report::parse_threshold("run.diverged==false")});
  REQUIRE(results.size() == 8);
  CHECK(results[0].passed);  // equal to the bound: inclusive
  CHECK(results[0].message == "endpoint.final_error = 1e-04 <= 1e-04");
  CHECK_FALSE(results[1].passed);
  CHECK(results[1].message == "endpoint.final_error = 1e-04 exceeds the bound 5e-05");
  CHECK_FALSE(results[2].passed);
  CHECK(results[2].message == "endpoint.reached = false, expected true");
  CHECK(results[3].passed);
  CHECK(results[3].message == "endpoint.reached = false");
  CHECK_FALSE(results[4].passed);
  CHECK_FALSE(results[4].value.has_value());
  CHECK(results[4].message ==
        "endpoint.settle_time is unavailable (the final endpoint is outside the tolerance "
        "0.02 m), so endpoint.settle_time <= 2 cannot be checked");
  CHECK_FALSE(results[5].passed);
  CHECK(results[5].message ==
        "mpc.fallbacks is unavailable (the run has no MPC solver (no 'mpc_status' channel)), so "
        "mpc.fallbacks <= 0 cannot be checked");
  CHECK(results[6].passed);
  CHECK(results[7].passed);
  CHECK(results[7].message == "run.diverged = false");

  CHECK_FALSE(report::overall_passed(m, results));
  const std::vector<report::ThresholdResult> good = {results[0], results[3], results[6]};
  CHECK(report::overall_passed(m, good));
  CHECK(report::overall_passed(m, {}));
  m.run.status = RunStatus::diverged;
  CHECK_FALSE(report::overall_passed(m, good));
  const auto diverged =
      report::check_thresholds(m, {report::parse_threshold("run.diverged==false")});
  CHECK(diverged[0].message == "run.diverged = true, expected false");

  // A hand-made threshold whose op does not fit its metric is refused, not silently read.
  CHECK_THROWS_WITH(
      report::check_thresholds(
          m, {Threshold{"endpoint.reached", Threshold::Op::le, 1, false, "command line"}}),
      Catch::StartsWith("threshold 'endpoint.reached <= 1': 'endpoint.reached' is a boolean"));
}
