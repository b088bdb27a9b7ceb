// Tests of engine/io/scenario_file.cpp: the reference examples (loaded, rejected, run),
// resolved defaults, and every class of located error on its full message text.

#include <catch2/catch.hpp>
#include <filesystem>
#include <set>
#include <string>
#include <vector>

#include "engine/base/units.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "scenario_test_support.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

namespace {

namespace fs = std::filesystem;
using skelarm::ComputedTorqueSettings;
using skelarm::ControllerType;
using skelarm::CurveType;
using skelarm::PeriodicCurveTask;
using skelarm::ReachingTaskSpec;
using skelarm::Scenario;
using skelarm::TaskType;
using skelarm::io::InputError;
using skelarm::io::load_scenario;
using skelarm::io::parse_scenario;
using skelarm::test::controller_of;
using skelarm::test::kMinimal;
using skelarm::test::kTwoLinks;
using skelarm::test::scenario_error;
using skelarm::test::task_file;
using skelarm::test::task_of;
using skelarm::test::with_task;

// Every controller type, in the order of the messages that list them.
constexpr const char* kControllerTypes =
    "computed_torque, inverse_dynamics_pd, joint_pd, mpc, virtual_spring_damper, "
    "time_varying_stiffness, online_shaping, position_dependent_shaping, adaptive_shaping";
const std::string kControllerTypesQuoted =
    "\"computed_torque\", \"inverse_dynamics_pd\", \"joint_pd\", \"mpc\", "
    "\"virtual_spring_damper\", \"time_varying_stiffness\", \"online_shaping\", "
    "\"position_dependent_shaping\", \"adaptive_shaping\"";

fs::path examples_dir() {
  return skelarm::test::reference_path("examples");
}

bool have_examples() {
  if (fs::is_directory(examples_dir())) return true;
  SKELARM_SKIP("reference examples " << examples_dir().string() << " not found: test skipped");
  return false;
}

/// The error of loading a reference example, with the folder left out.
std::string example_error(const std::string& file) {
  try {
    (void)load_scenario(examples_dir() / file);
  } catch (const InputError& e) {
    const std::string what = e.what();
    const std::string dir = (examples_dir() / "").string();
    return what.rfind(dir, 0) == 0 ? what.substr(dir.size()) : what;
  }
  return "(no error)";
}

struct ErrorCase {
  std::string text;
  std::string expected;
};

void check_errors(const std::vector<ErrorCase>& cases) {
  for (const ErrorCase& c : cases) {
    INFO(c.text);
    CHECK(scenario_error(c.text) == c.expected);
  }
}

}  // namespace

TEST_CASE(
    "reference examples: scenarios load unchanged (multi_target.toml's endpoint controller too), "
    "robots don't",
    "[io][scenario]") {
  if (!have_examples()) return;
  int count = 0;
  for (const auto& entry : fs::directory_iterator(examples_dir()))
    if (entry.path().extension() == ".toml") ++count;
  CHECK(count == 8);  // a new example needs a line below

  const Scenario reach = load_scenario(examples_dir() / "reach.toml");
  CHECK(reach.name == "reach");
  CHECK(reach.skeleton.links.size() == 2);
  CHECK(reach.initial.q_deg == std::vector<double>{34.4, 57.3});
  CHECK(reach.initial.dq_deg == std::vector<double>{0.0, 0.0});
  CHECK(reach.task.type() == TaskType::reaching);
  REQUIRE(task_of<ReachingTaskSpec>(reach).target);
  CHECK(task_of<ReachingTaskSpec>(reach).target->pos == Eigen::Vector2d(0.55, 1.21));
  CHECK(task_of<ReachingTaskSpec>(reach).target->tolerance == 0.02);
  CHECK(task_of<ReachingTaskSpec>(reach).target->color == "purple");
  CHECK(task_of<ReachingTaskSpec>(reach).target->label.empty());
  CHECK(reach.task.duration == 2.0);
  CHECK(task_of<ReachingTaskSpec>(reach).schedule == skelarm::Schedule::minimum_jerk);
  CHECK(reach.simulator.dt == 0.002);
  CHECK(reach.simulator.enforce_limits);
  CHECK(reach.controller.type() == ControllerType::computed_torque);
  CHECK(controller_of<ComputedTorqueSettings>(reach).kp == std::vector<double>{200.0});
  CHECK(controller_of<ComputedTorqueSettings>(reach).kd == std::vector<double>{30.0});

  const Scenario reach4 = load_scenario(examples_dir() / "reach_four_dof_robot.toml");
  CHECK(reach4.skeleton.links.size() == 4);
  CHECK(reach4.skeleton.base_length == 0.05);
  CHECK(reach4.task.duration == 5.0);

  const Scenario curve = load_scenario(examples_dir() / "periodic_curve.toml");
  CHECK(curve.task.type() == TaskType::periodic_curve);
  CHECK(task_of<PeriodicCurveTask>(curve).curve.type == CurveType::ellipse);
  CHECK(task_of<PeriodicCurveTask>(curve).curve.center == Eigen::Vector2d(0.9, 0.0));
  CHECK(task_of<PeriodicCurveTask>(curve).curve.a == 0.4);
  CHECK(task_of<PeriodicCurveTask>(curve).curve.b == 0.25);
  CHECK(task_of<PeriodicCurveTask>(curve).curve.period == 2.0);
  CHECK(curve.task.duration == 4.0);
  CHECK(curve.simulator.dt == 0.005);
  CHECK(controller_of<ComputedTorqueSettings>(curve).kp == std::vector<double>{400.0});

  const Scenario rose = load_scenario(examples_dir() / "periodic_curve_four_dof_robot.toml");
  CHECK(task_of<PeriodicCurveTask>(rose).curve.type == CurveType::rose);
  CHECK(task_of<PeriodicCurveTask>(rose).curve.k == 5.0);
  CHECK(task_of<PeriodicCurveTask>(rose).curve.a == 0.2);
  CHECK(task_of<PeriodicCurveTask>(rose).curve.period == 10.0);

  // The reference implementation's endpoint controller, with its gains.
  const Scenario multi = load_scenario(examples_dir() / "multi_target.toml");
  CHECK(controller_of<skelarm::VirtualSpringDamperSettings>(multi) ==
        skelarm::VirtualSpringDamperSettings{.k_task = 150.0, .d_task = 25.0, .c_joint = 0.0});
  CHECK(task_of<skelarm::MultiTargetReachingTaskSpec>(multi).active == 0);
  // Robot files (load_robot reads them) are not scenarios: they have no task.
  for (const char* robot : {"simple_robot.toml", "base_offset_robot.toml", "four_dof_robot.toml"})
    CHECK(example_error(robot) ==
          std::string(robot) +
              ":1:1: task: missing required section; expected a [task] table with type = one of "
              "\"reaching\", \"multi_target_reaching\", \"periodic_curve\", "
              "\"trajectory_tracking\", \"joint_trajectory_tracking\", \"joint_reaching\"");
}

TEST_CASE("reference examples run to the end", "[io][scenario][run]") {
  if (!have_examples()) return;
  for (const char* file : {"reach.toml", "reach_four_dof_robot.toml", "periodic_curve.toml",
                           "periodic_curve_four_dof_robot.toml"}) {
    INFO(file);
    const Scenario s = load_scenario(examples_dir() / file);
    const skelarm::ControlledRun run = skelarm::run_scenario(s);
    CHECK(run.status == skelarm::RunStatus::ok);
    CHECK(run.reason.empty());
  }
}

TEST_CASE("the project's scenarios load", "[io][scenario]") {
  const fs::path dir = fs::path(SKELARM_SOURCE_DIR) / "scenarios";
  if (!fs::is_directory(dir)) return;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() != ".toml") continue;
    INFO(entry.path().string());
    // Without a base folder the recording a tracking task names need not exist yet.
    CHECK_NOTHROW(
        parse_scenario(skelarm::test::read_text(entry.path()), entry.path().filename().string()));
  }
}

TEST_CASE("a trajectory-tracking scenario runs on the reference recording", "[io][scenario][run]") {
  const fs::path recording = skelarm::test::reference_path("demo_recording.sklog.npz");
  if (!fs::is_regular_file(recording)) {
    SKELARM_SKIP(recording.string() << " not found: test skipped");
    return;
  }
  skelarm::test::TempDir dir("scenario-tracking");
  fs::copy_file(recording, dir.path() / "demo.sklog.npz");
  for (const char* type : {"trajectory_tracking", "joint_trajectory_tracking"}) {
    INFO(type);
    const std::string text = kTwoLinks +
                             "[initial]\nq = [34.4, 57.3]\n"
                             "[task]\ntype = \"" +
                             type +
                             "\"\nfile = \"demo.sklog.npz\"\n"
                             "[controller]\ntype = \"inverse_dynamics_pd\"\n";
    skelarm::test::write_text(dir.path() / "track.toml", text);
    const Scenario s = load_scenario(dir.path() / "track.toml");
    CHECK(task_file(s) == "demo.sklog.npz");
    CHECK(std::visit(
        [](const auto& t) {
          if constexpr (requires { t.interpolator; })
            return t.interpolator == skelarm::Interpolator::cubic_spline;
          else
            return false;
        },
        s.task.settings));
    const fs::path file = skelarm::io::resolve_task_file(s, dir.path());
    CHECK(file == dir.path() / "demo.sklog.npz");
    const skelarm::StateLog log = skelarm::io::read_state_log(file);
    const skelarm::ControlledRun run = skelarm::run_scenario(s, &log);
    CHECK(run.status == skelarm::RunStatus::ok);
  }
}

TEST_CASE("resolved defaults: every key the spec defaults is filled in", "[io][scenario]") {
  const Scenario s = parse_scenario(kMinimal, "dir/minimal.toml");
  CHECK(s.name == "minimal");
  CHECK(s.skeleton.base_length == 0.0);
  CHECK(s.skeleton.links[0].com == Eigen::Vector2d::Zero());
  CHECK(s.skeleton.links[0].limit_min_deg == -180.0);
  CHECK(s.skeleton.links[0].limit_max_deg == 180.0);
  CHECK_FALSE(s.skeleton.links[0].q0_deg);
  CHECK(s.initial.q_deg == std::vector<double>{0.0, 0.0});
  CHECK(s.initial.dq_deg == std::vector<double>{0.0, 0.0});
  CHECK(s.task.duration == 2.0);
  const ReachingTaskSpec& reaching = task_of<ReachingTaskSpec>(s);
  CHECK(reaching.schedule == skelarm::Schedule::minimum_jerk);
  CHECK(reaching.to_joints == skelarm::TaskToJoints{});
  CHECK(std::get<skelarm::IkConversion>(reaching.to_joints.method).ik_method ==
        skelarm::IkMethod::lm_sugihara);
  CHECK(reaching.to_joints.reference_dt == 0.02);
  CHECK(reaching.to_joints.conversion() == skelarm::Conversion::ik);
  CHECK(reaching.target->color == "purple");
  CHECK_FALSE(reaching.target->tolerance);  // the spec gives none (the metrics use 0.02)
  CHECK(s.simulator == skelarm::SimulatorSpec{});
  CHECK(s.simulator.dt == 0.002);
  CHECK(s.disturbances.empty());
  CHECK(s.render == skelarm::RenderSpec{});
  CHECK(s.render.width == 640);
  CHECK(s.render.height == 480);
  CHECK(s.render.fps == 30.0);
  CHECK(s.render.ghosts == 5);
  CHECK(s.report.thresholds.empty());
  CHECK(s.controller == skelarm::ControllerSpec{});  // computed_torque's gains are the defaults
  CHECK(parse_scenario(kMinimal, "").name == "scenario");

  SECTION("q defaults to each link's q0, else 0") {
    const std::string text = R"([[link]]
length = 1.0
mass = 1.0
inertia = 0.1
q0 = 25
[[link]]
length = 1.0
mass = 1.0
inertia = 0.1
[task]
type = "joint_reaching"
q_target = [10, 20]
[controller]
type = "joint_pd"
)";
    const Scenario legacy = parse_scenario(text, "legacy.toml");
    CHECK(legacy.skeleton.links[0].q0_deg == 25.0);
    CHECK_FALSE(legacy.skeleton.links[1].q0_deg);
    CHECK(legacy.initial.q_deg == std::vector<double>{25.0, 0.0});
    CHECK(controller_of<skelarm::JointPdSettings>(legacy).kp == std::vector<double>{300.0});
    CHECK(controller_of<skelarm::JointPdSettings>(legacy).kd == std::vector<double>{40.0});
  }
  SECTION("gains default per controller type; scalars stay one value, lists one per joint") {
    const auto controller = [](const std::string& body) {
      return parse_scenario(kTwoLinks + "[task]\ntype = \"reaching\"\ntarget = [1, 1]\n" +
                                "[controller]\n" + body,
                            "c.toml")
          .controller;
    };
    const auto id = std::get<skelarm::InverseDynamicsPdSettings>(
        controller("type = \"inverse_dynamics_pd\"\n").settings);
    CHECK(id.kp == std::vector<double>{100.0});
    CHECK(id.kd == std::vector<double>{20.0});
    const auto pd = std::get<skelarm::JointPdSettings>(
        controller("type = \"joint_pd\"\nkp = [1, 2]\nkd = 3\n").settings);
    CHECK(pd.kp == std::vector<double>{1.0, 2.0});
    CHECK(pd.kd == std::vector<double>{3.0});
    const skelarm::ControllerSpec mpc = controller("type = \"mpc\"\n");
    const skelarm::ControllerSpec expected{.settings = skelarm::MpcSettings{}, .model_error = {}};
    CHECK(mpc == expected);
    CHECK(mpc.type() == ControllerType::mpc);
    const auto& m = std::get<skelarm::MpcSettings>(mpc.settings);
    CHECK(m.horizon == 6);
    CHECK(m.tau_max.empty());
    CHECK(m.max_iter == 20);
  }
  SECTION("curve parameters default per curve; the period defaults to the duration") {
    const auto curve = [](const std::string& name) {
      return parse_scenario(
                 with_task("type = \"periodic_curve\"\nduration = 3.5\ncurve = \"" + name + "\"\n"),
                 "c.toml")
          .task;
    };
    for (CurveType type : {CurveType::circle, CurveType::ellipse, CurveType::lemniscate,
                           CurveType::vertical_lemniscate, CurveType::rose}) {
      skelarm::CurveParams expected = skelarm::default_curve_params(type);
      expected.period = 3.5;
      CHECK(std::get<PeriodicCurveTask>(curve(std::string(skelarm::to_string(type))).settings)
                .curve == expected);
    }
  }
  SECTION("multi-target: active defaults to 0; target tables and arrays mix") {
    const Scenario m = parse_scenario(
        with_task("type = \"multi_target_reaching\"\n"
                  "targets = [[1, 2], { pos = [3, 4], label = \"B\", color = \"teal\" }]\n"),
        "m.toml");
    const auto& multi = task_of<skelarm::MultiTargetReachingTaskSpec>(m);
    CHECK(multi.active == 0);
    REQUIRE(multi.targets.size() == 2);
    CHECK(multi.targets[0].pos == Eigen::Vector2d(1, 2));
    CHECK(multi.targets[1].label == "B");
    CHECK(multi.targets[1].color == "teal");
  }
  SECTION("an integer where a float is expected is fine") {
    const Scenario i = parse_scenario(kMinimal + "[simulator]\ndt = 1\n", "i.toml");
    CHECK(i.simulator.dt == 1.0);
  }
  SECTION("a start angle outside its limits loads; the builder clamps it with a warning") {
    const Scenario c = parse_scenario(R"([skeleton]
[[skeleton.link]]
length = 1.0
mass = 1.0
inertia = 0.1
limits = [-10, 10]
[initial]
q = [45]
[task]
type = "joint_reaching"
q_target = [5]
[controller]
type = "joint_pd"
)",
                                      "clamp.toml");
    CHECK(c.initial.q_deg == std::vector<double>{45.0});
    std::vector<std::string> warnings;
    const skelarm::RunSpec spec = skelarm::to_run_spec(c, &warnings);
    CHECK(spec.initial.q[0] == skelarm::deg2rad(10.0));
    REQUIRE(warnings.size() == 1);
    CHECK(warnings[0] ==
          "initial.q[0] = 45 deg is outside the limits [-10, 10] deg; clamped to 10");
  }
}

TEST_CASE("located errors: sections, keys, types, ranges and lengths", "[io][scenario]") {
  check_errors({
      // Unknown sections and keys.
      {kMinimal + "[controler]\n",
       "bad.toml:18:1: controler: unknown section; expected one of: skeleton, initial, task, "
       "simulator, controller, disturbance, render, report; did you mean \"controller\"?"},
      {"[contoller]\n" + kMinimal,
       "bad.toml:1:1: contoller: unknown section; expected one of: skeleton, initial, task, "
       "simulator, controller, disturbance, render, report; did you mean \"controller\"?"},
      {kMinimal + "[[disturbances]]\nstart = 1\n",
       "bad.toml:18:1: disturbances: unknown section; expected one of: skeleton, initial, task, "
       "simulator, controller, disturbance, render, report; did you mean \"disturbance\"?"},
      {"name = \"x\"\n" + kMinimal,
       "bad.toml:1:8: name: unknown key; expected one of the sections: skeleton, initial, task, "
       "simulator, controller, disturbance, render, report"},
      {"dt = 0.1\n" + kMinimal,
       "bad.toml:1:6: dt: this key belongs in [simulator], not in [the top level]"},
      {kMinimal + "kp_gain = 3\n",
       "bad.toml:18:1: controller.kp_gain: unknown key; expected one of: type, kp, kd, "
       "model_error"},
      {kMinimal + "[report]\nthreshold = 1\n",
       "bad.toml:19:1: report.threshold: unknown key; expected one of: thresholds, baseline"},
      {kMinimal + "[render]\n[render.colors]\n",
       "bad.toml:19:9: render.colors: unknown section; expected one of: size, fps, frames, "
       "show_com, trail, ghosts"},
      // Wrong types.
      {kMinimal + "[simulator]\ndt = \"fast\"\n",
       "bad.toml:19:6: simulator.dt: expected a number > 0, got a string \"fast\""},
      {kMinimal + "[simulator]\nenforce_limits = 1\n",
       "bad.toml:19:18: simulator.enforce_limits: expected true or false, got 1"},
      {kMinimal + "kd = \"high\"\n",
       "bad.toml:18:6: controller.kd: expected a number >= 0 or an array of 2 numbers (one per "
       "joint), got a string \"high\""},
      {kMinimal + "[render]\nsize = [640.5, 480]\n",
       "bad.toml:19:9: render.size[0]: expected an integer >= 1, got 640.5"},
      {kMinimal + "[simulator]\ndt = nan\n",
       "bad.toml:19:6: simulator.dt: expected a finite number, got nan"},
      // Out of range.
      {kMinimal + "[simulator]\ndt = 0\n",
       "bad.toml:19:6: simulator.dt: expected a number > 0, got 0"},
      {kMinimal + "kd = -1\n", "bad.toml:18:6: controller.kd: expected a number >= 0, got -1"},
      {kMinimal + "[controller.model_error]\nmass_scale = 0\n",
       "bad.toml:19:14: controller.model_error.mass_scale: expected a number > 0, got 0"},
      {kMinimal + "[render]\nsize = [640, 0]\n",
       "bad.toml:19:14: render.size[1]: expected an integer >= 1, got 0"},
      {kMinimal + "[render]\nfps = 0\n", "bad.toml:19:7: render.fps: expected a number > 0, got 0"},
      {kMinimal + "[render]\nghosts = -1\n",
       "bad.toml:19:10: render.ghosts: expected an integer >= 0, got -1"},
      {kMinimal + "[render]\nghosts = 99999999999\n",
       "bad.toml:19:10: render.ghosts: expected an integer >= 0 that fits in 32 bits, got "
       "99999999999"},
      {kMinimal + "[[disturbance]]\nstart = 1\nstop = 0.5\nforce = [0, 1]\n",
       "bad.toml:20:8: disturbance[0].stop: expected stop >= start, got start = 1 and stop = "
       "0.5"},
      {kTwoLinks + "[[skeleton.link]]\nlength = 0\nmass = 1\ninertia = 0\n" +
           kMinimal.substr(kTwoLinks.size()),
       "bad.toml:12:10: skeleton.link[2].length: expected a number > 0, got 0"},
      {R"([skeleton]
[[skeleton.link]]
length = 1.0
mass = 1.0
inertia = 0.1
limits = [10, -10]
)" + kMinimal.substr(kTwoLinks.size()),
       "bad.toml:6:10: skeleton.link[0].limits: expected min <= max, got [10, -10]"},
      // Vector lengths.
      {kMinimal + "[initial]\nq = [1, 2, 3]\n",
       "bad.toml:19:5: initial.q: expected 2 numbers (one per joint), got an array of 3 values"},
      {kMinimal + "[initial]\ndq = 5\n",
       "bad.toml:19:6: initial.dq: expected 2 numbers (one per joint), got 5"},
      {kMinimal + "kp = [1, 2, 3]\n",
       "bad.toml:18:6: controller.kp: expected a number >= 0 or an array of 2 numbers (one per "
       "joint), got an array of 3 values"},
      {kMinimal + "[render]\nsize = [640]\n",
       "bad.toml:19:8: render.size: expected 2 integers [width, height], got an array of 1 "
       "value"},
      {kMinimal + "[simulator]\ngravity = [0, -9.81, 0]\n",
       "bad.toml:19:11: simulator.gravity: expected 2 numbers [x, y], got an array of 3 values"},
      // Missing required keys and sections.
      {kMinimal + "[[disturbance]]\nstart = 1\nstop = 1.5\n",
       "bad.toml:18:1: disturbance[0].force: missing required key; expected 2 numbers [x, y]"},
      {kTwoLinks + "[task]\ntype = \"reaching\"\ntarget = [1, 1]\n",
       "bad.toml:1:1: controller: missing required section; expected a [controller] table with "
       "type = one of " +
           kControllerTypesQuoted},
      {kTwoLinks + "[task]\ntype = \"reaching\"\ntarget = [1, 1]\n[controller]\nkp = 1\n",
       "bad.toml:14:1: controller.type: missing required key; expected one of " +
           kControllerTypesQuoted},
      {"[task]\ntype = \"reaching\"\n",
       "bad.toml:1:1: skeleton: missing required key; expected a [skeleton] table with "
       "[[skeleton.link]] entries (or the legacy flat layout: top-level [[link]] entries)"},
      // Enumerations.
      {kMinimal.substr(0, kMinimal.rfind("type = ")) + "type = \"pd\"\n",
       "bad.toml:17:8: controller.type: unknown controller type 'pd' (expected one of " +
           std::string(kControllerTypes) + ")"},
      {kMinimal.substr(0, kMinimal.rfind("type = ")) + "type = 3\n",
       "bad.toml:17:8: controller.type: expected one of " + kControllerTypesQuoted + ", got 3"},
      // Syntax (toml++'s description, at its position) and encoding.
      {kMinimal + "[task\n",
       "bad.toml:18:6: Error while parsing table header: expected ']', saw '\\n'"},
      {"a = \"\xff\"\n", "bad.toml:1:5: Encountered invalid utf-8 sequence"},
  });
}

TEST_CASE("located errors: [task] by type", "[io][scenario]") {
  check_errors({
      {with_task("target = [0.5, 1.0]\n"),
       "bad.toml:11:1: task.type: missing required key; expected one of \"reaching\", "
       "\"multi_target_reaching\", \"periodic_curve\", \"trajectory_tracking\", "
       "\"joint_trajectory_tracking\", \"joint_reaching\""},
      {with_task("type = \"reach\"\n"),
       "bad.toml:12:8: task.type: unknown task type 'reach' (expected one of reaching, "
       "multi_target_reaching, periodic_curve, trajectory_tracking, joint_trajectory_tracking, "
       "joint_reaching)"},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\ndt = 0.002\n"),
       "bad.toml:14:6: task.dt: this key belongs in [simulator], not in [task]"},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nenforce_limits = false\n"),
       "bad.toml:14:18: task.enforce_limits: this key belongs in [simulator], not in [task]"},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nduration = -2\n"),
       "bad.toml:14:12: task.duration: expected a number > 0, got -2"},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nschedule = \"fast\"\n"),
       "bad.toml:14:12: task.schedule: expected one of linear, cubic, quintic, minimum_jerk, got "
       "\"fast\""},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nik_method = \"newton\"\n"),
       "bad.toml:14:13: task.ik_method: unknown IK method 'newton' (expected one of "
       "lm_sugihara, lm, sr_inverse, pseudoinverse, nr)"},
      // reaching
      {with_task("type = \"reaching\"\n"),
       "bad.toml:11:1: task.target: missing required key; expected [x, y] or a table { pos = "
       "[x, y], label, color, tolerance } (a reaching task needs a target)"},
      {with_task("type = \"reaching\"\ntarget = [1, 2, 3]\n"),
       "bad.toml:13:10: task.target: expected 2 numbers [x, y], got an array of 3 values"},
      {with_task("type = \"reaching\"\ntarget = \"here\"\n"),
       "bad.toml:13:10: task.target: expected [x, y] or a table { pos = [x, y], label, color, "
       "tolerance }, got a string \"here\""},
      {with_task("type = \"reaching\"\ntarget = { tolerance = 0.1 }\n"),
       "bad.toml:13:10: task.target.pos: missing required key; expected 2 numbers [x, y]"},
      {with_task("type = \"reaching\"\ntarget = { pos = [1, 2], tolerance = 0 }\n"),
       "bad.toml:13:38: task.target.tolerance: expected a number > 0, got 0"},
      {with_task("type = \"reaching\"\ntarget = { pos = [1, 2], colour = \"red\" }\n"),
       "bad.toml:13:26: task.target.colour: unknown key; expected one of: pos, label, color, "
       "tolerance"},
      // multi_target_reaching
      {with_task("type = \"multi_target_reaching\"\n"),
       "bad.toml:11:1: task.targets: missing required key; expected a non-empty array of targets "
       "(each [x, y] or a table { pos = [x, y], label, color, tolerance })"},
      {with_task("type = \"multi_target_reaching\"\ntargets = []\n"),
       "bad.toml:13:11: task.targets: expected a non-empty array of targets (each [x, y] or a "
       "table { pos = [x, y], label, color, tolerance }), got an empty array"},
      {with_task("type = \"multi_target_reaching\"\ntargets = [[1, 2], 3]\n"),
       "bad.toml:13:20: task.targets[1]: expected [x, y] or a table { pos = [x, y], label, "
       "color, tolerance }, got 3"},
      {with_task("type = \"multi_target_reaching\"\ntargets = [[1, 2], [3, 4]]\nactive = 2\n"),
       "bad.toml:14:10: task.active: expected an integer in [0, 1] (an index into the 2 "
       "targets), got 2"},
      {with_task("type = \"multi_target_reaching\"\ntargets = [[1, 2]]\nactive = -1\n"),
       "bad.toml:14:10: task.active: expected an integer in [0, 0] (an index into the 1 "
       "targets), got -1"},
      {with_task("type = \"multi_target_reaching\"\ntargets = [[1, 2]]\ntarget = [1, 2]\n"),
       "bad.toml:14:10: task.target: not used by task type \"multi_target_reaching\" (it is a "
       "key of: reaching)"},
      // periodic_curve
      {with_task("type = \"periodic_curve\"\n"),
       "bad.toml:11:1: task.curve: missing required key; expected one of \"circle\", "
       "\"ellipse\", \"lemniscate\", \"vertical_lemniscate\", \"rose\""},
      {with_task("type = \"periodic_curve\"\ncurve = \"square\"\n"),
       "bad.toml:13:9: task.curve: expected one of circle, ellipse, lemniscate, "
       "vertical_lemniscate, rose, got \"square\""},
      {with_task("type = \"periodic_curve\"\ncurve = \"ellipse\"\nradius = 1\n"),
       "bad.toml:14:10: task.radius: not used by curve \"ellipse\" (it is a key of: circle)"},
      {with_task("type = \"periodic_curve\"\ncurve = \"lemniscate\"\nphase = 1\n"),
       "bad.toml:14:9: task.phase: not used by curve \"lemniscate\" (it is a key of: circle, "
       "ellipse)"},
      {with_task("type = \"periodic_curve\"\ncurve = \"rose\"\nk = 2.5\n"),
       "bad.toml:14:5: task.k: expected a positive integer, got 2.5"},
      {with_task("type = \"periodic_curve\"\ncurve = \"rose\"\nk = 0\n"),
       "bad.toml:14:5: task.k: expected a positive integer, got 0"},
      {with_task("type = \"periodic_curve\"\ncurve = \"circle\"\nradius = -1\n"),
       "bad.toml:14:10: task.radius: expected a number > 0, got -1"},
      {with_task("type = \"periodic_curve\"\ncurve = \"circle\"\nperiod = 0\n"),
       "bad.toml:14:10: task.period: expected a number > 0, got 0"},
      {with_task("type = \"periodic_curve\"\ncurve = \"circle\"\nschedule = \"linear\"\n"),
       "bad.toml:14:12: task.schedule: not used by task type \"periodic_curve\" (it is a key of: "
       "reaching, multi_target_reaching, joint_reaching)"},
      // Keys of other types (the lists come from the settings variant's alternatives).
      {with_task("type = \"joint_reaching\"\nq_target = [1, 2]\nconversion = \"ik\"\n"),
       "bad.toml:14:14: task.conversion: not used by task type \"joint_reaching\" (it is a key "
       "of: reaching, multi_target_reaching, periodic_curve, trajectory_tracking)"},
      {with_task("type = \"reaching\"\ntarget = [1, 1]\nfile = \"x\"\n"),
       "bad.toml:14:8: task.file: not used by task type \"reaching\" (it is a key of: "
       "trajectory_tracking, joint_trajectory_tracking)"},
      {with_task("type = \"joint_trajectory_tracking\"\nfile = \"x\"\nreference_dt = 0.1\n"),
       "bad.toml:14:16: task.reference_dt: not used by task type \"joint_trajectory_tracking\" "
       "(it is a key of: reaching, multi_target_reaching, periodic_curve, trajectory_tracking)"},
      // trajectory_tracking / joint_trajectory_tracking
      {with_task("type = \"trajectory_tracking\"\n"),
       "bad.toml:11:1: task.file: missing required key; expected a string (the recording, a "
       ".sklog.npz)"},
      {with_task("type = \"trajectory_tracking\"\nfile = \"\"\n"),
       "bad.toml:13:8: task.file: expected the path of a recording (a .sklog.npz), got a string "
       "\"\""},
      {with_task("type = \"trajectory_tracking\"\nfile = \"x.npz\"\ninterpolator = \"akima\"\n"),
       "bad.toml:14:16: task.interpolator: unknown interpolator 'akima' (expected one of linear, "
       "cubic_spline, lagrange)"},
      {with_task("type = \"joint_trajectory_tracking\"\nfile = \"x.npz\"\nik_method = \"lm\"\n"),
       "bad.toml:14:13: task.ik_method: not used by task type \"joint_trajectory_tracking\" (it "
       "is a key of: reaching, multi_target_reaching, periodic_curve, trajectory_tracking)"},
      // joint_reaching
      {with_task("type = \"joint_reaching\"\n"),
       "bad.toml:11:1: task.q_target: missing required key; expected 2 numbers (one per joint)"},
      {with_task("type = \"joint_reaching\"\nq_target = [1]\n"),
       "bad.toml:13:12: task.q_target: expected 2 numbers (one per joint), got an array of 1 "
       "value"},
      {with_task("type = \"joint_reaching\"\nq_target = [1, 2]\nreference_dt = 0.1\n"),
       "bad.toml:14:16: task.reference_dt: not used by task type \"joint_reaching\" (it is a key "
       "of: reaching, multi_target_reaching, periodic_curve, trajectory_tracking)"},
      // conversion
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nconversion = \"magic\"\n"),
       "bad.toml:14:14: task.conversion: unknown conversion 'magic' (expected one of ik, "
       "resolved_rate)"},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\ndamping = 0.1\n"),
       "bad.toml:14:11: task.damping: only used with conversion = \"resolved_rate\", not \"ik\""},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nk_task = 1\n"),
       "bad.toml:14:10: task.k_task: only used with conversion = \"resolved_rate\", not \"ik\""},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nconversion = \"resolved_rate\"\n"
                 "ik_method = \"lm\"\n"),
       "bad.toml:15:13: task.ik_method: only used with conversion = \"ik\", not "
       "\"resolved_rate\""},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nconversion = \"resolved_rate\"\n"
                 "damping = 0\n"),
       "bad.toml:15:11: task.damping: expected a number > 0, got 0"},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nconversion = \"resolved_rate\"\n"
                 "k_task = -1\n"),
       "bad.toml:15:10: task.k_task: expected a number >= 0, got -1"},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nreference_dt = 0\n"),
       "bad.toml:14:16: task.reference_dt: expected a number > 0, got 0"},
      // reference_interpolation
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nreference_interpolation = \"spline\"\n"),
       "bad.toml:14:27: task.reference_interpolation: unknown reference interpolation 'spline' "
       "(expected one of linear, cubic)"},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nreference_interpolation = 3\n"),
       "bad.toml:14:27: task.reference_interpolation: expected one of \"linear\", \"cubic\", got "
       "3"},
      {with_task("type = \"reaching\"\ntarget = [1, 2]\nconversion = \"resolved_rate\"\n"
                 "reference_interpolation = \"cubic\"\n"),
       "bad.toml:15:27: task.reference_interpolation: only used with conversion = \"ik\", not "
       "\"resolved_rate\""},
      {with_task("type = \"joint_reaching\"\nq_target = [1, 2]\nreference_interpolation = "
                 "\"cubic\"\n"),
       "bad.toml:14:27: task.reference_interpolation: not used by task type \"joint_reaching\" "
       "(it is a key of: reaching, multi_target_reaching, periodic_curve, trajectory_tracking)"},
  });
}

TEST_CASE("located errors: [controller] by type", "[io][scenario]") {
  const auto controller = [](const std::string& body) {
    return kTwoLinks + "[task]\ntype = \"reaching\"\ntarget = [1, 1]\n[controller]\n" + body;
  };
  // [controller] is line 14; its body starts at line 15.
  check_errors({
      {controller("type = \"computed_torque\"\nhorizon = 3\n"),
       "bad.toml:16:11: controller.horizon: not used by controller type \"computed_torque\" (it "
       "is a key of: mpc)"},
      {controller("type = \"joint_pd\"\ntau_max = 3\n"),
       "bad.toml:16:11: controller.tau_max: not used by controller type \"joint_pd\" (it is a "
       "key of: mpc)"},
      {controller("type = \"mpc\"\nkp = 3\n"),
       "bad.toml:16:6: controller.kp: not used by controller type \"mpc\" (it is a key of: "
       "computed_torque, inverse_dynamics_pd, joint_pd)"},
      {controller("type = \"mpc\"\nhorizon = 0\n"),
       "bad.toml:16:11: controller.horizon: expected an integer in [1, 10000], got 0"},
      {controller("type = \"mpc\"\nhorizon = 2.5\n"),
       "bad.toml:16:11: controller.horizon: expected an integer in [1, 10000], got 2.5"},
      // The horizon sizes the solver's workspaces: a huge one is refused, not allocated.
      {controller("type = \"mpc\"\nhorizon = 2e9\n"),
       "bad.toml:16:11: controller.horizon: expected an integer in [1, 10000], got 2e+09"},
      {controller("type = \"mpc\"\nhorizon = 10001\n"),
       "bad.toml:16:11: controller.horizon: expected an integer in [1, 10000], got 10001"},
      {controller("type = \"mpc\"\nmax_iter = 0\n"),
       "bad.toml:16:12: controller.max_iter: expected an integer >= 1, got 0"},
      {controller("type = \"mpc\"\ntau_max = 0\n"),
       "bad.toml:16:11: controller.tau_max: expected a number > 0, got 0"},
      {controller("type = \"mpc\"\ntau_max = [1, 2, 3]\n"),
       "bad.toml:16:11: controller.tau_max: expected a number > 0 or an array of 2 numbers (one "
       "per joint), got an array of 3 values"},
      {controller("type = \"mpc\"\nq_weight = -1\n"),
       "bad.toml:16:12: controller.q_weight: expected a number >= 0, got -1"},
      {controller("type = \"mpc\"\ntau_weight = [1, 2]\n"),
       "bad.toml:16:14: controller.tau_weight: expected a number >= 0, got an array of 2 "
       "values"},
      {controller("type = \"mpc\"\nhard_limits = \"yes\"\n"),
       "bad.toml:16:15: controller.hard_limits: expected true or false, got a string \"yes\""},
      {controller("type = \"mpc\"\nhorizon = 6\n[controller.model_error]\nmass = 2\n"),
       "bad.toml:18:1: controller.model_error.mass: unknown key; expected one of: mass_scale, "
       "inertia_scale"},
      {controller("type = \"mpc\"\n[controller.model_error]\ninertia_scale = -1\n"),
       "bad.toml:17:17: controller.model_error.inertia_scale: expected a number > 0, got -1"},
  });
}

TEST_CASE("[controller]: the endpoint (reaching) controllers' keys and defaults",
          "[io][scenario][reaching]") {
  const auto controller = [](const std::string& body) {
    return parse_scenario(
               kTwoLinks + "[task]\ntype = \"reaching\"\ntarget = [1, 1]\n[controller]\n" + body,
               "c.toml")
        .controller;
  };
  using namespace skelarm;
  // The defaults of scenario-format.md's table.
  CHECK(controller("type = \"virtual_spring_damper\"\n").settings ==
        ControllerSettings{VirtualSpringDamperSettings{.k_task = 150, .d_task = 25, .c_joint = 0}});
  CHECK(controller("type = \"time_varying_stiffness\"\n").settings ==
        ControllerSettings{
            TimeVaryingStiffnessSettings{.k0 = 150, .alpha = 6, .zeta1 = 0.15, .c_joint = 0}});
  CHECK(controller("type = \"online_shaping\"\n").settings ==
        ControllerSettings{OnlineShapingSettings{
            .k_task = 150, .d_task = 25, .c_joint = 0, .r = 0.5, .t1 = 0.2, .t2 = 0.2}});
  CHECK(controller("type = \"position_dependent_shaping\"\n").settings ==
        ControllerSettings{PositionDependentShapingSettings{
            .k_task = 150, .d_task = 25, .c_joint = 0, .a = 0.01, .t1 = 0.2, .t2 = 0.2}});
  CHECK(controller("type = \"adaptive_shaping\"\n").settings ==
        ControllerSettings{AdaptiveShapingSettings{.k_task = 150,
                                                   .d_task = 25,
                                                   .c_joint = 0,
                                                   .epsilon = 0.01,
                                                   .t_adapt = 5.0,
                                                   .t1 = 0.2,
                                                   .t2 = 0.2}});
  // Every key of every type is read.
  CHECK(
      controller("type = \"adaptive_shaping\"\nk_task = 1\nd_task = 2\nc_joint = 3\n"
                 "epsilon = 0.5\nt_adapt = 4\nt1 = 5\nt2 = 6\n")
          .settings ==
      ControllerSettings{AdaptiveShapingSettings{
          .k_task = 1, .d_task = 2, .c_joint = 3, .epsilon = 0.5, .t_adapt = 4, .t1 = 5, .t2 = 6}});
  CHECK(controller("type = \"time_varying_stiffness\"\nk0 = 100\nalpha = 4\nzeta1 = 0.2\n"
                   "c_joint = 1\n")
            .settings == ControllerSettings{TimeVaryingStiffnessSettings{
                             .k0 = 100, .alpha = 4, .zeta1 = 0.2, .c_joint = 1}});
  CHECK(controller("type = \"online_shaping\"\nr = 1\nt1 = 0.1\n").settings ==
        ControllerSettings{OnlineShapingSettings{.r = 1.0, .t1 = 0.1}});
  CHECK(controller("type = \"position_dependent_shaping\"\na = 0.2\nt2 = 0.3\n").settings ==
        ControllerSettings{PositionDependentShapingSettings{.a = 0.2, .t2 = 0.3}});
  // A multi-target task has a target too.
  CHECK(parse_scenario(kTwoLinks + "[task]\ntype = \"multi_target_reaching\"\ntargets = [[1, 1]]\n"
                                   "[controller]\ntype = \"online_shaping\"\n",
                       "m.toml")
            .controller.type() == ControllerType::online_shaping);
}

TEST_CASE("located errors: the endpoint (reaching) controllers", "[io][scenario][reaching]") {
  const auto controller = [](const std::string& body) {
    return kTwoLinks + "[task]\ntype = \"reaching\"\ntarget = [1, 1]\n[controller]\n" + body;
  };
  // [controller] is line 14; its body starts at line 15.
  check_errors({
      {controller("type = \"virtual_spring_damper\"\nk_task = -1\n"),
       "bad.toml:16:10: controller.k_task: expected a number >= 0, got -1"},
      {controller("type = \"time_varying_stiffness\"\nalpha = \"fast\"\n"),
       "bad.toml:16:9: controller.alpha: expected a number >= 0, got a string \"fast\""},
      {controller("type = \"online_shaping\"\nr = 0\n"),
       "bad.toml:16:5: controller.r: expected a number > 0 and <= 1, got 0"},
      {controller("type = \"online_shaping\"\nr = 1.5\n"),
       "bad.toml:16:5: controller.r: expected a number > 0 and <= 1, got 1.5"},
      {controller("type = \"online_shaping\"\nt1 = 0\n"),
       "bad.toml:16:6: controller.t1: expected a number > 0, got 0"},
      {controller("type = \"position_dependent_shaping\"\na = 0\n"),
       "bad.toml:16:5: controller.a: expected a number > 0, got 0"},
      {controller("type = \"adaptive_shaping\"\nepsilon = 1\n"),
       "bad.toml:16:11: controller.epsilon: expected a number > 0 and < 1, got 1"},
      {controller("type = \"adaptive_shaping\"\nt_adapt = -2\n"),
       "bad.toml:16:11: controller.t_adapt: expected a number > 0, got -2"},
      // Keys of other types, and an unknown key.
      {controller("type = \"virtual_spring_damper\"\nk0 = 100\n"),
       "bad.toml:16:6: controller.k0: not used by controller type \"virtual_spring_damper\" (it "
       "is a key of: time_varying_stiffness)"},
      {controller("type = \"time_varying_stiffness\"\nk_task = 100\n"),
       "bad.toml:16:10: controller.k_task: not used by controller type \"time_varying_stiffness\" "
       "(it is a key of: virtual_spring_damper, online_shaping, position_dependent_shaping, "
       "adaptive_shaping)"},
      {controller("type = \"online_shaping\"\nepsilon = 0.1\n"),
       "bad.toml:16:11: controller.epsilon: not used by controller type \"online_shaping\" (it "
       "is a key of: adaptive_shaping)"},
      {controller("type = \"adaptive_shaping\"\nkp = 1\n"),
       "bad.toml:16:6: controller.kp: not used by controller type \"adaptive_shaping\" (it is a "
       "key of: computed_torque, inverse_dynamics_pd, joint_pd)"},
      {controller("type = \"virtual_spring_damper\"\nk_taks = 3\n"),
       "bad.toml:16:1: controller.k_taks: unknown key; expected one of: type, k_task, d_task, "
       "c_joint, model_error"},
      // An endpoint controller needs a task with a target.
      {kTwoLinks + "[task]\ntype = \"periodic_curve\"\ncurve = \"circle\"\n[controller]\n"
                   "type = \"adaptive_shaping\"\n",
       "bad.toml:15:8: controller.type: controller type \"adaptive_shaping\" is an endpoint "
       "(reaching) controller and needs a task with a target (reaching, "
       "multi_target_reaching), got task type \"periodic_curve\""},
  });
}

TEST_CASE("[report.thresholds]: metric paths and bounds, located, only the syntax is checked",
          "[io][scenario]") {
  const Scenario s = parse_scenario(kMinimal + R"([report.thresholds]
"endpoint.final_error" = 0.002
"endpoint.reached" = true
joint_error.rms_norm = 1e-3
limits.contacts = 0
run = { diverged = false }
)",
                                    "t.toml");
  using skelarm::ThresholdSpec;
  const std::vector<ThresholdSpec> expected = {{"endpoint.final_error", 0.002, std::nullopt},
                                               {"endpoint.reached", 0.0, true},
                                               {"joint_error.rms_norm", 1e-3, std::nullopt},
                                               {"limits.contacts", 0.0, std::nullopt},
                                               {"run.diverged", 0.0, false}};
  CHECK(s.report.thresholds == expected);
  // Each threshold knows where its value was, for report::check_threshold_metrics.
  const skelarm::io::SourceLocation first{.file = "t.toml",
                                          .line = 19,
                                          .column = 26,
                                          .key_path = "report.thresholds.\"endpoint.final_error\""};
  CHECK(s.report.thresholds[0].where == first);
  const skelarm::io::SourceLocation last{
      .file = "t.toml", .line = 23, .column = 20, .key_path = "report.thresholds.run.diverged"};
  CHECK(s.report.thresholds[4].where == last);
  CHECK_THROWS_WITH(s.report.thresholds[4].where.fail("a reason"),
                    "t.toml:23:20: report.thresholds.run.diverged: a reason");

  // Metric paths and kinds are the report's business: the loader keeps what is written.
  const Scenario unknown = parse_scenario(
      kMinimal + "[report.thresholds]\n\"endpoint.final_eror\" = 1\n\"endpoint.reached\" = 1\n",
      "u.toml");
  const std::vector<ThresholdSpec> as_written = {{"endpoint.final_eror", 1.0, std::nullopt},
                                                 {"endpoint.reached", 1.0, std::nullopt}};
  CHECK(unknown.report.thresholds == as_written);

  const std::string head = kMinimal + "[report.thresholds]\n";  // keys from line 19
  check_errors({
      {head + "\"endpoint.final_error\" = \"small\"\n",
       "bad.toml:19:26: report.thresholds.\"endpoint.final_error\": expected a number (the "
       "largest allowed value of \"endpoint.final_error\") or true or false (for a boolean "
       "metric), got a string \"small\""},
      {head + "endpoint.final_error = 0.1\n\"endpoint.final_error\" = 0.2\n",
       "bad.toml:20:26: report.thresholds.\"endpoint.final_error\": a second threshold for "
       "metric \"endpoint.final_error\"; give each metric one"},
      {head + "endpoint = {}\n",
       "bad.toml:19:12: report.thresholds.endpoint: expected thresholds of the metrics "
       "\"endpoint.*\", got an empty table"},
  });
}

TEST_CASE("files: load_scenario names the file, checks the recording", "[io][scenario]") {
  skelarm::test::TempDir dir("scenario-files");
  const fs::path missing = dir.path() / "missing.toml";
  try {
    (void)load_scenario(missing);
    FAIL("no error");
  } catch (const InputError& e) {
    CHECK(std::string(e.what()) ==
          missing.string() + ": cannot open the file: No such file or directory");
  }

  skelarm::test::write_text(
      dir.path() / "track.toml",
      with_task("type = \"trajectory_tracking\"\nfile = \"rec.sklog.npz\"\n"));
  try {
    (void)load_scenario(dir.path() / "track.toml");
    FAIL("no error");
  } catch (const InputError& e) {
    const fs::path p = dir.path() / "rec.sklog.npz";
    CHECK(std::string(e.what()) == (dir.path() / "track.toml").string() +
                                       ":13:8: task.file: expected an existing recording file, "
                                       "got \"rec.sklog.npz\" (" +
                                       p.string() + " does not exist)");
  }
  fs::create_directory(dir.path() / "rec.sklog.npz");
  CHECK_THROWS_WITH(load_scenario(dir.path() / "track.toml"),
                    Catch::Matchers::EndsWith("rec.sklog.npz is not a regular file)"));
  fs::remove(dir.path() / "rec.sklog.npz");
  skelarm::test::write_text(dir.path() / "rec.sklog.npz", "");
  const Scenario s = load_scenario(dir.path() / "track.toml");
  CHECK(s.name == "track");
  CHECK(task_file(s) == "rec.sklog.npz");  // stored as written
  CHECK(skelarm::io::resolve_task_file(s, dir.path()) == dir.path() / "rec.sklog.npz");
  Scenario absolute = s;
  *recording_file(absolute.task) = "/data/rec.sklog.npz";
  CHECK(skelarm::io::resolve_task_file(absolute, dir.path()) == "/data/rec.sklog.npz");
  Scenario moved = s;
  skelarm::io::make_task_file_absolute(moved, dir.path());
  CHECK(task_file(moved) == (fs::absolute(dir.path()) / "rec.sklog.npz").string());
  skelarm::io::make_task_file_absolute(absolute, dir.path());
  CHECK(task_file(absolute) == "/data/rec.sklog.npz");
  // Parsing text touches no file unless given a folder.
  const std::string text = skelarm::test::read_text(dir.path() / "track.toml");
  CHECK_NOTHROW(parse_scenario(text, "track.toml"));
  CHECK_THROWS_AS(parse_scenario(text, "track.toml", dir.path() / "elsewhere"), InputError);
}

TEST_CASE("reference_dt longer than the task is a located error", "[scenario][errors]") {
  const std::string text =
      "[skeleton]\n[[skeleton.link]]\nlength = 1.0\nmass = 1.0\ninertia = 0.1\n"
      "[task]\ntype = \"reaching\"\ntarget = [0.5, 0.5]\nduration = 1.0\nreference_dt = 2.02\n"
      "[controller]\ntype = \"computed_torque\"\n";
  CHECK_THROWS_WITH(skelarm::io::parse_scenario(text, "short.toml"),
                    "short.toml:10:16: task.reference_dt: expected a sampling interval of at most "
                    "twice task.duration (1 s), got 2.02");
}
