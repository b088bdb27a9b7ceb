// Tests of engine/fk_reference.cpp: the endpoint reference traced by a joint reference.

#include "engine/plan/fk_reference.hpp"

#include <Eigen/Core>
#include <catch2/catch.hpp>
#include <memory>
#include <random>
#include <stdexcept>
#include <thread>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "engine/plan/spline.hpp"
#include "engine/plan/trajectory.hpp"
#include "support/common.hpp"

namespace skelarm {
namespace {

using Catch::Matchers::Message;

// Central differences with step 1e-5 s on smooth motions of O(1) m: truncation h²/6·|p⃛| ≲ 1e-9
// (|p⃛| ≲ 1e2 m/s³) and rounding ε|p|/h ~ 1e-11 (ε|ṗ|/h ~ 1e-10 for p̈).
constexpr double kFdStep = 1e-5;
constexpr double kFdTol = 1e-7;
// J q̈ + J̇ q̇ against the acceleration pass of forward_kinematics: the same sums in another
// order, a few ulp of O(10) m/s².
constexpr double kKinTol = 1e-12;

// Endpoint sample from the forward-kinematics acceleration pass (an independent computation).
TaskSample direct(const ArmModel& arm, const JointReference& joints, double t) {
  Eigen::VectorXd q(arm.dof()), dq(arm.dof()), ddq(arm.dof());
  joints.sample(t, q, dq, ddq);
  Kinematics kin(arm);
  forward_kinematics(arm, kin, q, dq, ddq);
  return {kin.endpoint(), kin.endpoint_velocity(), kin.endpoint_acceleration()};
}

void require_matches_finite_differences(const TaskReference& ref, double t) {
  INFO("t = " << t);
  const TaskSample s = ref.sample(t), a = ref.sample(t + kFdStep), b = ref.sample(t - kFdStep);
  SKELARM_REQUIRE_NEAR(s.dp, (a.p - b.p) / (2 * kFdStep), 0.0, kFdTol);
  SKELARM_REQUIRE_NEAR(s.ddp, (a.dp - b.dp) / (2 * kFdStep), 0.0, kFdTol);
}

TEST_CASE("ForwardKinematicsTaskReference of a point-to-point joint motion", "[fk_reference]") {
  std::mt19937_64 rng(21);
  const double duration = 2.0;
  for (int n : {2, 3, 5}) {
    INFO(n << " links");
    const ArmModel arm = n == 2 ? default_two_link_arm() : test::random_arm(n, rng);
    const auto joints = std::make_shared<PointToPointJointReference>(
        test::random_vector(n, rng, -1.5, 1.5), test::random_vector(n, rng, -1.5, 1.5), duration,
        Schedule::quintic);
    const ForwardKinematicsTaskReference ref(arm, joints);
    REQUIRE(ref.joints() == joints);
    REQUIRE(ref.arm() == arm);

    for (double t : {0.1, 0.45, 0.9, 1.0, 1.37, 1.8}) {
      require_matches_finite_differences(ref, t);
      const TaskSample s = ref.sample(t), d = direct(arm, *joints, t);
      REQUIRE(s.p == d.p);
      SKELARM_REQUIRE_NEAR(s.dp, d.dp, 0.0, kKinTol);
      SKELARM_REQUIRE_NEAR(s.ddp, d.ddp, 0.0, kKinTol);
    }
    // The joint reference holds at rest outside [0, T], and so does the endpoint.
    for (double t : {-1.0, duration + 0.5}) {
      INFO("t = " << t);
      const TaskSample s = ref.sample(t);
      REQUIRE(s.p == endpoint_position(
                         arm, t < 0 ? joints->trajectory().start() : joints->trajectory().goal()));
      REQUIRE(s.dp == Eigen::Vector2d::Zero());
      REQUIRE(s.ddp == Eigen::Vector2d::Zero());
    }
  }
}

TEST_CASE("ForwardKinematicsTaskReference of a recorded joint spline", "[fk_reference]") {
  // The intended use: a recorded joint demonstration replayed as an endpoint reference.
  const int samples = 41;
  std::vector<double> times(samples);
  Eigen::MatrixXd q(samples, 2);
  for (int i = 0; i < samples; ++i) {
    const double t = 0.05 * i;
    times[static_cast<std::size_t>(i)] = t;
    q(i, 0) = 0.4 + 0.6 * std::sin(1.3 * t);
    q(i, 1) = 1.1 - 0.5 * std::cos(2.1 * t);
  }
  const ArmModel arm = default_two_link_arm();
  const auto joints = std::make_shared<SplineJointReference>(times, q);
  const ForwardKinematicsTaskReference ref(arm, joints);
  // Mid-segment points, so that t ± h stays on one cubic.
  for (double t : {0.125, 0.675, 1.025, 1.475, 1.925}) {
    require_matches_finite_differences(ref, t);
    const TaskSample s = ref.sample(t), d = direct(arm, *joints, t);
    SKELARM_REQUIRE_NEAR(s.ddp, d.ddp, 0.0, kKinTol);
  }
}

TEST_CASE("ForwardKinematicsTaskReference samples concurrently", "[fk_reference]") {
  std::mt19937_64 rng(22);
  const ArmModel arm = test::random_arm(4, rng);
  const ForwardKinematicsTaskReference ref(
      arm, std::make_shared<PointToPointJointReference>(test::random_vector(4, rng, -1.0, 1.0),
                                                        test::random_vector(4, rng, -1.0, 1.0), 1.5,
                                                        Schedule::minimum_jerk));
  const int steps = 2000;
  const auto at = [](int k) { return 1.6 * k / steps; };
  std::vector<TaskSample> serial(steps);
  for (int k = 0; k < steps; ++k)
    serial[static_cast<std::size_t>(k)] = ref.sample(at(k));

  const int workers = 4;
  std::vector<std::vector<TaskSample>> parallel(workers, std::vector<TaskSample>(steps));
  std::vector<std::thread> threads;
  for (int w = 0; w < workers; ++w)
    threads.emplace_back([&, w] {
      for (int k = 0; k < steps; ++k)
        parallel[static_cast<std::size_t>(w)][static_cast<std::size_t>(k)] = ref.sample(at(k));
    });
  for (auto& th : threads)
    th.join();

  for (int w = 0; w < workers; ++w)
    for (int k = 0; k < steps; ++k) {
      const TaskSample& a = parallel[static_cast<std::size_t>(w)][static_cast<std::size_t>(k)];
      const TaskSample& b = serial[static_cast<std::size_t>(k)];
      INFO("worker " << w << ", step " << k);
      REQUIRE((a.p == b.p && a.dp == b.dp && a.ddp == b.ddp));
    }
}

TEST_CASE("ForwardKinematicsTaskReference rejects a missing or mismatched joint reference",
          "[fk_reference]") {
  const ArmModel arm = default_two_link_arm();
  REQUIRE_THROWS_MATCHES(ForwardKinematicsTaskReference(arm, nullptr), std::invalid_argument,
                         Message("ForwardKinematicsTaskReference: the joint reference is null"));
  const auto three = std::make_shared<PointToPointJointReference>(
      Eigen::VectorXd::Zero(3), Eigen::VectorXd::Ones(3), 1.0, Schedule::cubic);
  REQUIRE_THROWS_MATCHES(ForwardKinematicsTaskReference(arm, three), std::invalid_argument,
                         Message("ForwardKinematicsTaskReference: the joint reference has 3 "
                                 "values but the arm has 2 joints"));
}

}  // namespace
}  // namespace skelarm
