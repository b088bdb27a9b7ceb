// summary.md: the verdict, the key-metrics table, the failures with value and bound, the links;
// the batch table with one row per run.
#include "report/summary_md.hpp"

#include <catch2/catch.hpp>
#include <sstream>

using namespace skelarm;
using Catch::Contains;
using json = nlohmann::ordered_json;

namespace {

json run_doc(bool passed, const std::string& status) {
  return {{"context", {{"scenario", "reach"}}},
          {"run",
           {{"status", status},
            {"reason", status == "ok" ? "" : "joint 2 is pinned"},
            {"controller", "computed_torque"},
            {"task", "reaching"},
            {"final_time", 2.0}}},
          {"endpoint", {{"final_error", 0.003}, {"reached", false}}},
          {"torque", {{"peak_abs", 1.5}}},
          {"thresholds",
           json::array({{{"metric", "endpoint.final_error"},
                         {"op", "<="},
                         {"bound", 0.001},
                         {"value", 0.003},
                         {"passed", passed},
                         {"message", "endpoint.final_error = 0.003 exceeds the bound 0.001"}}})},
          {"passed", passed}};
}

/// The lines of `text` that are rows of a Markdown table (start with '|').
std::vector<std::string> table_rows(const std::string& text) {
  std::vector<std::string> rows;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    if (!line.empty() && line.front() == '|') rows.push_back(line);
  return rows;
}

}  // namespace

TEST_CASE("run_verdict: diverged and pinned by run.status, else passed or failed", "[summary]") {
  CHECK(report::run_verdict(run_doc(true, "ok")) == "passed");
  CHECK(report::run_verdict(run_doc(false, "ok")) == "failed");
  CHECK(report::run_verdict(run_doc(false, "diverged")) == "diverged");
  CHECK(report::run_verdict(run_doc(false, "pinned")) == "pinned");
  CHECK(report::run_verdict(json()) == "failed");
}

TEST_CASE("run_summary_md: verdict, key metrics table, failures, links", "[summary]") {
  const std::string md = report::run_summary_md(run_doc(false, "pinned"), {"plots/torque.png"});
  CHECK_THAT(md, Contains("## skelarm: reach — ❌ pinned"));
  const std::vector<std::string> rows = table_rows(md);
  // Key metrics: header, separator, one row per key metric; then the failures table.
  REQUIRE(rows.size() == 2 + report::key_metric_paths().size() + 2 + 2);
  CHECK(rows[0] == "| Metric | Value | Unit |");
  CHECK(rows[2] == "| `endpoint.final_error` | 0.003 | m |");
  CHECK(rows[3] == "| `endpoint.reached` | false |  |");
  CHECK(rows[4] == "| `endpoint_error.rms_norm` | n/a | m |");
  const std::size_t f = 2 + report::key_metric_paths().size();
  CHECK(rows[f] == "| Check | Value | Bound | Message |");
  CHECK(rows[f + 2] == "| `run.status` | pinned | ok | joint 2 is pinned |");
  CHECK(rows[f + 3] ==
        "| `endpoint.final_error` | 0.003 | <= 0.001 | endpoint.final_error = 0.003 exceeds the "
        "bound 0.001 |");
  CHECK_THAT(md, Contains("[report.html](report.html)") &&
                     Contains("[metrics.json](metrics.json)") &&
                     Contains("[plots/torque.png](plots/torque.png)"));
  // A passing run has no failures table.
  CHECK_THAT(report::run_summary_md(run_doc(true, "ok"), {}), !Contains("### Failures"));
}

TEST_CASE("batch_summary_md: one row per run with verdict, failures and a link", "[summary]") {
  const std::string md =
      report::batch_summary_md({{.name = "reach-a", .metrics = run_doc(true, "ok")},
                                {.name = "reach-b", .metrics = run_doc(false, "ok")},
                                {.name = "broken", .metrics = nullptr, .error = "a | b"}});
  CHECK_THAT(md, Contains("1 of 3 runs passed."));
  const std::vector<std::string> rows = table_rows(md);
  REQUIRE(rows.size() == 5);
  CHECK_THAT(rows[2], Catch::StartsWith("| reach-a | ✅ passed | 0.003 |"));
  CHECK_THAT(rows[2], Catch::EndsWith("|  | [report](reach-a/report.html) |"));
  CHECK_THAT(rows[3], Contains("`endpoint.final_error`"));
  CHECK_THAT(rows[4], Contains("a \\| b"));  // a '|' in a cell is escaped
}
