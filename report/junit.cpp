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

}  // namespace

std::optional<Divergence> divergence(const Metrics& m) {
  if (!m.run.diverged()) return std::nullopt;
  return Divergence{m.run.diverged_at.value_or(m.run.final_time), m.run.reason};
}

std::string junit_xml(std::string_view suite, const std::vector<ThresholdResult>& results,
                      const std::optional<Divergence>& divergence, double time_s) {
  std::size_t failures = divergence ? 1 : 0;
  for (const ThresholdResult& r : results)
    if (!r.passed) ++failures;
  const std::string tests = std::to_string(results.size() + 1);
  const std::string fails = std::to_string(failures);
  const std::string name = attr(suite);

  std::string x = "<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n";
  x += "<testsuites name=\"skelarm\" tests=\"" + tests + "\" failures=\"" + fails +
       "\" errors=\"0\" time=\"" + seconds(time_s) + "\">\n";
  x += "  <testsuite name=\"" + name + "\" tests=\"" + tests + "\" failures=\"" + fails +
       "\" errors=\"0\" skipped=\"0\" time=\"" + seconds(time_s) + "\">\n";

  x += "    <testcase classname=\"" + name + "\" name=\"run completes\" time=\"" + seconds(time_s) +
       "\"";
  if (divergence) {
    const std::string message =
        "the run diverged at t = " + format_number(divergence->time) + " s: " + divergence->reason;
    x += ">\n      <failure message=\"" + attr(message) + "\" type=\"diverged\">" +
         escape(message, Markup::xml_text) + "</failure>\n    </testcase>\n";
  } else {
    x += "/>\n";
  }

  for (const ThresholdResult& r : results) {
    const Threshold& t = r.threshold;
    x += "    <testcase classname=\"" + name + "\" name=\"" + attr(describe(t)) + "\" time=\"0\"";
    if (r.passed) {
      x += "/>\n";
      continue;
    }
    const std::string body = r.message + "\nmetric: " + t.metric + "\nthreshold: " + describe(t) +
                             "\nsource: " + t.source;
    x += ">\n      <failure message=\"" + attr(r.message) + "\" type=\"threshold\">" +
         escape(body, Markup::xml_text) + "</failure>\n    </testcase>\n";
  }
  x += "  </testsuite>\n</testsuites>\n";
  return x;
}

}  // namespace skelarm::report
