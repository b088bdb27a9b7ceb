// Tests of engine/integrators.cpp: the semi-implicit Euler step with hard joint stops, and the
// adaptive simulate_robot (validation, output times, accuracy, energy conservation).

#include "engine/sim/integrators.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "support/common.hpp"

using Catch::Matchers::Message;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using skelarm::ArmModel;
using skelarm::RobotState;

namespace {

// One Euler update rounds once per multiply-add; states are O(1).
constexpr double kStepTol = 1e-14;
// FD with a force against FD with the equivalent torque Jᵀ F: rounding of RNEA sums.
constexpr double kEquivalenceTol = 1e-11;
// Times of the output grid are k·(duration/steps): two roundings each.
constexpr double kTimeTol = 1e-14;
// The brief's energy budget for 5 s of free motion under the adaptive integrator.
constexpr double kEnergyRel = 1e-6;
// Dopri5 integrates a quadratic in t exactly; what is left is the rounding of ~1e3 steps.
constexpr double kPolynomialTol = 1e-10;
// The error control bounds each step's error in the state, not the energy: with the default
// rtol 1e-6 the 5 s drift reaches ~3e-6 of E0, so the energy test asks for 1e-8.
constexpr skelarm::AdaptiveOptions kTightOptions{.dt = 0.01, .rtol = 1e-8, .atol = 1e-10};
constexpr std::uint64_t kSeed = 99;
const Eigen::Vector2d kGravity(0.0, -9.81);

ArmModel limited_two_link_arm() {
  std::vector<skelarm::Link> links = skelarm::default_two_link_arm().links();
  links[0].q_min = -0.5;
  links[0].q_max = 0.5;
  links[1].q_min = -1.0;
  links[1].q_max = 1.0;
  return ArmModel(0.0, links);
}

skelarm::TorqueFunction zero_torque(int n) {
  return [n](double, const RobotState&) -> Eigen::VectorXd { return Eigen::VectorXd::Zero(n); };
}

// Total energy KE + V with V = −Σ m g·c.
double total_energy(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& dq) {
  skelarm::Workspace ws(arm);
  double e = skelarm::kinetic_energy(arm, ws, q, dq);
  for (int i = 0; i < arm.dof(); ++i)
    e -= arm.link(i).mass * arm.gravity().dot(ws.kin.com_pos.col(i));
  return e;
}

}  // namespace

TEST_CASE("semi-implicit Euler updates q̇ first, then q with the new q̇", "[integrators]") {
  std::mt19937_64 rng(kSeed);
  const int n = 3;
  const ArmModel arm = skelarm::test::random_arm(n, rng).with_gravity(kGravity);
  skelarm::StepWorkspace ws(arm);
  const double dt = 0.01;
  for (int k = 0; k < 10; ++k) {
    RobotState s{skelarm::test::random_vector(n, rng, -3.0, 3.0),
                 skelarm::test::random_vector(n, rng, -2.0, 2.0)};
    const Eigen::VectorXd tau = skelarm::test::random_vector(n, rng, -3.0, 3.0);
    skelarm::Workspace dyn(arm);
    Eigen::VectorXd ddq(n);
    skelarm::forward_dynamics(arm, dyn, s.q, s.dq, tau, {}, ddq);
    const Eigen::VectorXd dq1 = s.dq + dt * ddq;
    const Eigen::VectorXd q1 = s.q + dt * dq1;
    REQUIRE(skelarm::semi_implicit_euler_step(arm, ws, s, tau, dt, false));
    SKELARM_REQUIRE_NEAR(s.dq, dq1, 0.0, kStepTol);
    SKELARM_REQUIRE_NEAR(s.q, q1, 0.0, kStepTol);
    SKELARM_REQUIRE_NEAR(ws.ddq, ddq, 0.0, kStepTol);
  }
}

TEST_CASE("an external force in the step acts like the extra torque Jᵀ F", "[integrators]") {
  std::mt19937_64 rng(kSeed + 1);
  const int n = 4;
  const ArmModel arm = skelarm::test::random_arm(n, rng);
  skelarm::StepWorkspace ws(arm);
  const RobotState start{skelarm::test::random_vector(n, rng, -3.0, 3.0),
                         skelarm::test::random_vector(n, rng, -2.0, 2.0)};
  const Eigen::VectorXd tau = skelarm::test::random_vector(n, rng, -3.0, 3.0);
  const Eigen::Vector2d f(3.0, -2.0);
  const std::vector<skelarm::PointForce> push{skelarm::endpoint_force(arm, f)};
  skelarm::Kinematics kin(arm);
  skelarm::forward_kinematics(arm, kin, start.q);
  Eigen::Matrix2Xd jac(2, n);
  skelarm::endpoint_jacobian(kin, jac);

  RobotState pushed = start, equivalent = start;
  REQUIRE(skelarm::semi_implicit_euler_step(arm, ws, pushed, tau, 0.01, false, push));
  const Eigen::VectorXd tau_eq = tau + jac.transpose() * f;
  REQUIRE(skelarm::semi_implicit_euler_step(arm, ws, equivalent, tau_eq, 0.01, false));
  SKELARM_REQUIRE_NEAR(pushed.dq, equivalent.dq, 0.0, kEquivalenceTol);
  SKELARM_REQUIRE_NEAR(pushed.q, equivalent.q, 0.0, kEquivalenceTol);
}

TEST_CASE("hard joint stops clamp the angle and zero that joint's velocity", "[integrators]") {
  const ArmModel arm = limited_two_link_arm();
  skelarm::StepWorkspace ws(arm);
  const Eigen::Vector2d tau = Eigen::Vector2d::Zero();
  const double dt = 0.01;

  SECTION("upper limit") {
    RobotState s{Eigen::Vector2d(0.499, 0.0), Eigen::Vector2d(1.0, 0.2)};
    RobotState free = s;
    REQUIRE(skelarm::semi_implicit_euler_step(arm, ws, free, tau, dt, false));
    REQUIRE(free.q[0] > 0.5);  // without stops the joint passes its limit
    REQUIRE(skelarm::semi_implicit_euler_step(arm, ws, s, tau, dt, true));
    // A clamped angle is the limit itself (a copy, not a computation).
    REQUIRE(s.q[0] == 0.5);
    REQUIRE(s.dq[0] == 0.0);
    // The other joint moves as without stops.
    REQUIRE_THAT(s.q[1], WithinAbs(free.q[1], kStepTol));
    REQUIRE_THAT(s.dq[1], WithinAbs(free.dq[1], kStepTol));
  }
  SECTION("lower limit of the second joint") {
    RobotState s{Eigen::Vector2d(0.0, -0.995), Eigen::Vector2d(0.0, -2.0)};
    REQUIRE(skelarm::semi_implicit_euler_step(arm, ws, s, tau, dt, true));
    REQUIRE(s.q[1] == -1.0);
    REQUIRE(s.dq[1] == 0.0);
    REQUIRE(s.dq[0] != 0.0);  // the coupled first joint keeps its (new) velocity
  }
  SECTION("apply_joint_stops counts the clamped joints") {
    RobotState s{Eigen::Vector2d(0.7, -1.5), Eigen::Vector2d(1.0, -1.0)};
    REQUIRE(skelarm::apply_joint_stops(arm, s) == 2);
    REQUIRE(s.q == Eigen::Vector2d(0.5, -1.0));
    REQUIRE(s.dq == Eigen::Vector2d::Zero());
    RobotState inside{Eigen::Vector2d(0.5, 0.3), Eigen::Vector2d(1.0, -1.0)};
    REQUIRE(skelarm::apply_joint_stops(arm, inside) == 0);
    REQUIRE(inside.dq == Eigen::Vector2d(1.0, -1.0));
  }
}

TEST_CASE("a step on a singular mass matrix fails and leaves the state unchanged",
          "[integrators]") {
  std::vector<skelarm::Link> links = skelarm::default_two_link_arm().links();
  links[1].mass = 0.0;
  links[1].inertia = 0.0;
  const ArmModel arm(0.0, links);
  skelarm::StepWorkspace ws(arm);
  RobotState s{Eigen::Vector2d(0.3, 0.2), Eigen::Vector2d(0.1, 0.4)};
  const RobotState before = s;
  REQUIRE_FALSE(
      skelarm::semi_implicit_euler_step(arm, ws, s, Eigen::Vector2d(1.0, 1.0), 0.01, true));
  REQUIRE(s == before);
}

TEST_CASE("simulate_robot validates its input", "[integrators]") {
  const ArmModel arm = skelarm::default_two_link_arm();
  const RobotState start{Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d::Zero()};
  const auto tau = zero_torque(2);
  using skelarm::simulate_robot;
  REQUIRE_THROWS_MATCHES(simulate_robot(arm, start, 0.0, tau), std::invalid_argument,
                         Message("simulate_robot: duration must be > 0, got 0"));
  REQUIRE_THROWS_MATCHES(simulate_robot(arm, start, -1.5, tau), std::invalid_argument,
                         Message("simulate_robot: duration must be > 0, got -1.5"));
  REQUIRE_THROWS_MATCHES(simulate_robot(arm, start, std::nan(""), tau), std::invalid_argument,
                         Message("simulate_robot: duration must be > 0, got nan"));
  REQUIRE_THROWS_MATCHES(simulate_robot(arm, start, 1.0, tau, {.dt = 0.0}), std::invalid_argument,
                         Message("simulate_robot: dt must be > 0, got 0"));
  REQUIRE_THROWS_MATCHES(simulate_robot(arm, start, 1.0, tau, {.dt = -1e-3}), std::invalid_argument,
                         Message("simulate_robot: dt must be > 0, got -0.001"));
  REQUIRE_THROWS_MATCHES(
      simulate_robot(arm, start, 0.004, tau, {.dt = 0.01}), std::invalid_argument,
      Message("simulate_robot: duration / dt must round to at least one step, got duration "
              "0.004 and dt 0.01"));
  REQUIRE_THROWS_MATCHES(
      simulate_robot(arm, {Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero()}, 1.0, tau),
      std::invalid_argument, Message("initial q has 3 values but the arm has 2 joints"));
  REQUIRE_THROWS_MATCHES(
      simulate_robot(arm, {Eigen::Vector2d::Zero(), Eigen::VectorXd()}, 1.0, tau),
      std::invalid_argument, Message("initial dq has 0 values but the arm has 2 joints"));
  REQUIRE_THROWS_MATCHES(simulate_robot(arm, start, 1.0, skelarm::TorqueFunction{}),
                         std::invalid_argument,
                         Message("simulate_robot: no torque callback given"));
  REQUIRE_THROWS_MATCHES(simulate_robot(arm, start, 1.0, zero_torque(1)), std::invalid_argument,
                         Message("torque callback result has 1 values but the arm has 2 joints"));
}

TEST_CASE("simulate_robot throws on a singular mass matrix", "[integrators]") {
  std::vector<skelarm::Link> links = skelarm::default_two_link_arm().links();
  links[1].mass = 0.0;
  links[1].inertia = 0.0;
  const ArmModel arm(0.0, links);
  const RobotState start{Eigen::Vector2d(0.5, 0.25), Eigen::Vector2d::Zero()};
  REQUIRE_THROWS_AS(skelarm::simulate_robot(arm, start, 1.0, zero_torque(2)), std::domain_error);
}

TEST_CASE("simulate_robot samples at 0, dt, …, duration", "[integrators]") {
  const ArmModel arm = skelarm::default_two_link_arm();
  const RobotState start{Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d(0.3, -0.1)};
  SECTION("duration a multiple of dt") {
    const auto out = skelarm::simulate_robot(arm, start, 1.0, zero_torque(2), {.dt = 0.1});
    REQUIRE(out.time.size() == 11);
    REQUIRE(out.q.size() == 11);
    REQUIRE(out.dq.size() == 11);
    for (std::size_t k = 0; k < out.time.size(); ++k)
      REQUIRE_THAT(out.time[k], WithinAbs(0.1 * static_cast<double>(k), kTimeTol));
    REQUIRE(out.time.front() == 0.0);
    REQUIRE(out.time.back() == 1.0);  // duration·steps/steps is exact
    // The first sample is the initial state itself.
    REQUIRE(out.q.front() == start.q);
    REQUIRE(out.dq.front() == start.dq);
  }
  SECTION("round(duration / dt) + 1 samples ending at duration") {
    // 0.93 / 0.1 rounds to 9: ten samples spaced duration / 9.
    const auto out = skelarm::simulate_robot(arm, start, 0.93, zero_torque(2), {.dt = 0.1});
    REQUIRE(out.time.size() == 10);
    REQUIRE(out.time.back() == 0.93);
    for (std::size_t k = 0; k < out.time.size(); ++k)
      REQUIRE_THAT(out.time[k], WithinAbs(0.93 * static_cast<double>(k) / 9.0, kTimeTol));
    // numpy.linspace(0, 0.93, 10) element by element: k·(0.93/9), the last one 0.93.
    REQUIRE(out.time[4] == 4.0 * (0.93 / 9.0));
  }
  SECTION("the 2 ms grid of a scenario") {
    const auto out = skelarm::simulate_robot(arm, start, 2.0, zero_torque(2), {.dt = 0.002});
    REQUIRE(out.time.size() == 1001);
    REQUIRE_THAT(out.time[500], WithinAbs(1.0, kTimeTol));
  }
}

TEST_CASE("simulate_robot follows a constant-acceleration motion exactly", "[integrators]") {
  // One link under constant torque and no gravity: q̈ = τ / (I + m|c|²), q quadratic in t.
  skelarm::Link link;
  link.length = 0.7;
  link.mass = 1.3;
  link.inertia = 0.04;
  link.com = {0.3, 0.05};
  const ArmModel arm(0.1, {link});
  const double tau = 0.8;
  const double acc = tau / (link.inertia + link.mass * link.com.squaredNorm());
  const RobotState start{Eigen::VectorXd::Constant(1, 0.2), Eigen::VectorXd::Constant(1, -0.5)};
  std::vector<double> seen;
  const auto out = skelarm::simulate_robot(arm, start, 2.0,
                                           [&](double t, const RobotState&) -> Eigen::VectorXd {
                                             seen.push_back(t);
                                             return Eigen::VectorXd::Constant(1, tau);
                                           },
                                           {.dt = 0.05});
  for (std::size_t k = 0; k < out.time.size(); ++k) {
    const double t = out.time[k];
    REQUIRE_THAT(out.q[k][0], WithinAbs(0.2 - 0.5 * t + 0.5 * acc * t * t, kPolynomialTol));
    REQUIRE_THAT(out.dq[k][0], WithinAbs(-0.5 + acc * t, kPolynomialTol));
  }
  // The callback is asked at times from 0 on (the last step may end past the last sample).
  REQUIRE_FALSE(seen.empty());
  REQUIRE(*std::min_element(seen.begin(), seen.end()) == 0.0);
}

TEST_CASE("with zero torque simulate_robot conserves energy over 5 s", "[integrators]") {
  std::mt19937_64 rng(kSeed + 2);
  for (int n : {2, 3, 5}) {
    for (const Eigen::Vector2d& g : {Eigen::Vector2d(0.0, 0.0), kGravity}) {
      const ArmModel arm = skelarm::test::random_arm(n, rng).with_gravity(g);
      const RobotState start{skelarm::test::random_vector(n, rng, -1.5, 1.5),
                             skelarm::test::random_vector(n, rng, -2.0, 2.0)};
      const auto out = skelarm::simulate_robot(arm, start, 5.0, zero_torque(n), kTightOptions);
      REQUIRE(out.time.size() == 501);
      const double e0 = total_energy(arm, start.q, start.dq);
      // Relative to |E0|, or to the kinetic energy when the potential happens to cancel it.
      skelarm::Workspace ws(arm);
      const double scale =
          std::max(std::abs(e0), skelarm::kinetic_energy(arm, ws, start.q, start.dq));
      double worst = 0;
      for (std::size_t k = 0; k < out.time.size(); ++k)
        worst = std::max(worst, std::abs(total_energy(arm, out.q[k], out.dq[k]) - e0));
      INFO("n = " << n << ", g = " << g.y() << ", E0 = " << e0 << ", worst drift " << worst);
      REQUIRE(worst <= kEnergyRel * scale);
    }
  }
}
