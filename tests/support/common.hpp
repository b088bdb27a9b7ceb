#pragma once
/// @file Helpers every test suite shares, with no JSON or file-format package: reference
/// fixture paths, matrix comparison that names the first differing element, seeded random
/// arms.

#include <Eigen/Core>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "support/skip.hpp"

namespace skelarm::test {

/// Path of a file of the reference implementation's figures (../shared/reference/NAME).
inline std::filesystem::path reference_path(const std::string& name) {
  return std::filesystem::path(SKELARM_REFERENCE_DIR) / name;
}

/// The text of reference fixture NAME, or nullopt after SKELARM_SKIP naming the path when the
/// fixture (or its folder) is absent.
inline std::optional<std::string> read_reference_text(const std::string& name) {
  const auto path = reference_path(name);
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    SKELARM_SKIP("reference fixture " << path.string() << " not found: conformance test skipped");
    return std::nullopt;
  }
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

// The fixture conversions below read any JSON value type with at(key), [i], size(), range-for
// and get<T>() (nlohmann::json in the io/render/report/cli suites, FixtureJson in the engine's).

/// A JSON list of numbers as a vector.
template <class Json>
Eigen::VectorXd to_vector(const Json& j) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i)
    v[static_cast<Eigen::Index>(i)] = j[i].template get<double>();
  return v;
}

/// A JSON list of rows as a matrix.
template <class Json>
Eigen::MatrixXd to_matrix(const Json& rows) {
  const auto r = static_cast<Eigen::Index>(rows.size());
  const auto c = r ? static_cast<Eigen::Index>(rows[0].size()) : 0;
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index k = 0; k < c; ++k)
      m(i, k) =
          rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].template get<double>();
  return m;
}

/// An arm built from a `robots[i].params` block (lengths in m, angles in radians).
template <class Json>
ArmModel arm_from_reference_params(const Json& params) {
  std::vector<Link> links;
  for (const auto& l : params.at("links")) {
    links.push_back(
        Link{.length = l.at("length").template get<double>(),
             .mass = l.at("mass").template get<double>(),
             .inertia = l.at("inertia").template get<double>(),
             .com = {l.at("com")[0].template get<double>(), l.at("com")[1].template get<double>()},
             .q_min = l.at("qmin").template get<double>(),
             .q_max = l.at("qmax").template get<double>()});
  }
  REQUIRE(static_cast<int>(links.size()) == params.at("num_joints").template get<int>());
  return ArmModel(params.at("base_length").template get<double>(), std::move(links));
}

/// Empty when |a − b| <= max(abs_tol, rel_tol·|b|) everywhere; otherwise names the first
/// differing element with both values at full precision.
inline std::string first_mismatch(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b,
                                  double rel_tol, double abs_tol) {
  std::ostringstream os;
  os.precision(17);
  if (a.rows() != b.rows() || a.cols() != b.cols()) {
    os << "shape " << a.rows() << "x" << a.cols() << " != " << b.rows() << "x" << b.cols();
    return os.str();
  }
  for (Eigen::Index i = 0; i < a.rows(); ++i)
    for (Eigen::Index k = 0; k < a.cols(); ++k) {
      const double x = a(i, k), y = b(i, k);
      const double tol = std::max(abs_tol, rel_tol * std::abs(y));
      if (!(std::abs(x - y) <= tol)) {
        os << "element (" << i << ", " << k << "): " << x << " vs expected " << y << " (diff "
           << std::abs(x - y) << ", tol " << tol << ")";
        return os.str();
      }
    }
  return {};
}

#define SKELARM_REQUIRE_NEAR(a, b, rel, abs_)                                               \
  do {                                                                                      \
    const std::string skelarm_mismatch_ =                                                   \
        ::skelarm::test::first_mismatch(Eigen::MatrixXd(a), Eigen::MatrixXd(b), rel, abs_); \
    INFO(#a " vs " #b ": " << skelarm_mismatch_);                                           \
    REQUIRE(skelarm_mismatch_.empty());                                                     \
  } while (0)

/// A random but physically sensible arm of `n` links (seeded; deterministic per seed).
inline ArmModel random_arm(int n, std::mt19937_64& rng, bool with_limits = false) {
  std::uniform_real_distribution<double> len(0.2, 1.2), mass(0.1, 2.0), frac(0.1, 0.9),
      off(-0.05, 0.05), lim(0.5, 2.5);
  std::vector<Link> links;
  for (int i = 0; i < n; ++i) {
    Link l;
    l.length = len(rng);
    l.mass = mass(rng);
    l.inertia = l.mass * l.length * l.length / 12.0 * frac(rng) * 2.0;
    l.com = {frac(rng) * l.length, off(rng)};
    if (with_limits) {
      l.q_min = -lim(rng);
      l.q_max = lim(rng);
    }
    links.push_back(l);
  }
  return ArmModel(std::uniform_real_distribution<double>(0.0, 0.3)(rng), links);
}

inline Eigen::VectorXd random_vector(int n, std::mt19937_64& rng, double lo, double hi) {
  std::uniform_real_distribution<double> d(lo, hi);
  Eigen::VectorXd v(n);
  for (int i = 0; i < n; ++i)
    v[i] = d(rng);
  return v;
}

}  // namespace skelarm::test
