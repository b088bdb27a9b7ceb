// Tests of report/batch.cpp: best-value marking, links, escaping and summary.json of the batch
// comparison page, for hand-written metrics documents of four controllers on one task.

#include "report/batch.hpp"

#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "html_fixture.hpp"

using skelarm::report::batch_columns;
using skelarm::report::batch_index_html;
using skelarm::report::batch_summary;
using skelarm::report::BatchRow;
using skelarm::report::best_rows;
using skelarm::test::html::controllers;
using skelarm::test::html::count;
using skelarm::test::html::Json;

namespace {

std::size_t column(std::string_view path) {
  const auto& c = batch_columns();
  for (std::size_t i = 0; i < c.size(); ++i)
    if (c[i].path == path) return i;
  FAIL("no column " << path);
  return 0;
}

/// The <td> of row `run` for `metric` (from its opening tag to </td>).
std::string cell(const std::string& html, const std::string& run, const std::string& metric) {
  const auto tr = html.find("<tr data-run=\"" + run + "\">");
  REQUIRE(tr != std::string::npos);
  const auto end = html.find("</tr>", tr);
  const auto td = html.find("data-metric=\"" + metric + "\"", tr);
  if (td == std::string::npos || td > end) return {};
  const auto open = html.rfind("<td", td);
  return html.substr(open, html.find("</td>", td) + 5 - open);
}

}  // namespace

TEST_CASE("best_rows marks the lowest value of each column, all rows on a tie", "[html][batch]") {
  const auto rows = controllers();
  const auto best = best_rows(rows);
  REQUIRE(best.size() == batch_columns().size());
  using V = std::vector<std::size_t>;
  CHECK(best[column("endpoint.final_error")] == V{0});
  CHECK(best[column("torque.peak_abs")] == V{2, 3});             // PD and MPC tie
  CHECK(best[column("endpoint.settle_time")] == V{1, 3});        // PD's null is no candidate
  CHECK(best[column("mpc.solve_time_mean")].empty());            // one MPC run: nothing to compare
  CHECK(best[column("joint_error.rms_norm")] == V{0, 1, 2, 3});  // all equal in the fixture
  // A single run is no comparison.
  CHECK(best_rows({rows[0]})[column("endpoint.final_error")].empty());
}

TEST_CASE("index.html marks the best values bold, links each run and sorts", "[html][batch]") {
  const auto rows = controllers();
  const std::string html = batch_index_html(rows);

  const std::string best = cell(html, "reach_ct", "endpoint.final_error");
  CHECK(best ==
        "<td class=\"num best\" data-metric=\"endpoint.final_error\" data-sort=\"1.85e-05\" "
        "title=\"1.85e-05\"><strong>1.85e-5</strong></td>");
  CHECK(cell(html, "reach_pd", "endpoint.final_error") ==
        "<td class=\"num\" data-metric=\"endpoint.final_error\" data-sort=\"0.031\" "
        "title=\"0.031\">0.031</td>");
  CHECK(cell(html, "reach_pd", "torque.peak_abs").find("best") != std::string::npos);
  CHECK(cell(html, "reach_mpc", "torque.peak_abs").find("<strong>0.07</strong>") !=
        std::string::npos);
  CHECK(cell(html, "reach_ct", "torque.peak_abs").find("best") == std::string::npos);
  CHECK(cell(html, "reach_mpc", "mpc.solve_time_mean").find("best") == std::string::npos);
  // Counted over the page: 1 + 2 + 2 + 4 (joint RMS) + 4 (endpoint RMS) + 4 (∫τ²) best cells.
  CHECK(count(html, "class=\"num best\"") == 17);
  CHECK(count(html, "<strong>") == 17 + 1);  // + the word "bold" in the note

  // Missing values sort last: empty sort key and n/a.
  CHECK(count(html, "<td class=\"na\" data-sort=\"\">n/a</td>") == 1 + 3);  // settle + 3 MPC
  // Links, results, sorting script.
  for (const char* name : {"reach_ct", "reach_ff", "reach_pd", "reach_mpc"})
    CHECK(html.find(std::string("<a href=\"") + name + "/report.html\">" + name + "</a>") !=
          std::string::npos);
  CHECK(count(html, "<span class=\"badge pass\">PASS</span>") == 3);
  CHECK(count(html, "<span class=\"badge fail\">FAIL</span>") == 1);
  CHECK(count(html, "<button type=\"button\" class=\"sort\">") == 4 + batch_columns().size());
  CHECK(html.find("addEventListener('click', function () { sortBy(col); })") != std::string::npos);
  CHECK(html.find("3 passed, 1 failed") != std::string::npos);
  CHECK(html.find("http://") == std::string::npos);
  CHECK(html.find("https://") == std::string::npos);
  CHECK(html.find("src=") == std::string::npos);
  CHECK(count(html, "<script") == 1);
}

TEST_CASE("index.html escapes names, labels and link targets", "[html][batch]") {
  const std::string hostile = "<script>alert(1)</script>\"'&";
  auto rows = controllers();
  rows[0].name = hostile;
  rows[0].scenario = hostile;
  rows[0].controller = hostile;
  rows[0].report = "runs/" + hostile + " #1?.html";
  rows[1].report = "javascript:alert(1)";
  rows[2].report.clear();
  const std::string html = batch_index_html(rows, hostile);
  CHECK(html.find(hostile) == std::string::npos);
  CHECK(html.find("<script>alert") == std::string::npos);
  CHECK(count(html, "<script") == 1);
  const std::string escaped = "&lt;script&gt;alert(1)&lt;/script&gt;&quot;&#39;&amp;";
  CHECK(html.find("<title>" + escaped + "</title>") != std::string::npos);
  CHECK(html.find("<tr data-run=\"" + escaped + "\"><td data-sort=\"" + escaped + "\">") !=
        std::string::npos);
  CHECK(
      html.find("<a href=\"runs/%3Cscript%3Ealert%281%29%3C/script%3E%22%27%26%20%231%3F.html\">" +
                escaped + "</a>") != std::string::npos);
  // A scheme cannot survive as a scheme; a run without a report has no link.
  CHECK(html.find("href=\"javascript%3Aalert%281%29\"") != std::string::npos);
  CHECK(html.find("<td data-sort=\"reach_pd\">reach_pd</td>") != std::string::npos);
  CHECK(count(html, "<a href=") == 3);
}

TEST_CASE("summary.json lists each run with its headline metrics", "[html][batch]") {
  const auto rows = controllers();
  const Json s = batch_summary(rows);
  CHECK(s["schema_version"] == 1);
  CHECK(s["context"] == Json::parse(R"({"program": "skelarm", "version": "0.1.0",
      "git_revision": "3876c27", "build_type": "Release"})"));
  CHECK(s["counts"] == Json::parse(R"({"runs": 4, "passed": 3, "failed": 1, "diverged": 0})"));
  CHECK(s["passed"] == false);
  REQUIRE(s["runs"].size() == 4);
  const Json& pd = s["runs"][2];
  CHECK(pd["name"] == "reach_pd");
  CHECK(pd["controller"] == "pd");
  CHECK(pd["task"] == "reaching");
  CHECK(pd["passed"] == false);
  CHECK(pd["report"] == "reach_pd/report.html");
  CHECK(pd["failed_thresholds"] == Json::array({"endpoint.final_error"}));
  // Exact values, in column order, null when unavailable.
  const Json& metrics = pd["metrics"];
  REQUIRE(metrics.size() == batch_columns().size());
  std::size_t i = 0;
  for (const auto& [key, value] : metrics.items())
    CHECK(key == batch_columns()[i++].path);
  CHECK(metrics["endpoint.final_error"] == 0.031);
  CHECK(metrics["joint_error.rms_norm"] == 7.3e-05);
  CHECK(metrics["endpoint.settle_time"].is_null());
  CHECK(metrics["mpc.solve_time_mean"].is_null());
  CHECK(s["runs"][3]["metrics"]["mpc.solve_time_mean"] == 0.0021);
  CHECK(s["runs"][0]["failed_thresholds"] == Json::array());
  CHECK(s["best"]["endpoint.final_error"] == Json::array({"reach_ct"}));
  CHECK(s["best"]["torque.peak_abs"] == Json::array({"reach_pd", "reach_mpc"}));
  CHECK(s["best"]["mpc.solve_time_mean"] == Json::array());
  // The dump round-trips the doubles exactly.
  CHECK(Json::parse(s.dump()) == s);

  // A run without a metrics document (it failed before writing one).
  BatchRow broken;
  broken.name = "broken";
  const Json b = batch_summary({broken});
  CHECK(b["context"] == Json::object());
  CHECK(b["runs"][0]["metrics"]["endpoint.final_error"].is_null());
  CHECK(b["counts"]["failed"] == 1);
  CHECK_NOTHROW(batch_index_html({broken}));
}

namespace {

/// The four controllers on reach, then the same four on a second scenario where every error is
/// ten times larger: ranked across scenarios, the second scenario would have no best at all.
std::vector<BatchRow> two_scenarios() {
  auto rows = controllers();
  for (BatchRow row : controllers()) {
    row.name += "_j";
    row.scenario = "joint_reach";
    row.metrics["endpoint"]["final_error"] =
        10 * row.metrics["endpoint"]["final_error"].get<double>();
    rows.push_back(std::move(row));
  }
  return rows;
}

}  // namespace

TEST_CASE("best values are marked among the runs of one scenario, never across scenarios",
          "[html][batch]") {
  auto rows = two_scenarios();
  using V = std::vector<std::size_t>;
  CHECK(best_rows(rows)[column("endpoint.final_error")] == V{0, 4});
  CHECK(best_rows(rows)[column("torque.peak_abs")] == V{2, 3, 6, 7});
  CHECK(batch_summary(rows)["best"]["endpoint.final_error"] ==
        Json::array({"reach_ct", "reach_ct_j"}));
  // A scenario of one run has nothing to be compared with.
  BatchRow solo = controllers()[0];
  solo.name = "solo";
  solo.scenario = "solo";
  solo.metrics["endpoint"]["final_error"] = 1e-9;
  rows.push_back(solo);
  CHECK(best_rows(rows)[column("endpoint.final_error")] == V{0, 4});
  const std::string html = batch_index_html(rows);
  CHECK(cell(html, "solo", "endpoint.final_error").find("best") == std::string::npos);
  CHECK(cell(html, "reach_ct_j", "endpoint.final_error").find("best") != std::string::npos);
}

TEST_CASE("index.html groups its columns and shows thumbnails, failed thresholds and comparisons",
          "[html][batch]") {
  auto rows = controllers();
  rows[0].thumbnail_png = skelarm::test::html::solid_png(16, 12, skelarm::test::html::kPathColour);
  rows[2].metrics["thresholds"][0]["message"] = "endpoint.final_error = 0.031 exceeds 1e-04";
  rows[2].metrics["thresholds"][0]["value"] = 0.031;
  for (BatchRow& r : rows)
    r.compare = "reach/compare.html";
  const std::string html = batch_index_html(rows);
  CHECK(count(html, "<th class=\"group\" scope=\"colgroup\"") == 4);
  CHECK(html.find("<th class=\"group\" scope=\"colgroup\" colspan=\"4\">run</th><th "
                  "class=\"group\" scope=\"colgroup\" colspan=\"3\">tracking error</th><th "
                  "class=\"group\" scope=\"colgroup\" colspan=\"2\">effort</th><th class=\"group\" "
                  "scope=\"colgroup\" colspan=\"2\">timing</th>") != std::string::npos);
  // The sort headings are the last header row (the sort script reads that one).
  CHECK(html.find("table.tHead.rows[table.tHead.rows.length - 1].cells") != std::string::npos);
  CHECK(count(html,
              "<img class=\"thumb\" alt=\"endpoint path of reach_ct\" "
              "src=\"data:image/png;base64,") == 1);
  CHECK(count(html, "<ul class=\"failed\">") == 1);
  CHECK(html.find("<ul class=\"failed\"><li title=\"endpoint.final_error = 0.031 exceeds "
                  "1e-04\">endpoint.final_error = 0.031 &gt; 1e-4</li></ul>") != std::string::npos);
  CHECK(count(html, "<a class=\"compare\" href=\"reach/compare.html\">compare</a>") == 4);
}
