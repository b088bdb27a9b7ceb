// MPC: exact derivatives of the rollout cost and constraints, solver behaviour and fallbacks.
#include "engine/control/mpc.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "engine/plan/trajectory.hpp"
#include "engine/sim/simulate.hpp"
#include "support/fixed_reference.hpp"
#include "support/reference_fixture.hpp"

using namespace skelarm;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// Central differences with step h have truncation error O(h²·f''') and round-off O(ε f / h);
// h = 1e-6 balances them at ~1e-9 relative for these O(1) quantities.
constexpr double kFdStep = 1e-6;
constexpr double kFdRelTol = 1e-6;
constexpr double kFdAbsTol = 1e-7;
// The rollout cost reaches 1e3..1e5 in the gradient test; a larger step keeps round-off small.
constexpr double kCostFdStep = 1e-4;
constexpr double kEps = std::numeric_limits<double>::epsilon();
// NLopt's NLOPT_FORCED_STOP, as the mpc_status channel records it.
constexpr int kNloptForcedStop = -5;

using ConstantReference = test::FixedJointReference;

// Task reference at a fixed point.
class FixedPoint final : public TaskReference {
 public:
  explicit FixedPoint(Eigen::Vector2d p) : p_(p) {}
  TaskSample sample(double) const override { return {p_, {0, 0}, {0, 0}}; }

 private:
  Eigen::Vector2d p_;
};

}  // namespace

TEST_CASE("MPC cost gradient is exact (adjoint vs central differences)", "[mpc][gradient]") {
  std::mt19937_64 rng(11);
  for (int n : {1, 2, 4, 7}) {
    for (int variant = 0; variant < 3; ++variant) {
      const ArmModel arm =
          test::random_arm(n, rng, true).with_gravity({0, variant == 2 ? -9.81 : 0});
      MpcOptions o = default_mpc_options(n, 0.02);
      o.horizon = 5;
      o.limit_weight = variant == 2 ? 100.0 : 0.0;
      o.endpoint_weight = variant >= 1 ? 30.0 : 0.0;
      MpcProblem problem(arm, o);
      // Start near a limit with a velocity that drives through it so the penalty is exercised.
      RobotState s{arm.q_max() - Eigen::VectorXd::Constant(n, 0.01),
                   Eigen::VectorXd::Constant(n, 2.0)};
      const Eigen::MatrixXd qr = Eigen::MatrixXd::Random(n, o.horizon + 1) * 0.5;
      const Eigen::MatrixXd dqr = Eigen::MatrixXd::Random(n, o.horizon + 1);
      const Eigen::Matrix2Xd pr = Eigen::Matrix2Xd::Random(2, o.horizon + 1);
      problem.set_problem(s, qr, dqr, pr);
      const int nu = n * o.horizon;
      std::vector<double> u(static_cast<std::size_t>(nu)), g(u.size());
      for (double& x : u)
        x = std::uniform_real_distribution<double>(-2, 2)(rng);
      const double J = problem.cost(u.data(), g.data());
      REQUIRE(std::isfinite(J));
      for (int j = 0; j < nu; ++j) {
        std::vector<double> up = u, um = u;
        up[static_cast<std::size_t>(j)] += kCostFdStep;
        um[static_cast<std::size_t>(j)] -= kCostFdStep;
        const double fd = (problem.cost(up.data(), nullptr) - problem.cost(um.data(), nullptr)) /
                          (2 * kCostFdStep);
        // Round-off of the difference quotient is ~eps*|J|/h; the h^2 truncation is far below.
        const double tol =
            kFdRelTol * std::abs(fd) + 100 * kEps * std::max(1.0, std::abs(J)) / kCostFdStep;
        INFO("links " << n << ", variant " << variant << ", variable " << j);
        REQUIRE_THAT(g[static_cast<std::size_t>(j)], WithinAbs(fd, tol));
      }
    }
  }
}

TEST_CASE("MPC limit constraint gradient matches central differences", "[mpc][gradient]") {
  std::mt19937_64 rng(5);
  const int n = 3;
  const ArmModel arm = test::random_arm(n, rng, true);
  MpcOptions o = default_mpc_options(n, 0.05);
  o.horizon = 4;
  o.hard_limits = true;
  MpcProblem problem(arm, o);
  RobotState s{Eigen::VectorXd::Zero(n), Eigen::VectorXd::Constant(n, 1.0)};
  problem.set_problem(s, Eigen::MatrixXd::Zero(n, 5), Eigen::MatrixXd::Zero(n, 5),
                      Eigen::Matrix2Xd::Zero(2, 5));
  const int nu = n * o.horizon, m = 2 * nu;
  std::vector<double> u(static_cast<std::size_t>(nu)), c(static_cast<std::size_t>(m)),
      grad(static_cast<std::size_t>(m * nu)), cp(c.size()), cm(c.size());
  for (double& x : u)
    x = std::uniform_real_distribution<double>(-1, 1)(rng);
  problem.limit_constraints(u.data(), c.data(), grad.data());
  for (int j = 0; j < nu; ++j) {
    std::vector<double> up = u, um = u;
    up[static_cast<std::size_t>(j)] += kFdStep;
    um[static_cast<std::size_t>(j)] -= kFdStep;
    problem.limit_constraints(up.data(), cp.data(), nullptr);
    problem.limit_constraints(um.data(), cm.data(), nullptr);
    for (int i = 0; i < m; ++i) {
      const double fd =
          (cp[static_cast<std::size_t>(i)] - cm[static_cast<std::size_t>(i)]) / (2 * kFdStep);
      INFO("constraint " << i << ", variable " << j);
      REQUIRE_THAT(grad[static_cast<std::size_t>(i * nu + j)], WithinAbs(fd, kFdAbsTol));
    }
  }
}

TEST_CASE("MPC respects the torque bound and still tracks", "[mpc]") {
  const ArmModel arm = default_two_link_arm();
  const Eigen::VectorXd q0 = Eigen::Vector2d(0.6, 1.0);
  const Eigen::VectorXd target = Eigen::Vector2d(0.9, 0.6);
  auto ref = std::make_shared<ConstantReference>(target, Eigen::Vector2d::Zero());
  MpcOptions o = default_mpc_options(2, 0.02);
  constexpr double kTauMax = 0.5;  // well below what an unconstrained step change would ask for
  o.tau_max = Eigen::Vector2d::Constant(kTauMax);
  JointSpaceMPC mpc(arm, ref, o);
  ControlledOptions so;
  so.duration = 3.0;
  so.dt = 0.02;
  const ControlledRun run = simulate_controlled(arm, {q0, Eigen::Vector2d::Zero()}, mpc, so);
  REQUIRE(run.status == RunStatus::ok);
  const int tau = run.log.index("tau");
  double peak = 0;
  bool saturated = false;
  for (std::size_t k = 0; k < run.log.frames(); ++k) {
    peak = std::max(peak, run.log.at(tau, k).cwiseAbs().maxCoeff());
    saturated = saturated || run.log.at(tau, k).cwiseAbs().maxCoeff() > kTauMax - 1e-9;
  }
  CHECK(peak <= kTauMax);
  CHECK(saturated);  // the bound was active, so this test exercises it
  const int q = run.log.index("q");
  const Eigen::VectorXd q_final = run.log.at(q, run.log.frames() - 1);
  CHECK((q_final - target).norm() < 0.02);
  CHECK(mpc.fallbacks() == 0);
}

TEST_CASE("MPC falls back to the shifted solution when the cost is not finite", "[mpc]") {
  const ArmModel arm = default_two_link_arm();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  auto ref =
      std::make_shared<ConstantReference>(Eigen::Vector2d(nan, 0.0), Eigen::Vector2d::Zero());
  JointSpaceMPC mpc(arm, ref, default_mpc_options(2, 0.05));
  ControlledOptions so;
  so.duration = 0.5;
  so.dt = 0.05;
  const ControlledRun run =
      simulate_controlled(arm, {Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d::Zero()}, mpc, so);
  CHECK(run.status == RunStatus::ok);
  CHECK(mpc.fallbacks() == mpc.solves());
  CHECK(mpc.solves() == 11);
  const int fb = run.log.index("mpc_fallback");
  CHECK(run.log.at(fb, 3)[0] == 1.0);
  // The cause is kept: NLopt was stopped because the cost was not finite.
  CHECK(mpc.last_solve().status == MpcStatus::forced_stop);
  CHECK(mpc.last_solve().failure == "the rollout cost is not finite");
  CHECK_FALSE(is_usable(mpc.last_solve().status));
  const int status = run.log.index("mpc_status");
  CHECK(run.log.at(status, 3)[0] == static_cast<double>(kNloptForcedStop));
}

TEST_CASE("MPC statuses are NLopt's codes with names and messages", "[mpc][status]") {
  CHECK(std::string(to_string(MpcStatus::ftol_reached)) == "ftol_reached");
  CHECK(std::string(to_string(MpcStatus::roundoff_limited)) == "roundoff_limited");
  CHECK(std::string(describe(MpcStatus::forced_stop)) ==
        "the cost or constraints failed; the shifted previous solution is applied");
  CHECK(is_usable(MpcStatus::maxeval_reached));
  CHECK(is_usable(MpcStatus::roundoff_limited));
  CHECK_FALSE(is_usable(MpcStatus::failure));
  CHECK_FALSE(is_usable(MpcStatus::not_solved));
  // A normal solve ends usable, with no failure message, and records its code.
  const ArmModel arm = default_two_link_arm();
  auto ref =
      std::make_shared<ConstantReference>(Eigen::Vector2d(0.9, 0.6), Eigen::Vector2d::Zero());
  JointSpaceMPC mpc(arm, ref, default_mpc_options(2, 0.05));
  CHECK(mpc.last_solve().status == MpcStatus::not_solved);
  const RobotState start{Eigen::Vector2d(0.6, 1.0), Eigen::Vector2d::Zero()};
  mpc.reset(0.0, start);
  mpc.update(0.0, start);
  CHECK(is_usable(mpc.last_solve().status));
  CHECK(mpc.last_solve().failure.empty());
  CHECK(mpc.last_solve().evaluations > 0);
}

TEST_CASE("MPC endpoint weight needs a task reference", "[mpc]") {
  const ArmModel arm = default_two_link_arm();
  auto ref = std::make_shared<ConstantReference>(Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero());
  MpcOptions o = default_mpc_options(2, 0.05);
  o.endpoint_weight = 1.0;
  CHECK_THROWS_WITH(JointSpaceMPC(arm, ref, o),
                    "mpc: endpoint_weight > 0 needs a task-space reference");
  CHECK_NOTHROW(JointSpaceMPC(arm, ref, o, std::make_shared<FixedPoint>(Eigen::Vector2d(1, 1))));
  o.horizon = 0;
  CHECK_THROWS_WITH(JointSpaceMPC(arm, ref, o), "mpc: horizon must be >= 1, got 0");
}

namespace {

std::shared_ptr<SampledJointReference> reach_reference(const skelarm::test::FixtureJson& jr) {
  return std::make_shared<SampledJointReference>(
      jr["times"].get<std::vector<double>>(), test::to_matrix(jr["q"]), test::to_matrix(jr["dq"]),
      test::to_matrix(jr["ddq"]));
}

double mpc_reach_final_error(const skelarm::test::FixtureJson& run, double dt, int* fallbacks) {
  const ArmModel arm = default_two_link_arm();
  auto reference = reach_reference(run["joint_reference"]);
  MpcOptions o = default_mpc_options(2, dt);  // horizon 6, max_iter 20: the scenario defaults
  JointSpaceMPC mpc(arm, reference, o);
  ControlledOptions so;
  so.duration = 2.0;
  so.dt = dt;
  const RobotState start{test::to_vector(run["resolved"]["initial_q"]), Eigen::Vector2d::Zero()};
  const ControlledRun r = simulate_controlled(arm, start, mpc, so);
  REQUIRE(r.status == RunStatus::ok);
  *fallbacks = mpc.fallbacks();
  const Eigen::Vector2d tip = r.log.at(r.log.index("tip"), r.log.frames() - 1);
  return (tip - Eigen::Vector2d(0.55, 1.21)).norm();
}

}  // namespace

TEST_CASE("MPC reach is no worse than the reference implementation", "[mpc][acceptance]") {
  const auto ref = test::load_reference_fixture("scenarios.json");
  if (!ref) return;
  const skelarm::test::FixtureJson& run = (*ref)["runs"][0];
  int fallbacks = -1;
  // The reference's L-BFGS-B MPC reached 2.01 mm at dt = 0.05 (scenarios.json run 1) and
  // 0.90 mm at dt = 0.002 (issue figure).
  const double coarse = mpc_reach_final_error(run, 0.05, &fallbacks);
  CHECK(fallbacks == 0);
  CHECK(coarse <= (*ref)["runs"][1]["final_endpoint_error"].get<double>());
  const double fine = mpc_reach_final_error(run, 0.002, &fallbacks);
  CHECK(fallbacks == 0);
  CHECK(fine <= 0.90e-3);
  WARN("MPC reach final endpoint error: " << coarse * 1e3 << " mm at dt 0.05, " << fine * 1e3
                                          << " mm at dt 0.002");
}

TEST_CASE("hard_limits keeps the arm off a stop that the soft penalty hits", "[mpc][limits]") {
  // Joint 2 may not exceed 60°; the reference asks for 100°.
  constexpr double kDeg = M_PI / 180.0;
  std::vector<Link> links = default_two_link_arm().links();
  links[1].q_min = -90 * kDeg;
  links[1].q_max = 60 * kDeg;
  const ArmModel arm(0.0, links);
  const Eigen::VectorXd q0 = Eigen::Vector2d(30 * kDeg, 20 * kDeg);
  const Eigen::VectorXd q1 = Eigen::Vector2d(10 * kDeg, 100 * kDeg);
  auto reference =
      std::make_shared<PointToPointJointReference>(q0, q1, 1.0, Schedule::minimum_jerk);
  ControlledOptions so;
  so.duration = 1.5;
  so.dt = 0.01;
  MpcOptions o = default_mpc_options(2, so.dt);
  o.limit_weight = 100.0;

  JointSpaceMPC soft(arm, reference, o);
  const ControlledRun pinned = simulate_controlled(arm, {q0, Eigen::Vector2d::Zero()}, soft, so);
  REQUIRE(pinned.status == RunStatus::ok);
  CHECK(pinned.limit_contacts > 10);  // pressed against the stop for many steps
  const int q = pinned.log.index("q");
  CHECK(pinned.log.at(q, pinned.log.frames() - 1)[1] == links[1].q_max);

  o.hard_limits = true;
  JointSpaceMPC hard(arm, reference, o);
  const ControlledRun held = simulate_controlled(arm, {q0, Eigen::Vector2d::Zero()}, hard, so);
  REQUIRE(held.status == RunStatus::ok);
  CHECK(held.limit_contacts == 0);
  CHECK(hard.infeasible_solves() == 0);
  CHECK(hard.fallbacks() == 0);
  const int viol = held.log.index("mpc_max_violation");
  double worst_violation = 0, highest = -1e9;
  for (std::size_t k = 0; k < held.log.frames(); ++k) {
    worst_violation = std::max(worst_violation, held.log.at(viol, k)[0]);
    highest = std::max(highest, held.log.at(q, k)[1]);
  }
  CHECK(worst_violation <= 1e-6);
  CHECK(highest < links[1].q_max);
  CHECK(highest > links[1].q_max - 0.01);  // it does go as far as it may
}

namespace {

// A problem like the gradient test's: random arm (gravity, limit and endpoint terms by variant)
// near a limit, random references, random torques in u.
MpcProblem random_problem(int n, int variant, std::mt19937_64& rng, std::vector<double>& u) {
  const ArmModel arm = test::random_arm(n, rng, true).with_gravity({0, variant == 2 ? -9.81 : 0});
  MpcOptions o = default_mpc_options(n, 0.02);
  o.horizon = 5;
  o.limit_weight = variant == 2 ? 100.0 : 0.0;
  o.endpoint_weight = variant >= 1 ? 30.0 : 0.0;
  MpcProblem problem(arm, o);
  const RobotState s{arm.q_max() - Eigen::VectorXd::Constant(n, 0.01),
                     Eigen::VectorXd::Constant(n, 2.0)};
  problem.set_problem(s, Eigen::MatrixXd::Random(n, o.horizon + 1) * 0.5,
                      Eigen::MatrixXd::Random(n, o.horizon + 1),
                      Eigen::Matrix2Xd::Random(2, o.horizon + 1));
  u.resize(static_cast<std::size_t>(n * o.horizon));
  for (double& x : u)
    x = std::uniform_real_distribution<double>(-2, 2)(rng);
  return problem;
}

double dot(const std::vector<double>& a, const std::vector<double>& b) {
  double s = 0;
  for (std::size_t i = 0; i < a.size(); ++i)
    s += a[i] * b[i];
  return s;
}

}  // namespace

TEST_CASE("Gauss-Newton step descends along the adjoint gradient as its model predicts",
          "[mpc][gauss_newton]") {
  // At the minimiser δ of the model J + gᵀδ + ½δᵀHδ, gᵀδ = −δᵀHδ = −2·(predicted decrease):
  // true only if the Riccati recursion's gradient is the adjoint's and δ is the model's minimiser.
  std::mt19937_64 rng(23);
  for (int n : {1, 2, 4, 7}) {
    for (int variant = 0; variant < 3; ++variant) {
      std::vector<double> u;
      MpcProblem problem = random_problem(n, variant, rng, u);
      std::vector<double> grad(u.size()), step(u.size());
      REQUIRE(std::isfinite(problem.cost(u.data(), grad.data())));
      double predicted = -1;
      REQUIRE(problem.gauss_newton_step(u.data(), step.data(), &predicted));
      INFO("links " << n << ", variant " << variant);
      CHECK(predicted > 0);
      CHECK_THAT(dot(grad, step), WithinRel(-2.0 * predicted, 1e-8));
    }
  }
}

TEST_CASE("Gauss-Newton step on linear dynamics lands on the minimiser", "[mpc][gauss_newton]") {
  // One link without gravity: H is constant and the bias zero, so the rollout is linear in τ and
  // the cost exactly quadratic; one step reaches its minimiser, where the gradient vanishes.
  std::mt19937_64 rng(3);
  const ArmModel arm = test::random_arm(1, rng, false);
  MpcOptions o = default_mpc_options(1, 0.02);
  o.horizon = 8;
  MpcProblem problem(arm, o);
  problem.set_problem({Eigen::VectorXd::Constant(1, 0.3), Eigen::VectorXd::Constant(1, -1.0)},
                      Eigen::MatrixXd::Random(1, 9), Eigen::MatrixXd::Random(1, 9), {});
  std::vector<double> u(8, 0.5), grad(8), step(8);
  problem.cost(u.data(), grad.data());
  const double initial_gradient = std::sqrt(dot(grad, grad));
  double predicted = 0;
  REQUIRE(problem.gauss_newton_step(u.data(), step.data(), &predicted));
  for (std::size_t j = 0; j < u.size(); ++j)
    u[j] += step[j];
  problem.cost(u.data(), grad.data());
  CHECK(std::sqrt(dot(grad, grad)) < 1e-9 * initial_gradient);
}

TEST_CASE("Gauss-Newton solve converges to a stationary point", "[mpc][gauss_newton]") {
  std::mt19937_64 rng(31);
  for (int n : {2, 4}) {
    for (int variant = 0; variant < 3; ++variant) {
      std::vector<double> u;
      MpcProblem problem = random_problem(n, variant, rng, u);
      std::vector<double> grad(u.size()), step(u.size()), trial(u.size());
      const double initial_cost = problem.cost(u.data(), grad.data());
      const double initial_gradient = std::sqrt(dot(grad, grad));
      const GaussNewtonOutcome out = solve_gauss_newton(problem, u, {}, {}, 60, step, trial);
      INFO("links " << n << ", variant " << variant << ", " << out.evaluations << " evaluations");
      REQUIRE(out.usable);
      CHECK(out.status == MpcStatus::ftol_reached);
      const double cost = problem.cost(u.data(), grad.data());
      CHECK(cost < initial_cost);
      CHECK(std::sqrt(dot(grad, grad)) < 1e-4 * initial_gradient);
    }
  }
}

TEST_CASE("Gauss-Newton solve gives up when a step leaves the torque bounds",
          "[mpc][gauss_newton]") {
  std::mt19937_64 rng(31);
  std::vector<double> u;
  MpcProblem problem = random_problem(2, 0, rng, u);
  std::fill(u.begin(), u.end(), 0.0);
  const std::vector<double> lower(u.size(), -1e-3), upper(u.size(), 1e-3);
  std::vector<double> step(u.size()), trial(u.size());
  const GaussNewtonOutcome out = solve_gauss_newton(problem, u, lower, upper, 60, step, trial);
  CHECK_FALSE(out.usable);
  CHECK(std::all_of(u.begin(), u.end(), [](double x) { return x == 0.0; }));
}

TEST_CASE("MPC reach converges in two or three evaluations per solve, repeatably",
          "[mpc][gauss_newton]") {
  const ArmModel arm = default_two_link_arm();
  const RobotState start{Eigen::Vector2d(0.6, 1.0), Eigen::Vector2d::Zero()};
  auto reference = std::make_shared<PointToPointJointReference>(start.q, Eigen::Vector2d(0.2, 1.4),
                                                                1.0, Schedule::minimum_jerk);
  ControlledOptions so;
  so.duration = 1.0;
  so.dt = 0.002;
  const MpcOptions o = default_mpc_options(2, so.dt);
  JointSpaceMPC first(arm, reference, o), second(arm, reference, o);
  const ControlledRun a = simulate_controlled(arm, start, first, so);
  const ControlledRun b = simulate_controlled(arm, start, second, so);
  REQUIRE(a.status == RunStatus::ok);
  const int evaluations = a.log.index("mpc_evaluations");
  const int status = a.log.index("mpc_status");
  const int q = a.log.index("q"), tau = a.log.index("tau");
  for (std::size_t k = 0; k < a.log.frames(); ++k) {
    INFO("frame " << k);
    REQUIRE(a.log.at(evaluations, k)[0] <= 3.0);
    REQUIRE(a.log.at(status, k)[0] == static_cast<double>(MpcStatus::ftol_reached));
    REQUIRE(a.log.at(q, k) == b.log.at(q, k));
    REQUIRE(a.log.at(tau, k) == b.log.at(tau, k));
  }
  CHECK(first.fallbacks() == 0);
}
