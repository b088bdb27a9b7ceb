// Tests of engine/kinematics.cpp: conformance with the reference implementation and
// differential properties over seeded random arms.

#include "engine/model/kinematics.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>

#include "dynamics_fixture.hpp"
#include "support/reference_fixture.hpp"

using Catch::Matchers::WithinAbs;
using skelarm::ArmModel;
using skelarm::Kinematics;
using skelarm::test::kConformanceAbs;
using skelarm::test::kConformanceRel;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Central-difference step: near the cube root of eps, where truncation (h²) and rounding (eps/h)
// errors balance.
constexpr double kStep = 1e-5;
// Safety factor over the first-order error estimate of a central difference.
constexpr double kFdSafety = 10.0;
// Rounding of a short sum of products of O(reach) terms, relative to the reach.
constexpr double kRoundingRel = 1e-13;
// Seeds of the random arms and states; one seed per arm size.
constexpr std::uint64_t kSeed = 20240601;
constexpr int kStatesPerArm = 10;
// A running sum of 5 values of magnitude <= 5: a few ulps of 25.
constexpr double kSumTol = 1e-13;

Eigen::Matrix2Xd jacobian_at(const ArmModel& arm, const Eigen::VectorXd& q) {
  Kinematics kin(arm);
  skelarm::forward_kinematics(arm, kin, q);
  Eigen::Matrix2Xd jac(2, arm.dof());
  skelarm::endpoint_jacobian(kin, jac);
  return jac;
}

}  // namespace

TEST_CASE("kinematics matches the reference implementation", "[kinematics][conformance]") {
  const auto ref = skelarm::test::load_reference_fixture("dynamics.json");
  if (!ref) return;
  for (const auto& robot : ref->at("robots")) {
    const ArmModel arm = skelarm::test::arm_from_reference_params(robot.at("params"));
    const int n = arm.dof();
    Kinematics kin(arm);
    Eigen::Matrix2Xd jac(2, n), jac_dot(2, n);
    int index = 0;
    for (const auto& s : robot.at("states")) {
      INFO("robot " << robot.at("name").get<std::string>() << ", state " << index++);
      const Eigen::VectorXd q = skelarm::test::to_vector(s.at("q"));
      const Eigen::VectorXd dq = skelarm::test::to_vector(s.at("dq"));
      const Eigen::VectorXd ddq = skelarm::test::to_vector(s.at("ddq"));
      skelarm::forward_kinematics(arm, kin, q, dq, ddq);
      skelarm::endpoint_jacobian(kin, jac);
      skelarm::endpoint_jacobian_dot(kin, jac_dot);
      using skelarm::test::to_matrix;
      using skelarm::test::to_vector;
      const double rel = kConformanceRel, abs = kConformanceAbs;
      SKELARM_REQUIRE_NEAR(kin.endpoint(), to_vector(s.at("endpoint")), rel, abs);
      SKELARM_REQUIRE_NEAR(skelarm::endpoint_position(arm, q), to_vector(s.at("endpoint")), rel,
                           abs);
      SKELARM_REQUIRE_NEAR(kin.joint_pos.leftCols(n).transpose(),
                           to_matrix(s.at("joint_positions")), rel, abs);
      SKELARM_REQUIRE_NEAR(kin.com_pos.transpose(), to_matrix(s.at("com_positions")), rel, abs);
      SKELARM_REQUIRE_NEAR(jac, to_matrix(s.at("jacobian")), rel, abs);
      SKELARM_REQUIRE_NEAR(jac_dot, to_matrix(s.at("coriolis_basis")), rel, abs);
      const Eigen::Vector2d v = jac * dq;
      const Eigen::Vector2d a = jac * ddq + jac_dot * dq;
      SKELARM_REQUIRE_NEAR(v, to_vector(s.at("endpoint_velocity")), rel, abs);
      SKELARM_REQUIRE_NEAR(a, to_vector(s.at("endpoint_acceleration")), rel, abs);
      SKELARM_REQUIRE_NEAR(kin.endpoint_velocity(), to_vector(s.at("endpoint_velocity_fk")), rel,
                           abs);
      SKELARM_REQUIRE_NEAR(kin.endpoint_acceleration(), to_vector(s.at("endpoint_acceleration_fk")),
                           rel, abs);
    }
    REQUIRE(index == 20);
  }
}

TEST_CASE("forward kinematics levels agree on the quantities they share", "[kinematics]") {
  std::mt19937_64 rng(kSeed);
  const ArmModel arm = skelarm::test::random_arm(5, rng);
  const Eigen::VectorXd q = skelarm::test::random_vector(5, rng, -3.0, 3.0);
  const Eigen::VectorXd dq = skelarm::test::random_vector(5, rng, -2.0, 2.0);
  const Eigen::VectorXd ddq = skelarm::test::random_vector(5, rng, -5.0, 5.0);
  Kinematics pos(arm), vel(arm), acc(arm);
  skelarm::forward_kinematics(arm, pos, q);
  skelarm::forward_kinematics(arm, vel, q, dq);
  skelarm::forward_kinematics(arm, acc, q, dq, ddq);
  // The same arithmetic in the same order: positions and velocities are identical.
  REQUIRE(pos.joint_pos == acc.joint_pos);
  REQUIRE(pos.com_pos == acc.com_pos);
  REQUIRE(pos.com_offset == acc.com_offset);
  REQUIRE(pos.theta == acc.theta);
  REQUIRE(vel.joint_vel == acc.joint_vel);
  REQUIRE(vel.com_vel == acc.com_vel);
  REQUIRE(vel.omega == acc.omega);
  // Absolute angles and rates are running sums of the relative ones.
  double th = 0, w = 0, a = 0;
  for (int i = 0; i < 5; ++i) {
    th += q[i];
    w += dq[i];
    a += ddq[i];
    REQUIRE_THAT(acc.theta[i], WithinAbs(th, kSumTol));
    REQUIRE_THAT(acc.omega[i], WithinAbs(w, kSumTol));
    REQUIRE_THAT(acc.alpha[i], WithinAbs(a, kSumTol));
  }
  // Joint 1 is at (base_length, 0) and does not move.
  REQUIRE(acc.joint_pos.col(0) == Eigen::Vector2d(arm.base_length(), 0.0));
  REQUIRE(acc.joint_vel.col(0) == Eigen::Vector2d::Zero());
  REQUIRE(acc.joint_acc.col(0) == Eigen::Vector2d::Zero());
}

TEST_CASE("link geometry: each link spans its length, the COM sits at its offset", "[kinematics]") {
  std::mt19937_64 rng(kSeed + 1);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng);
    const Eigen::VectorXd q = skelarm::test::random_vector(n, rng, -3.0, 3.0);
    Kinematics kin(arm);
    skelarm::forward_kinematics(arm, kin, q);
    for (int i = 0; i < n; ++i) {
      const Eigen::Vector2d span = kin.joint_pos.col(i + 1) - kin.joint_pos.col(i);
      REQUIRE_THAT(span.norm(), WithinAbs(arm.link(i).length, kRoundingRel * arm.reach()));
      const Eigen::Vector2d u(std::cos(kin.theta[i]), std::sin(kin.theta[i]));
      SKELARM_REQUIRE_NEAR(span / arm.link(i).length, u, 0.0, kRoundingRel * arm.reach());
      const Eigen::Vector2d rc = kin.com_pos.col(i) - kin.joint_pos.col(i);
      REQUIRE_THAT(rc.norm(), WithinAbs(arm.link(i).com.norm(), kRoundingRel * arm.reach()));
      REQUIRE_THAT(skelarm::cross(span, rc) / arm.link(i).length,
                   WithinAbs(arm.link(i).com.y(), kRoundingRel * arm.reach()));
    }
  }
}

TEST_CASE("the Jacobian equals central differences of forward kinematics", "[kinematics]") {
  std::mt19937_64 rng(kSeed + 2);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng, true);
    // p is a sum of rotations, so |∂³p/∂q_i³| <= reach: truncation h²/6·reach, rounding
    // eps·|p|/h with |p| <= base + reach.
    const double scale = arm.reach() + arm.base_length();
    const double tol = kFdSafety * (kStep * kStep / 6.0 + kEps / kStep) * scale;
    for (int k = 0; k < kStatesPerArm; ++k) {
      INFO("n = " << n << ", state " << k);
      const Eigen::VectorXd q = skelarm::test::random_vector(n, rng, -3.0, 3.0);
      Eigen::Matrix2Xd fd(2, n);
      for (int i = 0; i < n; ++i) {
        Eigen::VectorXd qp = q, qm = q;
        qp[i] += kStep;
        qm[i] -= kStep;
        fd.col(i) = (skelarm::endpoint_position(arm, qp) - skelarm::endpoint_position(arm, qm)) /
                    (2 * kStep);
      }
      SKELARM_REQUIRE_NEAR(jacobian_at(arm, q), fd, 0.0, tol);
    }
  }
}

// The fast paths the reaching controllers and the simulation loop take are exact: the same
// operations on the same values, so a log made with them is bit-identical to one made without.
TEST_CASE("endpoint_and_jacobian and every kinematics level give the endpoint bit for bit",
          "[kinematics]") {
  std::mt19937_64 rng(kSeed + 7);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng);
    for (int k = 0; k < kStatesPerArm; ++k) {
      INFO("n = " << n << ", state " << k);
      const Eigen::VectorXd q = skelarm::test::random_vector(n, rng, -3.0, 3.0);
      const Eigen::VectorXd dq = skelarm::test::random_vector(n, rng, -2.0, 2.0);
      const Eigen::VectorXd ddq = skelarm::test::random_vector(n, rng, -5.0, 5.0);
      Eigen::Matrix2Xd fast(2, n);
      const Eigen::Vector2d tip = skelarm::endpoint_and_jacobian(arm, q, fast);
      CHECK((fast.array() == jacobian_at(arm, q).array()).all());
      CHECK((tip.array() == skelarm::endpoint_position(arm, q).array()).all());
      Kinematics kin(arm);
      skelarm::forward_kinematics(arm, kin, q);
      CHECK((tip.array() == kin.endpoint().array()).all());
      skelarm::forward_kinematics_for_dynamics<double>(arm, kin, q, dq, ddq);
      CHECK((tip.array() == kin.endpoint().array()).all());
    }
  }
}

TEST_CASE("J̇ equals the difference of J along q̇, and ẍ = J q̈ + J̇ q̇", "[kinematics]") {
  std::mt19937_64 rng(kSeed + 3);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng);
    const double scale = arm.reach() + arm.base_length();
    for (int k = 0; k < kStatesPerArm; ++k) {
      INFO("n = " << n << ", state " << k);
      const Eigen::VectorXd q = skelarm::test::random_vector(n, rng, -3.0, 3.0);
      const Eigen::VectorXd dq = skelarm::test::random_vector(n, rng, -2.0, 2.0);
      const Eigen::VectorXd ddq = skelarm::test::random_vector(n, rng, -5.0, 5.0);
      Kinematics kin(arm);
      skelarm::forward_kinematics(arm, kin, q, dq, ddq);
      Eigen::Matrix2Xd jac(2, n), jac_dot(2, n);
      skelarm::endpoint_jacobian(kin, jac);
      skelarm::endpoint_jacobian_dot(kin, jac_dot);

      // J(q + s q̇) column i is a rotation of a vector of length <= reach at rates <= |q̇|₁, so
      // |d³J/ds³| <= reach·|q̇|₁³.
      const double w = dq.lpNorm<1>();
      const double tol = kFdSafety * (kStep * kStep / 6.0 * w * w * w + kEps / kStep) * scale;
      const Eigen::Matrix2Xd fd =
          (jacobian_at(arm, q + kStep * dq) - jacobian_at(arm, q - kStep * dq)) / (2 * kStep);
      SKELARM_REQUIRE_NEAR(jac_dot, fd, 0.0, tol);

      // Velocity and acceleration propagated by FK against the Jacobian forms (rounding only).
      const double round_tol = kRoundingRel * scale * (1 + w) * (1 + w + ddq.lpNorm<1>());
      SKELARM_REQUIRE_NEAR(kin.endpoint_velocity(), jac * dq, 0.0, round_tol);
      SKELARM_REQUIRE_NEAR(kin.endpoint_acceleration(), jac * ddq + jac_dot * dq, 0.0, round_tol);
    }
  }
}

TEST_CASE("COM velocities and accelerations are the time derivatives of COM positions",
          "[kinematics]") {
  std::mt19937_64 rng(kSeed + 4);
  const int n = 4;
  const ArmModel arm = skelarm::test::random_arm(n, rng);
  const Eigen::VectorXd q = skelarm::test::random_vector(n, rng, -3.0, 3.0);
  const Eigen::VectorXd dq = skelarm::test::random_vector(n, rng, -2.0, 2.0);
  const Eigen::VectorXd ddq = skelarm::test::random_vector(n, rng, -5.0, 5.0);
  // Along the trajectory q(t) = q + t q̇ + ½ t² q̈, central differences at t = 0.
  auto at = [&](double t) {
    Kinematics kin(arm);
    skelarm::forward_kinematics(arm, kin, q + t * dq + 0.5 * t * t * ddq, dq + t * ddq, ddq);
    return kin;
  };
  const Kinematics k0 = at(0), kp = at(kStep), km = at(-kStep);
  // Derivatives up to third order are bounded by reach·(|q̇|₁ + |q̈|₁)³; generous but derived.
  const double w = dq.lpNorm<1>() + ddq.lpNorm<1>();
  const double scale = (arm.reach() + arm.base_length()) * (1 + w * w * w);
  const double tol = kFdSafety * (kStep * kStep / 6.0 + kEps / kStep) * scale;
  SKELARM_REQUIRE_NEAR(k0.com_vel, (kp.com_pos - km.com_pos) / (2 * kStep), 0.0, tol);
  SKELARM_REQUIRE_NEAR(k0.com_acc, (kp.com_vel - km.com_vel) / (2 * kStep), 0.0, tol);
  SKELARM_REQUIRE_NEAR(k0.joint_vel, (kp.joint_pos - km.joint_pos) / (2 * kStep), 0.0, tol);
  SKELARM_REQUIRE_NEAR(k0.joint_acc, (kp.joint_vel - km.joint_vel) / (2 * kStep), 0.0, tol);
}
