#pragma once
/// @file A test that cannot run here (a fixture, a program or a GL context is missing) is
/// skipped, never passed: it prints "SKIPPED: why", which ctest's SKIP_REGULAR_EXPRESSION turns
/// into a skipped test in its summary. Under CI (CI=true) the same absence is a failure,
/// because CI installs every fixture and program.

#include <catch2/catch.hpp>
#include <cstdlib>
#include <iostream>
#include <sstream>
#include <string>
#include <string_view>

namespace skelarm::test {

/// True when the CI environment variable says "true" (as GitHub, GitLab and .ci/run set it).
inline bool running_in_ci() {
  const char* ci = std::getenv("CI");
  return ci != nullptr && std::string_view(ci) == "true";
}

/// Skip the current test because of `why`, or fail it under CI.
inline void report_skip(const std::string& why) {
  if (running_in_ci()) FAIL("missing under CI=true (CI installs every fixture): " << why);
  std::cout << "SKIPPED: " << why << std::endl;
}

}  // namespace skelarm::test

/// SKELARM_SKIP("fixture " << path << " not found"); then return from the test.
#define SKELARM_SKIP(message)                              \
  do {                                                     \
    std::ostringstream skelarm_skip_text;                  \
    skelarm_skip_text << message;                          \
    ::skelarm::test::report_skip(skelarm_skip_text.str()); \
  } while (false)
