// The whole tracking pipeline: plan → IK joint reference → controller → simulate_controlled,
// against the reference implementation and the spec's behaviours (endpoint path tracking).
#include <catch2/catch.hpp>
#include <cmath>
#include <memory>

#include "engine/control/controllers.hpp"
#include "engine/model/kinematics.hpp"
#include "engine/plan/conversion.hpp"
#include "engine/plan/curves.hpp"
#include "engine/plan/trajectory.hpp"
#include "engine/sim/simulate.hpp"
#include "test_support.hpp"

using namespace skelarm;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

constexpr double kSampleTol = 1e-9;   // reference README: computed-torque samples
constexpr double kStatRelTol = 1e-6;  // reference README: statistics

struct ErrorStats {
  double rms{0}, max{0}, mean{0}, final{0};
};

ErrorStats stats(const std::vector<double>& norms) {
  ErrorStats s;
  for (double e : norms) {
    s.rms += e * e;
    s.mean += e;
    s.max = std::max(s.max, e);
  }
  s.rms = std::sqrt(s.rms / static_cast<double>(norms.size()));
  s.mean /= static_cast<double>(norms.size());
  s.final = norms.back();
  return s;
}

}  // namespace

TEST_CASE("reach.toml with computed torque end to end matches the reference",
          "[pipeline][conformance]") {
  const auto ref = test::load_reference_json("scenarios.json");
  if (!ref) return;
  const nlohmann::json& run = (*ref)["runs"][0];
  const ArmModel arm = default_two_link_arm();
  const Eigen::VectorXd q0 = Eigen::Vector2d(34.4 * (M_PI / 180.0), 57.3 * (M_PI / 180.0));
  SKELARM_REQUIRE_NEAR(q0, test::to_vector(run["resolved"]["initial_q"]), 0, 0);
  const Eigen::Vector2d p0 = endpoint_position(arm, q0), target(0.55, 1.21);
  SKELARM_REQUIRE_NEAR(p0, test::to_vector(run["start_endpoint"]), 0, 1e-15);
  const PointToPointTaskReference task(p0, target, 2.0, Schedule::minimum_jerk);
  IkJointReference jr = ik_joint_reference(arm, task, q0, 2.0, 0.02);
  CHECK(jr.health.not_converged == 0);
  auto reference = std::make_shared<SampledJointReference>(std::move(jr.reference));
  SKELARM_REQUIRE_NEAR(reference->q(), test::to_matrix(run["joint_reference"]["q"]), 0, kSampleTol);

  ComputedTorque ct(arm, reference, Eigen::Vector2d::Constant(200), Eigen::Vector2d::Constant(30));
  ControlledOptions o;  // 2 s at 2 ms, limits enforced
  const ControlledRun r = simulate_controlled(arm, {q0, Eigen::Vector2d::Zero()}, ct, o);
  REQUIRE(r.status == RunStatus::ok);
  const StateLog& log = r.log;
  const int q = log.index("q"), tip = log.index("tip");
  const nlohmann::json& s = run["samples"];
  for (std::size_t i = 0; i < s["t"].size(); ++i) {
    const std::size_t k = std::min(i * 10, log.frames() - 1);
    INFO("frame " << k);
    SKELARM_REQUIRE_NEAR(log.at(q, k), test::to_vector(s["q"][i]), 0, kSampleTol);
  }
  // Endpoint path tracking against the planned task-space reference.
  std::vector<double> endpoint_errors;
  for (std::size_t k = 0; k < log.frames(); ++k)
    endpoint_errors.push_back((log.at(tip, k) - task.sample(log.time()[k]).p).norm());
  const ErrorStats e = stats(endpoint_errors);
  const nlohmann::json& je = run["endpoint_tracking_error"];
  CHECK_THAT(e.rms, WithinRel(je["rms_norm"].get<double>(), kStatRelTol));
  CHECK_THAT(e.max, WithinRel(je["max_norm"].get<double>(), kStatRelTol));
  CHECK_THAT(e.mean, WithinRel(je["mean_norm"].get<double>(), kStatRelTol));
  CHECK_THAT(e.final, WithinRel(je["final_norm"].get<double>(), kStatRelTol));
  CHECK(e.max < 1e-4);  // the endpoint follows the planned straight path within 0.1 mm
}

TEST_CASE("computed torque traces an ellipse after the initial transient", "[pipeline]") {
  const ArmModel arm = default_two_link_arm();
  CurveParams c = default_curve_params(CurveType::ellipse);
  c.center = {0.9, 0.6};
  c.a = 0.3;
  c.b = 0.15;
  c.period = 2.0;
  const PeriodicCurve curve(c);
  // Start on the curve: solve IK for its first point from a nearby pose.
  const Eigen::VectorXd seed = Eigen::Vector2d(0.2, 1.2);
  IkJointReference jr = ik_joint_reference(arm, curve, seed, 4.0, 0.01);
  REQUIRE(jr.health.not_converged == 0);
  auto reference = std::make_shared<SampledJointReference>(std::move(jr.reference));
  Eigen::VectorXd q_start(2), dq(2), ddq(2);
  reference->sample(0.0, q_start, dq, ddq);
  ComputedTorque ct(arm, reference, Eigen::Vector2d::Constant(400), Eigen::Vector2d::Constant(40));
  ControlledOptions o;
  o.duration = 4.0;
  const ControlledRun r = simulate_controlled(arm, {q_start, Eigen::Vector2d::Zero()}, ct, o);
  REQUIRE(r.status == RunStatus::ok);
  const int tip = r.log.index("tip");
  double worst = 0;
  for (std::size_t k = 0; k < r.log.frames(); ++k)
    if (r.log.time()[k] > 0.5)
      worst = std::max(worst, (r.log.at(tip, k) - curve.sample(r.log.time()[k]).p).norm());
  // IK samples every 10 ms joined linearly: the chord error of the joint reference dominates.
  CHECK(worst < 2e-3);
}
