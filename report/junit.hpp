#pragma once
/// @file JUnit XML of a run's gates (junit.xml), the format CI servers (GitHub, GitLab, Jenkins)
/// display: <testsuites><testsuite><testcase/>… with a test case "run completes" (failing when
/// the run diverged or ended pinned), one per threshold and one per baseline comparison. A test
/// case's name is the metric path alone ("endpoint.final_error", "baseline:torque.rms"): the
/// bound is in the failure message and in <properties>, so tuning a bound keeps the test's
/// history. A batch writes one document with a <testsuite> per run.

#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "report/metrics.hpp"
#include "report/thresholds.hpp"

namespace skelarm::report {

/// Why and when a run stopped early or ended pinned.
struct Divergence {
  double time{0.0};  ///< s
  std::string reason;
  std::string type{"diverged"};  ///< the failure's type: "diverged" or "pinned"
};

/// The divergence (or the pinned end) of a run, or nullopt when it completed.
std::optional<Divergence> divergence(const Metrics& m);

/// One <testcase>.
struct JunitCase {
  std::string name;                                             ///< the metric path alone
  std::vector<std::pair<std::string, std::string>> properties;  ///< (name, value)
  std::optional<std::string> failure;  ///< the failure message; nullopt when it passed
  std::string failure_type;            ///< "threshold", "baseline", "diverged", "pinned"
  std::string failure_text;            ///< the failure's body
  double time_s{0.0};                  ///< s
};

/// One <testsuite>: a run.
struct JunitSuite {
  std::string name;       ///< the run (scenario name; the run's folder in a batch)
  std::string classname;  ///< every case's classname: scenario, or scenario.controller-file
  std::vector<JunitCase> cases;
  double time_s{0.0};  ///< s, the run's wall time
};

/// "run completes", failing with `divergence` when there is one.
JunitCase run_case(const std::optional<Divergence>& divergence, double time_s);

/// One case per threshold, named by its metric; each carries `time_s` (the run's wall time).
std::vector<JunitCase> threshold_cases(const std::vector<ThresholdResult>& results, double time_s);

/// The suite of one run: "run completes" then the threshold cases (append baseline cases).
JunitSuite junit_suite(std::string_view name, const std::vector<ThresholdResult>& results,
                       const std::optional<Divergence>& divergence, double time_s);

/// The JUnit document of `suites` (one per run; a batch passes all its runs). Every string is
/// XML-escaped; bytes that are not valid UTF-8 or not allowed in XML 1.0 become U+FFFD.
std::string junit_document(const std::vector<JunitSuite>& suites);

/// The JUnit document of one run (junit_suite of the arguments, classname = `suite`).
std::string junit_xml(std::string_view suite, const std::vector<ThresholdResult>& results,
                      const std::optional<Divergence>& divergence, double time_s = 0.0);

}  // namespace skelarm::report
