// Tests of `skelarm ik` by running the built binary: output fields, conformance with the
// reference ik.json, the default seed, options, the retry after a joint limit, and bad input.

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <numbers>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "engine/io/robot_file.hpp"
#include "engine/model/kinematics.hpp"
#include "test_support.hpp"

namespace {

using nlohmann::json;
using skelarm::test::run_skelarm;

// reference/README.md: IK q agrees to 1e-9 where the problem is well conditioned.
constexpr double kIkQAbs = 1e-9;
// p(q) recomputed here vs the solver's: same arithmetic up to evaluation order.
constexpr double kPositionAbs = 1e-15;

const std::string kTwoLinkRobot = R"([skeleton]
[[skeleton.link]]
length = 1.0
mass = 1.0
inertia = 0.1
com = [0.5, 0.0]
q0 = 30

[[skeleton.link]]
length = 0.8
mass = 0.8
inertia = 0.05
com = [0.4, 0.0]
q0 = 60
)";

std::string join(const json& values) {
  std::string out;
  for (const json& v : values) {
    if (!out.empty()) out += ',';
    out += v.dump();
  }
  return out;
}

}  // namespace

TEST_CASE("ik prints the result fields and seeds from the links' q0", "[cli][ik]") {
  const auto file = skelarm::test::write_scratch_file("ik_fields.toml", kTwoLinkRobot);
  const auto r = run_skelarm({"ik", file.string(), "--target=0.55,1.21"});
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  const json out = json::parse(r.out);
  for (const char* key :
       {"target", "q0", "method", "q", "position", "residual", "residual_norm", "iterations",
        "status", "joint_limits_hit", "success", "attempts", "seed"})
    CHECK(out.contains(key));
  CHECK(out.size() == 13);
  CHECK(out["attempts"] == 1);
  CHECK(out["seed"] == "start");
  CHECK(out["target"] == json::array({0.55, 1.21}));
  CHECK(skelarm::test::to_vector(out["q0"]) == skelarm::io::deg2rad({30.0, 60.0}));
  CHECK(out["method"] == "lm_sugihara");
  CHECK(out["status"] == "converged");
  CHECK(out["success"] == true);
  CHECK(out["joint_limits_hit"] == false);
  CHECK(out["iterations"].is_number_integer());
  CHECK(out["residual_norm"].get<double>() <= 1e-6);
  // position = p(q) and residual = target − position.
  const skelarm::ArmModel arm = skelarm::io::load_robot(file);
  const Eigen::Vector2d p = skelarm::endpoint_position(arm, skelarm::test::to_vector(out["q"]));
  const Eigen::VectorXd position = skelarm::test::to_vector(out["position"]);
  CHECK_THAT(position[0], Catch::Matchers::WithinAbs(p.x(), kPositionAbs));
  CHECK_THAT(position[1], Catch::Matchers::WithinAbs(p.y(), kPositionAbs));
  const Eigen::VectorXd residual = skelarm::test::to_vector(out["residual"]);
  CHECK(residual[0] == 0.55 - position[0]);
  CHECK(residual[1] == 1.21 - position[1]);
}

TEST_CASE("ik reproduces the reference ik.json", "[cli][ik]") {
  const auto ref = skelarm::test::load_reference_json("ik.json");
  if (!ref) return;
  const json& robot = (*ref)["robots"][0];
  const std::string file = skelarm::test::reference_path(robot["source"].get<std::string>());
  // Well-conditioned problems (seed sensitivity 0): the reach.toml target, the lower half plane.
  for (std::size_t k : {std::size_t{0}, std::size_t{3}}) {
    const json& problem = robot["problems"][k];
    for (const char* method : {"lm_sugihara", "lm", "sr_inverse", "pseudoinverse", "nr"}) {
      const json& expected = problem["results"][method];
      INFO("problem " << k << " (" << problem["note"] << "), method " << method);
      const auto r =
          run_skelarm({"ik", file, "--target=" + join(problem["target"]),
                       "--q0=" + join(problem["q0"]), std::string("--method=") + method});
      INFO("stderr: " << r.err);
      REQUIRE(r.exit_code == (expected["success"].get<bool>() ? 0 : 1));
      const json out = json::parse(r.out);
      CHECK(out["method"] == method);
      CHECK(out["status"] == expected["status"]);
      CHECK(out["iterations"] == expected["iterations"]);
      CHECK(out["joint_limits_hit"] == expected["joint_limits_hit"]);
      CHECK(out["success"] == expected["success"]);
      SKELARM_REQUIRE_NEAR(skelarm::test::to_vector(out["q"]),
                           skelarm::test::to_vector(expected["q"]), 0.0, kIkQAbs);
    }
  }
}

TEST_CASE("ik options and exit code 1 for an unsuccessful solve", "[cli][ik]") {
  const auto file = skelarm::test::write_scratch_file("ik_options.toml", kTwoLinkRobot).string();
  SECTION("unreachable target") {
    const auto r = run_skelarm({"ik", file, "--target=2.5,0.5"});
    CHECK(r.exit_code == 1);
    CHECK(r.err.empty());
    const json out = json::parse(r.out);
    CHECK(out["success"] == false);
    CHECK(out["status"] != "converged");
  }
  SECTION("--max-iterations") {
    const auto r = run_skelarm({"ik", file, "--target=0.55,1.21", "--max-iterations=1"});
    CHECK(r.exit_code == 1);
    const json out = json::parse(r.out);
    CHECK(out["iterations"] == 1);
    CHECK(out["status"] == "max_iterations");
  }
  SECTION("--tolerance and --damping") {
    const auto r = run_skelarm(
        {"ik", file, "--target", "-0.5,-1.2", "--tolerance=0.1", "--damping=0.5", "--q0=0,0"});
    CHECK(r.exit_code == 0);
    const json out = json::parse(r.out);
    CHECK(out["q0"] == json::array({0.0, 0.0}));
    CHECK(out["success"] == true);
    CHECK(out["residual_norm"].get<double>() <= 0.1);
  }
}

TEST_CASE("ik retries after a stop at a joint limit; --no-retry makes one attempt", "[cli][ik]") {
  // From q0 = (−3, −3) rad toward (−1, −1) m the elbow runs into its −180° stop and the first
  // attempt stalls there; continuing from the other end of its range (+180°) reaches the target.
  const auto file = skelarm::test::write_scratch_file("ik_retry.toml", kTwoLinkRobot).string();
  const std::vector<std::string> args{"ik", file, "--target=-1,-1", "--q0=-3,-3"};
  const auto retried = run_skelarm(args);
  INFO("stderr: " << retried.err);
  REQUIRE(retried.exit_code == 0);
  const json out = json::parse(retried.out);
  CHECK(out["success"] == true);
  CHECK(out["status"] == "converged");
  CHECK(out["attempts"] == 2);
  CHECK(out["seed"] == "wrapped");
  CHECK(out["residual_norm"].get<double>() <= 1e-6);

  std::vector<std::string> single = args;
  single.push_back("--no-retry");
  const auto once = run_skelarm(single);
  INFO("stderr: " << once.err);
  REQUIRE(once.exit_code == 1);
  const json first = json::parse(once.out);
  CHECK(first["success"] == false);
  CHECK(first["status"] == "stalled");
  CHECK(first["joint_limits_hit"] == true);
  CHECK(first["attempts"] == 1);
  CHECK(first["seed"] == "start");
  CHECK_THAT(skelarm::test::to_vector(first["q"])[1],
             Catch::Matchers::WithinAbs(-std::numbers::pi, 1e-12));  // the -180° stop
}

TEST_CASE("ik bad input: exit code 2 and one line on stderr", "[cli][ik]") {
  const std::string robot =
      skelarm::test::write_scratch_file("ik_errors.toml", kTwoLinkRobot).string();
  const std::string three = skelarm::test::write_scratch_file("ik_errors_3dof.toml", kTwoLinkRobot +
                                                                                         R"(
[[skeleton.link]]
length = 0.5
mass = 0.5
inertia = 0.01
)")
                                .string();
  struct Case {
    std::vector<std::string> args;
    std::string prefix;  // the whole line when `whole`
    bool whole;
  };
  const Case cases[] = {
      {{"ik", robot, "--target=1"},
       robot + ": --target: expected 2 values (x,y), got 1 (\"1\")",
       true},
      {{"ik", robot, "--target=1,x"},
       robot + ": --target: expected a finite number, got \"x\" (value 2 of \"1,x\")",
       true},
      {{"ik", robot, "--target=1,1", "--q0=0"},
       robot + ": --q0: expected 2 values (one per joint), got 1 (\"0\")",
       true},
      {{"ik", robot, "--target=1,1", "--max-iterations=0"},
       robot + ": --max-iterations: expected an integer >= 1, got \"0\"",
       true},
      {{"ik", robot, "--target=1,1", "--max-iterations=2.5"},
       robot + ": --max-iterations: expected an integer >= 1, got \"2.5\"",
       true},
      {{"ik", robot, "--target=1,1", "--tolerance=-1"},
       robot + ": --tolerance: expected a number >= 0, got \"-1\"",
       true},
      {{"ik", robot, "--target=1,1", "--damping=abc"},
       robot + ": --damping: expected a number >= 0, got \"abc\"",
       true},
      // The engine's own message follows the located prefix.
      {{"ik", robot, "--target=1,1", "--method=newton"}, robot + ": --method: ", false},
      {{"ik", three, "--target=1,1", "--method=nr"}, three + ": ", false},
      {{"ik", robot}, "--target is required (see 'skelarm ik --help')", true},
      {{"ik", robot, "--target=1,1", "--bogus=1"},
       "The following argument was not expected: --bogus=1 (see 'skelarm ik --help')",
       true},
  };
  for (const Case& c : cases) {
    std::string cmd;
    for (const auto& a : c.args)
      cmd += " " + a;
    INFO("skelarm" << cmd);
    const auto r = run_skelarm(c.args);
    INFO("stderr: " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
    if (c.whole) {
      CHECK(r.err == "skelarm: " + c.prefix + "\n");
    } else {
      CHECK_THAT(r.err, Catch::Matchers::StartsWith("skelarm: " + c.prefix));
      CHECK(r.err.find('\n') == r.err.size() - 1);  // one line
    }
  }
}
