#pragma once
// scenarios/reach.toml as the report tests use it, with its [controller] table and step
// replaced as TOML text (so the tests do not depend on how the scenario struct holds them).

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

#include "engine/io/scenario_file.hpp"

namespace skelarm::test {

/// scenarios/reach.toml with `controller` (the lines of a [controller] table) and `dt`.
inline Scenario reach_with(const std::string& controller, const std::string& dt = "0.002") {
  std::ifstream in(std::filesystem::path(SKELARM_SOURCE_DIR) / "scenarios" / "reach.toml");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t at = text.find("[controller]");
  const std::size_t end = text.find("\n[", at);
  REQUIRE((at != std::string::npos && end != std::string::npos));
  text.replace(at, end + 1 - at, "[controller]\n" + controller + "\n");
  const std::string step = "dt = 0.002";
  const std::size_t step_at = text.find(step);
  REQUIRE(step_at != std::string::npos);
  text.replace(step_at, step.size(), "dt = " + dt);
  return io::parse_scenario(text, "reach.toml");
}

}  // namespace skelarm::test
