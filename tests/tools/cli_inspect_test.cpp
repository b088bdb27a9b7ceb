// Tests of `skelarm inspect` (tools/main.cpp, tools/commands.cpp) by running the built binary:
// conformance with the reference dynamics.json, round-trip printing, argument forms, and the
// exit code and one-line message of every kind of bad input.

#include <catch2/catch.hpp>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "engine/io/robot_file.hpp"
#include "engine/model/dynamics.hpp"
#include "engine/model/kinematics.hpp"
#include "test_support.hpp"

namespace {

using nlohmann::json;
using skelarm::test::run_skelarm;

// reference/README.md: dynamics agree to 1e-12 relative (1e-12 absolute near zero).
constexpr double kReferenceRel = 1e-12;
constexpr double kReferenceAbs = 1e-12;

const std::string kTwoLinkRobot = R"([skeleton]
[[skeleton.link]]
length = 1.0
mass = 1.0
inertia = 0.1
com = [0.5, 0.0]

[[skeleton.link]]
length = 0.8
mass = 0.8
inertia = 0.05
com = [0.4, 0.0]
)";

/// "a,b,c" with each number printed so that it reads back identically.
std::string join(const json& values) {
  std::string out;
  for (const json& v : values) {
    if (!out.empty()) out += ',';
    out += v.dump();
  }
  return out;
}

std::string join(const Eigen::VectorXd& v) {
  std::string out;
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i) out += ',';
    out += json(v[i]).dump();
  }
  return out;
}

/// A JSON number, vector or list of rows as a matrix (a scalar is 1×1, a vector a column).
Eigen::MatrixXd as_matrix(const json& j) {
  if (j.is_number()) return Eigen::MatrixXd::Constant(1, 1, j.get<double>());
  if (!j.empty() && j[0].is_array()) return skelarm::test::to_matrix(j);
  return skelarm::test::to_vector(j);
}

json run_inspect_ok(const std::vector<std::string>& args) {
  const auto r = run_skelarm(args);
  INFO("stderr: " << r.err);
  REQUIRE(r.exit_code == 0);
  REQUIRE(r.err.empty());
  return json::parse(r.out);
}

const std::vector<std::string> kOutputKeys = {"endpoint",
                                              "joint_positions",
                                              "com_positions",
                                              "jacobian",
                                              "coriolis_basis",
                                              "endpoint_velocity",
                                              "endpoint_acceleration",
                                              "mass_matrix",
                                              "bias",
                                              "inverse_dynamics_tau",
                                              "forward_dynamics_ddq",
                                              "kinetic_energy",
                                              "kinetic_energy_rate"};
const std::vector<std::string> kInputKeys = {"q", "dq", "ddq", "tau", "gravity"};

}  // namespace

TEST_CASE("inspect reproduces the reference dynamics.json", "[cli][inspect]") {
  const auto ref = skelarm::test::load_reference_json("dynamics.json");
  if (!ref) return;
  for (const json& robot : (*ref)["robots"]) {
    const std::string file = skelarm::test::reference_path(robot["source"].get<std::string>());
    const json& states = robot["states"];
    for (std::size_t k : {std::size_t{0}, std::size_t{7}, std::size_t{13}, states.size() - 1}) {
      const json& s = states[k];
      INFO(file << " state " << k);
      const json out =
          run_inspect_ok({"inspect", file, "--q=" + join(s["q"]), "--dq=" + join(s["dq"]),
                          "--ddq=" + join(s["ddq"]), "--tau=" + join(s["tau"])});
      // Exactly the inputs and the reference's per-state fields that apply.
      std::set<std::string> keys;
      for (const auto& item : out.items())
        keys.insert(item.key());
      std::set<std::string> expected(kOutputKeys.begin(), kOutputKeys.end());
      expected.insert(kInputKeys.begin(), kInputKeys.end());
      CHECK(keys == expected);
      // The inputs echo back bit-identically.
      for (const char* in : {"q", "dq", "ddq", "tau"})
        CHECK(out[in] == s[in]);
      CHECK(out["gravity"] == json::array({0.0, 0.0}));
      for (const std::string& key : kOutputKeys) {
        INFO(key);
        SKELARM_REQUIRE_NEAR(as_matrix(out[key]), as_matrix(s[key]), kReferenceRel, kReferenceAbs);
      }
    }
  }
}

TEST_CASE("inspect --gravity applies to bias and inverse and forward dynamics", "[cli][inspect]") {
  const auto ref = skelarm::test::load_reference_json("dynamics.json");
  if (!ref) return;
  const json g = (*ref)["meta"]["gravity_vector_for_gravity_entries"];
  for (const json& robot : (*ref)["robots"]) {
    const std::string file = skelarm::test::reference_path(robot["source"].get<std::string>());
    const json& s = robot["states"][3];
    INFO(file);
    const json out = run_inspect_ok({"inspect", file, "--q=" + join(s["q"]),
                                     "--dq=" + join(s["dq"]), "--ddq=" + join(s["ddq"]),
                                     "--tau=" + join(s["tau"]), "--gravity=" + join(g)});
    CHECK(out["gravity"] == g);
    for (const char* key : {"bias", "inverse_dynamics_tau", "forward_dynamics_ddq"}) {
      INFO(key);
      SKELARM_REQUIRE_NEAR(as_matrix(out[key]), as_matrix(s[std::string(key) + "_gravity"]),
                           kReferenceRel, kReferenceAbs);
    }
    // Gravity-free by definition: the mass matrix, kinematics and the energy rate.
    for (const char* key : {"mass_matrix", "endpoint_acceleration", "kinetic_energy_rate"}) {
      INFO(key);
      SKELARM_REQUIRE_NEAR(as_matrix(out[key]), as_matrix(s[key]), kReferenceRel, kReferenceAbs);
    }
  }
}

TEST_CASE("inspect prints doubles that read back bit-identical", "[cli][inspect]") {
  const auto file = skelarm::test::write_scratch_file("inspect_roundtrip.toml", kTwoLinkRobot);
  const skelarm::ArmModel arm = skelarm::io::load_robot(file);
  Eigen::VectorXd q(2), dq(2), ddq(2);
  q << 0.1234567890123456789, -2.9876543210987654;
  dq << 1.0 / 3.0, -7e-5;
  ddq << 1e10 / 7.0, 0.0;
  const json out = run_inspect_ok(
      {"inspect", file.string(), "--q=" + join(q), "--dq=" + join(dq), "--ddq=" + join(ddq)});
  CHECK(skelarm::test::to_vector(out["q"]) == q);
  CHECK(skelarm::test::to_vector(out["dq"]) == dq);
  CHECK(skelarm::test::to_vector(out["ddq"]) == ddq);
  skelarm::Workspace ws(arm);
  Eigen::VectorXd tau(2);
  skelarm::inverse_dynamics(arm, ws, q, dq, ddq, {}, tau);
  CHECK(skelarm::test::to_vector(out["inverse_dynamics_tau"]) == tau);
  skelarm::bias(arm, ws, q, dq);
  CHECK(skelarm::test::to_vector(out["bias"]) == ws.bias);
  CHECK(out["kinetic_energy"].get<double>() == skelarm::kinetic_energy(arm, ws, q, dq));
}

TEST_CASE("negative values in the --q=-0.1 and --q -0.1 forms", "[cli][inspect]") {
  const auto file = skelarm::test::write_scratch_file("inspect_negative.toml", kTwoLinkRobot);
  const json expected = json::array({-0.1, 0.2});
  CHECK(run_inspect_ok({"inspect", file.string(), "--q=-0.1,0.2"})["q"] == expected);
  CHECK(run_inspect_ok({"inspect", file.string(), "--q", "-0.1,0.2"})["q"] == expected);
  CHECK(run_inspect_ok({"inspect", "--q", "-0.1,0.2", file.string()})["q"] == expected);
  CHECK(run_inspect_ok({"inspect", file.string(), "--q=-0.1, +0.2", "--gravity",
                        "-1,-9.81"})["gravity"] == json::array({-1.0, -9.81}));
}

TEST_CASE("bad input: exit code 2 and one line on stderr naming the file", "[cli][inspect]") {
  const std::string robot =
      skelarm::test::write_scratch_file("inspect_errors.toml", kTwoLinkRobot).string();
  const std::string syntax =
      skelarm::test::write_scratch_file("inspect_syntax.toml",
                                        "[skeleton]\nbase_length = [1, 2\n[[skeleton.link]]\n")
          .string();
  const std::string invalid =
      skelarm::test::write_scratch_file("inspect_invalid.toml",
                                        "[[skeleton.link]]\nlength = 1\nmass = -1\ninertia = 0\n")
          .string();
  const std::string missing = (skelarm::test::scratch_dir() / "no_such_robot.toml").string();
  struct Case {
    std::vector<std::string> args;
    std::string message;
  };
  const Case cases[] = {
      {{"inspect", missing, "--q=0,0"},
       missing + ": cannot open the file: No such file or directory"},
      {{"inspect", syntax, "--q=0,0"},
       syntax + ":3:1: Error while parsing array: expected comma or closing ']', saw '['"},
      {{"inspect", invalid, "--q=0"},
       invalid + ":3:8: skeleton.link[0].mass: expected a number >= 0, got -1"},
      {{"inspect", robot, "--q=0.1"},
       robot + ": --q: expected 2 values (one per joint), got 1 (\"0.1\")"},
      {{"inspect", robot, "--q=0.1,0.2,0.3"},
       robot + ": --q: expected 2 values (one per joint), got 3 (\"0.1,0.2,0.3\")"},
      {{"inspect", robot, "--q=0.1,abc"},
       robot + ": --q: expected a finite number, got \"abc\" (value 2 of \"0.1,abc\")"},
      {{"inspect", robot, "--q=0,0", "--dq=1,"},
       robot + ": --dq: expected a finite number, got \"\" (value 2 of \"1,\")"},
      {{"inspect", robot, "--q=0,0", "--tau=nan,0"},
       robot + ": --tau: expected a finite number, got \"nan\" (value 1 of \"nan,0\")"},
      {{"inspect", robot, "--q=0,0", "--ddq=1e999,0"},
       robot + ": --ddq: expected a finite number, got \"1e999\" (value 1 of \"1e999,0\")"},
      {{"inspect", robot, "--q=0,0", "--gravity=-9.81"},
       robot + ": --gravity: expected 2 values (gx,gy), got 1 (\"-9.81\")"},
      {{"inspect", robot, "--q=0,0", "--foo"},
       "The following argument was not expected: --foo (see 'skelarm inspect --help')"},
      {{"inspect", robot}, "--q is required (see 'skelarm inspect --help')"},
      {{"inspect", "--q=0,0"}, "ROBOT is required (see 'skelarm inspect --help')"},
      {{"frobnicate"},
       "The following argument was not expected: frobnicate (see 'skelarm --help')"},
  };
  for (const Case& c : cases) {
    std::string cmd;
    for (const auto& a : c.args)
      cmd += " " + a;
    INFO("skelarm" << cmd);
    const auto r = run_skelarm(c.args);
    CHECK(r.exit_code == 2);
    CHECK(r.out.empty());
    CHECK(r.err == "skelarm: " + c.message + "\n");
  }
}

TEST_CASE("help and version", "[cli]") {
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--help"}, {"inspect", "--help"}, {"ik", "--help"}}) {
    const auto r = run_skelarm(args);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Matchers::Contains("Usage: skelarm"));
    CHECK_THAT(r.out, Catch::Matchers::Contains("Example"));
  }
  const auto v = run_skelarm({"--version"});
  CHECK(v.exit_code == 0);
  CHECK_FALSE(v.out.empty());
}

TEST_CASE("inspect with a singular mass matrix prints null dynamics and warns", "[cli][inspect]") {
  // A massless, inertia-less tip link: H is singular, so forward dynamics has no answer.
  const auto file =
      skelarm::test::write_scratch_file("inspect_singular.toml",
                                        "[[skeleton.link]]\nlength = 1\nmass = 1\ninertia = 0.1\n"
                                        "[[skeleton.link]]\nlength = 1\nmass = 0\ninertia = 0\n");
  const auto r = run_skelarm({"inspect", file.string(), "--q=0.1,0.2", "--tau=1,1"});
  CHECK(r.exit_code == 0);
  CHECK(r.err ==
        "skelarm: warning: the mass matrix is singular at this q; forward_dynamics_ddq and "
        "kinetic_energy_rate are null\n");
  const json out = json::parse(r.out);
  CHECK(out["forward_dynamics_ddq"].is_null());
  CHECK(out["kinetic_energy_rate"].is_null());
  CHECK(out["mass_matrix"] == json::array({json::array({0.1, 0.0}), json::array({0.0, 0.0})}));
}
