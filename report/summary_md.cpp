#include "report/summary_md.hpp"

#include "report/html_text.hpp"
#include "report/metric_catalogue.hpp"

namespace skelarm::report {

namespace {

using json = nlohmann::ordered_json;

const json* at_path(const json& doc, std::string_view path) {
  const json* node = &doc;
  while (!path.empty()) {
    const std::size_t dot = path.find('.');
    const std::string key(path.substr(0, dot));
    if (!node->is_object() || !node->contains(key)) return nullptr;
    node = &(*node)[key];
    path = dot == std::string_view::npos ? std::string_view() : path.substr(dot + 1);
  }
  return node;
}

/// A value as a table cell: numbers to 4 significant digits, null as "n/a".
std::string cell(const json* v) {
  if (!v || v->is_null()) return "n/a";
  if (v->is_boolean()) return v->get<bool>() ? "true" : "false";
  if (v->is_number()) return format_readable(v->get<double>(), 4);
  if (v->is_string()) return v->get<std::string>();
  return v->dump();
}

/// Markdown table cells may not hold '|' or line breaks.
std::string md(std::string s) {
  std::string out;
  for (char c : s) {
    if (c == '|')
      out += "\\|";
    else if (c == '\n' || c == '\r')
      out += ' ';
    else
      out += c;
  }
  return out;
}

std::string badge(const std::string& verdict) {
  if (verdict == "passed") return "✅ passed";
  if (verdict == "failed") return "❌ failed";
  return "❌ " + verdict;
}

void threshold_failures(const json& metrics, std::vector<Failure>& out) {
  const json* th = at_path(metrics, "thresholds");
  if (!th || !th->is_array()) return;
  for (const json& t : *th) {
    if (t.value("passed", true)) continue;
    out.push_back({.check = t.value("metric", ""),
                   .value = cell(at_path(t, "value")),
                   .bound = t.value("op", "") + " " + cell(at_path(t, "bound")),
                   .message = t.value("message", "")});
  }
}

void baseline_failures(const json& metrics, std::vector<Failure>& out) {
  const json* b = at_path(metrics, "baseline");
  if (!b || !b->is_object() || !b->contains("metrics")) return;
  for (const auto& [metric, r] : (*b)["metrics"].items()) {
    if (r.value("passed", true)) continue;
    out.push_back({.check = "baseline:" + metric,
                   .value = cell(at_path(r, "value")),
                   .bound = "baseline " + cell(at_path(r, "baseline")) + " +" +
                            cell(at_path(r, "margin")) + " %",
                   .message = r.value("message", "")});
  }
}

std::string key_metrics_table(const json& metrics) {
  std::string out = "| Metric | Value | Unit |\n|---|---:|---|\n";
  for (std::string_view path : key_metric_paths()) {
    const MetricInfo* info = find_metric(path);
    out += "| `" + std::string(path) + "` | " + md(cell(at_path(metrics, path))) + " | " +
           std::string(info ? info->unit : "") + " |\n";
  }
  return out;
}

}  // namespace

const std::vector<std::string_view>& key_metric_paths() {
  static const std::vector<std::string_view> paths = {
      "endpoint.final_error", "endpoint.reached",     "endpoint_error.rms_norm",
      "joint_error.rms_norm", "endpoint.settle_time", "torque.peak_abs"};
  return paths;
}

std::string run_verdict(const json& metrics) {
  const json* status = at_path(metrics, "run.status");
  if (status && status->is_string() && (*status == "diverged" || *status == "pinned"))
    return status->get<std::string>();
  const json* passed = at_path(metrics, "passed");
  return passed && passed->is_boolean() && passed->get<bool>() ? "passed" : "failed";
}

std::vector<Failure> run_failures(const json& metrics) {
  std::vector<Failure> out;
  const std::string verdict = run_verdict(metrics);
  if (verdict == "diverged" || verdict == "pinned")
    out.push_back({.check = "run.status",
                   .value = verdict,
                   .bound = "ok",
                   .message = cell(at_path(metrics, "run.reason"))});
  threshold_failures(metrics, out);
  baseline_failures(metrics, out);
  return out;
}

std::string run_summary_md(const json& metrics, const std::vector<std::string>& plots) {
  const std::string verdict = run_verdict(metrics);
  std::string out = "## skelarm: " + md(cell(at_path(metrics, "context.scenario"))) + " — " +
                    badge(verdict) + "\n\n";
  out += "Controller `" + md(cell(at_path(metrics, "run.controller"))) + "`, task `" +
         md(cell(at_path(metrics, "run.task"))) + "`, status `" +
         md(cell(at_path(metrics, "run.status"))) + "`, " +
         cell(at_path(metrics, "run.final_time")) + " s simulated.\n\n";
  out += "### Key metrics\n\n" + key_metrics_table(metrics) + "\n";
  const std::vector<Failure> failures = run_failures(metrics);
  if (!failures.empty()) {
    out += "### Failures\n\n| Check | Value | Bound | Message |\n|---|---:|---|---|\n";
    for (const Failure& f : failures)
      out += "| `" + md(f.check) + "` | " + md(f.value) + " | " + md(f.bound) + " | " +
             md(f.message) + " |\n";
    out += "\n";
  }
  out +=
      "### Files\n\n[report.html](report.html) · [metrics.json](metrics.json) · "
      "[junit.xml](junit.xml)";
  for (const std::string& p : plots)
    out += " · [" + p + "](" + p + ")";
  return out + "\n";
}

std::string batch_summary_md(const std::vector<SummaryRow>& rows) {
  std::size_t passed = 0;
  for (const SummaryRow& r : rows)
    if (r.error.empty() && run_verdict(r.metrics) == "passed") ++passed;
  const bool all = passed == rows.size();
  std::string out = "## skelarm batch — " + badge(all ? "passed" : "failed") + "\n\n" +
                    std::to_string(passed) + " of " + std::to_string(rows.size()) +
                    " runs passed.\n\n| Run | Verdict |";
  for (std::string_view path : key_metric_paths())
    out += " `" + std::string(path) + "` |";
  out += " Failures | Report |\n|---|---|";
  for (std::size_t i = 0; i < key_metric_paths().size(); ++i)
    out += "---:|";
  out += "---|---|\n";
  for (const SummaryRow& r : rows) {
    out += "| " + md(r.name) + " | ";
    if (!r.error.empty()) {
      out += badge("error") + " |";
      for (std::size_t i = 0; i < key_metric_paths().size(); ++i)
        out += " |";
      out += " " + md(r.error) + " | |\n";
      continue;
    }
    out += badge(run_verdict(r.metrics)) + " |";
    for (std::string_view path : key_metric_paths())
      out += " " + md(cell(at_path(r.metrics, path))) + " |";
    std::string checks;
    for (const Failure& f : run_failures(r.metrics))
      checks += (checks.empty() ? "`" : ", `") + md(f.check) + "`";
    out += " " + checks + " | [report](" + r.name + "/report.html) |\n";
  }
  return out;
}

}  // namespace skelarm::report
