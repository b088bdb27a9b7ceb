#include "report/batch.hpp"

#include <algorithm>
#include <optional>

#include "report/base64.hpp"
#include "report/compare.hpp"
#include "report/escape.hpp"
#include "report/html_text.hpp"

namespace skelarm::report {

using Json = nlohmann::ordered_json;

namespace {

/// The metric at `path` of a row as a double, or nullopt when absent, null or not a number.
std::optional<double> metric_value(const BatchRow& row, std::string_view path) {
  if (!row.metrics.is_object()) return std::nullopt;
  const Json* v = find_path(row.metrics, path);
  if (v && v->is_number()) return v->get<double>();
  return std::nullopt;
}

std::string text_at(const Json& doc, std::string_view path) {
  const Json* v = doc.is_object() ? find_path(doc, path) : nullptr;
  return v && v->is_string() ? v->get<std::string>() : std::string{};
}

std::string json_text(const Json& v) {
  return v.dump(-1, ' ', false, Json::error_handler_t::replace);
}

constexpr std::string_view kBatchCss = R"css(
th button.sort{font:inherit;font-weight:600;background:none;border:0;padding:0;cursor:pointer;
color:inherit;text-align:left}
th[aria-sort=ascending] button.sort::after{content:" \25B2"}
th[aria-sort=descending] button.sort::after{content:" \25BC"}
th .unit{display:block;font-weight:400;color:var(--muted);font-size:12px}
td.best{background:#e3f4e8}
#runs{table-layout:fixed;width:100%}
#runs th,#runs td{overflow-wrap:anywhere;vertical-align:top}
#runs thead th{font-size:13px;overflow-wrap:break-word}
#runs th.group{text-align:center;border-bottom:2px solid var(--line);font-size:13px}
#runs col.run{width:14%}#runs col.scenario{width:9%}#runs col.controller{width:10%}
#runs col.result{width:13%}
img.thumb{display:block;width:100%;max-width:128px;height:auto;margin-top:4px}
ul.failed{margin:4px 0 0;padding-left:16px;font-size:12px;color:var(--muted)}
)css";

// Sorting by a click on a heading: numeric columns by their exact value (data-sort), text columns
// by text; rows without a value stay at the end in both directions. A second click reverses.
constexpr std::string_view kSortJs = R"js(
(function () {
  'use strict';
  var table = document.getElementById('runs');
  if (!table) return;
  var body = table.tBodies[0];
  var heads = table.tHead.rows[table.tHead.rows.length - 1].cells;
  var sortedBy = -1, direction = 1;
  function sortBy(col) {
    direction = col === sortedBy ? -direction : 1;
    sortedBy = col;
    var numeric = heads[col].dataset.type === 'num';
    var rows = Array.prototype.slice.call(body.rows);
    rows.sort(function (a, b) {
      var x = a.cells[col].dataset.sort, y = b.cells[col].dataset.sort;
      var xMissing = x === undefined || x === '', yMissing = y === undefined || y === '';
      if (xMissing || yMissing) return xMissing === yMissing ? 0 : (xMissing ? 1 : -1);
      var c = numeric ? Number(x) - Number(y) : x.localeCompare(y);
      return direction * c;
    });
    rows.forEach(function (r) { body.appendChild(r); });
    for (var i = 0; i < heads.length; ++i)
      heads[i].setAttribute('aria-sort',
          i === col ? (direction > 0 ? 'ascending' : 'descending') : 'none');
  }
  Array.prototype.forEach.call(heads, function (th, col) {
    var button = th.querySelector('button.sort');
    if (button) button.addEventListener('click', function () { sortBy(col); });
  });
})();
)js";

std::string sort_head(std::string_view label, std::string_view unit, bool numeric) {
  std::string out = std::string("<th scope=\"col\" data-type=\"") + (numeric ? "num" : "text") +
                    "\" aria-sort=\"none\"><button type=\"button\" class=\"sort\">" +
                    escape(label, Markup::html);
  if (!unit.empty()) out += "<span class=\"unit\">" + escape(unit, Markup::html) + "</span>";
  return out + "</button></th>";
}

std::string text_td(std::string_view text) {
  return "<td data-sort=\"" + escape(text, Markup::html) + "\">" + escape(text, Markup::html) +
         "</td>";
}

// The column widths, the group headings over the metric columns and the sortable headings.
std::string table_head() {
  const auto& columns = batch_columns();
  std::string out =
      "<colgroup><col class=\"run\"><col class=\"scenario\"><col class=\"controller\"><col "
      "class=\"result\"></colgroup><thead><tr><th class=\"group\" scope=\"colgroup\" "
      "colspan=\"4\">run</th>";
  for (std::size_t c = 0; c < columns.size();) {
    std::size_t n = 1;
    while (c + n < columns.size() && columns[c + n].group == columns[c].group)
      ++n;
    out += "<th class=\"group\" scope=\"colgroup\" colspan=\"" + std::to_string(n) + "\">" +
           escape(columns[c].group, Markup::html) + "</th>";
    c += n;
  }
  out += "</tr><tr>" + sort_head("run", "", false) + sort_head("scenario", "", false) +
         sort_head("controller", "", false) + sort_head("result", "", true);
  for (const BatchColumn& c : columns)
    out += sort_head(c.label, c.unit, true);
  return out + "</tr></thead>";
}

// The run's name linked to its report, with its path thumbnail below.
std::string run_cell(const BatchRow& row) {
  std::string out = "<td data-sort=\"" + escape(row.name, Markup::html) + "\">";
  if (row.report.empty())
    out += escape(row.name, Markup::html);
  else
    out += "<a href=\"" + escape(url_path_escape(row.report.generic_string()), Markup::html) +
           "\">" + escape(row.name, Markup::html) + "</a>";
  if (!row.thumbnail_png.empty())
    out += "<img class=\"thumb\" alt=\"endpoint path of " + escape(row.name, Markup::html) +
           "\" src=\"data:image/png;base64," + base64_encode(row.thumbnail_png) + "\">";
  return out + "</td>";
}

// The scenario's name, with a link to its comparison of controllers when there is one.
std::string scenario_cell(const BatchRow& row) {
  if (row.compare.empty()) return text_td(row.scenario);
  return "<td data-sort=\"" + escape(row.scenario, Markup::html) + "\">" +
         escape(row.scenario, Markup::html) + "<br><a class=\"compare\" href=\"" +
         escape(url_path_escape(row.compare.generic_string()), Markup::html) +
         "\">compare</a></td>";
}

// One failed threshold, short: "metric = value > bound" (the full message on hover); the message
// alone when the value or bound is not a number (an unavailable metric, a boolean).
std::string failed_item(const Json& t) {
  const Json& message = t.contains("message") ? t["message"] : t["metric"];
  const std::string full = message.is_string() ? message.get<std::string>() : message.dump();
  const Json* metric = find_path(t, "metric");
  const Json* value = find_path(t, "value");
  const Json* bound = find_path(t, "bound");
  std::string shown = full;
  if (metric && metric->is_string() && value && value->is_number() && bound && bound->is_number())
    shown = metric->get<std::string>() + " = " + format_readable(value->get<double>()) + " > " +
            format_readable(bound->get<double>());
  return "<li title=\"" + escape(full, Markup::html) + "\">" + escape(shown, Markup::html) +
         "</li>";
}

// The verdict badge and, below it, each failed threshold: its metric, value and bound.
std::string result_cell(const BatchRow& row) {
  // Sort key of the result: passed runs first, diverged ones last.
  const char* result = row.diverged ? "DIVERGED" : row.passed ? "PASS" : "FAIL";
  std::string out = std::string("<td data-sort=\"") +
                    (row.passed     ? "0"
                     : row.diverged ? "2"
                                    : "1") +
                    "\"><span class=\"badge " + (row.passed ? "pass" : "fail") + "\">" + result +
                    "</span>";
  std::string failed;
  const Json* th = row.metrics.is_object() ? find_path(row.metrics, "thresholds") : nullptr;
  if (th && th->is_array())
    for (const Json& t : *th)
      if (t.is_object() && !t.value("passed", false)) failed += failed_item(t);
  if (!failed.empty()) out += "<ul class=\"failed\">" + failed + "</ul>";
  return out + "</td>";
}

// The metric cells of row `r`, the best of its scenario bold.
std::string metric_cells(const BatchRow& row, std::size_t r,
                         const std::vector<std::vector<std::size_t>>& best) {
  const auto& columns = batch_columns();
  std::string out;
  for (std::size_t c = 0; c < columns.size(); ++c) {
    const Json* v = row.metrics.is_object() ? find_path(row.metrics, columns[c].path) : nullptr;
    if (!v || !v->is_number()) {
      out += "<td class=\"na\" data-sort=\"\">n/a</td>";
      continue;
    }
    const bool is_best = std::find(best[c].begin(), best[c].end(), r) != best[c].end();
    const std::string exact = json_text(*v);
    const std::string shown = escape(format_readable(v->get<double>()), Markup::html);
    out += std::string("<td class=\"num") + (is_best ? " best" : "") + "\" data-metric=\"" +
           std::string(columns[c].path) + "\" data-sort=\"" + exact + "\" title=\"" + exact +
           "\">" + (is_best ? "<strong>" + shown + "</strong>" : shown) + "</td>";
  }
  return out;
}

}  // namespace

const std::vector<std::string_view>& batch_product_names() {
  static const std::vector<std::string_view> names = {"index.html", "summary.json", "junit.xml",
                                                      "summary.md"};
  return names;
}

bool is_batch_product_name(std::string_view name) {
  const auto lower = [](char c) {
    return c >= 'A' && c <= 'Z' ? static_cast<char>(c - 'A' + 'a') : c;
  };
  for (const std::string_view product : batch_product_names())
    if (std::equal(name.begin(), name.end(), product.begin(), product.end(),
                   [&](char a, char b) { return lower(a) == lower(b); }))
      return true;
  return false;
}

const std::vector<BatchColumn>& batch_columns() {
  static const std::vector<BatchColumn> columns = {
      {"endpoint.final_error", "final endpoint error", "m", "tracking error"},
      {"endpoint_error.rms_norm", "endpoint error RMS", "m", "tracking error"},
      {"joint_error.rms_norm", "joint error RMS", "rad", "tracking error"},
      {"torque.peak_abs", "peak |τ|", "N·m", "effort"},
      {"torque.integral_squared", "∫|τ|² dt", "N²·m²·s", "effort"},
      {"endpoint.settle_time", "settle time", "s", "timing"},
      {"mpc.solve_time_mean", "MPC solve time mean", "s", "timing"},
  };
  return columns;
}

std::vector<std::vector<std::size_t>> best_rows(const std::vector<BatchRow>& rows) {
  const auto& columns = batch_columns();
  std::vector<std::vector<std::size_t>> best(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    for (std::size_t first = 0; first < rows.size(); ++first) {
      const std::string& scenario = rows[first].scenario;
      bool seen = false;  // the scenario's rows were ranked at an earlier row
      for (std::size_t r = 0; r < first && !seen; ++r)
        seen = rows[r].scenario == scenario;
      if (seen) continue;
      std::optional<double> lowest;
      int count = 0;
      for (std::size_t r = first; r < rows.size(); ++r)
        if (const auto v = metric_value(rows[r], columns[c].path);
            v && rows[r].scenario == scenario) {
          ++count;
          if (!lowest || *v < *lowest) lowest = v;
        }
      if (count < 2) continue;
      // Exact equality is the tie: the values come from the same JSON text round trip, so equal
      // results print and compare equal.
      for (std::size_t r = first; r < rows.size(); ++r)
        if (const auto v = metric_value(rows[r], columns[c].path);
            v && rows[r].scenario == scenario && *v == *lowest)
          best[c].push_back(r);
    }
    std::sort(best[c].begin(), best[c].end());
  }
  return best;
}

Json batch_summary(const std::vector<BatchRow>& rows) {
  const auto& columns = batch_columns();
  const auto best = best_rows(rows);
  Json out = Json::object();
  out["schema_version"] = 1;
  Json context = Json::object();
  for (const BatchRow& row : rows)
    if (context = program_context(row.metrics); !context.empty()) break;
  out["context"] = context;
  const auto passed = static_cast<std::size_t>(
      std::count_if(rows.begin(), rows.end(), [](const BatchRow& r) { return r.passed; }));
  out["counts"] = {{"runs", rows.size()},
                   {"passed", passed},
                   {"failed", rows.size() - passed},
                   {"diverged", std::count_if(rows.begin(), rows.end(),
                                              [](const BatchRow& r) { return r.diverged; })}};
  out["passed"] = passed == rows.size();
  Json runs = Json::array();
  for (const BatchRow& row : rows) {
    Json r = Json::object();
    r["name"] = row.name;
    r["scenario"] = row.scenario;
    r["controller"] = row.controller;
    r["task"] = text_at(row.metrics, "run.task");
    r["passed"] = row.passed;
    r["diverged"] = row.diverged;
    r["report"] = row.report.generic_string();
    Json metrics = Json::object();
    for (const BatchColumn& c : columns) {
      const Json* v = row.metrics.is_object() ? find_path(row.metrics, c.path) : nullptr;
      metrics[std::string(c.path)] = v && v->is_number() ? *v : Json(nullptr);
    }
    r["metrics"] = metrics;
    Json failed = Json::array();
    const Json* th = row.metrics.is_object() ? find_path(row.metrics, "thresholds") : nullptr;
    if (th && th->is_array())
      for (const Json& t : *th)
        if (t.is_object() && !t.value("passed", false)) failed.push_back(t.value("metric", ""));
    r["failed_thresholds"] = failed;
    runs.push_back(std::move(r));
  }
  out["runs"] = std::move(runs);
  Json best_json = Json::object();
  for (std::size_t c = 0; c < columns.size(); ++c) {
    Json names = Json::array();
    for (const std::size_t r : best[c])
      names.push_back(rows[r].name);
    best_json[std::string(columns[c].path)] = names;
  }
  out["best"] = best_json;
  return out;
}

std::string batch_index_html(const std::vector<BatchRow>& rows, std::string_view title) {
  const auto best = best_rows(rows);
  const auto passed = std::count_if(rows.begin(), rows.end(), [](auto& r) { return r.passed; });

  std::string out = detail::page_open(title, kBatchCss);
  out += "<main>\n<header><h1>" + escape(title, Markup::html) + "</h1></header>\n<section>\n";
  out += "<p id=\"counts\">" + std::to_string(rows.size()) + " runs: " + std::to_string(passed) +
         " passed, " + std::to_string(rows.size() - static_cast<std::size_t>(passed)) +
         " failed. Click a heading to sort; the best (lowest) value of each metric among the runs "
         "of one scenario is marked <strong>bold</strong> (runs of different scenarios are not "
         "ranked against each other); hover a value for its exact figure.</p>\n";
  out += "<table id=\"runs\">" + table_head() + "<tbody>\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const BatchRow& row = rows[r];
    out += "<tr data-run=\"" + escape(row.name, Markup::html) + "\">" + run_cell(row) +
           scenario_cell(row) + text_td(row.controller) + result_cell(row) +
           metric_cells(row, r, best) + "</tr>\n";
  }
  out += "</tbody></table>\n</section>\n</main>\n";
  out +=
      "<footer>Written by skelarm. This page is self-contained: it loads nothing from a "
      "network; each run links to its own report.html.</footer>\n";
  out += detail::page_close(kSortJs);
  return out;
}

}  // namespace skelarm::report
