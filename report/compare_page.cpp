/// @file compare.html (report/compare.hpp).

#include <algorithm>

#include "report/base64.hpp"
#include "report/compare.hpp"
#include "report/escape.hpp"
#include "report/html_text.hpp"
#include "report/metric_catalogue.hpp"

namespace skelarm::report {

using Json = nlohmann::ordered_json;

namespace {

constexpr std::string_view kCompareCss = R"css(
#metrics{table-layout:fixed;width:100%}
#metrics thead th:first-child{width:24%}
#metrics th,#metrics td{overflow-wrap:anywhere}
#metrics th .unit{display:block;font-weight:400;color:var(--muted);font-size:12px}
td.best{background:#e3f4e8}
figure.compare img{width:100%;height:auto}
)css";

std::string html(std::string_view text) {
  return escape(text, Markup::html);
}

std::string direction_note(MetricDirection d) {
  switch (d) {
    case MetricDirection::lower_is_better:
      return "lower is better";
    case MetricDirection::higher_is_better:
      return "higher is better";
    case MetricDirection::none:
      break;
  }
  return "not ranked";
}

std::string value_text(const Json& v) {
  if (v.is_boolean()) return v.get<bool>() ? "true" : "false";
  return format_readable(v.get<double>());
}

// The runs: label, link to the run's report, verdict.
std::string runs_section(const std::vector<CompareRun>& runs) {
  std::string out = "<section>\n<h2>Runs</h2>\n<ul id=\"runs\">\n";
  for (const CompareRun& run : runs) {
    out += "<li data-label=\"" + html(run.label) + "\">";
    if (run.report.empty())
      out += html(run.label);
    else
      out += "<a href=\"" + html(url_path_escape(run.report.generic_string())) + "\">" +
             html(run.label) + "</a>";
    const bool passed = run_passed(run);
    out += std::string(" <span class=\"badge ") + (passed ? "pass\">PASS" : "fail\">FAIL") +
           "</span> <span class=\"note\">" + html(run.dir.generic_string()) + "</span></li>\n";
  }
  return out + "</ul>\n</section>\n";
}

std::string plots_section(const std::vector<ComparePlot>& plots) {
  std::string out;
  for (const ComparePlot& p : plots) {
    if (p.png.empty()) continue;
    out += "<figure class=\"compare\" data-file=\"" + html(p.file.generic_string()) +
           "\"><img alt=\"" + html(p.caption) + "\" src=\"data:image/png;base64," +
           base64_encode(p.png) + "\"><figcaption>" + html(p.caption) + "</figcaption></figure>\n";
  }
  return out.empty() ? out : "<section>\n<h2>Overlays</h2>\n" + out + "</section>\n";
}

// One row: the metric's path, unit and direction, then a cell per run.
std::string metric_row(const MetricInfo& info, const std::vector<CompareRun>& runs,
                       const std::vector<std::size_t>& best) {
  std::string out = "<tr data-metric=\"" + std::string(info.path) + "\"><th scope=\"row\">" +
                    html(info.path) + "<span class=\"unit\">" +
                    html(info.unit.empty() ? std::string_view("—") : info.unit) + ", " +
                    direction_note(info.direction) + "</span></th>";
  for (std::size_t r = 0; r < runs.size(); ++r) {
    const Json* v = runs[r].metrics.is_object() ? find_path(runs[r].metrics, info.path) : nullptr;
    if (!v || !(v->is_number() || v->is_boolean())) {
      out += "<td class=\"na\">n/a</td>";
      continue;
    }
    const bool is_best = std::find(best.begin(), best.end(), r) != best.end();
    const std::string exact = v->dump();
    const std::string shown = html(value_text(*v));
    out += std::string("<td class=\"num") + (is_best ? " best" : "") + "\" data-run=\"" +
           html(runs[r].label) + "\" title=\"" + exact + "\">" +
           (is_best ? "<strong>" + shown + "</strong>" : shown) + "</td>";
  }
  return out + "</tr>\n";
}

std::string metrics_section(const std::vector<CompareRun>& runs) {
  const auto& catalogue = metric_catalogue();
  const auto best = best_runs(runs);
  std::string out =
      "<section>\n<h2>Metrics</h2>\n<p class=\"note\">Every metric side by side; the best value of "
      "each ranked metric is <strong>bold</strong> (ties all marked; a metric needs two runs with "
      "a value to be ranked). Hover a value for its exact figure.</p>\n<table "
      "id=\"metrics\"><thead><tr><th scope=\"col\">metric</th>";
  for (const CompareRun& run : runs)
    out += "<th scope=\"col\">" + html(run.label) + "</th>";
  out += "</tr></thead><tbody>\n";
  for (std::size_t m = 0; m < catalogue.size(); ++m) {
    const bool any = std::any_of(runs.begin(), runs.end(), [&](const CompareRun& run) {
      const Json* v = run.metrics.is_object() ? find_path(run.metrics, catalogue[m].path) : nullptr;
      return v && (v->is_number() || v->is_boolean());
    });
    if (any) out += metric_row(catalogue[m], runs, best[m]);
  }
  return out + "</tbody></table>\n</section>\n";
}

}  // namespace

std::string compare_html(const std::vector<CompareRun>& runs, const std::vector<ComparePlot>& plots,
                         std::string_view title) {
  std::string out = detail::page_open(title, kCompareCss);
  out += "<main>\n<header><h1>" + html(title) + "</h1></header>\n";
  out += runs_section(runs);
  out += metrics_section(runs);
  out += plots_section(plots);
  out +=
      "</main>\n<footer>Written by skelarm compare. This page is self-contained: it loads "
      "nothing from a network; each run links to its own report.html.</footer>\n";
  out += detail::page_close("");
  return out;
}

}  // namespace skelarm::report
