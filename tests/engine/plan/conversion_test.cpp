// Tests of engine/conversion.cpp: IK joint reference against the reference implementation,
// resolved-rate drift correction, posture continuity of warm-started IK on redundant arms.
#include "engine/plan/conversion.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "engine/plan/trajectory.hpp"
#include "support/reference_fixture.hpp"

namespace skelarm {
namespace {

using Catch::Matchers::Equals;
using Catch::Matchers::WithinAbs;

// scenarios.json promises the IK joint reference to 1e-9.
constexpr double kConformanceTol = 1e-9;

// p_r(t) = c + r(cos φ, sin φ), φ = φ0 + ω t: a circle traced at constant speed, for all t.
class CircleTask final : public TaskReference {
 public:
  CircleTask(const Eigen::Vector2d& center, double radius, double phase, double omega)
      : c_(center), r_(radius), phi0_(phase), w_(omega) {}
  TaskSample sample(double t) const override {
    const double phi = phi0_ + w_ * t;
    const Eigen::Vector2d u(std::cos(phi), std::sin(phi));
    TaskSample s;
    s.p = c_ + r_ * u;
    s.dp = r_ * w_ * perp(u);
    s.ddp = -r_ * w_ * w_ * u;
    return s;
  }

 private:
  Eigen::Vector2d c_;
  double r_, phi0_, w_;
};

// An n-link arm of equal links with ±170° limits.
ArmModel chain(int n, double total_length) {
  constexpr double kLimit = 170.0 * std::numbers::pi / 180.0;
  std::vector<Link> links;
  for (int i = 0; i < n; ++i) {
    const double l = total_length / n;
    links.push_back(Link{l, 1.0, 0.1 * l * l, {0.5 * l, 0.0}, -kLimit, kLimit});
  }
  return ArmModel(0.0, links);
}

// max_k |p(q_k) − p_r(t_k)| over the samples of a joint reference (m).
double max_endpoint_drift(const ArmModel& model, const TaskReference& task,
                          const SampledJointReference& ref) {
  double drift = 0;
  for (std::size_t k = 0; k < ref.times().size(); ++k) {
    const Eigen::VectorXd q = ref.q().row(static_cast<Eigen::Index>(k)).transpose();
    drift = std::max(drift, (endpoint_position(model, q) - task.sample(ref.times()[k]).p).norm());
  }
  return drift;
}

// max_k max_i |q_{k+1,i} − q_{k,i}| (rad).
double max_joint_step(const Eigen::MatrixXd& q) {
  double step = 0;
  for (Eigen::Index k = 0; k + 1 < q.rows(); ++k)
    step = std::max(step, (q.row(k + 1) - q.row(k)).cwiseAbs().maxCoeff());
  return step;
}

std::vector<double> to_times(const skelarm::test::FixtureJson& j) {
  return j.get<std::vector<double>>();
}

}  // namespace

TEST_CASE("Sample times are numpy.linspace(0, T, round(T/dt) + 1)", "[conversion]") {
  const std::vector<double> t = reference_sample_times(2.0, 0.02);
  REQUIRE(t.size() == 101);
  REQUIRE(t.front() == 0.0);
  REQUIRE(t.back() == 2.0);
  // numpy gives 35·0.02 = 0.7000000000000001, not the nearest double to 0.7.
  REQUIRE(t[35] == 35 * 0.02);
  REQUIRE(t[35] != 0.7);
  // Python's round() takes halves to even: 2.5 intervals → 2, 3.5 → 4 (exact binary ratios).
  REQUIRE(reference_sample_times(2.5, 1.0).size() == 3);
  REQUIRE(reference_sample_times(0.875, 0.25).size() == 5);
  REQUIRE(reference_sample_times(1.0, 0.3).size() == 4);
}

TEST_CASE("IK joint reference reproduces the reach scenario's reference",
          "[conversion][conformance]") {
  const auto fixture = test::load_reference_fixture("scenarios.json");
  if (!fixture) return;
  const auto& run = test::example_run(*fixture, "reach");
  const auto& resolved = run.at("resolved");
  const ArmModel model = test::arm_from_reference_params(resolved.at("robot"));
  const Eigen::VectorXd q_start = test::to_vector(resolved.at("initial_q"));
  const Eigen::Vector2d target = test::to_vector(resolved.at("task").at("target"));
  const double duration = resolved.at("task").at("duration").get<double>();
  REQUIRE(resolved.at("task").at("schedule").get<std::string>() == "minimum_jerk");

  const PointToPointTaskReference task(endpoint_position(model, q_start), target, duration,
                                       Schedule::minimum_jerk);
  const IkJointReference result = ik_joint_reference(model, task, q_start, duration, 0.02);

  const auto& expected = run.at("joint_reference");
  REQUIRE(result.reference.times() == to_times(expected.at("times")));
  SKELARM_REQUIRE_NEAR(result.reference.q(), test::to_matrix(expected.at("q")), 0.0,
                       kConformanceTol);
  SKELARM_REQUIRE_NEAR(result.reference.dq(), test::to_matrix(expected.at("dq")), 0.0,
                       kConformanceTol);
  SKELARM_REQUIRE_NEAR(result.reference.ddq(), test::to_matrix(expected.at("ddq")), 0.0,
                       kConformanceTol);
  REQUIRE(result.health.samples == 101);
  REQUIRE(result.health.not_converged == 0);
  REQUIRE(result.health.max_residual <= IkOptions{}.position_tolerance);
}

TEST_CASE("Resolved-rate task feedback removes the drift on a curved path", "[conversion]") {
  // The Euler steps cut the circle's chords, so open-loop integration drifts outwards; the
  // feedback term pulls the reference back. A factor of 5 is a clear margin of the effect.
  constexpr double kMinDriftRatio = 5.0;
  // With K = 20/s the error stays at a few 1e-4 m (the open loop reaches ~4e-3 m).
  constexpr double kMaxCorrectedDrift = 1e-3;
  const ArmModel model = default_two_link_arm();
  const CircleTask task({0.8, 0.6}, 0.3, 0.0, std::numbers::pi / 2);
  const Eigen::VectorXd q_start = solve_ik(model, task.sample(0.0).p, Eigen::Vector2d(0.2, 1.0)).q;
  const double duration = 2.0, dt = 0.01;

  const SampledJointReference open_loop =
      resolved_rate_joint_reference(model, task, q_start, duration, dt, 1e-3, 0.0);
  const SampledJointReference corrected =
      resolved_rate_joint_reference(model, task, q_start, duration, dt, 1e-3, 20.0);
  const double drift_open = max_endpoint_drift(model, task, open_loop);
  const double drift_corrected = max_endpoint_drift(model, task, corrected);
  INFO("drift with k_task = 0: " << drift_open << " m, with k_task = 20: " << drift_corrected);
  REQUIRE(drift_open >= kMinDriftRatio * drift_corrected);
  REQUIRE(drift_corrected <= kMaxCorrectedDrift);

  // The stored q̇ is the rate law at each sample, and consecutive q differ by one Euler step.
  REQUIRE(open_loop.times() == reference_sample_times(duration, dt));
  const Eigen::Index k = 57;
  const Eigen::VectorXd euler =
      open_loop.q().row(k) +
      (open_loop.times()[k + 1] - open_loop.times()[k]) * open_loop.dq().row(k);
  SKELARM_REQUIRE_NEAR(open_loop.q().row(k + 1).transpose(), euler, 0.0, 1e-15);
  SKELARM_REQUIRE_NEAR(open_loop.ddq(), numpy_gradient(open_loop.dq(), open_loop.times()), 0.0,
                       0.0);
}

TEST_CASE("Warm-started IK keeps a redundant arm's posture continuous", "[conversion]") {
  // A 10 ms sample moves the endpoint by at most ~1 cm here, i.e. < 0.01 rad of a joint; a
  // posture switch would jump by a large fraction of a radian.
  constexpr double kMaxJointStep = 0.02;
  for (int n : {3, 4}) {
    INFO(n << " links");
    const ArmModel model = chain(n, 1.6);
    Eigen::VectorXd q_start(n);
    for (int i = 0; i < n; ++i)
      q_start[i] = i == 0 ? 0.2 : 0.6;
    const Eigen::Vector2d p0 = endpoint_position(model, q_start);

    SECTION("point to point") {
      const PointToPointTaskReference task(p0, Eigen::Vector2d(-0.3, 0.9), 2.0,
                                           Schedule::minimum_jerk);
      const IkJointReference r = ik_joint_reference(model, task, q_start, 2.0, 0.01);
      REQUIRE(r.health.not_converged == 0);
      REQUIRE(max_endpoint_drift(model, task, r.reference) <= IkOptions{}.position_tolerance);
      INFO("max joint step " << max_joint_step(r.reference.q()));
      REQUIRE(max_joint_step(r.reference.q()) <= kMaxJointStep);
      // The first sample is the start pose itself (p_r(0) = p(q_start) converges at once).
      SKELARM_REQUIRE_NEAR(r.reference.q().row(0).transpose(), q_start, 0.0, 0.0);
    }
    SECTION("circle") {
      const Eigen::Vector2d center = p0 - Eigen::Vector2d(0.25, 0.0);
      const CircleTask task(center, 0.25, 0.0, std::numbers::pi / 2);
      const IkJointReference r = ik_joint_reference(model, task, q_start, 4.0, 0.01);
      REQUIRE(r.health.not_converged == 0);
      INFO("max joint step " << max_joint_step(r.reference.q()));
      REQUIRE(max_joint_step(r.reference.q()) <= kMaxJointStep);
      for (Eigen::Index k = 0; k < r.reference.q().rows(); ++k) {
        REQUIRE((r.reference.q().row(k).transpose().array() >= model.q_min().array()).all());
        REQUIRE((r.reference.q().row(k).transpose().array() <= model.q_max().array()).all());
      }
    }
  }
}

TEST_CASE("Conversions reject bad input with a message naming it", "[conversion][validation]") {
  const ArmModel model = default_two_link_arm();
  const Eigen::Vector2d q0(0.3, 0.8);
  const PointToPointTaskReference task(endpoint_position(model, q0), Eigen::Vector2d(0.5, 1.0), 1.0,
                                       Schedule::quintic);

  REQUIRE_THROWS_WITH(ik_joint_reference(model, task, Eigen::Vector3d::Zero(), 1.0, 0.01),
                      Equals("q_start has 3 values but the arm has 2 joints"));
  REQUIRE_THROWS_WITH(ik_joint_reference(model, task, q0, -1.0, 0.01),
                      Equals("ik_joint_reference: duration must be finite and > 0 s, got -1"));
  REQUIRE_THROWS_WITH(ik_joint_reference(model, task, q0, 1.0, 0.0),
                      Equals("ik_joint_reference: sample_dt must be finite and > 0 s, got 0"));
  REQUIRE_THROWS_WITH(
      ik_joint_reference(model, task, q0, 1.0, 3.0),
      Equals("ik_joint_reference: duration / sample_dt must round to 1..10000000 intervals, got "
             "0 (duration 1 s, sample_dt 3 s)"));
  IkOptions bad;
  bad.max_iterations = 0;
  REQUIRE_THROWS_WITH(ik_joint_reference(model, task, q0, 1.0, 0.01, bad),
                      Equals("IkOptions.max_iterations must be >= 1, got 0"));

  REQUIRE_THROWS_WITH(
      resolved_rate_joint_reference(model, task, Eigen::VectorXd::Zero(1), 1.0, 0.01),
      Equals("q_start has 1 values but the arm has 2 joints"));
  REQUIRE_THROWS_WITH(
      resolved_rate_joint_reference(model, task, q0, 1.0, 0.01, 0.0),
      Equals("resolved_rate_joint_reference: damping must be finite and > 0 m², got 0"));
  REQUIRE_THROWS_WITH(
      resolved_rate_joint_reference(model, task, q0, 1.0, 0.01, 1e-3, -2.0),
      Equals("resolved_rate_joint_reference: k_task must be finite and >= 0 1/s, got -2"));
  REQUIRE_THROWS_WITH(
      resolved_rate_joint_reference(model, task, q0, INFINITY, 0.01),
      Equals("resolved_rate_joint_reference: duration must be finite and > 0 s, got inf"));
}

}  // namespace skelarm
