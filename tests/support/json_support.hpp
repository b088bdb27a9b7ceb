#pragma once
/// @file Reference fixtures read with nlohmann/json, for the suites that link it (io, render,
/// report, cli). The engine suite reads the same fixtures with support/reference_fixture.hpp;
/// to_vector, to_matrix and arm_from_reference_params (support/common.hpp) take either.

#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "support/common.hpp"

namespace skelarm::test {

/// The parsed reference JSON, or nullopt (after SKELARM_SKIP naming the path) when absent.
inline std::optional<nlohmann::json> load_reference_json(const std::string& name) {
  const std::optional<std::string> text = read_reference_text(name);
  if (!text) return std::nullopt;
  return nlohmann::json::parse(*text);
}

}  // namespace skelarm::test
