// Tests of engine/io/robot_file.cpp: the [skeleton] reader on the reference examples, the
// legacy flat layout, and every class of located error (the message text is the contract).

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <string>

#include "engine/io/input_error.hpp"
#include "engine/io/robot_file.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

namespace {

using skelarm::ArmModel;
using skelarm::io::InputError;
using skelarm::io::parse_robot_file;
using skelarm::io::RobotFile;

/// The full what() of the InputError that parsing `text` (as "bad.toml") throws.
std::string error_of(const std::string& text) {
  try {
    (void)parse_robot_file(text, "bad.toml");
  } catch (const InputError& e) {
    return e.what();
  }
  return "(no error)";
}

// A valid two-link robot; tests append or replace lines.
const std::string kLink0 = R"([skeleton]
[[skeleton.link]]
length = 1.0
mass = 1.0
inertia = 0.1
)";

}  // namespace

TEST_CASE("deg2rad is numpy.deg2rad: deg * (pi / 180)", "[io][robot]") {
  CHECK(skelarm::io::deg2rad(180.0) == std::numbers::pi);
  CHECK(skelarm::io::deg2rad(-20.0) == -20.0 * (std::numbers::pi / 180.0));
  // Values printed by the reference (numpy) for the four_dof_robot limits.
  CHECK(skelarm::io::deg2rad(-20.0) == -0.3490658503988659);
  CHECK(skelarm::io::deg2rad(150.0) == 2.6179938779914944);
}

TEST_CASE("every reference example file loads", "[io][robot]") {
  const std::filesystem::path dir = skelarm::test::reference_path("examples");
  if (!std::filesystem::is_directory(dir)) {
    SKELARM_SKIP("reference examples " << dir.string() << " not found: test skipped");
    return;
  }
  struct Expected {
    const char* file;
    int dof;
    double base_length;
  };
  const Expected expected[] = {
      {"base_offset_robot.toml", 2, 0.5},
      {"four_dof_robot.toml", 4, 0.05},
      {"multi_target.toml", 2, 0.0},
      {"periodic_curve.toml", 2, 0.0},
      {"periodic_curve_four_dof_robot.toml", 4, 0.05},
      {"reach.toml", 2, 0.0},
      {"reach_four_dof_robot.toml", 4, 0.05},
      {"simple_robot.toml", 2, 0.0},
  };
  int count = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir))
    if (entry.path().extension() == ".toml") ++count;
  CHECK(count == static_cast<int>(std::size(expected)));  // a new example needs a line here
  for (const Expected& e : expected) {
    INFO(e.file);
    const RobotFile robot = skelarm::io::load_robot_file(dir / e.file);
    CHECK(robot.arm.dof() == e.dof);
    CHECK(robot.arm.base_length() == e.base_length);
    CHECK(robot.q0_deg == std::vector<double>(static_cast<std::size_t>(e.dof), 0.0));
  }
  // The 2-link examples are the built-in default arm.
  CHECK(skelarm::io::load_robot(dir / "reach.toml") == skelarm::default_two_link_arm());
}

TEST_CASE("loaded robots equal the reference parameters exactly", "[io][robot]") {
  const auto ref = skelarm::test::load_reference_json("dynamics.json");
  if (!ref) return;
  for (const auto& robot : (*ref)["robots"]) {
    const std::string source = robot["source"].get<std::string>();
    INFO(source);
    const ArmModel arm = skelarm::io::load_robot(skelarm::test::reference_path(source));
    const auto& params = robot["params"];
    REQUIRE(arm.dof() == params["num_joints"].get<int>());
    CHECK(arm.base_length() == params["base_length"].get<double>());
    for (int i = 0; i < arm.dof(); ++i) {
      const auto& p = params["links"][static_cast<std::size_t>(i)];
      const skelarm::Link& l = arm.link(i);
      INFO("link " << i);
      CHECK(l.length == p["length"].get<double>());
      CHECK(l.mass == p["mass"].get<double>());
      CHECK(l.inertia == p["inertia"].get<double>());
      CHECK(l.com.x() == p["com"][0].get<double>());
      CHECK(l.com.y() == p["com"][1].get<double>());
      // Bit-identical to numpy.deg2rad of the file's degrees.
      CHECK(l.q_min == p["qmin"].get<double>());
      CHECK(l.q_max == p["qmax"].get<double>());
    }
  }
}

TEST_CASE("defaults and alternative forms and integers and q0", "[io][robot]") {
  SECTION("defaults: base_length 0, com 0, limits [-180, 180] degrees, q0 0") {
    const RobotFile r = parse_robot_file(kLink0, "ok.toml");
    REQUIRE(r.arm.dof() == 1);
    CHECK(r.arm.base_length() == 0.0);
    CHECK(r.arm.link(0).com == Eigen::Vector2d::Zero());
    CHECK(r.arm.link(0).q_min == -std::numbers::pi);
    CHECK(r.arm.link(0).q_max == std::numbers::pi);
    CHECK(r.q0_deg == std::vector<double>{0.0});
  }
  SECTION("rgx/rgy and qmin/qmax (degrees), integers where floats are expected") {
    const RobotFile r = parse_robot_file(R"([skeleton]
base_length = 1
[[skeleton.link]]
length = 2
mass = 3
inertia = 0
rgx = 1
rgy = -0.25
qmin = -90
qmax = 45.5
q0 = 30
[[skeleton.link]]
length = 0.5
mass = 0
inertia = 0.5
qmax = 10
)",
                                         "ok.toml");
    REQUIRE(r.arm.dof() == 2);
    CHECK(r.arm.base_length() == 1.0);
    const skelarm::Link& l = r.arm.link(0);
    CHECK(l.length == 2.0);
    CHECK(l.mass == 3.0);
    CHECK(l.com == Eigen::Vector2d(1.0, -0.25));
    CHECK(l.q_min == skelarm::io::deg2rad(-90.0));
    CHECK(l.q_max == skelarm::io::deg2rad(45.5));
    CHECK(r.arm.link(1).q_min == -std::numbers::pi);
    CHECK(r.arm.link(1).q_max == skelarm::io::deg2rad(10.0));
    CHECK(r.q0_deg == std::vector<double>{30.0, 0.0});
    CHECK(r.q0()[0] == skelarm::io::deg2rad(30.0));
    CHECK(r.q0()[1] == 0.0);
  }
  SECTION("inline array of link tables") {
    const RobotFile r = parse_robot_file(
        "[skeleton]\nlink = [{ length = 1, mass = 1, inertia = 0.1, com = [0.5, 0] }]\n",
        "ok.toml");
    CHECK(r.arm.link(0).com == Eigen::Vector2d(0.5, 0.0));
  }
  SECTION("other sections are not the robot reader's business") {
    const RobotFile r = parse_robot_file(kLink0 + R"(
[initial]
q = "not checked here"
[task]
whatever = 1
[[disturbance]]
force = [1, 2]
)",
                                         "ok.toml");
    CHECK(r.arm.dof() == 1);
  }
}

TEST_CASE("the legacy flat layout", "[io][robot]") {
  const std::string legacy = R"(base_length = 0.25
[[link]]
length = 1.0
mass = 1.0
inertia = 0.1
com = [0.5, 0.0]
limits = [-90, 90]
[[link]]
length = 0.8
mass = 0.8
inertia = 0.05
rgx = 0.4
q0 = 15
)";
  const RobotFile r = parse_robot_file(legacy, "legacy.toml");
  REQUIRE(r.arm.dof() == 2);
  CHECK(r.arm.base_length() == 0.25);
  CHECK(r.arm.link(0).q_max == skelarm::io::deg2rad(90.0));
  CHECK(r.arm.link(1).com == Eigen::Vector2d(0.4, 0.0));
  CHECK(r.q0_deg == std::vector<double>{0.0, 15.0});

  CHECK(error_of("[[link]]\nlength = 1\nmass = -2\ninertia = 0\n") ==
        "bad.toml:3:8: link[0].mass: expected a number >= 0, got -2");
  CHECK(error_of(kLink0 + "[[link]]\nlength = 1\nmass = 1\ninertia = 0\n") ==
        "bad.toml:6:1: link: top-level base_length/[[link]] (the legacy flat layout) cannot be "
        "mixed with [skeleton]; move it into [skeleton]");
}

TEST_CASE("located errors: one per class", "[io][robot]") {
  SECTION("unknown key in a link (a typo)") {
    CHECK(error_of(kLink0 + "kp_gain = 3\n") ==
          "bad.toml:6:1: skeleton.link[0].kp_gain: unknown key; expected one of: length, mass, "
          "inertia, com, rgx, rgy, limits, qmin, qmax, q0");
  }
  SECTION("unknown key in [skeleton]") {
    CHECK(error_of(kLink0 + "[[skeleton.links]]\nlength = 1\n") ==
          "bad.toml:6:12: skeleton.links: unknown section; expected one of: base_length, link");
  }
  SECTION("the first unknown key in source order is reported") {
    CHECK(error_of(kLink0 + "zeta = 1\nalpha = 2\n") ==
          "bad.toml:6:1: skeleton.link[0].zeta: unknown key; expected one of: length, mass, "
          "inertia, com, rgx, rgy, limits, qmin, qmax, q0");
  }
  SECTION("wrong type") {
    CHECK(error_of("[[skeleton.link]]\nlength = 1\nmass = \"heavy\"\ninertia = 0\n") ==
          "bad.toml:3:8: skeleton.link[0].mass: expected a number >= 0, got a string \"heavy\"");
    CHECK(error_of("[[skeleton.link]]\nlength = true\nmass = 1\ninertia = 0\n") ==
          "bad.toml:2:10: skeleton.link[0].length: expected a number > 0, got a boolean (true)");
    CHECK(error_of("skeleton = 3\n") == "bad.toml:1:12: skeleton: expected a table, got 3");
    CHECK(error_of("[skeleton]\nlink = 1\n") ==
          "bad.toml:2:8: skeleton.link: expected an array of tables ([[skeleton.link]]), got 1");
    CHECK(error_of(kLink0 + "com = [0.5, \"x\"]\n") ==
          "bad.toml:6:13: skeleton.link[0].com[1]: expected a number, got a string \"x\"");
  }
  SECTION("out of range") {
    CHECK(error_of(kLink0 + "[[skeleton.link]]\nlength = 1\nmass = -1\ninertia = 0\n") ==
          "bad.toml:8:8: skeleton.link[1].mass: expected a number >= 0, got -1");
    CHECK(error_of("[[skeleton.link]]\nlength = 0\nmass = 1\ninertia = 0\n") ==
          "bad.toml:2:10: skeleton.link[0].length: expected a number > 0, got 0");
    CHECK(error_of("[[skeleton.link]]\nlength = 1\nmass = 1\ninertia = -0.5\n") ==
          "bad.toml:4:11: skeleton.link[0].inertia: expected a number >= 0, got -0.5");
    CHECK(error_of("[skeleton]\nbase_length = -1\n[[skeleton.link]]\n") ==
          "bad.toml:2:15: skeleton.base_length: expected a number >= 0, got -1");
    CHECK(error_of("[[skeleton.link]]\nlength = inf\nmass = 1\ninertia = 0\n") ==
          "bad.toml:2:10: skeleton.link[0].length: expected a finite number, got inf");
  }
  SECTION("limits min > max, in degrees as written") {
    CHECK(error_of(kLink0 + "limits = [30, -20]\n") ==
          "bad.toml:6:10: skeleton.link[0].limits: expected min <= max, got [30, -20]");
    CHECK(error_of(kLink0 + "qmin = 30\nqmax = 10.5\n") ==
          "bad.toml:7:8: skeleton.link[0].qmax: expected qmin <= qmax, got qmin = 30 and qmax = "
          "10.5");
    CHECK(error_of(kLink0 + "qmin = 190\n") ==
          "bad.toml:6:8: skeleton.link[0].qmin: expected qmin <= qmax, got qmin = 190 and qmax = "
          "180");
  }
  SECTION("missing required key") {
    CHECK(error_of("[[skeleton.link]]\nlength = 1\nmass = 1\n") ==
          "bad.toml:1:1: skeleton.link[0].inertia: missing required key; expected a number >= 0");
    CHECK(error_of("[skeleton]\nbase_length = 0.5\n") ==
          "bad.toml:1:1: skeleton.link: missing required key; expected an array of tables "
          "([[skeleton.link]]) with at least 1 entry");
    CHECK(error_of("[skeleton]\nlink = []\n") ==
          "bad.toml:2:8: skeleton.link: expected at least 1 entry, got an empty array");
    CHECK(error_of("[task]\ntype = \"reaching\"\n") ==
          "bad.toml:1:1: skeleton: missing required key; expected a [skeleton] table with "
          "[[skeleton.link]] entries (or the legacy flat layout: top-level [[link]] entries)");
  }
  SECTION("wrong vector length") {
    CHECK(error_of(kLink0 + "com = [0.5]\n") ==
          "bad.toml:6:7: skeleton.link[0].com: expected 2 numbers [x, y], got an array of 1 value");
    CHECK(error_of(kLink0 + "limits = [-10, 0, 10]\n") ==
          "bad.toml:6:10: skeleton.link[0].limits: expected 2 numbers [min, max], got an array of "
          "3 values");
    CHECK(error_of(kLink0 + "com = 0.5\n") ==
          "bad.toml:6:7: skeleton.link[0].com: expected 2 numbers [x, y], got 0.5");
  }
  SECTION("both forms of one setting") {
    CHECK(error_of(kLink0 + "com = [0.5, 0]\nrgx = 0.5\n") ==
          "bad.toml:7:7: skeleton.link[0].rgx: com = [x, y] and rgx/rgy are two forms of the same "
          "setting; give only one");
    CHECK(error_of(kLink0 + "rgy = 0.1\ncom = [0.5, 0]\n") ==
          "bad.toml:6:7: skeleton.link[0].rgy: com = [x, y] and rgx/rgy are two forms of the same "
          "setting; give only one");
    CHECK(error_of(kLink0 + "limits = [-90, 90]\nqmax = 90\n") ==
          "bad.toml:7:8: skeleton.link[0].qmax: limits = [min, max] and qmin/qmax are two forms "
          "of the same setting; give only one");
  }
  SECTION("TOML syntax errors carry toml++'s line, column and description") {
    CHECK(error_of("[skeleton]\nbase_length = [1, 2\n[[skeleton.link]]\n") ==
          "bad.toml:3:1: Error while parsing array: expected comma or closing ']', saw '['");
    CHECK(error_of("[skeleton]\nbase_length = 1\nbase_length = 2\n") ==
          "bad.toml:3:15: Error while parsing key-value pair: cannot redefine existing integer "
          "'base_length'");
  }
}

TEST_CASE("InputError carries its parts", "[io][robot]") {
  try {
    (void)parse_robot_file(kLink0 + "[[skeleton.link]]\nlength = 1\nmass = -1\ninertia = 0\n",
                           "reach.toml");
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(e.file() == "reach.toml");
    CHECK(e.line() == 8);
    CHECK(e.column() == 8);
    CHECK(e.key_path() == "skeleton.link[1].mass");
    CHECK(e.message() == "expected a number >= 0, got -1");
    const std::runtime_error& base = e;  // one exception type, a std::runtime_error
    CHECK(std::string(base.what()) == "reach.toml:8:8: skeleton.link[1].mass: " + e.message());
  }
}

TEST_CASE("files: load_robot reads a path and names it in errors", "[io][robot]") {
  const auto dir = std::filesystem::temp_directory_path() / "skelarm_toml_robot_reader_test";
  std::filesystem::create_directories(dir);
  const auto file = dir / "robot.toml";
  { std::ofstream(file) << kLink0 << "q0 = 12.5\n"; }
  const RobotFile r = skelarm::io::load_robot_file(file);
  CHECK(r.q0_deg == std::vector<double>{12.5});
  CHECK(skelarm::io::load_robot(file) == r.arm);
  { std::ofstream(file) << kLink0 << "mass = 2\n"; }
  try {
    (void)skelarm::io::load_robot(file);
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) ==
          file.string() +
              ":6:8: Error while parsing key-value pair: cannot redefine existing floating-point "
              "'mass'");
  }
  const auto missing = dir / "missing.toml";
  try {
    (void)skelarm::io::load_robot(missing);
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) ==
          missing.string() + ": cannot open the file: No such file or directory");
    CHECK(e.line() == 0);
    CHECK(e.key_path().empty());
  }
  try {
    (void)skelarm::io::load_robot(dir);
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) == dir.string() + ": cannot read the file: it is a directory");
  }
  std::filesystem::remove_all(dir);
}
