// Tests of report/compare.cpp and compare_page.cpp: the same-task check, the best per metric by
// the catalogue's direction, compare.json and compare.html, for hand-written metrics documents.

#include "report/compare.hpp"

#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "html_fixture.hpp"
#include "report/html_text.hpp"
#include "report/metric_catalogue.hpp"

using skelarm::ArmModel;
using skelarm::Link;
using skelarm::report::best_runs;
using skelarm::report::compare_html;
using skelarm::report::compare_json;
using skelarm::report::CompareRun;
using skelarm::report::metric_catalogue;
using skelarm::report::task_difference;
using skelarm::report::TaskSignature;
using skelarm::test::html::count;
using skelarm::test::html::Json;

namespace {

ArmModel arm(double second_length = 0.8, double second_mass = 0.8, double second_max = 3.0) {
  return ArmModel(0.0,
                  {Link{.length = 1.0, .mass = 1.0, .inertia = 0.1}, Link{.length = second_length,
                                                                          .mass = second_mass,
                                                                          .inertia = 0.05,
                                                                          .q_min = -3.0,
                                                                          .q_max = second_max}});
}

TaskSignature task() {
  TaskSignature s{.arm = arm(), .time = {0.0, 0.5, 1.0}};
  s.task_reference = {{0.8, 1.36}, {0.7, 1.3}, {0.55, 1.21}};
  return s;
}

std::size_t metric_index(std::string_view path) {
  const auto& c = metric_catalogue();
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i].path == path) return i;
  FAIL("no metric " << path);
  return 0;
}

CompareRun run(const std::string& label, double final_error, bool reached, bool passed = true) {
  CompareRun r{.label = label, .dir = "runs/" + label, .report = label + "/report.html"};
  r.metrics = skelarm::test::html::sample_metrics();
  r.metrics["endpoint"]["final_error"] = final_error;
  r.metrics["endpoint"]["reached"] = reached;
  r.metrics["passed"] = passed;
  return r;
}

/// Three runs: ct is most accurate, pd did not reach, mpc alone has solve times.
std::vector<CompareRun> three_runs() {
  std::vector<CompareRun> runs = {run("ct", 1.85e-5, true), run("pd", 0.031, false, false),
                                  run("mpc", 2.2e-4, true)};
  runs[2].metrics = skelarm::test::html::sample_mpc_metrics();
  runs[2].metrics["endpoint"]["final_error"] = 2.2e-4;
  runs[0].metrics["torque"]["peak_abs"] = 0.093;
  runs[1].metrics["torque"]["peak_abs"] = 0.07;
  runs[2].metrics["torque"]["peak_abs"] = 0.07;
  return runs;
}

}  // namespace

TEST_CASE("task_difference names the first arm parameter that differs", "[compare]") {
  const TaskSignature a = task();
  CHECK(!task_difference(a, a));
  TaskSignature b = a;
  b.arm = arm(0.45);
  CHECK(task_difference(a, b) == "link 2 length 0.8 vs 0.45");
  b.arm = arm(0.8, 0.5);
  CHECK(task_difference(a, b) == "link 2 mass 0.8 vs 0.5");
  b.arm = arm(0.8, 0.8, 2.0);
  CHECK(task_difference(a, b) == "link 2 upper limit 3 vs 2");
  b.arm = ArmModel(0.0, {Link{.length = 1.0}});
  CHECK(task_difference(a, b) == "2 links vs 1");
  b.arm = ArmModel(0.1, a.arm.links());
  CHECK(task_difference(a, b) == "base length 0 vs 0.1");
}

TEST_CASE("task_difference compares the time base and the reference within 1e-9", "[compare]") {
  const TaskSignature a = task();
  TaskSignature b = a;
  b.time.push_back(1.5);
  b.task_reference.push_back({0.55, 1.21});
  CHECK(task_difference(a, b) == "3 log samples vs 4");
  b = a;
  b.time[1] = 0.51;
  CHECK(task_difference(a, b) == "log sample 2 time 0.5 vs 0.51");
  // Rounding-level differences are the same reference; a millimetre is not.
  b = a;
  b.task_reference[1].x() += 1e-12;
  CHECK(!task_difference(a, b));
  b.task_reference[1].x() = 0.701;
  CHECK(task_difference(a, b) == "reference p_r at t = 0.5 s: (0.7, 1.3) vs (0.701, 1.3)");
  b.task_reference.clear();
  CHECK(task_difference(a, b) == "a task-space reference vs none");
}

TEST_CASE("task_difference falls back on the joint reference q_ref", "[compare]") {
  TaskSignature a = task();
  a.task_reference.clear();
  a.joint_reference = Eigen::MatrixXd::Zero(3, 2);
  TaskSignature b = a;
  CHECK(!task_difference(a, b));
  b.joint_reference(2, 1) = 0.25;
  CHECK(task_difference(a, b) == "joint reference q_ref at t = 1 s: joint 2 0 vs 0.25");
  b.joint_reference.resize(0, 0);
  CHECK(task_difference(a, b) == "a joint reference q_ref vs none");
}

TEST_CASE("best_runs ranks by the catalogue's direction; undirected metrics are not ranked",
          "[compare]") {
  const auto runs = three_runs();
  const auto best = best_runs(runs);
  REQUIRE(best.size() == metric_catalogue().size());
  using V = std::vector<std::size_t>;
  CHECK(best[metric_index("endpoint.final_error")] == V{0});        // lower is better
  CHECK(best[metric_index("torque.peak_abs")] == V{1, 2});          // a tie: both
  CHECK(best[metric_index("endpoint.reached")] == V{0, 2});         // true beats false
  CHECK(best[metric_index("mpc.solve_time_mean")].empty());         // wall clock: no direction
  CHECK(best[metric_index("mpc.fallbacks")].empty());               // one run has it
  CHECK(best[metric_index("joint_error.rms_norm")] == V{0, 1, 2});  // all equal
}

TEST_CASE("compare.json puts every metric side by side with the best labels", "[compare]") {
  const auto runs = three_runs();
  const Json j = compare_json(runs);
  CHECK(j["schema_version"] == 1);
  CHECK(j["passed"] == false);
  CHECK(j["context"]["program"] == "skelarm");
  REQUIRE(j["runs"].size() == 3);
  CHECK(j["runs"][1] == Json::parse(R"({"label": "pd", "dir": "runs/pd", "scenario": "reach",
      "controller": "computed_torque", "passed": false})"));
  REQUIRE(j["metrics"].size() == metric_catalogue().size());
  for (const Json& m : j["metrics"]) {
    INFO(m["path"]);
    for (const CompareRun& r : runs) {
      const Json* v = skelarm::report::find_path(r.metrics, m["path"].get<std::string>());
      CHECK(m["values"][r.label] == (v ? *v : Json(nullptr)));
    }
  }
  const Json& final_error = j["metrics"][metric_index("endpoint.final_error")];
  CHECK(final_error["direction"] == "lower");
  CHECK(final_error["unit"] == "m");
  CHECK(final_error["best"] == Json::array({"ct"}));
  CHECK(j["metrics"][metric_index("endpoint.reached")]["direction"] == "higher");
  CHECK(j["metrics"][metric_index("mpc.solve_time_mean")]["direction"].is_null());
  CHECK(j["best"]["torque.peak_abs"] == Json::array({"pd", "mpc"}));
  CHECK(!j["best"].contains("mpc.solve_time_mean"));
  CHECK(Json::parse(j.dump()) == j);
}

TEST_CASE("compare.html marks the best values, links the runs and embeds the plots",
          "[compare][html]") {
  auto runs = three_runs();
  runs[1].label = "<pd & \"co\">";
  const std::vector<std::uint8_t> png =
      skelarm::test::html::solid_png(8, 8, skelarm::test::html::kPlotColour);
  const std::string html =
      compare_html(runs, {{.caption = "Joint torques", .png = png, .file = "plots/t.png"}});
  CHECK(html.find("<a href=\"ct/report.html\">ct</a>") != std::string::npos);
  CHECK(html.find("<pd & ") == std::string::npos);
  CHECK(html.find("&lt;pd &amp; &quot;co&quot;&gt;") != std::string::npos);
  const auto row = html.find("<tr data-metric=\"endpoint.final_error\">");
  REQUIRE(row != std::string::npos);
  const std::string tr = html.substr(row, html.find("</tr>", row) - row);
  CHECK(count(tr, "class=\"num best\"") == 1);
  CHECK(tr.find("<td class=\"num best\" data-run=\"ct\" title=\"1.85e-05\"><strong>1.85e-5"
                "</strong></td>") != std::string::npos);
  // A metric no run has gets no row; mpc's solve time has a row but no best mark.
  CHECK(html.find("data-metric=\"ik.retried\"") == std::string::npos);
  const auto mpc = html.find("<tr data-metric=\"mpc.solve_time_mean\">");
  REQUIRE(mpc != std::string::npos);
  CHECK(html.substr(mpc, html.find("</tr>", mpc) - mpc).find("best") == std::string::npos);
  CHECK(count(html, "src=\"data:image/png;base64,") == 1);
  CHECK(count(html, "<span class=\"badge fail\">FAIL</span>") == 1);
  CHECK(html.find("http://") == std::string::npos);
  CHECK(html.find("https://") == std::string::npos);
}
