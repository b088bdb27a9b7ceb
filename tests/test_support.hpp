#pragma once
// Shared helpers of the test suite: reference fixtures, matrix comparison, seeded random arms.

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <sstream>
#include <string>

#include "engine/model/arm_model.hpp"
#include "support/skip.hpp"

namespace skelarm::test {

/// Path of a file of the reference implementation's figures (../shared/reference/NAME).
inline std::filesystem::path reference_path(const std::string& name) {
  return std::filesystem::path(SKELARM_REFERENCE_DIR) / name;
}

/// The parsed reference JSON, or nullopt (with a WARN naming the path) when the folder is absent.
inline std::optional<nlohmann::json> load_reference_json(const std::string& name) {
  const auto path = reference_path(name);
  std::ifstream in(path);
  if (!in) {
    SKELARM_SKIP("reference fixture " << path.string() << " not found: conformance test skipped");
    return std::nullopt;
  }
  return nlohmann::json::parse(in);
}

inline Eigen::VectorXd to_vector(const nlohmann::json& j) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(j.size()));
  for (std::size_t i = 0; i < j.size(); ++i) v[static_cast<Eigen::Index>(i)] = j[i].get<double>();
  return v;
}

/// A JSON list of rows as a matrix.
inline Eigen::MatrixXd to_matrix(const nlohmann::json& rows) {
  const auto r = static_cast<Eigen::Index>(rows.size());
  const auto c = r ? static_cast<Eigen::Index>(rows[0].size()) : 0;
  Eigen::MatrixXd m(r, c);
  for (Eigen::Index i = 0; i < r; ++i)
    for (Eigen::Index k = 0; k < c; ++k)
      m(i, k) = rows[static_cast<std::size_t>(i)][static_cast<std::size_t>(k)].get<double>();
  return m;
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
        os << "element (" << i << ", " << k << "): " << x << " vs expected " << y
           << " (diff " << std::abs(x - y) << ", tol " << tol << ")";
        return os.str();
      }
    }
  return {};
}

#define SKELARM_REQUIRE_NEAR(a, b, rel, abs_)                                              \
  do {                                                                                   \
    const std::string skelarm_mismatch_ =                                                \
        ::skelarm::test::first_mismatch(Eigen::MatrixXd(a), Eigen::MatrixXd(b), rel, abs_); \
    INFO(#a " vs " #b ": " << skelarm_mismatch_);                                        \
    REQUIRE(skelarm_mismatch_.empty());                                                  \
  } while (0)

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
  for (int i = 0; i < n; ++i) v[i] = d(rng);
  return v;
}

}  // namespace skelarm::test
