#pragma once
// The robots of ../shared/reference/dynamics.json as ArmModels, shared by the kinematics and
// dynamics conformance tests.

#include <nlohmann/json.hpp>
#include <vector>

#include "engine/arm_model.hpp"
#include "test_support.hpp"

namespace skelarm::test {

// The reference README states 1e-12 relative agreement, 1e-12 absolute near zero.
constexpr double kConformanceRel = 1e-12;
constexpr double kConformanceAbs = 1e-12;

/// An arm built from a `robots[i].params` block (lengths in m, angles in radians).
inline ArmModel arm_from_reference_params(const nlohmann::json& params) {
  std::vector<Link> links;
  for (const auto& l : params.at("links")) {
    Link link;
    link.length = l.at("length").get<double>();
    link.mass = l.at("mass").get<double>();
    link.inertia = l.at("inertia").get<double>();
    link.com = {l.at("com")[0].get<double>(), l.at("com")[1].get<double>()};
    link.q_min = l.at("qmin").get<double>();
    link.q_max = l.at("qmax").get<double>();
    links.push_back(link);
  }
  REQUIRE(static_cast<int>(links.size()) == params.at("num_joints").get<int>());
  return ArmModel(params.at("base_length").get<double>(), std::move(links));
}

/// The reference gravity of the `*_gravity` entries.
inline Eigen::Vector2d reference_gravity(const nlohmann::json& reference) {
  const auto& g = reference.at("meta").at("gravity_vector_for_gravity_entries");
  return {g[0].get<double>(), g[1].get<double>()};
}

}  // namespace skelarm::test
