#include "report/junit.hpp"

#include <cmath>

#include "engine/base/text.hpp"
#include "report/escape.hpp"

namespace skelarm::report {

namespace {

std::string attr(std::string_view s) {
  return escape(s, Markup::xml_attribute);
}

std::string seconds(double s) {
  return format_number(std::isfinite(s) && s > 0 ? s : 0.0);
}

std::size_t failures_of(const JunitSuite& s) {
  std::size_t n = 0;
  for (const JunitCase& c : s.cases)
    if (c.failure) ++n;
  return n;
}

std::string case_xml(const JunitSuite& s, const JunitCase& c) {
  std::string x = "    <testcase classname=\"" + attr(s.classname) + "\" name=\"" + attr(c.name) +
                  "\" time=\"" + seconds(c.time_s) + "\"";
  if (c.properties.empty() && !c.failure) return x + "/>\n";
  x += ">\n";
  if (!c.properties.empty()) {
    x += "      <properties>\n";
    for (const auto& [name, value] : c.properties)
      x += "        <property name=\"" + attr(name) + "\" value=\"" + attr(value) + "\"/>\n";
    x += "      </properties>\n";
  }
  if (c.failure)
    x += "      <failure message=\"" + attr(*c.failure) + "\" type=\"" + attr(c.failure_type) +
         "\">" + escape(c.failure_text, Markup::xml_text) + "</failure>\n";
  return x + "    </testcase>\n";
}

}  // namespace

std::optional<Divergence> divergence(const Metrics& m) {
  if (m.run.pinned) return Divergence{m.run.final_time, m.run.reason, "pinned"};
  if (!m.run.diverged()) return std::nullopt;
  return Divergence{m.run.diverged_at.value_or(m.run.final_time), m.run.reason, "diverged"};
}

JunitCase run_case(const std::optional<Divergence>& divergence, double time_s) {
  JunitCase c{.name = "run completes", .time_s = time_s};
  if (!divergence) return c;
  const std::string message =
      divergence->type == "pinned"
          ? "the run ended pinned at t = " + format_number(divergence->time) +
                " s: " + divergence->reason
          : "the run diverged at t = " + format_number(divergence->time) +
                " s: " + divergence->reason;
  c.failure = message;
  c.failure_type = divergence->type;
  c.failure_text = message;
  return c;
}

std::vector<JunitCase> threshold_cases(const std::vector<ThresholdResult>& results, double time_s) {
  std::vector<JunitCase> cases;
  for (const ThresholdResult& r : results) {
    const Threshold& t = r.threshold;
    JunitCase c{.name = t.metric,
                .properties = {{"threshold", describe(t)}, {"source", t.source}},
                .time_s = time_s};
    if (!r.passed) {
      c.failure = r.message;
      c.failure_type = "threshold";
      c.failure_text = r.message + "\nmetric: " + t.metric + "\nthreshold: " + describe(t) +
                       "\nsource: " + t.source;
    }
    cases.push_back(std::move(c));
  }
  return cases;
}

JunitSuite junit_suite(std::string_view name, const std::vector<ThresholdResult>& results,
                       const std::optional<Divergence>& divergence, double time_s) {
  JunitSuite s{.name = std::string(name), .classname = std::string(name), .time_s = time_s};
  s.cases.push_back(run_case(divergence, time_s));
  for (JunitCase& c : threshold_cases(results, time_s))
    s.cases.push_back(std::move(c));
  return s;
}

std::string junit_document(const std::vector<JunitSuite>& suites) {
  std::size_t tests = 0, failures = 0;
  double time = 0;
  for (const JunitSuite& s : suites) {
    tests += s.cases.size();
    failures += failures_of(s);
    if (std::isfinite(s.time_s) && s.time_s > 0) time += s.time_s;
  }
  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"skelarm\" tests=\"" + std::to_string(tests) + "\" failures=\"" +
       std::to_string(failures) + "\" errors=\"0\" time=\"" + seconds(time) + "\">\n";
  for (const JunitSuite& s : suites) {
    x += "  <testsuite name=\"" + attr(s.name) + "\" tests=\"" + std::to_string(s.cases.size()) +
         "\" failures=\"" + std::to_string(failures_of(s)) +
         "\" errors=\"0\" skipped=\"0\" time=\"" + seconds(s.time_s) + "\">\n";
    for (const JunitCase& c : s.cases)
      x += case_xml(s, c);
    x += "  </testsuite>\n";
  }
  return x + "</testsuites>\n";
}

std::string junit_xml(std::string_view suite, const std::vector<ThresholdResult>& results,
                      const std::optional<Divergence>& divergence, double time_s) {
  return junit_document({junit_suite(suite, results, divergence, time_s)});
}

}  // namespace skelarm::report
