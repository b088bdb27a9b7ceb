// Tests of the command-line overrides of engine/io/scenario_file.cpp: whole sections replaced
// from another file (errors located there), --pose, and apply_overrides.

#include <catch2/catch.hpp>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io/scenario_file.hpp"
#include "scenario_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using skelarm::ControllerType;
using skelarm::Scenario;
using skelarm::TaskType;
using skelarm::io::InputError;
using skelarm::io::override_section_text;

Scenario base() {
  return skelarm::io::parse_scenario(skelarm::test::kMinimal + R"([initial]
q = [30, 40]
dq = [1, 2]
[[disturbance]]
start = 0.5
stop = 0.6
force = [1, 0]
)",
                                     "base.toml");
}

/// The what() of the InputError that overriding `section` of base() with `text` throws.
std::string override_error(std::string_view section, const std::string& text) {
  Scenario s = base();
  try {
    override_section_text(s, section, text, "over.toml");
  } catch (const InputError& e) {
    CHECK(s == base());  // a failed override leaves the scenario as it was
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("override_section replaces one whole section, defaults included", "[io][scenario]") {
  const Scenario b = base();
  SECTION("controller") {
    Scenario s = b;
    override_section_text(s, "controller",
                          "[controller]\ntype = \"mpc\"\nhorizon = 3\n"
                          "[controller.model_error]\nmass_scale = 1.5\n",
                          "mpc.toml");
    const skelarm::ControllerSpec expected{.settings = skelarm::MpcSettings{.horizon = 3},
                                           .model_error = {.mass_scale = 1.5}};
    CHECK(s.controller == expected);
    s.controller = b.controller;
    CHECK(s == b);  // nothing else changed
  }
  SECTION("initial: keys left out take their defaults, not the base's values") {
    Scenario s = b;
    override_section_text(s, "initial", "[initial]\nq = [5, 6]\n", "pose.toml");
    CHECK(s.initial.q_deg == std::vector<double>{5.0, 6.0});
    CHECK(s.initial.dq_deg == std::vector<double>{0.0, 0.0});
  }
  SECTION("task, with its defaults (period = the new duration)") {
    Scenario s = b;
    override_section_text(s, "task",
                          "[task]\ntype = \"periodic_curve\"\ncurve = \"circle\"\n"
                          "radius = 0.2\nduration = 3\n",
                          "curve.toml");
    REQUIRE(s.task.type() == TaskType::periodic_curve);
    CHECK(std::get<skelarm::PeriodicCurveTask>(s.task.settings).curve.radius == 0.2);
    CHECK(std::get<skelarm::PeriodicCurveTask>(s.task.settings).curve.period == 3.0);
  }
  SECTION("disturbance replaces the list; simulator, render, report") {
    Scenario s = b;
    override_section_text(s, "disturbance",
                          "[[disturbance]]\nstart = 1\nstop = 2\nforce = [0, -1]\n"
                          "[[disturbance]]\nstart = 0\nstop = 3\nforce = [2, 0]\n",
                          "push.toml");
    REQUIRE(s.disturbances.size() == 2);
    CHECK(s.disturbances[1] == skelarm::Disturbance{0.0, 3.0, {2.0, 0.0}});
    override_section_text(s, "simulator", "[simulator]\ngravity = [0, -9.81]\n", "g.toml");
    CHECK(s.simulator.gravity == Eigen::Vector2d(0.0, -9.81));
    CHECK(s.simulator.dt == 0.002);
    override_section_text(s, "render", "[render]\nfps = 10\n", "r.toml");
    CHECK(s.render.fps == 10.0);
    override_section_text(s, "report", "[report.thresholds]\n\"torque.rms\" = 3\n", "t.toml");
    REQUIRE(s.report.thresholds.size() == 1);
    CHECK(s.report.thresholds[0].metric == "torque.rms");
  }
  SECTION("a relative task.file is relative to the override file, stored absolute") {
    skelarm::test::TempDir dir("scenario-override");
    fs::create_directory(dir.path() / "data");
    skelarm::test::write_text(dir.path() / "data" / "rec.sklog.npz", "");
    const std::string text =
        "[task]\ntype = \"joint_trajectory_tracking\"\nfile = \"data/rec.sklog.npz\"\n";
    skelarm::test::write_text(dir.path() / "track.toml", text);
    Scenario s = b;
    skelarm::io::override_section(s, "task", dir.path() / "track.toml");
    CHECK(skelarm::test::task_file(s) ==
          (fs::absolute(dir.path()) / "data" / "rec.sklog.npz").string());
    CHECK(skelarm::io::resolve_task_file(s, "/anywhere") == fs::path(skelarm::test::task_file(s)));
    // From text without a folder, the path is kept as written.
    Scenario t = b;
    override_section_text(t, "task", text, "track.toml");
    CHECK(skelarm::test::task_file(t) == "data/rec.sklog.npz");
  }
}

TEST_CASE("override errors are located in the override file", "[io][scenario]") {
  CHECK(override_error("controller", "[controller]\ntype = \"mpc\"\nhorizon = 0\n") ==
        "over.toml:3:11: controller.horizon: expected an integer in [1, 10000], got 0");
  CHECK(override_error("controller", "[controller]\ntype = \"joint_pd\"\nkp = [1, 2, 3]\n") ==
        "over.toml:3:6: controller.kp: expected a number >= 0 or an array of 2 numbers (one per "
        "joint), got an array of 3 values");
  CHECK(override_error("initial", "[initial]\nq = [1]\n") ==
        "over.toml:2:5: initial.q: expected 2 numbers (one per joint), got an array of 1 value");
  CHECK(override_error("controller", "[task]\ntype = \"reaching\"\n") ==
        "over.toml:1:1: task: unexpected section in an override file for [controller]; it may "
        "hold only [controller]");
  CHECK(override_error("controller", "# nothing\n") ==
        "over.toml:1:1: controller: missing required section; expected [controller] (the "
        "section this file overrides)");
  CHECK(override_error("disturbance", "[disturbance]\nstart = 1\n") ==
        "over.toml:1:1: disturbance: expected an array of tables ([[disturbance]]), got a table");
  CHECK(override_error("task", "[task]\ntype = \"reaching\"\n") ==
        "over.toml:1:1: task.target: missing required key; expected [x, y] or a table { pos = "
        "[x, y], label, color, tolerance } (a reaching task needs a target)");
  CHECK(override_error("task", "[task\n") ==
        "over.toml:1:6: Error while parsing table header: expected ']', saw '\\n'");

  Scenario s = base();
  CHECK_THROWS_MATCHES(
      override_section_text(s, "skeleton", "", "x.toml"), std::invalid_argument,
      Catch::Matchers::Message("override_section: cannot override section \"skeleton\" (expected "
                               "one of initial, task, simulator, controller, disturbance, render, "
                               "report)"));
  const fs::path missing = fs::temp_directory_path() / "skelarm-no-such-override.toml";
  CHECK_THROWS_WITH(skelarm::io::override_section(s, "task", missing),
                    missing.string() + ": cannot open the file: No such file or directory");
}

TEST_CASE("override_pose replaces initial.q in degrees", "[io][scenario]") {
  Scenario s = base();
  skelarm::io::override_pose(s, {20.0, 45.0});
  CHECK(s.initial.q_deg == std::vector<double>{20.0, 45.0});
  CHECK(s.initial.dq_deg == std::vector<double>{1.0, 2.0});  // kept
  CHECK_THROWS_MATCHES(
      skelarm::io::override_pose(s, {1.0, 2.0, 3.0}), std::invalid_argument,
      Catch::Matchers::Message("--pose: expected 2 values (one per joint), got 3"));
  CHECK_THROWS_MATCHES(
      skelarm::io::override_pose(s, {1.0, std::nan("")}), std::invalid_argument,
      Catch::Matchers::Message("--pose: expected finite angles (degrees), got nan for joint 2"));
  CHECK(s.initial.q_deg == std::vector<double>{20.0, 45.0});
}

TEST_CASE("apply_overrides: initial, task, controller, then pose", "[io][scenario]") {
  skelarm::test::TempDir dir("scenario-apply");
  skelarm::test::write_text(dir.path() / "i.toml", "[initial]\nq = [1, 2]\ndq = [3, 4]\n");
  skelarm::test::write_text(dir.path() / "t.toml",
                            "[task]\ntype = \"joint_reaching\"\nq_target = [90, 0]\n");
  skelarm::test::write_text(dir.path() / "c.toml", "[controller]\ntype = \"joint_pd\"\n");
  skelarm::io::ScenarioOverrides o;
  o.initial = dir.path() / "i.toml";
  o.task = dir.path() / "t.toml";
  o.controller = dir.path() / "c.toml";
  o.pose_deg = std::vector<double>{7.0, 8.0};
  const Scenario s = skelarm::io::apply_overrides(base(), o);
  CHECK(s.initial.q_deg == std::vector<double>{7.0, 8.0});
  CHECK(s.initial.dq_deg == std::vector<double>{3.0, 4.0});
  REQUIRE(s.task.type() == TaskType::joint_reaching);
  CHECK(std::get<skelarm::JointReachingTaskSpec>(s.task.settings).q_target_deg ==
        std::vector<double>{90.0, 0.0});
  REQUIRE(s.controller.type() == ControllerType::joint_pd);
  CHECK(std::get<skelarm::JointPdSettings>(s.controller.settings).kp == std::vector<double>{300.0});
  CHECK(skelarm::io::apply_overrides(base(), {}) == base());
}
