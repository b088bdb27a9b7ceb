// Tests of to_run_spec (engine/io/scenario.cpp): the one conversion from the file model
// (degrees) to the engine's RunSpec (radians), its defaults, and that every example scenario
// still simulates to the log it gave before the conversion existed.

#include <catch2/catch.hpp>
#include <cstdint>
#include <cstring>
#include <filesystem>
#include <optional>
#include <string>

#include "engine/base/units.hpp"
#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "scenario_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using namespace skelarm;

Scenario two_links() {
  Scenario s;
  s.skeleton.base_length = 0.1;
  s.skeleton.links = {LinkSpec{.length = 1.0,
                               .mass = 2.0,
                               .inertia = 0.1,
                               .com = {0.5, 0.0},
                               .limit_min_deg = -90.0,
                               .limit_max_deg = 135.0,
                               .q0_deg = 30.0},
                      LinkSpec{.length = 0.8,
                               .mass = 1.0,
                               .inertia = 0.05,
                               .com = {0.4, 0.01},
                               .limit_min_deg = -180.0,
                               .limit_max_deg = 180.0,
                               .q0_deg = std::nullopt}};
  s.task.settings = ReachingTaskSpec{.target = TargetSpec{.pos = {0.5, 1.0}}};
  return s;
}

/// Adds the bytes of `values` to the FNV-1a 64 hash h.
void fnv1a(std::uint64_t& h, const std::vector<double>& values) {
  for (double v : values) {
    unsigned char bytes[sizeof v];
    std::memcpy(bytes, &v, sizeof v);
    for (unsigned char b : bytes)
      h = (h ^ b) * 0x100000001b3ULL;
  }
}

constexpr std::uint64_t kFnvOffset = 0xcbf29ce484222325ULL;

/// FNV-1a 64 over the bytes of the doubles of the deterministic channels (wall-clock MPC solve
/// times excluded), in the order numpy stores them (row-major, little endian).
std::uint64_t fingerprint(const StateLog& log) {
  std::uint64_t h = kFnvOffset;
  fnv1a(h, log.time());
  for (const char* name : {"q", "dq", "tau", "q_ref", "error", "tip"})
    fnv1a(h, log.raw(log.index(name)));
  return h;
}

/// As fingerprint, for the logs of an endpoint (reaching) controller: no q_ref or error, but the
/// controller's endpoint, equilibrium and, when present, stiffness / apparent_initial.
std::uint64_t endpoint_fingerprint(const StateLog& log) {
  std::uint64_t h = kFnvOffset;
  fnv1a(h, log.time());
  for (const char* name :
       {"q", "dq", "tau", "endpoint", "equilibrium", "stiffness", "apparent_initial", "tip"})
    if (const int c = log.find(name); c >= 0) fnv1a(h, log.raw(c));
  return h;
}

}  // namespace

TEST_CASE("to_run_spec: the arm, start and targets in radians and SI", "[io][run_spec]") {
  Scenario s = two_links();
  s.simulator.gravity = {0.0, -9.81};
  s.initial = {.q_deg = {10.0, -20.0}, .dq_deg = {90.0, 0.0}};
  const RunSpec spec = to_run_spec(s);
  REQUIRE(spec.arm.dof() == 2);
  CHECK(spec.arm.base_length() == 0.1);
  CHECK(spec.arm.link(0).q_min == deg2rad(-90.0));
  CHECK(spec.arm.link(0).q_max == deg2rad(135.0));
  CHECK(spec.arm.link(1).com == Eigen::Vector2d(0.4, 0.01));
  CHECK(spec.arm.link(0).mass == 2.0);
  CHECK(spec.arm.gravity() == Eigen::Vector2d(0.0, -9.81));
  CHECK(spec.initial.q == Eigen::Vector2d(deg2rad(10.0), deg2rad(-20.0)));
  CHECK(spec.initial.dq == Eigen::Vector2d(deg2rad(90.0), 0.0));
  REQUIRE(spec.task.type() == TaskType::reaching);
  CHECK(std::get<ReachingTask>(spec.task.settings).target == Eigen::Vector2d(0.5, 1.0));
}

TEST_CASE("to_run_spec: defaults — q from each link's q0, dq zero, the file's settings",
          "[io][run_spec]") {
  Scenario s = two_links();
  const RunSpec spec = to_run_spec(s);
  CHECK(spec.initial.q == Eigen::Vector2d(deg2rad(30.0), 0.0));
  CHECK(spec.initial.dq == Eigen::Vector2d::Zero());
  CHECK(spec.task.duration == 2.0);
  const ReachingTask& reach = std::get<ReachingTask>(spec.task.settings);
  CHECK(reach.schedule == Schedule::minimum_jerk);
  CHECK(reach.to_joints == TaskToJoints{});
  CHECK(spec.controller == ControllerSpec{});
  CHECK(spec.controller.type() == ControllerType::computed_torque);
  CHECK(std::get<ComputedTorqueSettings>(spec.controller.settings).kp ==
        std::vector<double>{200.0});
  CHECK(spec.simulation == SimulationSpec{.dt = 0.002, .enforce_limits = true});
  CHECK(spec.disturbances.empty());
}

TEST_CASE("to_run_spec: every task type", "[io][run_spec]") {
  Scenario s = two_links();
  s.task.duration = 3.0;
  const TaskToJoints rr{.method = ResolvedRateConversion{.damping = 0.01, .k_task = 5.0},
                        .reference_dt = 0.01};
  SECTION("multi-target reaching keeps the positions and the active index") {
    s.task.settings = MultiTargetReachingTaskSpec{
        .targets = {TargetSpec{.pos = {1.0, 0.5}, .label = "A"}, TargetSpec{.pos = {0.2, 1.1}}},
        .active = 1,
        .schedule = Schedule::cubic,
        .to_joints = rr};
    const RunSpec spec = to_run_spec(s);
    CHECK(spec.task.duration == 3.0);
    CHECK(spec.task.settings ==
          TaskSettings{MultiTargetReachingTask{.targets = {{1.0, 0.5}, {0.2, 1.1}},
                                               .active = 1,
                                               .schedule = Schedule::cubic,
                                               .to_joints = rr}});
  }
  SECTION("periodic curve: the same struct") {
    const PeriodicCurveTask curve{.curve = default_curve_params(CurveType::rose), .to_joints = rr};
    s.task.settings = curve;
    CHECK(to_run_spec(s).task.settings == TaskSettings{curve});
  }
  SECTION("recorded tasks keep the interpolator, not the file") {
    s.task.settings = TrajectoryTrackingTaskSpec{
        .file = "rec.sklog.npz", .interpolator = Interpolator::linear, .to_joints = rr};
    CHECK(to_run_spec(s).task.settings ==
          TaskSettings{
              TrajectoryTrackingTask{.interpolator = Interpolator::linear, .to_joints = rr}});
    s.task.settings = JointTrajectoryTrackingTaskSpec{.file = "rec.sklog.npz"};
    CHECK(to_run_spec(s).task.settings == TaskSettings{JointTrajectoryTrackingTask{}});
  }
  SECTION("joint reaching: the target in radians") {
    s.task.settings =
        JointReachingTaskSpec{.q_target_deg = {45.0, -180.0}, .schedule = Schedule::quintic};
    const RunSpec spec = to_run_spec(s);
    const JointReachingTask& j = std::get<JointReachingTask>(spec.task.settings);
    CHECK(j.q_target == Eigen::Vector2d(deg2rad(45.0), deg2rad(-180.0)));
    CHECK(j.schedule == Schedule::quintic);
  }
}

TEST_CASE("to_run_spec: controller, simulator and disturbances pass through", "[io][run_spec]") {
  Scenario s = two_links();
  s.controller = ControllerSpec{.settings = MpcSettings{.horizon = 4, .tau_max = {3.0}},
                                .model_error = {.mass_scale = 1.2, .inertia_scale = 0.8}};
  s.simulator = SimulatorSpec{.dt = 0.01, .enforce_limits = false, .gravity = {0.0, 0.0}};
  s.disturbances = {Disturbance{.start = 0.5, .stop = 0.6, .force = {1.0, 2.0}}};
  const RunSpec spec = to_run_spec(s);
  CHECK(spec.controller == s.controller);
  CHECK(spec.simulation == SimulationSpec{.dt = 0.01, .enforce_limits = false});
  CHECK(spec.disturbances == s.disturbances);
}

TEST_CASE("to_run_spec: a start outside the limits is clamped, with a note in degrees",
          "[io][run_spec]") {
  Scenario s = two_links();
  s.initial.q_deg = {-100.0, 10.0};
  std::vector<std::string> warnings;
  const RunSpec spec = to_run_spec(s, &warnings);
  CHECK(spec.initial.q[0] == deg2rad(-90.0));
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0] ==
        "initial.q[0] = -100 deg is outside the limits [-90, 135] deg; clamped to -90");
  CHECK(to_run_spec(s).initial == spec.initial);  // without a list of notes, the same spec
}

TEST_CASE("to_run_spec: errors name the problem", "[io][run_spec][errors]") {
  Scenario s = two_links();
  s.task.settings = ReachingTaskSpec{};
  CHECK_THROWS_WITH(to_run_spec(s), "task.target: a reaching task needs a target");
  s = two_links();
  s.initial.q_deg = {1.0, 2.0, 3.0};
  CHECK_THROWS_WITH(to_run_spec(s), "initial.q has 3 values but the arm has 2 joints");
  s = two_links();
  s.skeleton.links[0].length = -1.0;
  CHECK_THROWS_AS(to_run_spec(s), std::invalid_argument);
}

TEST_CASE("every example scenario gives the log it gave before the RunSpec", "[io][run_spec]") {
  // Fingerprints of the logs of the release before to_run_spec (its golden set); the
  // reaching_comparison_* ones pin the endpoint controllers' runs as first wired (their
  // numbers are checked against the reference implementation in reaching_conformance_test).
  struct Expected {
    const char* name;
    std::size_t frames;
    std::uint64_t fingerprint;
  };
  const Expected expected[] = {
      {"demo_tracking", 1001, 0xc5397828c22ed743ULL},
      {"disturbance", 1001, 0x582ba708c89ae042ULL},
      {"ellipse", 2001, 0x4b8d8433e6eeb5e1ULL},
      {"ellipse_resolved_rate", 2001, 0xffda08bb620b860eULL},
      // Issue 13's filtered recordings: no release before them; these pin their logs as first
      // run (the filter path itself is checked against the reference by
      // filter_conformance_test.cpp).
      {"filtered_recording", 1001, 0x48fc226b3801b4e0ULL},
      {"filtered_recording_butterworth", 1001, 0x766f102e6abe81f0ULL},
      {"filtered_recording_lowpass", 1001, 0x4b4abb914e3a782bULL},
      {"filtered_recording_moving_average", 1001, 0xf5a41c8b61609accULL},
      {"filtered_recording_savgol", 1001, 0xbc67fece3c50b922ULL},
      {"joint_reach", 1001, 0xd9355a1f368a6676ULL},
      {"model_error", 1001, 0x5d50a9d1d6a7db91ULL},
      {"mpc_hard_limits", 151, 0xf7349be837d85724ULL},
      {"mpc_reach", 201, 0x90bae5e4da558d51ULL},        // Gauss-Newton MPC solver (issue 12)
      {"mpc_soft_limits", 151, 0x1189e67179fafdb5ULL},  // Gauss-Newton MPC solver
      {"multi_target", 1001, 0x10c785c1ef84f279ULL},
      {"reach", 1001, 0xbd5c51e1b4e4c34fULL},
      {"reach_4dof", 2501, 0xd93f666ded0f3f2dULL},
      {"reaching_comparison_adaptive_shaping", 2501, 0xce8760954e94b353ULL},
      {"reaching_comparison_online_shaping", 2501, 0xab60acbfa79011afULL},
      {"reaching_comparison_position_dependent_shaping", 2501, 0x61368140f656914fULL},
      {"reaching_comparison_time_varying_stiffness", 2501, 0xb51f01d42239431dULL},
      {"reaching_comparison_virtual_spring_damper", 2501, 0x4c37bb608940f931ULL},
      {"rose_4dof", 15001, 0xa1dfca7d978ce494ULL},
  };
  const fs::path dir = fs::path(SKELARM_SOURCE_DIR) / "scenarios";
  int files = 0;
  for (const auto& entry : fs::directory_iterator(dir))
    files += entry.path().extension() == ".toml";
  CHECK(files == static_cast<int>(std::size(expected)));  // a new example gets a fingerprint
  for (const Expected& e : expected) {
    INFO(e.name);
    const fs::path file = dir / (std::string(e.name) + ".toml");
    const Scenario s = io::load_scenario(file);
    std::optional<StateLog> recording;
    if (recording_file(s.task))
      recording = io::read_state_log(io::resolve_task_file(s, file.parent_path()));
    const ControlledRun run = simulate_run(to_run_spec(s), recording ? &*recording : nullptr);
    CHECK(run.status == RunStatus::ok);
    CHECK(run.log.frames() == e.frames);
    const bool endpoint = run.log.find("equilibrium") >= 0;
    CHECK((endpoint ? endpoint_fingerprint(run.log) : fingerprint(run.log)) == e.fingerprint);
  }
}
