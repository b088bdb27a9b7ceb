// Tests of engine/plan/natural_spline.cpp: the natural cubic spline's slopes and curvatures at
// its knots (a hand-solved case, exactness on straight lines, C¹ continuity across every knot
// on uneven spacing, the 2-sample chord) and its input checks.

#include "engine/plan/natural_spline.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <cmath>
#include <stdexcept>
#include <vector>

using namespace skelarm;
using Catch::Matchers::WithinAbs;

TEST_CASE("natural spline: a hand-solved three-knot case", "[plan][natural_spline]") {
  // h = 1: 4 M_1 = 6((0 − 1) − (1 − 0)) → M_1 = −3; ẏ_0 = 1 − (0 − 3)/6 = 1.5, ẏ_1 = −1 + 6/6 = 0,
  // ẏ_2 = −1 + (−3)/6 = −1.5.
  const KnotDerivatives d =
      natural_spline_knot_derivatives({0.0, 1.0, 2.0}, Eigen::Vector3d(0.0, 1.0, 0.0));
  CHECK_THAT(d.first(0, 0), WithinAbs(1.5, 1e-15));
  CHECK_THAT(d.first(1, 0), WithinAbs(0.0, 1e-15));
  CHECK_THAT(d.first(2, 0), WithinAbs(-1.5, 1e-15));
  CHECK(d.second(0, 0) == 0.0);
  CHECK_THAT(d.second(1, 0), WithinAbs(-3.0, 1e-15));
  CHECK(d.second(2, 0) == 0.0);
}

TEST_CASE("natural spline: straight lines are exact, two knots give the chord",
          "[plan][natural_spline]") {
  const std::vector<double> t{0.0, 0.3, 0.35, 1.0, 2.5};
  Eigen::MatrixXd y(5, 2);
  for (int i = 0; i < 5; ++i)
    y.row(i) << 2.0 - 3.0 * t[static_cast<std::size_t>(i)], 0.5 * t[static_cast<std::size_t>(i)];
  const KnotDerivatives d = natural_spline_knot_derivatives(t, y);
  for (int i = 0; i < 5; ++i) {
    CHECK_THAT(d.first(i, 0), WithinAbs(-3.0, 1e-13));
    CHECK_THAT(d.first(i, 1), WithinAbs(0.5, 1e-13));
    CHECK_THAT(d.second(i, 0), WithinAbs(0.0, 1e-12));
  }
  const KnotDerivatives chord = natural_spline_knot_derivatives({1.0, 3.0}, Eigen::Vector2d(1, 5));
  CHECK(chord.first(0, 0) == 2.0);
  CHECK(chord.first(1, 0) == 2.0);
  CHECK(chord.second.isZero());
}

TEST_CASE("natural spline: slopes agree from both sides of every knot on uneven spacing",
          "[plan][natural_spline]") {
  std::vector<double> t;
  Eigen::MatrixXd y(40, 1);
  double time = 0.0;
  for (int i = 0; i < 40; ++i) {
    time += 0.01 + 0.02 * std::abs(std::sin(1.7 * i));
    t.push_back(time);
    y(i, 0) = std::sin(3.0 * time) + 0.1 * std::cos(17.0 * time);
  }
  const KnotDerivatives d = natural_spline_knot_derivatives(t, y);
  // ẏ_i from the segment ending at knot i: (y_i − y_{i−1})/h + h (M_{i−1} + 2 M_i)/6.
  for (int i = 1; i < 40; ++i) {
    const double h = t[static_cast<std::size_t>(i)] - t[static_cast<std::size_t>(i) - 1];
    const double left =
        (y(i, 0) - y(i - 1, 0)) / h + h * (d.second(i - 1, 0) + 2.0 * d.second(i, 0)) / 6.0;
    INFO("knot " << i);
    CHECK_THAT(left, WithinAbs(d.first(i, 0), 1e-10));
  }
  CHECK(d.second(0, 0) == 0.0);
  CHECK(d.second(39, 0) == 0.0);
}

TEST_CASE("natural spline: bad inputs are refused", "[plan][natural_spline]") {
  CHECK_THROWS_AS(natural_spline_knot_derivatives({0.0}, Eigen::MatrixXd::Zero(1, 1)),
                  std::invalid_argument);
  CHECK_THROWS_AS(natural_spline_knot_derivatives({0.0, 1.0}, Eigen::MatrixXd::Zero(3, 1)),
                  std::invalid_argument);
  CHECK_THROWS_AS(natural_spline_knot_derivatives({0.0, 1.0, 1.0}, Eigen::MatrixXd::Zero(3, 1)),
                  std::invalid_argument);
}
