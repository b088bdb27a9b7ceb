#include "report/sweep_summary.hpp"

#include <algorithm>

#include "engine/io/atomic_file.hpp"
#include "report/escape.hpp"
#include "report/html_text.hpp"
#include "report/metric_catalogue.hpp"

namespace skelarm::report {

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

std::string json_line(const Json& v) {
  return v.dump(-1, ' ', false, Json::error_handler_t::replace);
}

const Json* at(const Json& doc, std::string_view path) {
  return doc.is_object() ? find_path(doc, path) : nullptr;
}

/// The headline metrics of a run as a small nested document (what batch_index_html reads).
Json headline_metrics(const Json& metrics) {
  Json out = Json::object();
  for (const BatchColumn& c : batch_columns())
    if (const Json* v = at(metrics, c.path); v && v->is_number()) {
      const std::string path(c.path);
      const std::size_t dot = path.find('.');
      out[path.substr(0, dot)][path.substr(dot + 1)] = *v;
    }
  return out;
}

std::string values_text(const Json& values) {
  std::string out;
  for (const auto& [key, v] : values.items())
    out += (out.empty() ? "" : ", ") + key + " = " + json_line(v);
  return out;
}

std::string testcase(const std::string& classname, const std::string& name,
                     const std::string& failure) {
  std::string out = "    <testcase classname=\"" + escape(classname, Markup::xml_attribute) +
                    "\" name=\"" + escape(name, Markup::xml_attribute) + "\" time=\"0\"";
  if (failure.empty()) return out + "/>\n";
  return out + ">\n      <failure message=\"" + escape(failure, Markup::xml_attribute) + "\"/>\n" +
         "    </testcase>\n";
}

}  // namespace

const std::vector<std::string>& sweep_summary_metrics() {
  static const std::vector<std::string> paths = [] {
    std::vector<std::string> out;
    for (const MetricInfo& m : metric_catalogue())
      if (!m.path.starts_with("mpc.solve_time")) out.emplace_back(m.path);
    return out;
  }();
  return paths;
}

SweepSummary::SweepSummary(Json header, std::size_t runs_total)
    : header_(std::move(header)), runs_total_(runs_total) {}

void SweepSummary::add(const SweepRunResult& run, const Json& metrics) {
  const Json* diverged = at(metrics, "run.diverged");
  const bool did_diverge = diverged && diverged->is_boolean() && diverged->get<bool>();
  Json m = Json::object();
  for (const std::string& path : sweep_summary_metrics()) {
    const Json* v = at(metrics, path);
    m[path] = v && (v->is_number() || v->is_boolean()) ? *v : Json(nullptr);
  }
  Json thresholds = Json::array();
  std::vector<Failure> failures;
  Json thresholded = Json::object();
  const std::string scenario = header_.value("scenario", "");
  std::string cases = testcase(scenario + "." + run.name, "run completes",
                               did_diverge ? "diverged: " + at(metrics, "run.reason")->dump() : "");
  std::size_t tests = 1, failed = did_diverge ? 1 : 0;
  if (const Json* th = at(metrics, "thresholds"); th && th->is_array())
    for (const Json& t : *th) {
      if (!t.is_object()) continue;
      const bool ok = t.value("passed", false);
      thresholds.push_back({{"metric", t.value("metric", "")},
                            {"op", t.value("op", "")},
                            {"bound", t.value("bound", Json(nullptr))},
                            {"value", t.value("value", Json(nullptr))},
                            {"passed", ok}});
      if (const Json& v = t.value("value", Json(nullptr)); v.is_number()) {
        thresholded[t.value("metric", "")] = v;
        if (!bounds_.contains(t.value("metric", "")))
          bounds_[t.value("metric", "")] = {{"op", t.value("op", "")},
                                            {"bound", t.value("bound", Json(nullptr))}};
      }
      if (!ok)
        failures.push_back({t.value("metric", ""), t.value("op", ""),
                            json_line(t.value("bound", Json(nullptr))),
                            json_line(t.value("value", Json(nullptr)))});
      cases += testcase(scenario + "." + run.name, t.value("metric", ""),
                        ok ? "" : t.value("message", "failed"));
      ++tests;
      failed += ok ? 0 : 1;
    }
  if (run.exit_code != 0 && failed == 0) {
    cases += testcase(scenario + "." + run.name, "exit code",
                      "the run ended with exit code " + std::to_string(run.exit_code));
    ++tests;
    ++failed;
  }
  suites_.push_back("  <testsuite name=\"" + escape(run.name, Markup::xml_attribute) +
                    "\" tests=\"" + std::to_string(tests) + "\" failures=\"" +
                    std::to_string(failed) + "\" errors=\"0\" skipped=\"0\" time=\"0\">\n" + cases +
                    "  </testsuite>\n");
  tests_ += tests;
  failures_ += failed;
  const std::string folder = run.folder.generic_string();
  run_json_.push_back(json_line(Json{{"index", run.index},
                                     {"name", run.name},
                                     {"values", run.values},
                                     {"passed", run.passed},
                                     {"diverged", did_diverge},
                                     {"exit_code", run.exit_code},
                                     {"folder", folder},
                                     {"metrics", m},
                                     {"thresholds", thresholds}}));
  const Json* controller = at(metrics, "run.controller");
  rows_.push_back(BatchRow{.name = run.name,
                           .scenario = scenario,
                           .controller = controller && controller->is_string()
                                             ? controller->get<std::string>()
                                             : std::string{},
                           .passed = run.passed,
                           .diverged = did_diverge,
                           .report = run.folder / "report.html",
                           .metrics = headline_metrics(metrics)});
  value_text_.push_back(values_text(run.values));
  failures_of_.push_back(std::move(failures));
  values_.push_back(run.values);
  thresholded_.push_back(std::move(thresholded));
}

void SweepSummary::add_missing(std::string description) {
  missing_.push_back(std::move(description));
}

std::size_t SweepSummary::passed() const {
  return static_cast<std::size_t>(
      std::count_if(rows_.begin(), rows_.end(), [](const BatchRow& r) { return r.passed; }));
}

std::string SweepSummary::summary_json() const {
  Json doc = Json::object();
  doc["schema_version"] = 1;
  doc["kind"] = "sweep";
  for (const auto& [key, v] : header_.items())
    doc[key] = v;
  doc["runs_total"] = runs_total_;
  const std::size_t diverged = static_cast<std::size_t>(
      std::count_if(rows_.begin(), rows_.end(), [](const BatchRow& r) { return r.diverged; }));
  doc["counts"] = {{"merged", rows_.size()},
                   {"missing", missing_.size()},
                   {"passed", passed()},
                   {"failed", rows_.size() - passed()},
                   {"diverged", diverged}};
  doc["passed"] = missing_.empty() && passed() == rows_.size();
  doc["missing"] = missing_;
  doc["runs"] = Json::array();
  std::string text = doc.dump(1, ' ', false, Json::error_handler_t::replace);
  // The runs, one line each, in place of the empty array that closes the document.
  const std::string empty = "\"runs\": []\n}";
  text.resize(text.size() - empty.size());
  text += "\"runs\": [";
  for (std::size_t i = 0; i < run_json_.size(); ++i)
    text += (i == 0 ? "\n  " : ",\n  ") + run_json_[i];
  return text + (run_json_.empty() ? "]\n}\n" : "\n ]\n}\n");
}

std::string SweepSummary::junit_xml() const {
  // A run missing from the shards (merged with --allow-missing) is a failed test case of its
  // own: the sweep did not pass, as summary.json's "passed" says.
  const std::size_t missing = missing_.size();
  const std::string scenario = header_.value("scenario", "");
  std::string out = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n<testsuites name=\"" +
                    escape(scenario + " sweep", Markup::xml_attribute) + "\" tests=\"" +
                    std::to_string(tests_ + missing) + "\" failures=\"" +
                    std::to_string(failures_ + missing) + "\" errors=\"0\" time=\"0\">\n";
  for (const std::string& s : suites_)
    out += s;
  for (const std::string& m : missing_)
    out += "  <testsuite name=\"" + escape(m, Markup::xml_attribute) +
           "\" tests=\"1\" failures=\"1\" errors=\"0\" skipped=\"0\" time=\"0\">\n" +
           testcase(scenario + "." + m, "run completes", "missing from the shards") +
           "  </testsuite>\n";
  return out + "</testsuites>\n";
}

void SweepSummary::write(const fs::path& folder) const {
  io::write_file_atomically(folder / "summary.json", summary_json(), "summary.json");
  io::write_file_atomically(folder / "junit.xml", junit_xml(), "junit.xml");
  io::write_file_atomically(folder / "summary.md", summary_md(), "summary.md");
  io::write_file_atomically(folder / "index.html", index_html(), "index.html");
}

}  // namespace skelarm::report
