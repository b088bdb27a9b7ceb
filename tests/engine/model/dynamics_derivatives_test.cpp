// ∂τ/∂q and ∂τ/∂q̇ of inverse dynamics by dual numbers through the one RNEA: the values equal
// the double RNEA bit for bit, the derivatives match central differences of it, with gravity
// and with external forces.
#include "engine/model/dynamics_derivatives.hpp"

#include <array>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "engine/model/dynamics.hpp"
#include "support/common.hpp"

using namespace skelarm;

namespace {

// Central differences with step h err by O(h²·τ''') (truncation) plus O(ε·|τ|/h) (round-off);
// h = 1e-6 balances them. The tolerance is that bound with a safety factor of 100, scaled by
// the size of the torques.
constexpr double kFdStep = 1e-6;
constexpr double kEps = std::numeric_limits<double>::epsilon();
constexpr double kFdSafety = 100.0;
double fd_tolerance(double scale) {
  return kFdSafety * (kFdStep * kFdStep + kEps / kFdStep) * std::max(1.0, scale);
}

struct FdDerivatives {
  Eigen::MatrixXd dtau_dq, dtau_dv;
};

// ∂τ/∂q and ∂τ/∂q̇ by central differences of the double inverse_dynamics.
FdDerivatives central_differences(const ArmModel& arm, const Eigen::VectorXd& q,
                                  const Eigen::VectorXd& dq, const Eigen::VectorXd& ddq,
                                  std::span<const PointForce> external) {
  const int n = arm.dof();
  Workspace ws(arm);
  FdDerivatives fd{.dtau_dq = Eigen::MatrixXd(n, n), .dtau_dv = Eigen::MatrixXd(n, n)};
  Eigen::VectorXd tp(n), tm(n);
  // (τ(x + h e_j) − τ(x − h e_j)) / 2h with x = q (of_velocity false) or q̇ (true).
  auto difference = [&](bool of_velocity, int j) -> Eigen::VectorXd {
    std::array<Eigen::VectorXd, 2> plus{q, dq}, minus{q, dq};
    plus[of_velocity ? 1 : 0][j] += kFdStep;
    minus[of_velocity ? 1 : 0][j] -= kFdStep;
    inverse_dynamics(arm, ws, plus[0], plus[1], ddq, external, tp);
    inverse_dynamics(arm, ws, minus[0], minus[1], ddq, external, tm);
    return (tp - tm) / (2 * kFdStep);
  };
  for (int j = 0; j < n; ++j) {
    fd.dtau_dq.col(j) = difference(false, j);
    fd.dtau_dv.col(j) = difference(true, j);
  }
  return fd;
}

// One force on every link, at a seeded point of it.
std::vector<PointForce> forces_on_every_link(const ArmModel& arm, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> along(0.0, 1.0), across(-0.1, 0.1), newton(-20, 20);
  std::vector<PointForce> forces;
  for (int i = 0; i < arm.dof(); ++i)
    forces.push_back(
        PointForce{.link = i,
                   .point = Eigen::Vector2d(along(rng) * arm.link(i).length, across(rng)),
                   .force = Eigen::Vector2d(newton(rng), newton(rng))});
  return forces;
}

void check_against_central_differences(const ArmModel& arm, std::span<const PointForce> external,
                                       std::mt19937_64& rng) {
  const int n = arm.dof();
  const Eigen::VectorXd q = test::random_vector(n, rng, -3, 3);
  const Eigen::VectorXd dq = test::random_vector(n, rng, -2, 2);
  const Eigen::VectorXd ddq = test::random_vector(n, rng, -5, 5);
  DerivativeWorkspace dws(arm);
  Eigen::MatrixXd dtau_dq(n, n), dtau_dv(n, n);
  inverse_dynamics_derivatives(arm, dws, q, dq, ddq, external, dtau_dq, dtau_dv);
  const FdDerivatives fd = central_differences(arm, q, dq, ddq, external);
  Workspace ws(arm);
  Eigen::VectorXd tau(n);
  inverse_dynamics(arm, ws, q, dq, ddq, external, tau);
  const double tol = fd_tolerance(tau.cwiseAbs().maxCoeff());
  INFO("links: " << n << ", external forces: " << external.size() << ", tolerance " << tol);
  SKELARM_REQUIRE_NEAR(dtau_dq, fd.dtau_dq, 0.0, tol);
  SKELARM_REQUIRE_NEAR(dtau_dv, fd.dtau_dv, 0.0, tol);
}

}  // namespace

TEST_CASE("inverse dynamics derivatives match central differences", "[derivatives]") {
  std::mt19937_64 rng(7);
  for (int n = 1; n <= 7; ++n)
    check_against_central_differences(test::random_arm(n, rng).with_gravity({0.3, -9.81}), {}, rng);
}

TEST_CASE("inverse dynamics derivatives include external forces", "[derivatives]") {
  std::mt19937_64 rng(19);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = test::random_arm(n, rng).with_gravity({0.0, -9.81});
    const std::vector<PointForce> forces = forces_on_every_link(arm, rng);
    check_against_central_differences(arm, forces, rng);
    // The forces matter: the derivatives differ from those without them.
    const Eigen::VectorXd q = test::random_vector(n, rng, -3, 3);
    const Eigen::VectorXd zero = Eigen::VectorXd::Zero(n);
    DerivativeWorkspace dws(arm);
    Eigen::MatrixXd with(n, n), without(n, n), dv(n, n);
    inverse_dynamics_derivatives(arm, dws, q, zero, zero, forces, with, dv);
    inverse_dynamics_derivatives(arm, dws, q, zero, zero, {}, without, dv);
    CHECK((with - without).cwiseAbs().maxCoeff() > 1e-3);
  }
}

TEST_CASE("the dual pass computes the same torques as the double RNEA", "[derivatives]") {
  // One implementation: the value part of the dual recursion is the double recursion, so the
  // torques agree exactly, not just to a tolerance.
  std::mt19937_64 rng(23);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel arm = test::random_arm(n, rng).with_gravity({0.2, -9.81});
    const std::vector<PointForce> forces = forces_on_every_link(arm, rng);
    const Eigen::VectorXd q = test::random_vector(n, rng, -3, 3);
    const Eigen::VectorXd dq = test::random_vector(n, rng, -2, 2);
    const Eigen::VectorXd ddq = test::random_vector(n, rng, -5, 5);
    Workspace ws(arm);
    Eigen::VectorXd tau(n);
    inverse_dynamics(arm, ws, q, dq, ddq, forces, tau);
    DerivativeWorkspace dws(arm);
    Eigen::MatrixXd dtau_dq(n, n), dtau_dv(n, n);
    inverse_dynamics_derivatives(arm, dws, q, dq, ddq, forces, dtau_dq, dtau_dv);
    for (int i = 0; i < n; ++i) {
      INFO("links " << n << ", joint " << i);
      CHECK(dws.tau[i].v == tau[i]);
    }
  }
}

TEST_CASE("dual numbers follow the product and chain rules", "[derivatives][dual]") {
  const Dual x(0.7, 1.0), y(-1.3, 0.5);
  const Dual p = x * y;
  CHECK(p.v == 0.7 * -1.3);
  CHECK(p.d == 1.0 * -1.3 + 0.7 * 0.5);
  CHECK((x - y).d == 0.5);
  CHECK((-x).d == -1.0);
  CHECK((2.0 * x).d == 2.0);
  CHECK(cos(x).d == -std::sin(0.7));
  CHECK(sin(x).d == std::cos(0.7));
  const Eigen::Matrix<Dual, 2, 1> u = direction(x);
  CHECK(u.x().v == std::cos(0.7));
  CHECK(u.y().d == std::cos(0.7));
}
