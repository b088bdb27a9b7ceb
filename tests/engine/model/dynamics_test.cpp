// Tests of engine/dynamics.cpp: conformance with the reference implementation, and the identities
// that tie RNEA, CRBA, forward dynamics and energy together over seeded random arms.

#include "engine/model/dynamics.hpp"

#include <Eigen/Eigenvalues>
#include <Eigen/Geometry>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <vector>

#include "dynamics_fixture.hpp"
#include "engine/model/kinematics.hpp"
#include "support/reference_fixture.hpp"

using Catch::Matchers::Message;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using skelarm::ArmModel;
using skelarm::PointForce;
using skelarm::Workspace;
using skelarm::test::kConformanceAbs;
using skelarm::test::kConformanceRel;

namespace {

constexpr double kEps = std::numeric_limits<double>::epsilon();
// Rounding of RNEA/CRBA sums relative to the size of their terms (a few hundred ulps at 7 links).
constexpr double kRoundingRel = 1e-13;
// FD(ID(q̈)) = q̈: H's condition number on these random arms stays far below 1e5 and each side
// rounds at ~1e-15 relative, so 1e-10 absolute on |q̈| <= 5 leaves a wide margin.
constexpr double kRoundTripTol = 1e-10;
// Central-difference step for the potential-energy gradient (cube root of eps).
constexpr double kStep = 1e-5;
// Safety factor over the first-order error estimate of a central difference.
constexpr double kFdSafety = 10.0;
constexpr std::uint64_t kSeed = 7031;
constexpr int kStatesPerArm = 10;
const Eigen::Vector2d kGravity(0.0, -9.81);

struct State {
  Eigen::VectorXd q, dq, ddq, tau;
};

State random_state(int n, std::mt19937_64& rng) {
  return {skelarm::test::random_vector(n, rng, -3.0, 3.0),
          skelarm::test::random_vector(n, rng, -2.0, 2.0),
          skelarm::test::random_vector(n, rng, -5.0, 5.0),
          skelarm::test::random_vector(n, rng, -3.0, 3.0)};
}

Eigen::VectorXd inverse_dynamics(const ArmModel& arm, const State& s,
                                 std::span<const PointForce> external = {}) {
  Workspace ws(arm);
  Eigen::VectorXd tau(arm.dof());
  skelarm::inverse_dynamics(arm, ws, s.q, s.dq, s.ddq, external, tau);
  return tau;
}

Eigen::MatrixXd mass_matrix(const ArmModel& arm, const Eigen::VectorXd& q) {
  Workspace ws(arm);
  skelarm::mass_matrix(arm, ws, q);
  return ws.mass_matrix;
}

// 2×n Jacobian of a point fixed in `link` (link-frame offset `point` from its joint).
Eigen::Matrix2Xd point_jacobian(const ArmModel& arm, const Eigen::VectorXd& q, int link,
                                const Eigen::Vector2d& point) {
  skelarm::Kinematics kin(arm);
  skelarm::forward_kinematics(arm, kin, q);
  const double th = kin.theta[link];
  const Eigen::Vector2d p =
      kin.joint_pos.col(link) + Eigen::Rotation2Dd(th).toRotationMatrix() * point;
  Eigen::Matrix2Xd jac = Eigen::Matrix2Xd::Zero(2, arm.dof());
  for (int i = 0; i <= link; ++i)
    jac.col(i) = skelarm::perp(p - kin.joint_pos.col(i));
  return jac;
}

// V(q) = −Σ m_i g·c_i, the potential whose gradient is the gravity torque.
double potential_energy(const ArmModel& arm, const Eigen::VectorXd& q) {
  skelarm::Kinematics kin(arm);
  skelarm::forward_kinematics(arm, kin, q);
  double v = 0;
  for (int i = 0; i < arm.dof(); ++i)
    v -= arm.link(i).mass * arm.gravity().dot(kin.com_pos.col(i));
  return v;
}

// Scale of the terms of H q̈ + b: bounds the rounding of either side.
double term_scale(const Eigen::MatrixXd& H, const State& s, const Eigen::VectorXd& b) {
  return 1.0 + H.cwiseAbs().maxCoeff() * s.ddq.lpNorm<1>() + b.lpNorm<Eigen::Infinity>() +
         s.dq.squaredNorm() * H.cwiseAbs().maxCoeff();
}

ArmModel arm_with_massless_tip() {
  std::vector<skelarm::Link> links = skelarm::default_two_link_arm().links();
  links[1].mass = 0.0;
  links[1].inertia = 0.0;
  return ArmModel(0.0, links);
}

}  // namespace

TEST_CASE("dynamics matches the reference implementation", "[dynamics][conformance]") {
  const auto ref = skelarm::test::load_reference_fixture("dynamics.json");
  if (!ref) return;
  const Eigen::Vector2d g = skelarm::test::reference_gravity(*ref);
  for (const auto& robot : ref->at("robots")) {
    const ArmModel flat = skelarm::test::arm_from_reference_params(robot.at("params"));
    const ArmModel heavy = flat.with_gravity(g);
    const int n = flat.dof();
    Workspace ws(flat);  // a workspace depends on the arm's size only
    Eigen::VectorXd out(n);
    int index = 0;
    for (const auto& s : robot.at("states")) {
      INFO("robot " << robot.at("name").get<std::string>() << ", state " << index++);
      using skelarm::test::to_matrix;
      using skelarm::test::to_vector;
      const Eigen::VectorXd q = to_vector(s.at("q")), dq = to_vector(s.at("dq")),
                            ddq = to_vector(s.at("ddq")), tau = to_vector(s.at("tau"));
      const double rel = kConformanceRel, abs = kConformanceAbs;

      skelarm::mass_matrix(flat, ws, q);
      SKELARM_REQUIRE_NEAR(ws.mass_matrix, to_matrix(s.at("mass_matrix")), rel, abs);
      skelarm::bias(flat, ws, q, dq);
      SKELARM_REQUIRE_NEAR(ws.bias, to_vector(s.at("bias")), rel, abs);
      skelarm::bias(heavy, ws, q, dq);
      SKELARM_REQUIRE_NEAR(ws.bias, to_vector(s.at("bias_gravity")), rel, abs);

      skelarm::inverse_dynamics(flat, ws, q, dq, ddq, {}, out);
      SKELARM_REQUIRE_NEAR(out, to_vector(s.at("inverse_dynamics_tau")), rel, abs);
      skelarm::inverse_dynamics(heavy, ws, q, dq, ddq, {}, out);
      SKELARM_REQUIRE_NEAR(out, to_vector(s.at("inverse_dynamics_tau_gravity")), rel, abs);

      skelarm::forward_dynamics(flat, ws, q, dq, tau, {}, out);
      SKELARM_REQUIRE_NEAR(out, to_vector(s.at("forward_dynamics_ddq")), rel, abs);
      skelarm::forward_dynamics(heavy, ws, q, dq, tau, {}, out);
      SKELARM_REQUIRE_NEAR(out, to_vector(s.at("forward_dynamics_ddq_gravity")), rel, abs);

      const double ke = s.at("kinetic_energy").get<double>();
      REQUIRE_THAT(skelarm::kinetic_energy(flat, ws, q, dq),
                   WithinRel(ke, rel) || WithinAbs(ke, abs));
      REQUIRE_THAT(skelarm::kinetic_energy(heavy, ws, q, dq),
                   WithinRel(ke, rel) || WithinAbs(ke, abs));
      const double rate = s.at("kinetic_energy_rate").get<double>();
      REQUIRE_THAT(skelarm::kinetic_energy_rate(flat, ws, q, dq, tau),
                   WithinRel(rate, rel) || WithinAbs(rate, abs));
      // Defined under zero gravity whatever the model's gravity.
      REQUIRE_THAT(skelarm::kinetic_energy_rate(heavy, ws, q, dq, tau),
                   WithinRel(rate, rel) || WithinAbs(rate, abs));
    }
    REQUIRE(index == 20);
  }
}

TEST_CASE("the mass matrix is symmetric positive definite", "[dynamics]") {
  std::mt19937_64 rng(kSeed);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng);
    for (int k = 0; k < kStatesPerArm; ++k) {
      INFO("n = " << n << ", state " << k);
      const Eigen::MatrixXd H = mass_matrix(arm, random_state(n, rng).q);
      // CRBA writes both triangles from one value.
      REQUIRE(H == H.transpose());
      const Eigen::SelfAdjointEigenSolver<Eigen::MatrixXd> eig(H);
      REQUIRE(eig.info() == Eigen::Success);
      INFO("eigenvalues " << eig.eigenvalues().transpose());
      REQUIRE(eig.eigenvalues().minCoeff() > 0.0);
    }
  }
}

TEST_CASE("mass matrix columns are inverse dynamics of unit accelerations", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 1);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng).with_gravity(kGravity);
    const ArmModel flat = arm.with_gravity(Eigen::Vector2d::Zero());
    State s = random_state(n, rng);
    const Eigen::MatrixXd H = mass_matrix(arm, s.q);
    const double tol = kRoundingRel * (1.0 + H.cwiseAbs().maxCoeff());
    s.dq.setZero();
    for (int j = 0; j < n; ++j) {
      s.ddq = Eigen::VectorXd::Unit(n, j);
      INFO("n = " << n << ", column " << j);
      SKELARM_REQUIRE_NEAR(inverse_dynamics(flat, s), H.col(j), 0.0, tol);
    }
  }
}

TEST_CASE("bias_and_mass_matrix gives what bias and mass_matrix give", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 9);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng).with_gravity(kGravity);
    const State s = random_state(n, rng);
    const std::vector<PointForce> push{skelarm::endpoint_force(arm, {1.0, 2.0})};
    Workspace one(arm), two(arm);
    skelarm::bias_and_mass_matrix(arm, one, s.q, s.dq, push);
    skelarm::bias(arm, two, s.q, s.dq, push);
    skelarm::mass_matrix(arm, two, s.q);
    // The same arithmetic on the same positions: identical, not merely close.
    REQUIRE(one.bias == two.bias);
    REQUIRE(one.mass_matrix == two.mass_matrix);
  }
}

TEST_CASE("forward dynamics leaves the Cholesky factor of H in the workspace", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 10);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng);
    const State s = random_state(n, rng);
    Workspace ws(arm);
    Eigen::VectorXd ddq(n);
    REQUIRE(skelarm::try_forward_dynamics(arm, ws, s.q, s.dq, s.tau, {}, ddq));
    const Eigen::MatrixXd L = ws.mass_matrix_factor.triangularView<Eigen::Lower>();
    INFO("n = " << n);
    REQUIRE((L.diagonal().array() > 0).all());
    const double tol = kRoundingRel * (1.0 + ws.mass_matrix.cwiseAbs().maxCoeff());
    SKELARM_REQUIRE_NEAR(L * L.transpose(), ws.mass_matrix, 0.0, tol);
  }
}

TEST_CASE("H q̈ + b = τ = ID(q, q̇, q̈), with and without gravity", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 2);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel flat = skelarm::test::random_arm(n, rng);
    for (const ArmModel& arm : {flat, flat.with_gravity(kGravity)}) {
      Workspace ws(arm);
      for (int k = 0; k < kStatesPerArm; ++k) {
        INFO("n = " << n << ", gravity " << arm.gravity().y() << ", state " << k);
        const State s = random_state(n, rng);
        const Eigen::VectorXd tau = inverse_dynamics(arm, s);
        skelarm::mass_matrix(arm, ws, s.q);
        skelarm::bias(arm, ws, s.q, s.dq);
        const Eigen::VectorXd lhs = ws.mass_matrix * s.ddq + ws.bias;
        const double scale = term_scale(ws.mass_matrix, s, ws.bias);
        SKELARM_REQUIRE_NEAR(lhs, tau, 0.0, kRoundingRel * scale);
      }
    }
  }
}

TEST_CASE("FD(ID(q̈)) = q̈ and ID(FD(τ)) = τ", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 3);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel flat = skelarm::test::random_arm(n, rng);
    for (const ArmModel& arm : {flat, flat.with_gravity(kGravity)}) {
      Workspace ws(arm);
      Eigen::VectorXd ddq(n), tau(n);
      for (int k = 0; k < kStatesPerArm; ++k) {
        INFO("n = " << n << ", gravity " << arm.gravity().y() << ", state " << k);
        const State s = random_state(n, rng);
        skelarm::inverse_dynamics(arm, ws, s.q, s.dq, s.ddq, {}, tau);
        skelarm::forward_dynamics(arm, ws, s.q, s.dq, tau, {}, ddq);
        SKELARM_REQUIRE_NEAR(ddq, s.ddq, 0.0, kRoundTripTol);

        REQUIRE(skelarm::try_forward_dynamics(arm, ws, s.q, s.dq, s.tau, {}, ddq));
        skelarm::inverse_dynamics(arm, ws, s.q, s.dq, ddq, {}, tau);
        SKELARM_REQUIRE_NEAR(tau, s.tau, 0.0, kRoundTripTol);
      }
    }
  }
}

TEST_CASE("kinetic energy is ½ q̇ᵀ H q̇ and its rate is q̇·τ", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 4);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng).with_gravity(kGravity);
    Workspace ws(arm);
    for (int k = 0; k < kStatesPerArm; ++k) {
      INFO("n = " << n << ", state " << k);
      const State s = random_state(n, rng);
      const Eigen::MatrixXd H = mass_matrix(arm, s.q);
      const double quadratic = 0.5 * s.dq.dot(H * s.dq);
      const double tol = kRoundingRel * (1.0 + H.cwiseAbs().maxCoeff() * s.dq.squaredNorm());
      REQUIRE_THAT(skelarm::kinetic_energy(arm, ws, s.q, s.dq), WithinAbs(quadratic, tol));
      // H q̈ + b = τ for the q̈ it uses, so the rate is the power q̇·τ (under zero gravity).
      const double power = s.dq.dot(s.tau);
      REQUIRE_THAT(skelarm::kinetic_energy_rate(arm, ws, s.q, s.dq, s.tau),
                   WithinAbs(power, kRoundTripTol * (1.0 + s.dq.lpNorm<1>() * s.tau.norm())));
    }
  }
}

TEST_CASE("the gravity torque is the gradient of the potential energy", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 5);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng).with_gravity(kGravity);
    State s = random_state(n, rng);
    s.dq.setZero();
    s.ddq.setZero();
    const Eigen::VectorXd tau_g = inverse_dynamics(arm, s);
    double total_mass = 0;
    for (const auto& l : arm.links())
      total_mass += l.mass;
    // |∂³V/∂q³| <= Σ m |g| reach; |V| <= Σ m |g| (base + reach).
    const double scale = total_mass * kGravity.norm() * (arm.reach() + arm.base_length());
    const double tol = kFdSafety * (kStep * kStep / 6.0 + kEps / kStep) * scale;
    Eigen::VectorXd grad(n);
    for (int i = 0; i < n; ++i) {
      Eigen::VectorXd qp = s.q, qm = s.q;
      qp[i] += kStep;
      qm[i] -= kStep;
      grad[i] = (potential_energy(arm, qp) - potential_energy(arm, qm)) / (2 * kStep);
    }
    INFO("n = " << n);
    SKELARM_REQUIRE_NEAR(tau_g, grad, 0.0, tol);
  }
}

TEST_CASE("an external force at the endpoint subtracts Jᵀ F", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 6);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng).with_gravity(kGravity);
    for (int k = 0; k < kStatesPerArm; ++k) {
      INFO("n = " << n << ", state " << k);
      const State s = random_state(n, rng);
      const Eigen::Vector2d f = skelarm::test::random_vector(2, rng, -10.0, 10.0);
      const PointForce push = skelarm::endpoint_force(arm, f);
      REQUIRE(push.link == n - 1);
      REQUIRE(push.point == Eigen::Vector2d(arm.link(n - 1).length, 0.0));
      REQUIRE(push.force == f);

      skelarm::Kinematics kin(arm);
      skelarm::forward_kinematics(arm, kin, s.q);
      Eigen::Matrix2Xd jac(2, n);
      skelarm::endpoint_jacobian(kin, jac);
      const Eigen::VectorXd expected = inverse_dynamics(arm, s) - jac.transpose() * f;
      const std::vector<PointForce> external{push};
      const Eigen::VectorXd tau = inverse_dynamics(arm, s, external);
      const double tol = kRoundingRel * (1.0 + expected.lpNorm<Eigen::Infinity>() +
                                         f.norm() * (arm.reach() + arm.base_length()));
      SKELARM_REQUIRE_NEAR(tau, expected, 0.0, tol);

      // The bias carries the same term, and forward dynamics sees it.
      Workspace ws(arm);
      skelarm::bias(arm, ws, s.q, s.dq);
      const Eigen::VectorXd b = ws.bias;
      skelarm::bias(arm, ws, s.q, s.dq, external);
      SKELARM_REQUIRE_NEAR(ws.bias, b - jac.transpose() * f, 0.0, tol);
      Eigen::VectorXd ddq(n);
      skelarm::forward_dynamics(arm, ws, s.q, s.dq, tau, external, ddq);
      SKELARM_REQUIRE_NEAR(ddq, s.ddq, 0.0, kRoundTripTol);
    }
  }
}

TEST_CASE("an external force at an interior link point subtracts that point's Jᵀ F", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 7);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = skelarm::test::random_arm(n, rng);
    for (int k = 0; k < kStatesPerArm; ++k) {
      INFO("n = " << n << ", state " << k);
      const State s = random_state(n, rng);
      std::vector<PointForce> external;
      Eigen::VectorXd expected = inverse_dynamics(arm, s);
      // Two forces on random links (possibly the same one): their effects superpose.
      for (int f = 0; f < 2; ++f) {
        PointForce e;
        e.link = std::uniform_int_distribution<int>(0, n - 1)(rng);
        e.point = skelarm::test::random_vector(2, rng, -0.5, 1.0);
        e.force = skelarm::test::random_vector(2, rng, -10.0, 10.0);
        expected -= point_jacobian(arm, s.q, e.link, e.point).transpose() * e.force;
        external.push_back(e);
      }
      const Eigen::VectorXd tau = inverse_dynamics(arm, s, external);
      const double tol = kRoundingRel * (1.0 + expected.lpNorm<Eigen::Infinity>() +
                                         20.0 * (arm.reach() + arm.base_length() + 1.0));
      SKELARM_REQUIRE_NEAR(tau, expected, 0.0, tol);
    }
  }
}

TEST_CASE("a singular mass matrix is reported, not divided by", "[dynamics]") {
  const ArmModel arm = arm_with_massless_tip();
  Workspace ws(arm);
  const Eigen::Vector2d q(0.5, 0.25), dq(0.1, -0.2), tau(1.0, 0.5);
  Eigen::VectorXd ddq = Eigen::Vector2d(7.0, 8.0);
  REQUIRE_FALSE(skelarm::try_forward_dynamics(arm, ws, q, dq, tau, {}, ddq));
  REQUIRE(ddq == Eigen::Vector2d(7.0, 8.0));  // left unchanged
  REQUIRE_THROWS_MATCHES(
      skelarm::forward_dynamics(arm, ws, q, dq, tau, {}, ddq), std::domain_error,
      Message("forward dynamics: the mass matrix is singular (not positive definite) at q = "
              "[0.5, 0.25]; a link with zero mass and zero inertia cannot be accelerated"));
  // Inverse dynamics and the mass matrix themselves are fine.
  Eigen::VectorXd out(2);
  REQUIRE_NOTHROW(skelarm::inverse_dynamics(arm, ws, q, dq, dq, {}, out));
  skelarm::mass_matrix(arm, ws, q);
  REQUIRE(ws.mass_matrix.col(1).isZero(0));
}

TEST_CASE("a workspace can be reused across states and calls", "[dynamics]") {
  std::mt19937_64 rng(kSeed + 8);
  const int n = 5;
  const ArmModel arm = skelarm::test::random_arm(n, rng).with_gravity(kGravity);
  Workspace shared(arm);
  Eigen::VectorXd a(n), b(n);
  for (int k = 0; k < kStatesPerArm; ++k) {
    const State s = random_state(n, rng);
    Workspace fresh(arm);
    skelarm::forward_dynamics(arm, shared, s.q, s.dq, s.tau, {}, a);
    skelarm::forward_dynamics(arm, fresh, s.q, s.dq, s.tau, {}, b);
    // Same arithmetic on the same inputs: stale scratch must not leak into results.
    REQUIRE(a == b);
  }
}
