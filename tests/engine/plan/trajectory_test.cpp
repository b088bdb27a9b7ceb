// Tests of engine/trajectory.cpp: schedules (against the reference implementation), point-to-point
// trajectories and their reference adapters, minimum jerk through via-points.

#include "engine/plan/trajectory.hpp"

#include <Eigen/LU>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "support/reference_fixture.hpp"

namespace skelarm {
namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::Message;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

// The fixture's stated agreement (in fact bit-for-bit: the same expressions in the same order,
// std::pow as Python's **).
constexpr double kFixtureTol = 1e-14;
// A one-segment spline is the quintic law up to the rounding of a 6×6 LU solve.
constexpr double kSplineTol = 1e-12;
// Central difference with step h on a polynomial schedule: O(h²·s⃛) + O(ε/h) ≈ 1e-8 at h = 1e-5.
constexpr double kScheduleFdStep = 1e-5;
constexpr double kScheduleFdTol = 1e-7;

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (double x : v)
    out[i++] = x;
  return out;
}

TEST_CASE("schedule names round-trip and unknown names are listed", "[trajectory]") {
  for (Schedule s : {Schedule::linear, Schedule::cubic, Schedule::quintic, Schedule::minimum_jerk})
    REQUIRE(parse_schedule(to_string(s)) == s);
  REQUIRE(to_string(Schedule::minimum_jerk) == "minimum_jerk");
  REQUIRE_THROWS_MATCHES(
      parse_schedule("septic"), std::invalid_argument,
      Message("schedule: expected one of linear, cubic, quintic, minimum_jerk, got \"septic\""));
}

TEST_CASE("evaluate_schedule checks the boundaries before the polynomial", "[trajectory]") {
  for (Schedule s :
       {Schedule::linear, Schedule::cubic, Schedule::quintic, Schedule::minimum_jerk}) {
    INFO(to_string(s));
    REQUIRE(evaluate_schedule(s, -1.0, 2.0) == ScheduleValue{0.0, 0.0, 0.0});
    REQUIRE(evaluate_schedule(s, 0.0, 2.0) == ScheduleValue{0.0, 0.0, 0.0});
    REQUIRE(evaluate_schedule(s, 2.0, 2.0) == ScheduleValue{1.0, 0.0, 0.0});
    REQUIRE(evaluate_schedule(s, 9.0, 2.0) == ScheduleValue{1.0, 0.0, 0.0});
  }
  // Just inside, the cubic's acceleration is close to 6/T², not 0.
  REQUIRE_THAT(evaluate_schedule(Schedule::cubic, 1e-9, 2.0).dds, WithinRel(1.5, 1e-8));
}

TEST_CASE("evaluate_schedule derivatives are the time derivatives of s", "[trajectory]") {
  const double T = 1.7, h = kScheduleFdStep;
  for (Schedule sch : {Schedule::linear, Schedule::cubic, Schedule::quintic}) {
    for (double t : {0.1, 0.4, 0.85, 1.2, 1.6}) {
      INFO(to_string(sch) << " at t = " << t);
      const ScheduleValue v = evaluate_schedule(sch, t, T);
      const ScheduleValue a = evaluate_schedule(sch, t + h, T);
      const ScheduleValue b = evaluate_schedule(sch, t - h, T);
      REQUIRE_THAT(v.ds, WithinAbs((a.s - b.s) / (2 * h), kScheduleFdTol));
      REQUIRE_THAT(v.dds, WithinAbs((a.ds - b.ds) / (2 * h), kScheduleFdTol));
    }
  }
}

TEST_CASE("evaluate_schedule rejects a non-positive duration", "[trajectory]") {
  REQUIRE_THROWS_MATCHES(evaluate_schedule(Schedule::cubic, 0.5, 0.0), std::invalid_argument,
                         Message("evaluate_schedule: duration must be finite and > 0 s, got 0"));
  REQUIRE_THROWS_MATCHES(evaluate_schedule(Schedule::linear, 0.5, -2.5), std::invalid_argument,
                         Message("evaluate_schedule: duration must be finite and > 0 s, got -2.5"));
}

TEST_CASE("point-to-point schedules reproduce the reference implementation",
          "[trajectory][conformance]") {
  const auto fixture = test::load_reference_fixture("trajectory.json");
  if (!fixture) return;
  int checked = 0;
  for (const auto& c : (*fixture)["cases"]) {
    const Eigen::VectorXd p0 = test::to_vector(c["p0"]);
    const Eigen::VectorXd p1 = test::to_vector(c["p1"]);
    const double T = c["T"].get<double>();
    for (const auto& [name, samples] : c["schedules"].items()) {
      const Schedule sch = parse_schedule(name);
      const PointToPointTrajectory traj(p0, p1, T, sch);
      const PointToPointJointReference joint(p0, p1, T, sch);
      REQUIRE(joint.dof() == p0.size());
      Eigen::VectorXd p(p0.size()), dp(p0.size()), ddp(p0.size());
      for (const auto& smp : samples) {
        const double t = smp["t"].get<double>();
        INFO("dim " << p0.size() << ", T " << T << ", " << name << ", t = " << t);
        const ScheduleValue v = evaluate_schedule(sch, t, T);
        REQUIRE_THAT(v.s, WithinAbs(smp["s"].get<double>(), kFixtureTol));
        REQUIRE_THAT(v.ds, WithinAbs(smp["ds"].get<double>(), kFixtureTol));
        REQUIRE_THAT(v.dds, WithinAbs(smp["dds"].get<double>(), kFixtureTol));

        traj.sample(t, p, dp, ddp);
        SKELARM_REQUIRE_NEAR(p, test::to_vector(smp["p_r"]), kFixtureTol, kFixtureTol);
        SKELARM_REQUIRE_NEAR(dp, test::to_vector(smp["dp_r"]), kFixtureTol, kFixtureTol);
        SKELARM_REQUIRE_NEAR(ddp, test::to_vector(smp["ddp_r"]), kFixtureTol, kFixtureTol);

        joint.sample(t, p, dp, ddp);
        SKELARM_REQUIRE_NEAR(p, test::to_vector(smp["p_r"]), kFixtureTol, kFixtureTol);
        SKELARM_REQUIRE_NEAR(ddp, test::to_vector(smp["ddp_r"]), kFixtureTol, kFixtureTol);

        if (p0.size() == 2) {
          const PointToPointTaskReference task(p0, p1, T, sch);
          const TaskSample s = task.sample(t);
          SKELARM_REQUIRE_NEAR(s.p, test::to_vector(smp["p_r"]), kFixtureTol, kFixtureTol);
          SKELARM_REQUIRE_NEAR(s.dp, test::to_vector(smp["dp_r"]), kFixtureTol, kFixtureTol);
          SKELARM_REQUIRE_NEAR(s.ddp, test::to_vector(smp["ddp_r"]), kFixtureTol, kFixtureTol);
        }
        ++checked;
      }
    }
  }
  // 3 cases × 4 schedules with 9 to 14 samples each.
  REQUIRE(checked == 4 * (14 + 9 + 8));
}

TEST_CASE("PointToPointTrajectory validates its input", "[trajectory]") {
  REQUIRE_THROWS_MATCHES(PointToPointTrajectory(vec({0, 0}), vec({1, 1, 1}), 1.0, Schedule::cubic),
                         std::invalid_argument,
                         Message("PointToPointTrajectory: p1 has 3 components but p0 has 2"));
  REQUIRE_THROWS_MATCHES(
      PointToPointTrajectory(vec({0, 0}), vec({1, 1}), 0.0, Schedule::cubic), std::invalid_argument,
      Message("PointToPointTrajectory: duration must be finite and > 0 s, got 0"));
  REQUIRE_THROWS_MATCHES(
      PointToPointTrajectory(vec({0, 0}), vec({1, 1}), -1.5, Schedule::quintic),
      std::invalid_argument,
      Message("PointToPointTrajectory: duration must be finite and > 0 s, got -1.5"));
  REQUIRE_THROWS_MATCHES(
      PointToPointTrajectory(Eigen::VectorXd(0), Eigen::VectorXd(0), 1.0, Schedule::linear),
      std::invalid_argument,
      Message("PointToPointTrajectory: p0 must have at least one component, got 0"));

  const PointToPointTrajectory traj(vec({0, 0}), vec({1, 1}), 1.0, Schedule::cubic);
  Eigen::VectorXd p(2), dp(3), ddp(2);
  REQUIRE_THROWS_MATCHES(
      traj.sample(0.5, p, dp, ddp), std::invalid_argument,
      Message("PointToPointTrajectory::sample: dp has 3 entries but the trajectory has 2 "
              "components"));
}

// ---------------------------------------------------------------------------------------------
// Minimum jerk through via-points

// A 2-D path through five points at uneven times.
MinimumJerkViaPoints five_point_path() {
  Eigen::MatrixXd points(5, 2);
  points << 0.8, 1.36,  //
      0.6, 1.1,         //
      0.9, 0.7,         //
      0.3, 0.5,         //
      0.55, 1.21;
  return MinimumJerkViaPoints(points, {0.0, 0.4, 1.1, 1.5, 2.3});
}

// Largest |d^order p/dt^order| over a fine grid: the scale a derivative tolerance is relative to.
double derivative_scale(const MinimumJerkViaPoints& traj, int order) {
  Eigen::VectorXd d(traj.dim());
  double scale = 0.0;
  const double t0 = traj.times().front(), t1 = traj.times().back();
  for (int i = 0; i <= 1000; ++i) {
    traj.derivative(t0 + (t1 - t0) * i / 1000.0, order, d);
    scale = std::max(scale, d.cwiseAbs().maxCoeff());
  }
  return scale;
}

TEST_CASE("minimum jerk with one segment is the quintic law", "[trajectory][minimum_jerk]") {
  const Eigen::VectorXd p0 = vec({0.2, -0.3, 1.0}), p1 = vec({-0.4, 0.9, 1.5});
  const double t0 = 0.7, T = 1.3;
  Eigen::MatrixXd points(2, 3);
  points.row(0) = p0.transpose();
  points.row(1) = p1.transpose();
  const MinimumJerkViaPoints spline(points, {t0, t0 + T});
  const PointToPointTrajectory quintic(p0, p1, T, Schedule::quintic);
  REQUIRE(spline.segments() == 1);
  Eigen::VectorXd a(3), da(3), dda(3), b(3), db(3), ddb(3);
  for (int i = -5; i <= 105; ++i) {
    const double t = t0 + T * i / 100.0;
    INFO("t = " << t);
    spline.sample(t, a, da, dda);
    quintic.sample(t - t0, b, db, ddb);
    SKELARM_REQUIRE_NEAR(a, b, kSplineTol, kSplineTol);
    SKELARM_REQUIRE_NEAR(da, db, kSplineTol, kSplineTol);
    SKELARM_REQUIRE_NEAR(dda, ddb, kSplineTol, kSplineTol);
  }
  // The rest-to-rest quintic's ∫ s⃛² du = 720, so ∫‖p⃛‖² dt = 720 ‖Δ‖² / T⁵.
  REQUIRE_THAT(spline.squared_jerk_integral(),
               WithinRel(720.0 * (p1 - p0).squaredNorm() / std::pow(T, 5), kSplineTol));
}

TEST_CASE("minimum jerk passes through every point and rests at both ends",
          "[trajectory][minimum_jerk]") {
  const MinimumJerkViaPoints traj = five_point_path();
  REQUIRE(traj.dim() == 2);
  REQUIRE(traj.segments() == 4);
  Eigen::VectorXd d(2), p(2), dp(2), ddp(2);
  for (std::size_t i = 0; i < traj.times().size(); ++i) {
    const Eigen::VectorXd expected = traj.points().row(static_cast<Eigen::Index>(i)).transpose();
    INFO("point " << i);
    traj.derivative(traj.times()[i], 0, d);
    SKELARM_REQUIRE_NEAR(d, expected, kSplineTol, kSplineTol);
    // Approached from the left too (the previous segment's end).
    traj.derivative(std::nextafter(traj.times()[i], -1e9), 0, d);
    SKELARM_REQUIRE_NEAR(d, expected, kSplineTol, kSplineTol);
    traj.sample(traj.times()[i], p, dp, ddp);
    SKELARM_REQUIRE_NEAR(p, expected, kSplineTol, kSplineTol);
  }
  const double v_scale = derivative_scale(traj, 1), a_scale = derivative_scale(traj, 2);
  for (double t : {traj.times().front(), traj.times().back()}) {
    INFO("end t = " << t);
    traj.derivative(t, 1, d);
    SKELARM_REQUIRE_NEAR(d, Eigen::Vector2d::Zero(), 0.0, kSplineTol * v_scale);
    traj.derivative(t, 2, d);
    SKELARM_REQUIRE_NEAR(d, Eigen::Vector2d::Zero(), 0.0, kSplineTol * a_scale);
  }
  // Held outside [t_0, t_m].
  traj.sample(-1.0, p, dp, ddp);
  SKELARM_REQUIRE_NEAR(p, traj.points().row(0).transpose(), 0.0, 0.0);
  SKELARM_REQUIRE_NEAR(dp, Eigen::Vector2d::Zero(), 0.0, 0.0);
  traj.sample(10.0, p, dp, ddp);
  SKELARM_REQUIRE_NEAR(p, traj.points().row(4).transpose(), 0.0, 0.0);
  SKELARM_REQUIRE_NEAR(ddp, Eigen::Vector2d::Zero(), 0.0, 0.0);
}

TEST_CASE("minimum jerk is C4 at the interior points", "[trajectory][minimum_jerk]") {
  const MinimumJerkViaPoints traj = five_point_path();
  Eigen::VectorXd left(2), right(2);
  for (int order = 1; order <= 5; ++order) {
    // The system is solved to ~1e-15 relative; the one-ulp step left adds ~1e-16·next derivative.
    const double tol = 1e-11 * derivative_scale(traj, order);
    for (std::size_t i = 1; i + 1 < traj.times().size(); ++i) {
      const double t = traj.times()[i];
      traj.derivative(std::nextafter(t, -1e9), order, left);
      traj.derivative(t, order, right);
      INFO("order " << order << " at point " << i << ": " << left.transpose() << " vs "
                    << right.transpose());
      if (order <= 4)
        SKELARM_REQUIRE_NEAR(left, right, 0.0, tol);
      else  // the fifth derivative jumps: proves the check above can fail
        REQUIRE((left - right).cwiseAbs().maxCoeff() > 1e3 * tol);
    }
  }
}

TEST_CASE("minimum jerk's jerk integral is exact and beats stopping at each point",
          "[trajectory][minimum_jerk]") {
  const MinimumJerkViaPoints traj = five_point_path();
  // Numerical ∫‖p⃛‖² dt: ‖p⃛‖² is a quartic in t on each segment, so 3-point Gauss–Legendre is
  // exact up to rounding.
  const double nodes[3] = {-std::sqrt(0.6), 0.0, std::sqrt(0.6)};
  const double weights[3] = {5.0 / 9.0, 8.0 / 9.0, 5.0 / 9.0};
  double numeric = 0.0, stop_and_go = 0.0;
  Eigen::VectorXd jerk(2);
  for (int j = 0; j < traj.segments(); ++j) {
    const double a = traj.times()[static_cast<std::size_t>(j)];
    const double b = traj.times()[static_cast<std::size_t>(j) + 1];
    for (int g = 0; g < 3; ++g) {
      traj.derivative(0.5 * (a + b) + 0.5 * (b - a) * nodes[g], 3, jerk);
      numeric += 0.5 * (b - a) * weights[g] * jerk.squaredNorm();
    }
    // A rest-to-rest quintic on this segment alone: 720 ‖Δ‖² / h⁵.
    const Eigen::Vector2d delta = traj.points().row(j + 1) - traj.points().row(j);
    stop_and_go += 720.0 * delta.squaredNorm() / std::pow(b - a, 5);
  }
  REQUIRE_THAT(traj.squared_jerk_integral(), WithinRel(numeric, 1e-12));
  INFO("via-point minimum jerk " << numeric << ", stopping at each point " << stop_and_go);
  REQUIRE(traj.squared_jerk_integral() < stop_and_go);
}

// ∫‖p⃛‖² dt of the piecewise quintic Hermite interpolant with the given knot velocities and
// accelerations (rows per knot): an independent construction of any C² candidate.
double hermite_jerk_integral(const Eigen::MatrixXd& points, const std::vector<double>& times,
                             const Eigen::MatrixXd& v, const Eigen::MatrixXd& a) {
  // Rows: p(0), p'(0), p''(0), p(1), p'(1), p''(1) of Σ c_k u^k.
  Eigen::Matrix<double, 6, 6> m;
  m << 1, 0, 0, 0, 0, 0,  //
      0, 1, 0, 0, 0, 0,   //
      0, 0, 2, 0, 0, 0,   //
      1, 1, 1, 1, 1, 1,   //
      0, 1, 2, 3, 4, 5,   //
      0, 0, 2, 6, 12, 20;
  const Eigen::PartialPivLU<Eigen::Matrix<double, 6, 6>> lu(m);
  double total = 0.0;
  for (Eigen::Index j = 0; j + 1 < points.rows(); ++j) {
    const double h = times[static_cast<std::size_t>(j) + 1] - times[static_cast<std::size_t>(j)];
    for (Eigen::Index c = 0; c < points.cols(); ++c) {
      Eigen::Matrix<double, 6, 1> rhs;
      rhs << points(j, c), h * v(j, c), h * h * a(j, c), points(j + 1, c), h * v(j + 1, c),
          h * h * a(j + 1, c);
      const Eigen::Matrix<double, 6, 1> k = lu.solve(rhs);
      // ∫₀ʰ p⃛² dt = h⁻⁵ ∫₀¹ (6k₃ + 24k₄u + 60k₅u²)² du by 3-point Gauss–Legendre (exact).
      for (double x : {-std::sqrt(0.6), 0.0, std::sqrt(0.6)}) {
        const double u = 0.5 + 0.5 * x, w = x == 0.0 ? 8.0 / 9.0 : 5.0 / 9.0;
        const double jerk = 6 * k[3] + 24 * k[4] * u + 60 * k[5] * u * u;
        total += 0.5 * w * jerk * jerk / std::pow(h, 5);
      }
    }
  }
  return total;
}

TEST_CASE("minimum jerk beats every nearby interpolant", "[trajectory][minimum_jerk]") {
  const MinimumJerkViaPoints traj = five_point_path();
  const Eigen::Index n = traj.points().rows();
  Eigen::MatrixXd v(n, 2), a(n, 2);
  Eigen::VectorXd d(2);
  for (Eigen::Index i = 0; i < n; ++i) {
    traj.derivative(traj.times()[static_cast<std::size_t>(i)], 1, d);
    v.row(i) = d.transpose();
    traj.derivative(traj.times()[static_cast<std::size_t>(i)], 2, d);
    a.row(i) = d.transpose();
  }
  const double optimum = traj.squared_jerk_integral();
  // The Hermite rebuild from the spline's own knot values is the spline itself.
  REQUIRE_THAT(hermite_jerk_integral(traj.points(), traj.times(), v, a), WithinRel(optimum, 1e-9));
  // Moving any interior knot velocity or acceleration (endpoints stay at rest) costs jerk.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double v_scale = derivative_scale(traj, 1), a_scale = derivative_scale(traj, 2);
  for (int trial = 0; trial < 50; ++trial) {
    const double size = trial < 25 ? 1e-3 : 0.1;
    Eigen::MatrixXd v2 = v, a2 = a;
    for (Eigen::Index i = 1; i + 1 < n; ++i)
      for (Eigen::Index c = 0; c < 2; ++c) {
        v2(i, c) += size * v_scale * noise(rng);
        a2(i, c) += size * a_scale * noise(rng);
      }
    INFO("trial " << trial);
    REQUIRE(hermite_jerk_integral(traj.points(), traj.times(), v2, a2) > optimum);
  }
}

TEST_CASE("minimum jerk via-points validates its input", "[trajectory][minimum_jerk]") {
  Eigen::MatrixXd one(1, 2);
  one << 0.0, 1.0;
  REQUIRE_THROWS_MATCHES(MinimumJerkViaPoints(one, {0.0}), std::invalid_argument,
                         Message("MinimumJerkViaPoints: at least 2 points are required, got 1"));
  const Eigen::MatrixXd three = Eigen::MatrixXd::Zero(3, 2);
  REQUIRE_THROWS_MATCHES(MinimumJerkViaPoints(three, {0.0, 1.0}), std::invalid_argument,
                         Message("MinimumJerkViaPoints: times has 2 entries but there are 3 "
                                 "points"));
  REQUIRE_THROWS_MATCHES(
      MinimumJerkViaPoints(three, {0.0, 1.0, 1.0}), std::invalid_argument,
      Message("MinimumJerkViaPoints: times must increase strictly, got times[2] = 1 after "
              "times[1] = 1"));
  REQUIRE_THROWS_MATCHES(
      MinimumJerkViaPoints(three, {0.0, 2.0, 1.5}), std::invalid_argument,
      Message("MinimumJerkViaPoints: times must increase strictly, got times[2] = 1.5 after "
              "times[1] = 2"));

  const MinimumJerkViaPoints traj = five_point_path();
  Eigen::VectorXd out(2), wrong(3);
  REQUIRE_THROWS_MATCHES(
      traj.derivative(0.5, 6, out), std::invalid_argument,
      Message("MinimumJerkViaPoints::derivative: order must be in 0 … 5, got 6"));
  REQUIRE_THROWS_WITH(traj.sample(0.5, out, wrong, out),
                      Contains("dp has 3 entries but the trajectory has 2 components"));
}

TEST_CASE("minimum jerk via-points as a task reference", "[trajectory][minimum_jerk]") {
  const MinimumJerkViaPoints traj = five_point_path();
  const MinimumJerkViaPointsTaskReference ref(traj);
  Eigen::VectorXd p(2), dp(2), ddp(2);
  for (double t : {-0.5, 0.0, 0.3, 1.1, 1.9, 2.3, 4.0}) {
    traj.sample(t, p, dp, ddp);
    const TaskSample s = ref.sample(t);
    SKELARM_REQUIRE_NEAR(s.p, p, 0.0, 0.0);
    SKELARM_REQUIRE_NEAR(s.dp, dp, 0.0, 0.0);
    SKELARM_REQUIRE_NEAR(s.ddp, ddp, 0.0, 0.0);
  }
  REQUIRE_THROWS_MATCHES(
      MinimumJerkViaPointsTaskReference(
          MinimumJerkViaPoints(Eigen::MatrixXd::Zero(2, 3), {0.0, 1.0})),
      std::invalid_argument,
      Message("MinimumJerkViaPointsTaskReference: the points must be 2-D (x, y), got 3 "
              "components"));
}

}  // namespace
}  // namespace skelarm
