// Tests of engine/ik.cpp: conformance with the reference implementation's figures, properties
// over random arms, input validation.
#include "engine/model/ik.hpp"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <stdexcept>
#include <string>

#include "engine/model/kinematics.hpp"
#include "ik_stop_cases.hpp"
#include "support/reference_fixture.hpp"

namespace skelarm {
namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::Equals;
using Catch::Matchers::WithinAbs;

// ik.json promises q to 1e-9 where the problem is well conditioned.
constexpr double kConformanceTol = 1e-9;
// Seed perturbation sensitivities at or below this are "insensitive": a 1e-12 change of the seed
// moves the answer by rounding noise only, so another LU must land on the same answer.
constexpr double kInsensitive = 1e-12;
// Recomputing p(q) in the test follows the same operations up to rounding of a few terms.
constexpr double kFkRoundoff = 1e-14;
// Poses whose Jacobian has a singular value below this (m) count as near-singular.
constexpr double kMinSingularValue = 0.05;

// "lm_sugihara[damping=0.01,step_scale=0.5,max_iterations=200]" → method and overrides.
IkOptions options_from_key(const std::string& key) {
  IkOptions options;
  const auto bracket = key.find('[');
  options.method = parse_ik_method(key.substr(0, bracket));
  if (bracket == std::string::npos) return options;
  std::string rest = key.substr(bracket + 1, key.size() - bracket - 2);
  while (!rest.empty()) {
    const auto comma = rest.find(',');
    const std::string item = rest.substr(0, comma);
    rest = comma == std::string::npos ? "" : rest.substr(comma + 1);
    const auto eq = item.find('=');
    const std::string name = item.substr(0, eq);
    const std::string value = item.substr(eq + 1);
    if (name == "damping") {
      options.damping = std::stod(value);
    } else if (name == "step_scale") {
      options.step_scale = std::stod(value);
    } else if (name == "max_iterations") {
      options.max_iterations = std::stoi(value);
    } else if (name == "position_tolerance") {
      options.position_tolerance = std::stod(value);
    } else if (name == "step_tolerance") {
      options.step_tolerance = std::stod(value);
    } else {
      FAIL("unknown IK option in fixture key: " << key);
    }
  }
  return options;
}

bool within_limits(const ArmModel& model, const Eigen::VectorXd& q) {
  return (q.array() >= model.q_min().array()).all() && (q.array() <= model.q_max().array()).all();
}

// Invariants every result satisfies, whatever the method and input.
void check_invariants(const ArmModel& model, const Eigen::Vector2d& target, const IkResult& r,
                      const IkOptions& options) {
  INFO(to_string(r));
  REQUIRE(r.q.size() == model.dof());
  REQUIRE(within_limits(model, r.q));
  SKELARM_REQUIRE_NEAR(r.position, endpoint_position(model, r.q), 0.0, kFkRoundoff);
  SKELARM_REQUIRE_NEAR(r.residual, target - r.position, 0.0, 0.0);
  REQUIRE_THAT(r.residual_norm, WithinAbs(r.residual.norm(), 0.0));
  REQUIRE(r.success == (r.residual_norm <= options.position_tolerance));
  REQUIRE(r.iterations >= 1);
  REQUIRE(r.iterations <= options.max_iterations);
  if (r.status == IkStatus::max_iterations) REQUIRE(r.iterations == options.max_iterations);
  if (r.status == IkStatus::converged) REQUIRE(r.success);
}

// Smallest of the min(2, n) singular values of the endpoint Jacobian (m).
double smallest_singular_value(const ArmModel& model, const Eigen::VectorXd& q) {
  Kinematics kin(model);
  forward_kinematics(model, kin, q);
  Eigen::Matrix2Xd jac(2, model.dof());
  endpoint_jacobian(kin, jac);
  if (model.dof() == 1) return jac.col(0).norm();
  const Eigen::Matrix2d jjt = jac * jac.transpose();
  return std::sqrt(
      std::max(0.0, Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d>(jjt).eigenvalues()[0]));
}

// The methods whose step is well defined on an arm of `dof` joints: nr needs a square J, and the
// plain pseudoinverse needs JJᵀ of rank 2 (a 1-link arm's JJᵀ is rank 1, always singular).
std::vector<IkMethod> methods_for(int dof) {
  std::vector<IkMethod> m{IkMethod::lm_sugihara, IkMethod::lm, IkMethod::sr_inverse};
  if (dof >= 2) m.push_back(IkMethod::pseudoinverse);
  if (dof == 2) m.push_back(IkMethod::nr);
  return m;
}

}  // namespace

TEST_CASE("IK reproduces the reference implementation's results", "[ik][conformance]") {
  const auto fixture = test::load_reference_fixture("ik.json");
  if (!fixture) return;
  int strict = 0, loose = 0;
  for (const auto& robot : fixture->at("robots")) {
    const ArmModel model = test::arm_from_reference_params(robot.at("params"));
    IkSolver solver(model);
    for (const auto& problem : robot.at("problems")) {
      const Eigen::Vector2d target = test::to_vector(problem.at("target"));
      const Eigen::VectorXd q0 = test::to_vector(problem.at("q0"));
      for (const auto& [key, expected] : problem.at("results").items()) {
        INFO(robot.at("name").get<std::string>()
             << ": " << problem.at("note").get<std::string>() << ", " << key);
        // The reference makes one attempt: compare that one (the retry comes after it).
        IkOptions options = options_from_key(key);
        options.retry_at_limits = false;
        const IkResult& r = solver.solve(target, q0, options);
        INFO(to_string(r));
        check_invariants(model, target, r, options);
        // Without sensitivity figures (parameter variants) the case is treated as well posed.
        const bool well_posed = expected.value("sensitivity_dq_final_for_1e-12_seed_perturbation",
                                               0.0) <= kInsensitive &&
                                expected.value("sensitivity_same_status_and_iterations", true);
        if (!well_posed) {
          // Ill-conditioned: another valid answer is acceptable; the invariants above hold.
          ++loose;
          continue;
        }
        ++strict;
        SKELARM_REQUIRE_NEAR(r.q, test::to_vector(expected.at("q")), 0.0, kConformanceTol);
        SKELARM_REQUIRE_NEAR(r.position, test::to_vector(expected.at("position")), 0.0,
                             kConformanceTol);
        SKELARM_REQUIRE_NEAR(r.residual, test::to_vector(expected.at("residual")), 0.0,
                             kConformanceTol);
        REQUIRE_THAT(r.residual_norm,
                     WithinAbs(expected.at("residual_norm").get<double>(), kConformanceTol));
        REQUIRE(std::string(to_string(r.status)) == expected.at("status").get<std::string>());
        REQUIRE(r.iterations == expected.at("iterations").get<int>());
        REQUIRE(r.joint_limits_hit == expected.at("joint_limits_hit").get<bool>());
        REQUIRE(r.success == expected.at("success").get<bool>());
      }
    }
  }
  // The fixture holds 8 problems × 6 variants; only a few are flagged ill-conditioned.
  CHECK(strict >= 40);
  CHECK(loose <= 8);
}

TEST_CASE("IK of a reachable target reproduces it on random arms", "[ik][property]") {
  std::mt19937_64 rng(20240611);
  for (int n = 1; n <= 7; ++n) {
    for (int trial = 0; trial < 20; ++trial) {
      const ArmModel model = test::random_arm(n, rng, /*with_limits=*/true);
      IkSolver solver(model);
      const Eigen::VectorXd lo = model.q_min(), hi = model.q_max();
      // Near a singular pose the damped steps converge only linearly and may not reach 1e-6
      // within 100 iterations, so targets come from well-conditioned poses.
      Eigen::VectorXd q_true(n);
      do {
        for (int i = 0; i < n; ++i)
          q_true[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
      } while (smallest_singular_value(model, q_true) < kMinSingularValue);
      const Eigen::Vector2d target = endpoint_position(model, q_true);
      // A seed near the solution, as in warm-started tracking: every method must get there.
      const Eigen::VectorXd near_seed =
          (q_true + test::random_vector(n, rng, -0.2, 0.2)).cwiseMax(lo).cwiseMin(hi);
      for (IkMethod method : methods_for(n)) {
        INFO("n = " << n << ", trial " << trial << ", " << to_string(method) << ", "
                    << to_string(model));
        IkOptions options;
        options.method = method;
        const IkResult& r = solver.solve(target, near_seed, options);
        check_invariants(model, target, r, options);
        INFO("q* = " << q_true.transpose() << ", seed = " << near_seed.transpose() << ": "
                     << to_string(r));
        REQUIRE(r.success);
        SKELARM_REQUIRE_NEAR(endpoint_position(model, r.q), target, 0.0,
                             options.position_tolerance);
      }
    }
  }
}

TEST_CASE("IK from a far seed mostly converges with the default method", "[ik][property]") {
  // From an arbitrary seed the clipped iteration can end in a local minimum at a joint limit, so
  // this is a rate, not a guarantee; the rate of the seeded sample is well above the bound.
  constexpr double kMinSuccessRate = 0.8;
  std::mt19937_64 rng(7);
  int tried = 0, succeeded = 0;
  for (int n = 1; n <= 7; ++n) {
    for (int trial = 0; trial < 30; ++trial) {
      const ArmModel model = test::random_arm(n, rng, /*with_limits=*/true);
      const Eigen::VectorXd lo = model.q_min(), hi = model.q_max();
      Eigen::VectorXd q_true(n), seed(n);
      for (int i = 0; i < n; ++i) {
        q_true[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
        seed[i] = std::uniform_real_distribution<double>(lo[i], hi[i])(rng);
      }
      const Eigen::Vector2d target = endpoint_position(model, q_true);
      const IkOptions options;
      const IkResult r = solve_ik(model, target, seed, options);
      INFO("n = " << n << ", trial " << trial);
      check_invariants(model, target, r, options);
      ++tried;
      succeeded += r.success ? 1 : 0;
    }
  }
  INFO(succeeded << " of " << tried << " solves succeeded");
  CHECK(static_cast<double>(succeeded) / tried >= kMinSuccessRate);
}

TEST_CASE("IK results stay within the joint limits", "[ik][property]") {
  std::mt19937_64 rng(99);
  for (int n = 1; n <= 7; ++n) {
    const ArmModel model = test::random_arm(n, rng, /*with_limits=*/true);
    IkSolver solver(model);
    for (int trial = 0; trial < 10; ++trial) {
      // Seeds beyond the limits and targets anywhere, including out of reach.
      const Eigen::VectorXd seed = test::random_vector(n, rng, -4.0, 4.0);
      const double r = 1.5 * (model.reach() + model.base_length());
      const Eigen::Vector2d target = test::random_vector(2, rng, -r, r);
      for (IkMethod method : methods_for(n)) {
        IkOptions options;
        options.method = method;
        INFO("n = " << n << ", trial " << trial << ", " << to_string(method));
        check_invariants(model, target, solver.solve(target, seed, options), options);
      }
    }
  }
}

TEST_CASE("IkSolver reuse and aliasing give the same answer as a fresh solve", "[ik]") {
  const ArmModel model = default_two_link_arm();
  const Eigen::Vector2d target(0.55, 1.21);
  const Eigen::Vector2d q0(0.6003932626860493, 1.0000736613927508);
  const IkResult fresh = solve_ik(model, target, q0);
  IkSolver solver(model);
  solver.solve(Eigen::Vector2d(-1.0, 0.3), Eigen::Vector2d(2.0, -1.0));
  const IkResult& again = solver.solve(target, q0);
  REQUIRE(again.q == fresh.q);
  REQUIRE(again.iterations == fresh.iterations);
  REQUIRE(again.status == fresh.status);
  // Warm start from the previous answer, read from the result being overwritten.
  const Eigen::VectorXd before = again.q;
  const IkResult& warm = solver.solve(target, solver.result().q);
  REQUIRE(warm.status == IkStatus::converged);
  REQUIRE(warm.iterations == 1);
  REQUIRE(warm.q == before);
}

TEST_CASE("IK stops as singular on an exactly singular Newton step", "[ik]") {
  const ArmModel model = default_two_link_arm();
  IkOptions options;
  options.method = IkMethod::nr;
  const IkResult r = solve_ik(model, Eigen::Vector2d(1.0, 0.5), Eigen::Vector2d::Zero(), options);
  REQUIRE(r.status == IkStatus::singular);
  REQUIRE(r.iterations == 1);
  REQUIRE(r.q == Eigen::Vector2d::Zero());
  REQUIRE_FALSE(r.success);
}

TEST_CASE("IK method names round-trip and unknown names are rejected", "[ik]") {
  for (IkMethod m : {IkMethod::lm_sugihara, IkMethod::lm, IkMethod::sr_inverse,
                     IkMethod::pseudoinverse, IkMethod::nr})
    REQUIRE(parse_ik_method(to_string(m)) == m);
  REQUIRE_THROWS_WITH(
      parse_ik_method("foo"),
      Equals("unknown IK method 'foo' (expected one of lm_sugihara, lm, sr_inverse, "
             "pseudoinverse, nr)"));
  REQUIRE_THROWS_AS(parse_ik_method(""), std::invalid_argument);
  REQUIRE_THROWS_AS(parse_ik_method("LM"), std::invalid_argument);
  REQUIRE(std::string(to_string(IkStatus::max_iterations)) == "max_iterations");
  REQUIRE(std::string(to_string(IkStatus::singular)) == "singular");
  REQUIRE(std::string(to_string(IkSeed::mirrored_elbow)) == "mirrored_elbow");
}

TEST_CASE("IK rejects bad input with a message naming it", "[ik][validation]") {
  const ArmModel model = default_two_link_arm();
  const Eigen::Vector2d target(0.5, 0.5);
  const Eigen::Vector2d q0(0.1, 0.2);
  IkSolver solver(model);

  REQUIRE_THROWS_WITH(solver.solve(target, Eigen::Vector3d(0, 0, 0)),
                      Equals("q0 has 3 values but the arm has 2 joints"));
  REQUIRE_THROWS_WITH(solver.solve(target, Eigen::Vector2d(0.0, std::nan(""))),
                      Equals("IK: q0 must be finite"));
  REQUIRE_THROWS_WITH(solver.solve(Eigen::Vector2d(INFINITY, 0.0), q0),
                      Contains("IK: target must be finite, got (inf, 0)"));

  IkOptions o;
  o.max_iterations = 0;
  REQUIRE_THROWS_WITH(solver.solve(target, q0, o),
                      Equals("IkOptions.max_iterations must be >= 1, got 0"));
  o = {};
  o.position_tolerance = -1e-3;
  REQUIRE_THROWS_WITH(solver.solve(target, q0, o),
                      Equals("IkOptions.position_tolerance must be >= 0, got -0.001"));
  o = {};
  o.step_tolerance = std::nan("");
  REQUIRE_THROWS_WITH(solver.solve(target, q0, o),
                      Equals("IkOptions.step_tolerance must be >= 0, got nan"));
  o = {};
  o.damping = -0.5;
  REQUIRE_THROWS_WITH(solver.solve(target, q0, o),
                      Equals("IkOptions.damping must be >= 0, got -0.5"));
  o = {};
  o.step_scale = 0.0;
  REQUIRE_THROWS_WITH(solver.solve(target, q0, o),
                      Equals("IkOptions.step_scale must be finite and > 0, got 0"));

  std::mt19937_64 rng(3);
  const ArmModel three = test::random_arm(3, rng);
  o = {};
  o.method = IkMethod::nr;
  REQUIRE_THROWS_WITH(
      solve_ik(three, target, Eigen::Vector3d(0.1, 0.2, 0.3), o),
      Equals("IK method nr needs a square Jacobian (2 joints) but the arm has 3 joints"));
}

TEST_CASE("IK retries from the alternative seeds when it fails at a joint limit", "[ik][retry]") {
  const std::vector<test::IkStopCase> cases = test::ik_stop_cases();
  int first_successes = 0, successes = 0, retried = 0;
  for (std::size_t c = 0; c < cases.size(); ++c) {
    const test::IkStopCase& k = cases[c];
    INFO("case " << c << ": " << to_string(k.arm) << ", q_start = " << k.q_start.transpose()
                 << ", target = " << k.target.transpose());
    IkSolver solver(k.arm);
    IkOptions single;
    single.retry_at_limits = false;
    const IkResult first = solver.solve(k.target, k.q_start, single);
    const IkResult& r = solver.solve(k.target, k.q_start, IkOptions{});
    INFO("first attempt " << to_string(first) << "; with retries " << to_string(r));
    check_invariants(k.arm, k.target, r, IkOptions{});
    first_successes += first.success ? 1 : 0;
    successes += r.success ? 1 : 0;
    if (first.success || !first.joint_limits_hit) {
      // No retry: the result is the first attempt's, bit for bit.
      REQUIRE(r.attempts == 1);
      REQUIRE(r.seed == IkSeed::start);
      REQUIRE(r.q == first.q);
      REQUIRE(r.iterations == first.iterations);
      REQUIRE(r.status == first.status);
    } else {
      ++retried;
      REQUIRE(r.attempts >= 2);
      REQUIRE(r.attempts <= 4);
      REQUIRE(r.seed != IkSeed::start);
    }
  }
  INFO(first_successes << " of " << cases.size() << " at the first attempt, " << successes
                       << " with retries");
  // The cases exercise the retry (the first attempt alone gives up at a stop on some) …
  CHECK(first_successes < static_cast<int>(cases.size()));
  CHECK(retried == static_cast<int>(cases.size()) - first_successes);
  // … and with it every target is reached.
  REQUIRE(successes == static_cast<int>(cases.size()));
}

TEST_CASE("IK retry seeds: wrapped pinned joint, mirrored elbow, mid-range", "[ik][retry]") {
  // The first attempt stops with a joint pinned at a limit; the seed that then succeeds depends
  // on what the stop allows: a ±180° joint wraps to the other end of its range, a narrower one
  // does not (the wrapped seed is skipped and not counted).
  const ArmModel full(0.0, {Link{.length = 1.0}, Link{.length = 0.8}});
  const ArmModel narrow(0.0, {Link{.length = 1.0, .q_min = -2.5, .q_max = 2.5},
                              Link{.length = 0.8, .q_min = -2.5, .q_max = 2.5}});
  struct Case {
    const ArmModel* arm;
    Eigen::Vector2d q0, target;
    IkSeed seed;
    int attempts;
  };
  const Case cases[] = {
      {&full, {-3.0, -3.0}, {-1.0, -1.0}, IkSeed::wrapped, 2},
      {&full, {-3.0, -3.0}, {-1.0, -0.5}, IkSeed::mirrored_elbow, 3},
      {&narrow, {-3.0, 0.5}, {-1.0, 0.5}, IkSeed::mid_range, 3},
  };
  for (const Case& c : cases) {
    INFO("q0 = " << c.q0.transpose() << ", target = " << c.target.transpose());
    IkSolver solver(*c.arm);
    IkOptions single;
    single.retry_at_limits = false;
    const IkResult first = solver.solve(c.target, c.q0, single);
    INFO("first attempt " << to_string(first));
    REQUIRE_FALSE(first.success);
    REQUIRE(first.joint_limits_hit);
    REQUIRE(first.attempts == 1);
    const IkResult& r = solver.solve(c.target, c.q0);
    INFO("with retries " << to_string(r));
    check_invariants(*c.arm, c.target, r, IkOptions{});
    REQUIRE(r.success);
    REQUIRE(r.seed == c.seed);
    REQUIRE(r.attempts == c.attempts);
  }
}

TEST_CASE("IK retry returns the best failed attempt for an unreachable target", "[ik][retry]") {
  // Out of reach: every attempt fails; the result is the smallest residual and counts them.
  std::mt19937_64 rng(5);
  const ArmModel arm = test::random_arm(3, rng, /*with_limits=*/true);
  const Eigen::Vector2d target(3.0 * arm.reach(), 0.5);
  IkSolver solver(arm);
  IkOptions single;
  single.retry_at_limits = false;
  const IkResult first = solver.solve(target, Eigen::Vector3d(0.2, -0.3, 0.1), single);
  const IkResult& r = solver.solve(target, Eigen::Vector3d(0.2, -0.3, 0.1));
  INFO(to_string(first) << " / " << to_string(r));
  check_invariants(arm, target, r, IkOptions{});
  REQUIRE_FALSE(r.success);
  REQUIRE(r.residual_norm <= first.residual_norm);
  if (first.joint_limits_hit) REQUIRE(r.attempts >= 2);
}

}  // namespace skelarm
