// Tests of engine/plan/lagrange.cpp: exactness on polynomials up to the degree, interpolation of
// the nodes, derivatives against finite differences, hold outside, validation.

#include "engine/plan/lagrange.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

namespace skelarm {
namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;

// Values O(1) on [0, 1] with ≤ 9 nodes: the barycentric sums round at ~1e-13 (the derivative
// formulas divide by t − t_j, so a few orders more).
constexpr double kValueTol = 1e-11;
constexpr double kDerivTol = 1e-8;

// p(t) = Σ c_k t^k with its derivatives.
struct Polynomial {
  std::vector<double> c;
  double value(double t, int order) const {
    double sum = 0;
    for (std::size_t k = static_cast<std::size_t>(order); k < c.size(); ++k) {
      double factor = 1;
      for (int m = 0; m < order; ++m)
        factor *= static_cast<double>(k) - m;
      sum += c[k] * factor * std::pow(t, static_cast<double>(k) - order);
    }
    return sum;
  }
};

std::vector<double> uneven_times(int n, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> step(0.05, 0.25);
  std::vector<double> t{0.1};
  for (int i = 1; i < n; ++i)
    t.push_back(t.back() + step(rng));
  return t;
}

}  // namespace

TEST_CASE("lagrange: exact on polynomials of degree <= N, value and derivatives", "[lagrange]") {
  std::mt19937_64 rng(13);
  std::uniform_real_distribution<double> coef(-1.0, 1.0);
  for (int nodes = 1; nodes <= 9; ++nodes) {
    const std::vector<double> t = uneven_times(nodes, rng);
    for (int degree = 0; degree < nodes; ++degree) {
      Polynomial p;
      for (int k = 0; k <= degree; ++k)
        p.c.push_back(coef(rng));
      Eigen::MatrixXd values(nodes, 1);
      for (int i = 0; i < nodes; ++i)
        values(i, 0) = p.value(t[std::size_t(i)], 0);
      const LagrangeInterpolant lag(t, values);
      Eigen::VectorXd y(1), dy(1), ddy(1);
      // Between the nodes and at each node (the differentiation-matrix branch).
      std::vector<double> probes = t;
      for (int i = 0; i + 1 < nodes; ++i)
        probes.push_back(0.37 * t[std::size_t(i)] + 0.63 * t[std::size_t(i) + 1]);
      for (double tq : probes) {
        INFO(nodes << " nodes, degree " << degree << ", t = " << tq);
        lag.sample(tq, y, dy, ddy);
        REQUIRE_THAT(y[0], WithinAbs(p.value(tq, 0), kValueTol));
        if (nodes == 1) continue;  // one node: a held constant, derivatives zero
        REQUIRE_THAT(dy[0], WithinAbs(p.value(tq, 1), kDerivTol));
        REQUIRE_THAT(ddy[0], WithinAbs(p.value(tq, 2), 1e2 * kDerivTol));
      }
    }
  }
}

TEST_CASE("lagrange: interpolates the nodes of arbitrary data, column by column", "[lagrange]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> value(-2.0, 2.0);
  const std::vector<double> t = uneven_times(8, rng);
  Eigen::MatrixXd v(8, 3);
  for (Eigen::Index i = 0; i < v.size(); ++i)
    v.data()[i] = value(rng);
  const LagrangeInterpolant lag(t, v);
  Eigen::VectorXd y(3), dy(3), ddy(3);
  for (int i = 0; i < 8; ++i) {
    lag.sample(t[std::size_t(i)], y, dy, ddy);
    REQUIRE(y == v.row(i).transpose());
  }
  // Just off a node the generic branch agrees with the node branch (continuity).
  Eigen::VectorXd y2(3), dy2(3), ddy2(3);
  lag.sample(t[3], y, dy, ddy);
  lag.sample(t[3] + 1e-9, y2, dy2, ddy2);
  REQUIRE((y2 - y).cwiseAbs().maxCoeff() < 1e-6);
  REQUIRE((dy2 - dy).cwiseAbs().maxCoeff() < 1e-3 * (1 + dy.cwiseAbs().maxCoeff()));
}

TEST_CASE("lagrange: derivatives agree with central differences of the interpolant", "[lagrange]") {
  const std::vector<double> t{0.0, 0.2, 0.45, 0.6, 0.9, 1.0};
  Eigen::MatrixXd v(6, 2);
  v << 0.1, 1.0, 0.4, 0.7, -0.2, 0.9, 0.3, 0.2, 0.8, -0.5, 0.5, 0.0;
  const LagrangeInterpolant lag(t, v);
  // Step 1e-5: truncation h²|y'''|/6 ~ 1e-8 for |y'''| ~ 1e3, rounding ε|y|/h ~ 1e-11.
  const double h = 1e-5;
  Eigen::VectorXd y(2), dy(2), ddy(2), yp(2), dyp(2), ddyp(2), ym(2), dym(2), ddym(2);
  for (double tq : {0.05, 0.3, 0.52, 0.77, 0.95}) {
    lag.sample(tq, y, dy, ddy);
    lag.sample(tq + h, yp, dyp, ddyp);
    lag.sample(tq - h, ym, dym, ddym);
    for (int c = 0; c < 2; ++c) {
      INFO("t = " << tq << ", column " << c);
      REQUIRE_THAT(dy[c], WithinAbs((yp[c] - ym[c]) / (2 * h), 1e-5 * (1 + std::abs(dy[c]))));
      REQUIRE_THAT(ddy[c], WithinAbs((dyp[c] - dym[c]) / (2 * h), 1e-5 * (1 + std::abs(ddy[c]))));
    }
  }
}

TEST_CASE("lagrange: holds outside the samples, NaN in, NaN out", "[lagrange]") {
  const LagrangeInterpolant lag({0.0, 1.0, 2.0},
                                (Eigen::MatrixXd(3, 1) << 1.0, 3.0, 2.0).finished());
  Eigen::VectorXd y(1), dy(1), ddy(1);
  lag.sample(-0.5, y, dy, ddy);
  REQUIRE((y[0] == 1.0 && dy[0] == 0.0 && ddy[0] == 0.0));
  lag.sample(2.5, y, dy, ddy);
  REQUIRE((y[0] == 2.0 && dy[0] == 0.0 && ddy[0] == 0.0));
  // At the last node the derivative is the parabola's: y = 1 + 3.5t − 1.5t², ẏ(2) = −2.5.
  lag.sample(2.0, y, dy, ddy);
  REQUIRE_THAT(dy[0], WithinAbs(-2.5, 1e-12));
  REQUIRE_THAT(ddy[0], WithinAbs(-3.0, 1e-12));
  lag.sample(std::nan(""), y, dy, ddy);
  REQUIRE(std::isnan(y[0]));
}

TEST_CASE("lagrange: validation", "[lagrange]") {
  REQUIRE_THROWS_WITH(LagrangeInterpolant({0.0, 0.0}, Eigen::MatrixXd::Zero(2, 1)),
                      Contains("strictly increasing; time 1 is 0"));
  REQUIRE_THROWS_WITH(LagrangeInterpolant({0.0, 1.0}, Eigen::MatrixXd::Zero(3, 1)),
                      Contains("2 times but 3 rows"));
  REQUIRE_THROWS_AS(LagrangeInterpolant({}, Eigen::MatrixXd::Zero(0, 1)), std::invalid_argument);
  const LagrangeInterpolant lag({0.0, 1.0}, Eigen::MatrixXd::Zero(2, 2));
  Eigen::VectorXd wrong(1), ok(2);
  REQUIRE_THROWS_WITH(lag.sample(0.5, wrong, ok, ok), Contains("y has 1 entries"));
}

}  // namespace skelarm
