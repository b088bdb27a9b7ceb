#include "report/batch.hpp"

#include <algorithm>
#include <optional>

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
)css";

// Sorting by a click on a heading: numeric columns by their exact value (data-sort), text columns
// by text; rows without a value stay at the end in both directions. A second click reverses.
constexpr std::string_view kSortJs = R"js(
(function () {
  'use strict';
  var table = document.getElementById('runs');
  if (!table) return;
  var body = table.tBodies[0];
  var heads = table.tHead.rows[0].cells;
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

}  // namespace

const std::vector<std::string_view>& batch_product_names() {
  static const std::vector<std::string_view> names = {"index.html", "summary.json"};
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
      {"endpoint.final_error", "final endpoint error", "m"},
      {"endpoint_error.rms_norm", "endpoint error RMS", "m"},
      {"joint_error.rms_norm", "joint error RMS", "rad"},
      {"torque.peak_abs", "peak |τ|", "N·m"},
      {"torque.integral_squared", "∫|τ|² dt", "N²·m²·s"},
      {"endpoint.settle_time", "settle time", "s"},
      {"mpc.solve_time_mean", "MPC solve time mean", "s"},
  };
  return columns;
}

std::vector<std::vector<std::size_t>> best_rows(const std::vector<BatchRow>& rows) {
  const auto& columns = batch_columns();
  std::vector<std::vector<std::size_t>> best(columns.size());
  for (std::size_t c = 0; c < columns.size(); ++c) {
    std::optional<double> lowest;
    int count = 0;
    for (const BatchRow& row : rows) {
      if (const auto v = metric_value(row, columns[c].path)) {
        ++count;
        if (!lowest || *v < *lowest) lowest = v;
      }
    }
    if (count < 2) continue;
    // Exact equality is the tie: the values come from the same JSON text round trip, so equal
    // results print and compare equal.
    for (std::size_t r = 0; r < rows.size(); ++r)
      if (const auto v = metric_value(rows[r], columns[c].path); v && *v == *lowest)
        best[c].push_back(r);
  }
  return best;
}

Json batch_summary(const std::vector<BatchRow>& rows) {
  const auto& columns = batch_columns();
  const auto best = best_rows(rows);
  Json out = Json::object();
  out["schema_version"] = 1;
  Json context = Json::object();
  for (const BatchRow& row : rows) {
    const Json* c = row.metrics.is_object() ? find_path(row.metrics, "context") : nullptr;
    if (!c || !c->is_object()) continue;
    for (const char* key : {"program", "version", "git_revision", "build_type"})
      context[key] = c->contains(key) ? (*c)[key] : Json(nullptr);
    break;
  }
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
  const auto& columns = batch_columns();
  const auto best = best_rows(rows);
  const auto passed = std::count_if(rows.begin(), rows.end(), [](auto& r) { return r.passed; });

  std::string out = detail::page_open(title, kBatchCss);
  out += "<main>\n<header><h1>" + escape(title, Markup::html) + "</h1></header>\n<section>\n";
  out += "<p id=\"counts\">" + std::to_string(rows.size()) + " runs: " + std::to_string(passed) +
         " passed, " + std::to_string(rows.size() - static_cast<std::size_t>(passed)) +
         " failed. Click a heading to sort; the best (lowest) value of each metric is marked "
         "<strong>bold</strong>; hover a value for its exact figure.</p>\n";
  out += "<table id=\"runs\"><thead><tr>" + sort_head("run", "", false) +
         sort_head("scenario", "", false) + sort_head("controller", "", false) +
         sort_head("result", "", true);
  for (const BatchColumn& c : columns)
    out += sort_head(c.label, c.unit, true);
  out += "</tr></thead><tbody>\n";
  for (std::size_t r = 0; r < rows.size(); ++r) {
    const BatchRow& row = rows[r];
    out += "<tr data-run=\"" + escape(row.name, Markup::html) + "\"><td data-sort=\"" +
           escape(row.name, Markup::html) + "\">";
    if (row.report.empty())
      out += escape(row.name, Markup::html);
    else
      out += "<a href=\"" + escape(url_path_escape(row.report.generic_string()), Markup::html) +
             "\">" + escape(row.name, Markup::html) + "</a>";
    out += "</td>" + text_td(row.scenario) + text_td(row.controller);
    // Sort key of the result: passed runs first, diverged ones last.
    const char* result = row.diverged ? "DIVERGED" : row.passed ? "PASS" : "FAIL";
    out += std::string("<td data-sort=\"") +
           (row.passed     ? "0"
            : row.diverged ? "2"
                           : "1") +
           "\"><span class=\"badge " + (row.passed ? "pass" : "fail") + "\">" + result +
           "</span></td>";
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
    out += "</tr>\n";
  }
  out += "</tbody></table>\n</section>\n</main>\n";
  out +=
      "<footer>Written by skelarm. This page is self-contained: it loads nothing from a "
      "network; each run links to its own report.html.</footer>\n";
  out += detail::page_close(kSortJs);
  return out;
}

}  // namespace skelarm::report
