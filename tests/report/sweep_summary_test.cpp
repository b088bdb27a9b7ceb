// Tests of report/sweep_summary.cpp and sweep_pages.cpp for hand-written metrics documents: the
// summary holds no wall-clock metric, failures reach summary.md and JUnit, and the plots show
// the threshold and, for random axes, the quantiles.

#include "report/sweep_summary.hpp"

#include <catch2/catch.hpp>

using namespace skelarm;
using Json = nlohmann::ordered_json;

namespace {

Json metrics_with(double final_error) {
  return Json{{"run", {{"diverged", false}, {"controller", "pd"}}},
              {"endpoint", {{"final_error", final_error}}},
              {"mpc", {{"solve_time_mean", 0.5}}},
              {"thresholds",
               {{{"metric", "endpoint.final_error"},
                 {"op", "<="},
                 {"bound", 0.5},
                 {"value", final_error},
                 {"passed", final_error <= 0.5},
                 {"message", "endpoint.final_error too large"}}}}};
}

Json header(const char* kind) {
  return Json{{"scenario", "reach"},
              {"axes", {{{"key", "controller.kp"}, {"kind", kind}, {"label", "kp"}}}}};
}

}  // namespace

TEST_CASE("a sweep summary lists values, verdicts and failures without wall times",
          "[report][sweep]") {
  report::SweepSummary s(header("list"), 3);
  for (int i = 0; i < 2; ++i)
    s.add({.index = static_cast<std::size_t>(i),
           .name = "kp-" + std::to_string(i),
           .values = {{"controller.kp", 100 * (i + 1)}},
           .folder = "kp-" + std::to_string(i),
           .exit_code = i,
           .passed = i == 0},
          metrics_with(0.25 + i));
  s.add_missing("kp-2 (index 2)");
  const Json doc = Json::parse(s.summary_json());
  CHECK(doc["runs_total"] == 3);
  CHECK(doc["counts"]["missing"] == 1);
  CHECK(doc["passed"] == false);
  CHECK(doc["runs"][1]["metrics"]["endpoint.final_error"] == 1.25);
  CHECK_FALSE(doc["runs"][1]["metrics"].contains("mpc.solve_time_mean"));
  const std::string md = s.summary_md();
  CHECK(md.find("# Sweep of reach: FAIL") == 0);
  CHECK(md.find("| kp-1 | controller.kp = 200 | endpoint.final_error = 1.25 (bound <= 0.5) |") !=
        std::string::npos);
  CHECK(md.find("- kp-2 (index 2)") != std::string::npos);
  const std::string junit = s.junit_xml();
  CHECK(junit.find("tests=\"4\" failures=\"1\"") != std::string::npos);
  CHECK(junit.find("<failure message=\"endpoint.final_error too large\"/>") != std::string::npos);
  const std::string html = s.index_html();
  CHECK(html.find("<a href=\"kp-1/report.html\">kp-1</a>: controller.kp = 200") !=
        std::string::npos);
  CHECK(html.find("endpoint.final_error against controller.kp") != std::string::npos);
  CHECK(html.find("stroke=\"#d62728\"") != std::string::npos);  // the threshold
  CHECK(html.find("distribution") == std::string::npos);        // no random axis
}

TEST_CASE("a Monte-Carlo sweep is plotted as a histogram with its quantiles", "[report][sweep]") {
  report::SweepSummary s(header("uniform"), 101);
  for (int i = 0; i <= 100; ++i)
    s.add({.index = static_cast<std::size_t>(i),
           .name = "sample-" + std::to_string(i),
           .values = {{"controller.kp", i}},
           .folder = "s",
           .exit_code = 0,
           .passed = true},
          metrics_with(i / 1000.0));
  const std::string html = s.index_html();
  CHECK(html.find("endpoint.final_error over 101 runs: 5 % 0.005, median 0.05, 95 % 0.095") !=
        std::string::npos);
  CHECK(html.find("against controller.kp") == std::string::npos);
}
