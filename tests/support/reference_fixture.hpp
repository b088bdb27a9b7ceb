#pragma once
/// @file Reference fixtures for the engine suite, read with the JSON-free FixtureJson reader,
/// plus the shared helpers of support/common.hpp.

#include <optional>
#include <stdexcept>
#include <string>

#include "support/common.hpp"
#include "support/fixture_json.hpp"

namespace skelarm::test {

/// Reference fixture NAME parsed, or nullopt (after SKELARM_SKIP naming the path) when absent.
inline std::optional<FixtureJson> load_reference_fixture(const std::string& name) {
  const std::optional<std::string> text = read_reference_text(name);
  if (!text) return std::nullopt;
  return parse_fixture_json(*text, name);
}

/// The run of example scenario `stem` in scenarios.json (named "example:<stem>.<extension>");
/// fails the test when there is none.
inline const FixtureJson& example_run(const FixtureJson& scenarios, const std::string& stem) {
  const std::string prefix = "example:" + stem + ".";
  for (const FixtureJson& run : scenarios.at("runs"))
    if (run.at("name").get<std::string>().starts_with(prefix)) return run;
  FAIL("scenarios.json has no run of example scenario " << stem);
  throw std::logic_error("unreachable");
}

}  // namespace skelarm::test
