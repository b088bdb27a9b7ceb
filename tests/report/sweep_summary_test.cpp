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
  CHECK(junit.find("tests=\"5\" failures=\"2\"") != std::string::npos);  // with the missing run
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

namespace {

/// The fill colours of the heat map's value cells, in document order.
std::vector<std::string> cell_fills(const std::string& html) {
  std::vector<std::string> out;
  for (std::size_t at = html.find("<rect class=\"cell"); at != std::string::npos;
       at = html.find("<rect class=\"cell", at + 1)) {
    const std::size_t fill = html.find("fill=\"#", at);
    out.push_back(html.substr(fill + 6, 7));
  }
  return out;
}

/// Relative luminance (sRGB weights, no gamma) of a "#rrggbb" colour.
double luminance(const std::string& hex) {
  const auto channel = [&](int k) { return std::stoi(hex.substr(1 + 2 * k, 2), nullptr, 16); };
  return 0.2126 * channel(0) + 0.7152 * channel(1) + 0.0722 * channel(2);
}

/// Add run `index` with the swept `values` and endpoint.final_error = `error` (<= 0.5 passes).
void add_run(report::SweepSummary& s, std::size_t index, Json values, double error) {
  s.add({.index = index,
         .name = "run-" + std::to_string(index),
         .values = std::move(values),
         .folder = "r",
         .exit_code = 0,
         .passed = error <= 0.5},
        metrics_with(error));
}

std::size_t count_of(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (std::size_t at = text.find(what); at != std::string::npos; at = text.find(what, at + 1))
    ++n;
  return n;
}

}  // namespace

TEST_CASE("two swept parameters are drawn as a heat map with failing cells marked",
          "[report][sweep]") {
  Json h{{"scenario", "reach"},
         {"mode", "grid"},
         {"axes",
          {{{"key", "controller.kp"}, {"kind", "list"}},
           {{"key", "controller.kd"}, {"kind", "range"}}}}};
  report::SweepSummary s(h, 12);
  // kp in {100, 200, 400} × kd in {10, 20, 30, 40}; the error is kp·kd / 10 000.
  std::size_t i = 0;
  for (const int kd : {10, 20, 30, 40})
    for (const int kp : {100, 200, 400}) {
      // 0.1 … 1.6; > 0.5 fails
      add_run(s, i++, {{"controller.kp", kp}, {"controller.kd", kd}}, 0.001 * kp * kd / 10.0);
    }
  const std::string html = s.index_html();
  CHECK(html.find("endpoint.final_error over controller.kp and controller.kd") !=
        std::string::npos);
  CHECK(count_of(html, "<rect class=\"cell") == 12);
  // Failing cells (e > 0.5): kp=400 with kd >= 20, kp=200 with kd >= 30 → 5 cells.
  CHECK(count_of(html, "<rect class=\"cell failed\"") == 5);
  CHECK(count_of(html, "fill=\"url(#hatch-0)\"") == 5);
  CHECK(html.find("a run there fails endpoint.final_error &lt;= 0.5") != std::string::npos);
  CHECK(html.find("linearGradient id=\"ramp-0\"") != std::string::npos);  // the legend
  // Colours rise in lightness with the value: order the cells by their value and compare.
  const std::vector<std::string> fills = cell_fills(html);
  REQUIRE(fills.size() == 12);
  std::vector<std::pair<double, double>> value_and_luminance;
  std::size_t k = 0;
  for (const int kd : {10, 20, 30, 40})  // the cells are written row by row, kd rising
    for (const int kp : {100, 200, 400})
      value_and_luminance.emplace_back(kp * kd, luminance(fills[k++]));
  std::sort(value_and_luminance.begin(), value_and_luminance.end());
  for (std::size_t j = 1; j < value_and_luminance.size(); ++j) {
    INFO(j);
    if (value_and_luminance[j].first > value_and_luminance[j - 1].first)
      CHECK(value_and_luminance[j].second > value_and_luminance[j - 1].second);
    else
      CHECK(value_and_luminance[j].second == value_and_luminance[j - 1].second);
  }
}

TEST_CASE("three swept parameters give a heat map per pair, each cell the worst value",
          "[report][sweep]") {
  Json h{{"scenario", "reach"},
         {"axes",
          {{{"key", "a"}, {"kind", "list"}},
           {{"key", "b"}, {"kind", "list"}},
           {{"key", "c"}, {"kind", "list"}}}}};
  report::SweepSummary s(h, 8);
  std::size_t i = 0;
  for (const int a : {1, 2})
    for (const int b : {1, 2})
      for (const int c : {1, 2})
        add_run(s, i++, {{"a", a}, {"b", b}, {"c", c}}, a == 2 && b == 2 && c == 2 ? 0.9 : 0.1);
  const std::string html = s.index_html();
  for (const char* title : {"over a and b", "over a and c", "over b and c"})
    CHECK(html.find(title) != std::string::npos);
  CHECK(count_of(html, "<rect class=\"cell") == 12);          // three 2 × 2 maps
  CHECK(count_of(html, "<rect class=\"cell failed\"") == 3);  // the (2, 2) cell of each
  CHECK(html.find(": 0.9</title>") != std::string::npos);     // the worst value, not a mean
  // A zip pairs the values: no heat map.
  h["mode"] = "zip";
  report::SweepSummary z(h, 2);
  add_run(z, 0, {{"a", 1}, {"b", 1}, {"c", 1}}, 0.1);
  add_run(z, 1, {{"a", 2}, {"b", 2}, {"c", 2}}, 0.2);
  CHECK(z.index_html().find("<rect class=\"cell") == std::string::npos);
}

TEST_CASE("a run missing from the shards is a failed JUnit test case of its own",
          "[report][sweep]") {
  report::SweepSummary s(header("list"), 2);
  add_run(s, 0, {{"controller.kp", 100}}, 0.25);
  s.add_missing("kp-1 (index 1)");
  const std::string junit = s.junit_xml();
  CHECK(junit.find("tests=\"3\" failures=\"1\"") != std::string::npos);
  CHECK(junit.find("<testsuite name=\"kp-1 (index 1)\" tests=\"1\" failures=\"1\"") !=
        std::string::npos);
  CHECK(junit.find("classname=\"reach.kp-1 (index 1)\" name=\"run completes\"") !=
        std::string::npos);
  CHECK(junit.find("<failure message=\"missing from the shards\"/>") != std::string::npos);
  CHECK(s.summary_md().find("## Missing runs\n\n- kp-1 (index 1)") != std::string::npos);
}

TEST_CASE("a heat map of a long axis keeps a plot's size with smaller cells", "[report][sweep]") {
  Json h{{"scenario", "reach"},
         {"axes", {{{"key", "a"}, {"kind", "range"}}, {{"key", "b"}, {"kind", "list"}}}}};
  report::SweepSummary s(h, 200);
  for (std::size_t i = 0; i < 200; ++i)
    add_run(s, i, {{"a", static_cast<int>(i / 2)}, {"b", static_cast<int>(i % 2)}}, 0.001 * i);
  const std::string html = s.index_html();
  CHECK(count_of(html, "<rect class=\"cell") == 200);
  const std::size_t at = html.find("aria-label=\"endpoint.final_error over a and b\"");
  REQUIRE(at != std::string::npos);
  const std::size_t svg = html.rfind("<svg", at);
  const std::size_t w = html.find("width=\"", svg) + 7;
  CHECK(std::stod(html.substr(w, html.find('"', w) - w)) < 700.0);  // 100 columns of 36 px: 3700
}
