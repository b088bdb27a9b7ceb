// Tests of engine/spline.cpp: the not-a-knot cubic spline (interpolation, continuity, the
// not-a-knot property, scipy's 2- and 3-sample special cases, hold outside, validation) and its
// task- and joint-space reference adapters.

#include "engine/plan/spline.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <random>
#include <stdexcept>
#include <vector>

#include "support/common.hpp"

namespace skelarm {
namespace {

using Catch::Matchers::Message;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

// Values O(1) and spacings 0.2 … 1 s: the slopes solve and the Horner evaluation round at a few
// ulp of the largest term (≲ 1e-14 for ÿ ~ 1e2); 1e-10 leaves a wide margin.
constexpr double kRoundTol = 1e-10;
// The third derivative 6c_3 divides slope differences by h² and differs in rounding from one
// segment to the next: 1e-8 on values of O(1e2).
constexpr double kThirdTol = 1e-8;
// Random data has third-derivative jumps of O(1) at generic knots; anything above this proves the
// continuity check at t_1 and t_{N−2} is not vacuous.
constexpr double kGenericJump = 1e-3;
// Central differences with step 1e-6 s inside a segment: truncation h²/6·|y'''| ~ 1e-11 and
// rounding ε|y|/h ~ 1e-10 (ε|ẏ|/h ~ 1e-9 for ÿ).
constexpr double kFdStep = 1e-6;
constexpr double kFdTol = 1e-6;

std::vector<double> random_times(int n, std::mt19937_64& rng, double t0 = 0.3) {
  std::uniform_real_distribution<double> gap(0.2, 1.0);
  std::vector<double> t(static_cast<std::size_t>(n));
  t[0] = t0;
  for (std::size_t i = 1; i < t.size(); ++i)
    t[i] = t[i - 1] + gap(rng);
  return t;
}

Eigen::MatrixXd random_values(int n, int cols, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> d(-1.0, 1.0);
  Eigen::MatrixXd v(n, cols);
  for (Eigen::Index i = 0; i < v.size(); ++i)
    v.data()[i] = d(rng);
  return v;
}

Eigen::VectorXd eval(const CubicSpline& s, double t, int order) {
  Eigen::VectorXd out(s.dim());
  s.derivative(t, order, out);
  return out;
}

double before(double t) {
  return std::nextafter(t, -std::numeric_limits<double>::infinity());
}

TEST_CASE("CubicSpline passes through every sample", "[spline]") {
  std::mt19937_64 rng(11);
  for (int n : {2, 3, 4, 5, 12}) {
    INFO(n << " samples");
    const auto t = random_times(n, rng);
    const Eigen::MatrixXd y = random_values(n, 3, rng);
    const CubicSpline s(t, y);
    REQUIRE(s.dim() == 3);
    REQUIRE(s.samples() == n);
    REQUIRE(s.segments() == n - 1);
    for (int i = 0; i < n; ++i) {
      INFO("sample " << i);
      // At the knots the value is the stored sample itself (u = 0, or the last sample).
      REQUIRE(eval(s, t[static_cast<std::size_t>(i)], 0) == Eigen::VectorXd(y.row(i).transpose()));
      // The previous segment's cubic ends there too.
      if (i > 0)
        SKELARM_REQUIRE_NEAR(eval(s, before(t[static_cast<std::size_t>(i)]), 0),
                             y.row(i).transpose(), kRoundTol, kRoundTol);
    }
  }
}

TEST_CASE("CubicSpline is C² at every knot and not-a-knot at the second and second-to-last",
          "[spline]") {
  std::mt19937_64 rng(12);
  const int n = 10;
  const auto t = random_times(n, rng);
  const CubicSpline s(t, random_values(n, 2, rng));
  bool some_generic_jump = false;
  for (int i = 1; i < n - 1; ++i) {
    const double ti = t[static_cast<std::size_t>(i)];
    INFO("knot " << i << " at t = " << ti);
    // Evaluated at the knot: the segment starting there; one ulp before: the one ending there.
    SKELARM_REQUIRE_NEAR(eval(s, ti, 1), eval(s, before(ti), 1), kRoundTol, kRoundTol);
    SKELARM_REQUIRE_NEAR(eval(s, ti, 2), eval(s, before(ti), 2), kRoundTol, kRoundTol);
    const Eigen::VectorXd jump = eval(s, ti, 3) - eval(s, before(ti), 3);
    if (i == 1 || i == n - 2)
      SKELARM_REQUIRE_NEAR(eval(s, ti, 3), eval(s, before(ti), 3), kThirdTol, kThirdTol);
    else if (jump.cwiseAbs().maxCoeff() > kGenericJump)
      some_generic_jump = true;
  }
  REQUIRE(some_generic_jump);
}

TEST_CASE("CubicSpline reproduces any cubic polynomial exactly", "[spline]") {
  std::mt19937_64 rng(13);
  for (int n : {4, 5, 9, 30}) {
    INFO(n << " samples");
    const auto t = random_times(n, rng, -1.0);
    const Eigen::MatrixXd a = random_values(4, 2, rng);  // row k: coefficient of t^k per column
    const auto poly = [&](double x, int order) {
      Eigen::VectorXd v = Eigen::VectorXd::Zero(2);
      for (int k = order; k < 4; ++k) {
        double f = 1.0;
        for (int r = 0; r < order; ++r)
          f *= k - r;
        v += f * std::pow(x, k - order) * a.row(k).transpose();
      }
      return v;
    };
    Eigen::MatrixXd y(n, 2);
    for (int i = 0; i < n; ++i)
      y.row(i) = poly(t[static_cast<std::size_t>(i)], 0).transpose();
    const CubicSpline s(t, y);
    for (int k = 0; k <= 40; ++k) {
      // (min: the rounded last point must not land just past the samples, where the spline holds)
      const double x = std::min(t.back(), t.front() + (t.back() - t.front()) * k / 40.0);
      INFO("t = " << x);
      // Up to |t| ≈ 30 the terms reach 3e4, so the tolerance scales with them.
      const double scale = 1.0 + std::pow(std::abs(x), 3);
      for (int order = 0; order <= 3; ++order) {
        INFO("order " << order);
        SKELARM_REQUIRE_NEAR(eval(s, x, order), poly(x, order), kRoundTol, kRoundTol * scale);
      }
    }
  }
}

TEST_CASE("CubicSpline with 2 samples is the straight line", "[spline]") {
  const CubicSpline s({1.0, 3.0}, (Eigen::MatrixXd(2, 2) << 0.5, -1.0, 1.5, 3.0).finished());
  for (double t : {1.0, 1.3, 2.0, 2.9, 3.0}) {
    INFO("t = " << t);
    SKELARM_REQUIRE_NEAR(eval(s, t, 0),
                         Eigen::Vector2d(0.5 + 0.5 * (t - 1.0), -1.0 + 2.0 * (t - 1.0)), kRoundTol,
                         kRoundTol);
    REQUIRE(eval(s, t, 1) == Eigen::VectorXd(Eigen::Vector2d(0.5, 2.0)));
    REQUIRE(eval(s, t, 2) == Eigen::VectorXd(Eigen::VectorXd::Zero(2)));
    REQUIRE(eval(s, t, 3) == Eigen::VectorXd(Eigen::VectorXd::Zero(2)));
  }
}

TEST_CASE("CubicSpline with 3 samples is the parabola through them", "[spline]") {
  // y = 2 − t + 3t² through t = 0, 0.5, 2 (uneven on purpose).
  const std::vector<double> t{0.0, 0.5, 2.0};
  const auto parabola = [](double x) { return 2.0 - x + 3.0 * x * x; };
  Eigen::MatrixXd y(3, 1);
  for (int i = 0; i < 3; ++i)
    y(i, 0) = parabola(t[static_cast<std::size_t>(i)]);
  const CubicSpline s(t, y);
  for (int k = 0; k <= 20; ++k) {
    const double x = 2.0 * k / 20.0;
    INFO("t = " << x);
    REQUIRE_THAT(eval(s, x, 0)[0], WithinAbs(parabola(x), kRoundTol));
    REQUIRE_THAT(eval(s, x, 1)[0], WithinAbs(-1.0 + 6.0 * x, kRoundTol));
    REQUIRE_THAT(eval(s, x, 2)[0], WithinAbs(6.0, kRoundTol));
    REQUIRE(eval(s, x, 3)[0] == 0.0);
  }
}

TEST_CASE("CubicSpline derivatives agree with central differences", "[spline]") {
  std::mt19937_64 rng(14);
  const int n = 8;
  const auto t = random_times(n, rng);
  const CubicSpline s(t, random_values(n, 3, rng));
  for (int j = 0; j < n - 1; ++j) {
    for (double frac : {0.25, 0.5, 0.8}) {
      const double x = t[static_cast<std::size_t>(j)] +
                       frac * (t[static_cast<std::size_t>(j) + 1] - t[static_cast<std::size_t>(j)]);
      INFO("segment " << j << ", t = " << x);
      Eigen::VectorXd y(3), dy(3), ddy(3), yp(3), dyp(3), ddyp(3), ym(3), dym(3), ddym(3);
      s.sample(x, y, dy, ddy);
      s.sample(x + kFdStep, yp, dyp, ddyp);
      s.sample(x - kFdStep, ym, dym, ddym);
      SKELARM_REQUIRE_NEAR(dy, (yp - ym) / (2 * kFdStep), 0.0, kFdTol);
      SKELARM_REQUIRE_NEAR(ddy, (dyp - dym) / (2 * kFdStep), 0.0, kFdTol);
      SKELARM_REQUIRE_NEAR(eval(s, x, 3), (ddyp - ddym) / (2 * kFdStep), 0.0, kFdTol);
      // sample() and derivative() are the same evaluation.
      REQUIRE(y == eval(s, x, 0));
      REQUIRE(dy == eval(s, x, 1));
      REQUIRE(ddy == eval(s, x, 2));
    }
  }
}

TEST_CASE("CubicSpline holds the end samples at rest outside the samples", "[spline]") {
  std::mt19937_64 rng(15);
  const int n = 6;
  const auto t = random_times(n, rng);
  const Eigen::MatrixXd v = random_values(n, 2, rng);
  const CubicSpline s(t, v);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(2);
  Eigen::VectorXd y(2), dy(2), ddy(2);
  for (double x : {t.front() - 5.0, before(t.front())}) {
    s.sample(x, y, dy, ddy);
    REQUIRE(y == Eigen::VectorXd(v.row(0).transpose()));
    REQUIRE(dy == zero);
    REQUIRE(ddy == zero);
    REQUIRE(eval(s, x, 3) == zero);
  }
  for (double x : {std::nextafter(t.back(), 1e9), t.back() + 100.0}) {
    s.sample(x, y, dy, ddy);
    REQUIRE(y == Eigen::VectorXd(v.row(n - 1).transpose()));
    REQUIRE(dy == zero);
    REQUIRE(ddy == zero);
  }
  // On the closed interval the end points still carry the one-sided derivatives.
  SKELARM_REQUIRE_NEAR(eval(s, t.back(), 1), eval(s, before(t.back()), 1), kRoundTol, kRoundTol);
  REQUIRE(eval(s, t.front(), 1) != zero);
  // NaN in, NaN out.
  s.sample(std::numeric_limits<double>::quiet_NaN(), y, dy, ddy);
  REQUIRE(y.array().isNaN().all());
  REQUIRE(ddy.array().isNaN().all());
}

TEST_CASE("CubicSpline on 15 000 samples of a smooth signal is accurate", "[spline]") {
  // A recording-sized input: 15 001 samples of (sin, cos) over 10 s, h = 1/1500 s. Construction
  // is one tridiagonal sweep (O(N)); a dense solve would need ~1.8 GB here.
  const int n = 15001;
  std::vector<double> t(static_cast<std::size_t>(n));
  Eigen::MatrixXd y(n, 2);
  for (int i = 0; i < n; ++i) {
    t[static_cast<std::size_t>(i)] = 10.0 * i / (n - 1);
    y(i, 0) = std::sin(t[static_cast<std::size_t>(i)]);
    y(i, 1) = std::cos(t[static_cast<std::size_t>(i)]);
  }
  const CubicSpline s(t, y);
  // Interpolation error O(h^(4−k)) in the k-th derivative (h⁴ ≈ 2e-13, h³ ≈ 3e-10, h² ≈ 4e-7,
  // times constants ≲ 1 for sin/cos; largest at the not-a-knot ends) plus rounding ε/h^k of the
  // divided differences. Measured over 1e5 points: 5e-15, 5e-11, 3e-7.
  constexpr double kDenseTol[3] = {1e-12, 1e-9, 3e-6};
  Eigen::VectorXd out(2);
  for (double x : {0.0, 1e-4, 0.001234, 0.5, 3.14159, 7.77777, 9.9995, 10.0}) {
    INFO("t = " << x);
    const Eigen::Vector2d expected[3] = {
        {std::sin(x), std::cos(x)}, {std::cos(x), -std::sin(x)}, {-std::sin(x), -std::cos(x)}};
    for (int order = 0; order < 3; ++order) {
      INFO("order " << order);
      SKELARM_REQUIRE_NEAR(eval(s, x, order), expected[order], 0.0, kDenseTol[order]);
    }
  }
}

TEST_CASE("CubicSpline rejects bad input with a message", "[spline]") {
  const Eigen::MatrixXd two = Eigen::MatrixXd::Zero(2, 1);
  REQUIRE_THROWS_MATCHES(CubicSpline({0.0}, Eigen::MatrixXd::Zero(1, 2)), std::invalid_argument,
                         Message("CubicSpline: at least 2 samples are required, got 1"));
  REQUIRE_THROWS_MATCHES(CubicSpline({0.0, 1.0, 2.0}, two), std::invalid_argument,
                         Message("CubicSpline: times has 3 entries but values has 2 rows"));
  REQUIRE_THROWS_MATCHES(CubicSpline({0.0, 1.0}, Eigen::MatrixXd(2, 0)), std::invalid_argument,
                         Message("CubicSpline: values must have at least one column, got 0"));
  REQUIRE_THROWS_MATCHES(
      CubicSpline({0.0, 1.0, 1.0}, Eigen::MatrixXd::Zero(3, 1)), std::invalid_argument,
      Message("CubicSpline: times must increase strictly, got times[2] = 1 after times[1] = 1"));
  REQUIRE_THROWS_MATCHES(
      CubicSpline({0.0, 2.0, 1.5}, Eigen::MatrixXd::Zero(3, 1)), std::invalid_argument,
      Message("CubicSpline: times must increase strictly, got times[2] = 1.5 after times[1] = 2"));
  REQUIRE_THROWS_MATCHES(CubicSpline({0.0, std::numeric_limits<double>::quiet_NaN()}, two),
                         std::invalid_argument,
                         Message("CubicSpline: times must be finite, got times[1] = nan"));
  Eigen::MatrixXd bad = Eigen::MatrixXd::Zero(3, 2);
  bad(2, 1) = std::numeric_limits<double>::infinity();
  REQUIRE_THROWS_MATCHES(CubicSpline({0.0, 1.0, 2.0}, bad), std::invalid_argument,
                         Message("CubicSpline: values must be finite, got values(2, 1) = inf"));
  // Samples a subnormal apart: the divided differences overflow.
  REQUIRE_THROWS_MATCHES(
      CubicSpline({0.0, 5e-324, 1.0}, (Eigen::MatrixXd(3, 1) << 0.0, 1.0, 0.0).finished()),
      std::invalid_argument,
      Message("CubicSpline: the spline coefficients overflow (samples too close together?)"));

  const CubicSpline s({0.0, 1.0}, two);
  Eigen::VectorXd wrong(3), right(1);
  REQUIRE_THROWS_MATCHES(s.sample(0.5, wrong, right, right), std::invalid_argument,
                         Message("CubicSpline::sample: y has 3 entries but the spline has 1 "
                                 "components"));
  REQUIRE_THROWS_MATCHES(s.derivative(0.5, 4, right), std::invalid_argument,
                         Message("CubicSpline::derivative: order must be in 0 … 3, got 4"));
}

TEST_CASE("SplineTaskReference samples the (x, y) spline", "[spline]") {
  std::mt19937_64 rng(16);
  const auto t = random_times(7, rng);
  const Eigen::MatrixXd xy = random_values(7, 2, rng);
  const SplineTaskReference ref(t, xy);
  const TaskReference& base = ref;
  const CubicSpline s(t, xy);
  for (double x : {t.front() - 1.0, t[2], 0.5 * (t[3] + t[4]), t.back(), t.back() + 1.0}) {
    INFO("t = " << x);
    const TaskSample got = base.sample(x);
    Eigen::VectorXd y(2), dy(2), ddy(2);
    s.sample(x, y, dy, ddy);
    REQUIRE(Eigen::VectorXd(got.p) == y);
    REQUIRE(Eigen::VectorXd(got.dp) == dy);
    REQUIRE(Eigen::VectorXd(got.ddp) == ddy);
  }
  REQUIRE_THROWS_MATCHES(SplineTaskReference(t, random_values(7, 3, rng)), std::invalid_argument,
                         Message("SplineTaskReference: xy must have 2 columns (x, y), got 3"));
  REQUIRE_THROWS_MATCHES(SplineTaskReference({0.0}, Eigen::MatrixXd::Zero(1, 2)),
                         std::invalid_argument,
                         Message("CubicSpline: at least 2 samples are required, got 1"));
}

TEST_CASE("SplineJointReference samples one spline per joint", "[spline]") {
  std::mt19937_64 rng(17);
  const auto t = random_times(9, rng);
  const Eigen::MatrixXd q = random_values(9, 3, rng);
  const std::shared_ptr<const JointReference> ref = std::make_shared<SplineJointReference>(t, q);
  REQUIRE(ref->dof() == 3);
  const CubicSpline s(t, q);
  Eigen::VectorXd a(3), da(3), dda(3), b(3), db(3), ddb(3);
  for (double x : {t.front() - 1.0, t[1], 0.3 * t[4] + 0.7 * t[5], t.back() + 2.0}) {
    INFO("t = " << x);
    ref->sample(x, a, da, dda);
    s.sample(x, b, db, ddb);
    REQUIRE(a == b);
    REQUIRE(da == db);
    REQUIRE(dda == ddb);
  }
  REQUIRE_THROWS_MATCHES(SplineJointReference({0.0, 1.0}, Eigen::MatrixXd::Zero(3, 2)),
                         std::invalid_argument,
                         Message("CubicSpline: times has 2 entries but values has 3 rows"));
}

}  // namespace
}  // namespace skelarm
