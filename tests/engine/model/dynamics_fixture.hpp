#pragma once
// The robots of ../shared/reference/dynamics.json as ArmModels, shared by the kinematics and
// dynamics conformance tests.

#include <vector>

#include "engine/model/arm_model.hpp"
#include "support/reference_fixture.hpp"

namespace skelarm::test {

// The reference README states 1e-12 relative agreement, 1e-12 absolute near zero.
constexpr double kConformanceRel = 1e-12;
constexpr double kConformanceAbs = 1e-12;

/// The reference gravity of the `*_gravity` entries.
inline Eigen::Vector2d reference_gravity(const skelarm::test::FixtureJson& reference) {
  const auto& g = reference.at("meta").at("gravity_vector_for_gravity_entries");
  return {g[0].get<double>(), g[1].get<double>()};
}

}  // namespace skelarm::test
