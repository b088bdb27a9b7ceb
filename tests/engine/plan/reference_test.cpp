// Tests of engine/reference.cpp: numpy.interp and numpy.gradient semantics, sampled references.

#include "engine/plan/reference.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "support/reference_fixture.hpp"

namespace skelarm {
namespace {

using Catch::Matchers::Message;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

// Linear interpolation of O(1) values is a handful of roundings: a few ulps.
constexpr double kInterpTol = 1e-15;
// Finite-difference formulas on O(1) data with O(0.1) spacing: rounding of a few ulps / h.
constexpr double kGradientTol = 1e-13;
// numpy.gradient's expressions are evaluated in numpy's order (no FMA contraction on the
// baseline x86-64 target), so agreement is bit-for-bit.
constexpr double kNumpyUlpTol = 0.0;

SampledSignal ramp_signal() {
  SampledSignal s;
  s.times = {0.0, 0.5, 1.5, 2.0};
  s.values.resize(4, 2);
  s.values << 1.0, 10.0,  //
      2.0, 20.0,          //
      0.0, 30.0,          //
      4.0, -10.0;
  return s;
}

TEST_CASE("interpolate holds the first and last values outside the samples", "[reference]") {
  const SampledSignal s = ramp_signal();
  Eigen::VectorXd out(2);
  interpolate(s, -1.0, out);
  SKELARM_REQUIRE_NEAR(out, Eigen::Vector2d(1.0, 10.0), 0.0, 0.0);
  interpolate(s, 0.0, out);
  SKELARM_REQUIRE_NEAR(out, Eigen::Vector2d(1.0, 10.0), 0.0, 0.0);
  interpolate(s, 2.0, out);
  SKELARM_REQUIRE_NEAR(out, Eigen::Vector2d(4.0, -10.0), 0.0, 0.0);
  interpolate(s, 1e9, out);
  SKELARM_REQUIRE_NEAR(out, Eigen::Vector2d(4.0, -10.0), 0.0, 0.0);
}

TEST_CASE("interpolate is exact at the samples and linear in between", "[reference]") {
  const SampledSignal s = ramp_signal();
  Eigen::VectorXd out(2);
  for (std::size_t i = 0; i < s.times.size(); ++i) {
    interpolate(s, s.times[i], out);
    SKELARM_REQUIRE_NEAR(out, s.values.row(static_cast<Eigen::Index>(i)).transpose(), 0.0, 0.0);
  }
  interpolate(s, 0.25, out);
  SKELARM_REQUIRE_NEAR(out, Eigen::Vector2d(1.5, 15.0), kInterpTol, kInterpTol);
  interpolate(s, 1.0, out);  // halfway through the second interval
  SKELARM_REQUIRE_NEAR(out, Eigen::Vector2d(1.0, 25.0), kInterpTol, kInterpTol);
  interpolate(s, 1.875, out);
  SKELARM_REQUIRE_NEAR(out, Eigen::Vector2d(3.0, 0.0), kInterpTol, kInterpTol);
}

TEST_CASE("interpolate finds the right interval among many samples", "[reference]") {
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> step(0.01, 0.2), value(-1.0, 1.0), when(-0.5, 25.0);
  SampledSignal s;
  s.times.push_back(0.0);
  for (int i = 1; i < 200; ++i)
    s.times.push_back(s.times.back() + step(rng));
  s.values.resize(200, 3);
  for (Eigen::Index i = 0; i < s.values.rows(); ++i)
    for (Eigen::Index c = 0; c < 3; ++c)
      s.values(i, c) = value(rng);
  Eigen::VectorXd out(3), expected(3);
  for (int trial = 0; trial < 500; ++trial) {
    const double t = when(rng);
    // Reference: linear scan for the bracketing interval.
    if (t <= s.times.front()) {
      expected = s.values.row(0).transpose();
    } else if (t >= s.times.back()) {
      expected = s.values.row(s.values.rows() - 1).transpose();
    } else {
      std::size_t j = 0;
      while (s.times[j + 1] <= t)
        ++j;
      const double w = (t - s.times[j]) / (s.times[j + 1] - s.times[j]);
      const auto r = static_cast<Eigen::Index>(j);
      expected = ((1 - w) * s.values.row(r) + w * s.values.row(r + 1)).transpose();
    }
    interpolate(s, t, out);
    INFO("t = " << t);
    SKELARM_REQUIRE_NEAR(out, expected, 1e-14, 1e-14);
  }
}

TEST_CASE("interpolate rejects a wrong output size", "[reference]") {
  const SampledSignal s = ramp_signal();
  Eigen::VectorXd out(3);
  REQUIRE_THROWS_MATCHES(interpolate(s, 0.5, out), std::invalid_argument,
                         Message("interpolate: out has 3 entries but the signal has 2 components"));
}

TEST_CASE("numpy_gradient on uniform spacing: central inside, one-sided at the ends",
          "[reference]") {
  const std::vector<double> times{0.0, 1.0, 2.0, 3.0, 4.0};
  Eigen::MatrixXd f(5, 1);
  f << 1.0, 2.0, 4.0, 7.0, 11.0;
  Eigen::MatrixXd expected(5, 1);
  expected << 1.0, 1.5, 2.5, 3.5, 4.0;
  SKELARM_REQUIRE_NEAR(numpy_gradient(f, times), expected, 0.0, kGradientTol);
}

TEST_CASE("numpy_gradient on non-uniform spacing is exact for quadratics inside", "[reference]") {
  const std::vector<double> times{0.0, 1.0, 3.0, 3.5, 5.0, 5.1};
  Eigen::MatrixXd f(6, 2);
  for (Eigen::Index i = 0; i < 6; ++i) {
    const double t = times[static_cast<std::size_t>(i)];
    f(i, 0) = t * t;
    f(i, 1) = 3.0 - 2.0 * t;
  }
  const Eigen::MatrixXd g = numpy_gradient(f, times);
  for (Eigen::Index i = 1; i < 5; ++i) {
    REQUIRE_THAT(g(i, 0), WithinAbs(2.0 * times[static_cast<std::size_t>(i)], kGradientTol));
    REQUIRE_THAT(g(i, 1), WithinAbs(-2.0, kGradientTol));
  }
  // Ends: (f1 − f0)/h0 and (f5 − f4)/h4.
  REQUIRE_THAT(g(0, 0), WithinAbs(1.0, kGradientTol));
  REQUIRE_THAT(g(5, 0), WithinAbs((5.1 * 5.1 - 25.0) / (5.1 - 5.0), 1e-11));
  REQUIRE_THAT(g(0, 1), WithinAbs(-2.0, kGradientTol));
  REQUIRE_THAT(g(5, 1), WithinAbs(-2.0, 1e-11));

  // t_i = 1 of the worked example times (0, 1, 3), f = t²: a = −2/3, b = 1/2, c = 1/6.
  Eigen::MatrixXd small(3, 1);
  small << 0.0, 1.0, 9.0;
  Eigen::MatrixXd expected(3, 1);
  expected << 1.0, 2.0, 4.0;
  SKELARM_REQUIRE_NEAR(numpy_gradient(small, {0.0, 1.0, 3.0}), expected, 0.0, kGradientTol);
}

TEST_CASE("numpy_gradient on equal spacing uses numpy's scalar-spacing formula", "[reference]") {
  // All differences of these times are exactly 0.25, so numpy divides by 2h instead of
  // weighting three samples; both are the same formula up to rounding, so compare exactly.
  const std::vector<double> times{1.0, 1.25, 1.5, 1.75, 2.0};
  Eigen::MatrixXd f(5, 2);
  f << 0.1, 0.7, 0.3, -0.2, 0.35, 0.9, 1.3, 0.45, 0.2, 0.3;
  const Eigen::MatrixXd g = numpy_gradient(f, times);
  for (Eigen::Index i = 1; i < 4; ++i)
    for (Eigen::Index c = 0; c < 2; ++c)
      REQUIRE(g(i, c) == (f(i + 1, c) - f(i - 1, c)) / 0.5);
  for (Eigen::Index c = 0; c < 2; ++c) {
    REQUIRE(g(0, c) == (f(1, c) - f(0, c)) / 0.25);
    REQUIRE(g(4, c) == (f(4, c) - f(3, c)) / 0.25);
  }
}

TEST_CASE("numpy_gradient with two samples is the one difference at both ends", "[reference]") {
  Eigen::MatrixXd f(2, 1);
  f << 1.0, 4.0;
  Eigen::MatrixXd expected(2, 1);
  expected << 1.5, 1.5;
  SKELARM_REQUIRE_NEAR(numpy_gradient(f, {0.0, 2.0}), expected, 0.0, 0.0);
}

TEST_CASE("numpy_gradient rejects too few samples and bad times", "[reference]") {
  Eigen::MatrixXd one(1, 2);
  one << 1.0, 2.0;
  REQUIRE_THROWS_MATCHES(
      numpy_gradient(one, {0.0}), std::invalid_argument,
      Message("numpy_gradient: at least 2 samples are required for first-order edges, got 1"));
  REQUIRE_THROWS_MATCHES(
      numpy_gradient(Eigen::MatrixXd(0, 2), {}), std::invalid_argument,
      Message("numpy_gradient: at least 2 samples are required for first-order edges, got 0"));
  REQUIRE_THROWS_MATCHES(numpy_gradient(Eigen::MatrixXd::Zero(3, 1), {0.0, 1.0}),
                         std::invalid_argument,
                         Message("numpy_gradient: values has 3 samples but times has 2"));
  REQUIRE_THROWS_MATCHES(
      numpy_gradient(Eigen::MatrixXd::Zero(3, 1), {0.0, 1.0, 1.0}), std::invalid_argument,
      Message("numpy_gradient: times must increase strictly, got times[2] = 1 after times[1] = 1"));
}

// The reference implementation's IK joint references: dq = gradient(q, times), ddq =
// gradient(dq, times) by numpy 1.24.2.
TEST_CASE("numpy_gradient reproduces numpy on the reference joint references",
          "[reference][conformance]") {
  const auto fixture = test::load_reference_fixture("scenarios.json");
  if (!fixture) return;
  for (const auto& run : (*fixture)["runs"]) {
    const auto& ref = run["joint_reference"];
    const std::vector<double> times = ref["times"].get<std::vector<double>>();
    const Eigen::MatrixXd q = test::to_matrix(ref["q"]);
    const Eigen::MatrixXd dq = test::to_matrix(ref["dq"]);
    const Eigen::MatrixXd ddq = test::to_matrix(ref["ddq"]);
    INFO("run " << run["name"].get<std::string>());
    const Eigen::MatrixXd our_dq = numpy_gradient(q, times);
    SKELARM_REQUIRE_NEAR(our_dq, dq, kNumpyUlpTol, 0.0);
    // Second derivative from the reference's own first derivative, then from ours.
    SKELARM_REQUIRE_NEAR(numpy_gradient(dq, times), ddq, kNumpyUlpTol, 0.0);
    SKELARM_REQUIRE_NEAR(numpy_gradient(our_dq, times), ddq, kNumpyUlpTol, 0.0);

    const SampledJointReference joint = SampledJointReference::from_positions(times, q);
    SKELARM_REQUIRE_NEAR(joint.dq(), dq, kNumpyUlpTol, 0.0);
    SKELARM_REQUIRE_NEAR(joint.ddq(), ddq, kNumpyUlpTol, 0.0);
  }
}

TEST_CASE("SampledJointReference reads q, dq, ddq by interpolation", "[reference]") {
  const std::vector<double> times{0.0, 1.0, 2.0};
  Eigen::MatrixXd q(3, 2), dq(3, 2), ddq(3, 2);
  q << 0.0, 1.0, 1.0, 2.0, 4.0, 3.0;
  dq << 1.0, 0.0, 2.0, 0.0, 3.0, 0.0;
  ddq << -1.0, -2.0, -3.0, -4.0, -5.0, -6.0;
  const SampledJointReference ref(times, q, dq, ddq);
  REQUIRE(ref.dof() == 2);
  REQUIRE(ref.times() == times);
  Eigen::VectorXd a(2), b(2), c(2);
  ref.sample(1.5, a, b, c);
  SKELARM_REQUIRE_NEAR(a, Eigen::Vector2d(2.5, 2.5), kInterpTol, kInterpTol);
  SKELARM_REQUIRE_NEAR(b, Eigen::Vector2d(2.5, 0.0), kInterpTol, kInterpTol);
  SKELARM_REQUIRE_NEAR(c, Eigen::Vector2d(-4.0, -5.0), kInterpTol, kInterpTol);
  ref.sample(-3.0, a, b, c);
  SKELARM_REQUIRE_NEAR(a, Eigen::Vector2d(0.0, 1.0), 0.0, 0.0);
  ref.sample(7.0, a, b, c);
  SKELARM_REQUIRE_NEAR(c, Eigen::Vector2d(-5.0, -6.0), 0.0, 0.0);
}

TEST_CASE("SampledJointReference with one sample holds it", "[reference]") {
  Eigen::MatrixXd q(1, 3);
  q << 0.1, 0.2, 0.3;
  const SampledJointReference ref({0.5}, q, Eigen::MatrixXd::Zero(1, 3),
                                  Eigen::MatrixXd::Zero(1, 3));
  Eigen::VectorXd a(3), b(3), c(3);
  for (double t : {-1.0, 0.5, 2.0}) {
    ref.sample(t, a, b, c);
    SKELARM_REQUIRE_NEAR(a, q.row(0).transpose(), 0.0, 0.0);
    SKELARM_REQUIRE_NEAR(b, Eigen::VectorXd::Zero(3), 0.0, 0.0);
  }
  // A single sample has no derivative (numpy.gradient needs two).
  REQUIRE_THROWS_AS(SampledJointReference::from_positions({0.5}, q), std::invalid_argument);
}

TEST_CASE("SampledJointReference::from_positions differentiates twice", "[reference]") {
  const std::vector<double> times{0.0, 0.1, 0.25, 0.3, 0.5};
  Eigen::MatrixXd q(5, 2);
  for (Eigen::Index i = 0; i < 5; ++i) {
    const double t = times[static_cast<std::size_t>(i)];
    q(i, 0) = std::sin(t);
    q(i, 1) = t * t * t;
  }
  const SampledJointReference ref = SampledJointReference::from_positions(times, q);
  const Eigen::MatrixXd dq = numpy_gradient(q, times);
  SKELARM_REQUIRE_NEAR(ref.q(), q, 0.0, 0.0);
  SKELARM_REQUIRE_NEAR(ref.dq(), dq, 0.0, 0.0);
  SKELARM_REQUIRE_NEAR(ref.ddq(), numpy_gradient(dq, times), 0.0, 0.0);
}

TEST_CASE("SampledJointReference validates its input", "[reference]") {
  const Eigen::MatrixXd q = Eigen::MatrixXd::Zero(3, 2);
  REQUIRE_THROWS_MATCHES(SampledJointReference({}, Eigen::MatrixXd(0, 2), Eigen::MatrixXd(0, 2),
                                               Eigen::MatrixXd(0, 2)),
                         std::invalid_argument,
                         Message("SampledJointReference: at least one sample is required, got 0"));
  REQUIRE_THROWS_MATCHES(SampledJointReference({0.0, 1.0, 2.0}, q, Eigen::MatrixXd::Zero(2, 2), q),
                         std::invalid_argument,
                         Message("SampledJointReference: dq has 2 samples but times has 3"));
  REQUIRE_THROWS_MATCHES(
      SampledJointReference({0.0, 1.0, 2.0}, q, q, Eigen::MatrixXd::Zero(3, 3)),
      std::invalid_argument,
      Message("SampledJointReference: ddq has 3 components but the positions have 2"));
  REQUIRE_THROWS_MATCHES(SampledJointReference({0.0, 1.0}, q, q, q), std::invalid_argument,
                         Message("SampledJointReference: q has 3 samples but times has 2"));
  REQUIRE_THROWS_MATCHES(
      SampledJointReference({0.0, 2.0, 1.0}, q, q, q), std::invalid_argument,
      Message("SampledJointReference: times must increase strictly, got times[2] = 1 after "
              "times[1] = 2"));
  REQUIRE_THROWS_MATCHES(
      SampledJointReference({0.0, std::nan(""), 1.0}, q, q, q), std::invalid_argument,
      Message("SampledJointReference: times must be finite, got times[1] = nan"));
}

TEST_CASE("SampledTaskReference samples p, dp, ddp and derives from positions", "[reference]") {
  const std::vector<double> times{0.0, 0.5, 1.0};
  Eigen::MatrixX2d p(3, 2);
  p << 0.0, 0.0, 0.5, 0.25, 1.0, 1.0;  // x = t, y = t²
  const SampledTaskReference ref = SampledTaskReference::from_positions(times, p);
  REQUIRE(ref.times() == times);
  TaskSample s = ref.sample(0.25);
  SKELARM_REQUIRE_NEAR(s.p, Eigen::Vector2d(0.25, 0.125), kInterpTol, kInterpTol);
  // Gradient rows: (1, 0.5), (1, 1), (1, 1.5); second: (0, 1), (0, 1), (0, 1).
  SKELARM_REQUIRE_NEAR(s.dp, Eigen::Vector2d(1.0, 0.75), kInterpTol, kInterpTol);
  SKELARM_REQUIRE_NEAR(s.ddp, Eigen::Vector2d(0.0, 1.0), kInterpTol, kInterpTol);
  s = ref.sample(5.0);
  SKELARM_REQUIRE_NEAR(s.p, Eigen::Vector2d(1.0, 1.0), 0.0, 0.0);
  SKELARM_REQUIRE_NEAR(s.dp, Eigen::Vector2d(1.0, 1.5), kInterpTol, kInterpTol);

  REQUIRE_THROWS_MATCHES(SampledTaskReference({0.0, 1.0}, p, p, p), std::invalid_argument,
                         Message("SampledTaskReference: p has 3 samples but times has 2"));
}

}  // namespace
}  // namespace skelarm
