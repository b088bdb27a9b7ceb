#pragma once
/// @file JUnit XML of a run's thresholds (junit.xml), the format CI servers (GitHub, GitLab,
/// Jenkins) display: <testsuites><testsuite><testcase/>… with one test case per threshold and
/// one "run completes" that fails when the run diverged.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "report/metrics.hpp"
#include "report/thresholds.hpp"

namespace skelarm::report {

/// Why and when a run stopped early.
struct Divergence {
  double time{0.0};  ///< s
  std::string reason;
};

/// The divergence of a run, or nullopt when it completed.
std::optional<Divergence> divergence(const Metrics& m);

/// The JUnit document: test suite `suite` (the scenario name, also every test case's
/// classname), a test case "run completes" (failing with the divergence when there is one)
/// followed by one test case per threshold named describe(threshold) ("metric <= bound"),
/// failing with the threshold's message. `time_s` (s) is the suite's time and that of
/// "run completes"; thresholds take no time. Every string is XML-escaped; bytes that are not
/// valid UTF-8 or not allowed in XML 1.0 become U+FFFD.
std::string junit_xml(std::string_view suite, const std::vector<ThresholdResult>& results,
                      const std::optional<Divergence>& divergence, double time_s = 0.0);

}  // namespace skelarm::report
