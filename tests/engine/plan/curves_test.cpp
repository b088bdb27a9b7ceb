// Tests of engine/curves.cpp: periodic endpoint curves and their analytic derivatives.

#include "engine/plan/curves.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "support/common.hpp"

namespace skelarm {
namespace {

using Catch::Matchers::Message;
using Catch::Matchers::WithinAbs;

constexpr double kPi = std::numbers::pi;
constexpr double kEps = std::numeric_limits<double>::epsilon();
// Closed-form points: a few roundings of sin/cos of O(1) arguments.
constexpr double kPointTol = 1e-14;
// Central-difference steps as a fraction of the period: near the error minimum of each formula.
constexpr double kVelocityStep = 1e-5;
constexpr double kAccelerationStep = 2e-5;
// The derivative bounds below are estimates, not sharp bounds: allow a factor of 10.
constexpr double kFdSafety = 10.0;

const std::vector<CurveType> kAllTypes{CurveType::circle, CurveType::ellipse, CurveType::lemniscate,
                                       CurveType::vertical_lemniscate, CurveType::rose};

// Non-default parameters of each type (off-origin centre, a phase, a period that is not 2π).
CurveParams test_params(CurveType type) {
  CurveParams p = default_curve_params(type);
  p.center = {0.9, -0.2};
  p.period = 1.7;
  switch (type) {
    case CurveType::circle:
      p.radius = 0.35;
      p.phase = 0.4;
      break;
    case CurveType::ellipse:
      p.a = 0.4;
      p.b = 0.25;
      p.phase = -1.1;
      break;
    case CurveType::lemniscate:
      p.a = 0.6;
      break;
    case CurveType::vertical_lemniscate:
      p.a = 0.3;
      p.b = 0.5;
      break;
    case CurveType::rose:
      p.a = 0.45;
      p.k = 3;
      break;
  }
  return p;
}

// |d^r p/dt^r| is at most about size · (ω·f)^r, with the type's own size and f its highest
// angular frequency in θ (1 for circle and ellipse, about 2 for the lemniscates, k + 1 for the
// rose, whose cos kθ·(cos θ, sin θ) has frequencies k ± 1).
double derivative_bound(const CurveParams& p, int order) {
  double size = p.a, f = 2.0;
  switch (p.type) {
    case CurveType::circle:
      size = p.radius;
      f = 1.0;
      break;
    case CurveType::ellipse:
      size = std::max(p.a, p.b);
      f = 1.0;
      break;
    case CurveType::lemniscate:
      break;
    case CurveType::vertical_lemniscate:
      size = std::max(p.a, p.b);
      break;
    case CurveType::rose:
      f = p.k + 1;
      break;
  }
  return size * std::pow(2 * kPi / p.period * f, order);
}

TEST_CASE("curve names round-trip and unknown names are listed", "[curves]") {
  for (CurveType t : kAllTypes)
    REQUIRE(parse_curve_type(to_string(t)) == t);
  REQUIRE(to_string(CurveType::vertical_lemniscate) == "vertical_lemniscate");
  REQUIRE_THROWS_MATCHES(
      parse_curve_type("spiral"), std::invalid_argument,
      Message("curve: expected one of circle, ellipse, lemniscate, vertical_lemniscate, rose, "
              "got \"spiral\""));
}

TEST_CASE("default curve parameters follow the scenario format", "[curves]") {
  const CurveParams circle = default_curve_params(CurveType::circle);
  REQUIRE(circle.radius == 1.0);
  REQUIRE(circle.phase == 0.0);
  REQUIRE(circle.center == Eigen::Vector2d::Zero());
  const CurveParams ellipse = default_curve_params(CurveType::ellipse);
  REQUIRE((ellipse.a == 1.0 && ellipse.b == 0.5));
  REQUIRE(default_curve_params(CurveType::lemniscate).a == 1.0);
  const CurveParams vertical = default_curve_params(CurveType::vertical_lemniscate);
  REQUIRE((vertical.a == 0.5 && vertical.b == 1.0));
  const CurveParams rose = default_curve_params(CurveType::rose);
  REQUIRE((rose.a == 1.0 && rose.k == 3.0));
  for (CurveType t : kAllTypes) {
    REQUIRE(default_curve_params(t).type == t);
    REQUIRE_NOTHROW(PeriodicCurve(default_curve_params(t)));
  }
}

TEST_CASE("curve velocity and acceleration match central differences of position", "[curves]") {
  for (CurveType type : kAllTypes) {
    const CurveParams params = test_params(type);
    const PeriodicCurve curve(params);
    // Central difference error: h²/6·|p⃛| truncation plus ε|p|/h rounding (velocity);
    // h²/12·|p⁗| plus 4ε|p|/h² (second difference).
    const double h1 = kVelocityStep * params.period, h2 = kAccelerationStep * params.period;
    const double p_scale = params.center.norm() + derivative_bound(params, 0);
    const double v_tol =
        kFdSafety * (h1 * h1 / 6 * derivative_bound(params, 3) + kEps * p_scale / h1);
    const double a_tol =
        kFdSafety * (h2 * h2 / 12 * derivative_bound(params, 4) + 4 * kEps * p_scale / (h2 * h2));
    for (double t : {-0.9, 0.0, 0.13, 0.5, 0.77, 1.2, 1.69, 2.5, 7.3}) {
      INFO(to_string(params) << " at t = " << t << " (tolerances " << v_tol << ", " << a_tol
                             << ")");
      const TaskSample s = curve.sample(t);
      const Eigen::Vector2d v_fd = (curve.sample(t + h1).p - curve.sample(t - h1).p) / (2 * h1);
      const Eigen::Vector2d a_fd =
          (curve.sample(t + h2).p - 2 * s.p + curve.sample(t - h2).p) / (h2 * h2);
      SKELARM_REQUIRE_NEAR(s.dp, v_fd, 0.0, v_tol);
      SKELARM_REQUIRE_NEAR(s.ddp, a_fd, 0.0, a_tol);
    }
  }
}

TEST_CASE("curves repeat after one period", "[curves]") {
  for (CurveType type : kAllTypes) {
    const CurveParams params = test_params(type);
    const PeriodicCurve curve(params);
    for (double t : {-0.4, 0.0, 0.31, 1.0, 3.3}) {
      INFO(to_string(params) << " at t = " << t);
      const TaskSample a = curve.sample(t), b = curve.sample(t + params.period),
                       c = curve.sample(t + 5 * params.period);
      // Shifting t by whole periods changes θ by rounding only: an effective time error of a
      // few ε·|t| (64 ε·(|t| + 6 period) is generous), times each derivative's rate of change.
      const double dt = 64 * kEps * (std::abs(t) + 6 * params.period);
      for (const TaskSample* other : {&b, &c}) {
        SKELARM_REQUIRE_NEAR(other->p, a.p, 0.0, dt * derivative_bound(params, 1));
        SKELARM_REQUIRE_NEAR(other->dp, a.dp, 0.0, dt * derivative_bound(params, 2));
        SKELARM_REQUIRE_NEAR(other->ddp, a.ddp, 0.0, dt * derivative_bound(params, 3));
      }
    }
  }
}

TEST_CASE("curves pass through known points", "[curves]") {
  const double r2 = std::sqrt(0.5);
  const Eigen::Vector2d c(0.9, -0.2);
  CurveParams p = test_params(CurveType::circle);
  p.phase = kPi / 2;
  const double omega = 2 * kPi / p.period;
  // circle, phase π/2: at t = 0 the top, moving in −x.
  TaskSample s = PeriodicCurve(p).sample(0.0);
  SKELARM_REQUIRE_NEAR(s.p, c + Eigen::Vector2d(0, 0.35), 0.0, kPointTol);
  SKELARM_REQUIRE_NEAR(s.dp, Eigen::Vector2d(-0.35 * omega, 0), 0.0, kPointTol);
  SKELARM_REQUIRE_NEAR(s.ddp, Eigen::Vector2d(0, -0.35 * omega * omega), 0.0, kPointTol);

  p = test_params(CurveType::ellipse);
  p.phase = 0;
  s = PeriodicCurve(p).sample(0.0);
  SKELARM_REQUIRE_NEAR(s.p, c + Eigen::Vector2d(0.4, 0), 0.0, kPointTol);
  s = PeriodicCurve(p).sample(p.period / 4);
  SKELARM_REQUIRE_NEAR(s.p, c + Eigen::Vector2d(0, 0.25), 0.0, kPointTol);

  // Lemniscate of Bernoulli: (a, 0) at θ = 0, the centre at θ = π/2, (a r2, a/2)/1.5 at π/4.
  p = test_params(CurveType::lemniscate);
  const PeriodicCurve lemniscate(p);
  SKELARM_REQUIRE_NEAR(lemniscate.sample(0.0).p, c + Eigen::Vector2d(0.6, 0), 0.0, kPointTol);
  SKELARM_REQUIRE_NEAR(lemniscate.sample(p.period / 4).p, c, 0.0, kPointTol);
  SKELARM_REQUIRE_NEAR(lemniscate.sample(p.period / 8).p,
                       c + Eigen::Vector2d(0.6 * r2 / 1.5, 0.3 / 1.5), 0.0, kPointTol);
  // It crosses the centre at 45°: at θ = π/2, x' = −a·1·(3 − 1)/2² = −a/2, y' = a(1 − 3)/2² = −a/2.
  SKELARM_REQUIRE_NEAR(lemniscate.sample(p.period / 4).dp,
                       Eigen::Vector2d(-0.3, -0.3) * (2 * kPi / p.period), 0.0, kPointTol);

  p = test_params(CurveType::vertical_lemniscate);
  const PeriodicCurve vertical(p);
  SKELARM_REQUIRE_NEAR(vertical.sample(0.0).p, c + Eigen::Vector2d(0, 0.5), 0.0, kPointTol);
  SKELARM_REQUIRE_NEAR(vertical.sample(p.period / 8).p, c + Eigen::Vector2d(0.15, 0.5 * r2), 0.0,
                       kPointTol);
  SKELARM_REQUIRE_NEAR(vertical.sample(p.period / 2).p, c + Eigen::Vector2d(0, -0.5), 0.0,
                       kPointTol);

  // Three-petal rose: (a, 0) at θ = 0; at θ = π/3, cos 3θ = −1 gives −a (cos π/3, sin π/3).
  p = test_params(CurveType::rose);
  const PeriodicCurve rose(p);
  SKELARM_REQUIRE_NEAR(rose.sample(0.0).p, c + Eigen::Vector2d(0.45, 0), 0.0, kPointTol);
  SKELARM_REQUIRE_NEAR(rose.sample(p.period / 6).p,
                       c - 0.45 * Eigen::Vector2d(0.5, std::sqrt(3.0) / 2), 0.0, kPointTol);
}

TEST_CASE("periodic curves validate their parameters", "[curves]") {
  CurveParams p = default_curve_params(CurveType::circle);
  p.period = 0;
  REQUIRE_THROWS_MATCHES(PeriodicCurve(p), std::invalid_argument,
                         Message("circle: period must be finite and > 0, got 0"));
  p = default_curve_params(CurveType::circle);
  p.radius = -0.5;
  REQUIRE_THROWS_MATCHES(PeriodicCurve(p), std::invalid_argument,
                         Message("circle: radius must be finite and > 0, got -0.5"));
  p = default_curve_params(CurveType::ellipse);
  p.b = 0;
  REQUIRE_THROWS_MATCHES(PeriodicCurve(p), std::invalid_argument,
                         Message("ellipse: b must be finite and > 0, got 0"));
  p = default_curve_params(CurveType::lemniscate);
  p.a = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_MATCHES(PeriodicCurve(p), std::invalid_argument,
                         Message("lemniscate: a must be finite and > 0, got inf"));
  p = default_curve_params(CurveType::vertical_lemniscate);
  p.a = -1;
  REQUIRE_THROWS_MATCHES(PeriodicCurve(p), std::invalid_argument,
                         Message("vertical_lemniscate: a must be finite and > 0, got -1"));
  p = default_curve_params(CurveType::rose);
  p.k = 2.5;
  REQUIRE_THROWS_MATCHES(PeriodicCurve(p), std::invalid_argument,
                         Message("rose: k must be a positive integer, got 2.5"));
  p.k = 0;
  REQUIRE_THROWS_MATCHES(PeriodicCurve(p), std::invalid_argument,
                         Message("rose: k must be a positive integer, got 0"));
  // A field the type does not read is not validated.
  p = default_curve_params(CurveType::circle);
  p.a = -1;
  REQUIRE_NOTHROW(PeriodicCurve(p));
}

TEST_CASE("a rose with k = 1 is a circle through the centre", "[curves]") {
  // a cos θ (cos θ, sin θ) = (a/2)(1 + cos 2θ, sin 2θ): radius a/2 about c + (a/2, 0), twice as
  // fast.
  CurveParams rose = default_curve_params(CurveType::rose);
  rose.k = 1;
  rose.a = 0.8;
  CurveParams circle = default_curve_params(CurveType::circle);
  circle.radius = 0.4;
  circle.center = {0.4, 0.0};
  circle.period = rose.period / 2;
  const PeriodicCurve a(rose), b(circle);
  for (double t : {0.0, 0.2, 0.9, 1.4}) {
    const TaskSample x = a.sample(t), y = b.sample(t);
    SKELARM_REQUIRE_NEAR(x.p, y.p, 0.0, kPointTol);
    SKELARM_REQUIRE_NEAR(x.dp, y.dp, 0.0, 1e-13);
    SKELARM_REQUIRE_NEAR(x.ddp, y.ddp, 0.0, 1e-12);
  }
}

}  // namespace
}  // namespace skelarm
