// Building runs from scenario data (no file format involved).
#include "engine/io/scenario.hpp"

#include <catch2/catch.hpp>

#include "engine/base/units.hpp"
#include "test_support.hpp"

using namespace skelarm;

namespace {

Scenario reach_scenario() {
  Scenario s;
  s.name = "reach";
  s.skeleton.links = {LinkSpec{1.0, 1.0, 0.1, {0.5, 0.0}}, LinkSpec{0.8, 0.8, 0.05, {0.4, 0.0}}};
  s.initial.q_deg = {34.4, 57.3};
  s.task.settings = ReachingTaskSpec{.target = TargetSpec{{0.55, 1.21}, "", "purple", 0.02}};
  return s;
}

}  // namespace

TEST_CASE("a reach scenario runs as the reference does", "[scenario]") {
  const auto ref = test::load_reference_json("scenarios.json");
  if (!ref) return;
  const ControlledRun run = run_scenario(reach_scenario());
  REQUIRE(run.status == RunStatus::ok);
  const StateLog& log = run.log;
  SKELARM_REQUIRE_NEAR(log.at(log.index("q"), log.frames() - 1),
                       test::to_vector((*ref)["runs"][0]["final_q"]), 0, 1e-9);
  CHECK(log.producer == "ComputedTorque");
}

TEST_CASE("every task type and controller builds and runs", "[scenario]") {
  for (ControllerType c : {ControllerType::computed_torque, ControllerType::inverse_dynamics_pd,
                           ControllerType::joint_pd, ControllerType::mpc}) {
    for (int task = 0; task < 4; ++task) {
      Scenario s = reach_scenario();
      s.task.duration = 0.5;
      s.simulator.dt = 0.01;
      // The type's default settings (the gains each type defaults to).
      const ControllerSettings by_type[] = {ComputedTorqueSettings{}, InverseDynamicsPdSettings{},
                                            JointPdSettings{}, MpcSettings{}};
      s.controller.settings = by_type[static_cast<int>(c)];
      REQUIRE(s.controller.type() == c);
      if (task == 1) {
        CurveParams curve = default_curve_params(CurveType::circle);
        curve.center = {0.8, 0.8};
        curve.radius = 0.3;
        curve.period = 0.5;
        s.task.settings = PeriodicCurveTask{.curve = curve};
      } else if (task == 2) {
        s.task.settings = JointReachingTaskSpec{.q_target_deg = {10.0, 80.0}};
      } else if (task == 3) {
        s.task.settings = MultiTargetReachingTaskSpec{
            .targets = {TargetSpec{{1.2, 0.4}}, TargetSpec{{0.3, 1.2}}},
            .active = 1,
            .to_joints = {.method = ResolvedRateConversion{.k_task = 10.0}}};
      }
      INFO("controller " << to_string(c) << ", task " << to_string(s.task.type()));
      const ControlledRun run = run_scenario(s);
      CHECK(run.status == RunStatus::ok);
      CHECK(run.log.frames() == 51);
    }
  }
}

TEST_CASE("a start outside the limits is clamped with a warning", "[scenario]") {
  Scenario s = reach_scenario();
  s.skeleton.links[1].limit_max_deg = 45.0;
  std::vector<std::string> warnings;
  const ArmModel arm = build_arm(s);
  const RobotState st = build_initial_state(s, arm, &warnings);
  CHECK(st.q[1] == deg2rad(45.0));
  REQUIRE(warnings.size() == 1);
  CHECK(warnings[0] ==
        "initial.q[1] = 57.3 deg is outside the limits [-180, 45] deg; clamped to 45");
}

TEST_CASE("scenario building errors name the problem", "[scenario][errors]") {
  CHECK(parse_controller_type("virtual_spring_damper") == ControllerType::virtual_spring_damper);
  CHECK(parse_controller_type("adaptive_shaping") == ControllerType::adaptive_shaping);
  CHECK_THROWS_WITH(parse_controller_type("pid"),
                    "unknown controller type 'pid' (expected one of computed_torque, "
                    "inverse_dynamics_pd, joint_pd, mpc, virtual_spring_damper, "
                    "time_varying_stiffness, online_shaping, position_dependent_shaping, "
                    "adaptive_shaping)");
  CHECK_THROWS_WITH(parse_task_type("reach"), Catch::StartsWith("unknown task type 'reach'"));
  Scenario s = reach_scenario();
  s.task.settings = MultiTargetReachingTaskSpec{.targets = {TargetSpec{{1.2, 0.4}}}, .active = 3};
  CHECK_THROWS_WITH(build_run(s), "task.active = 3 is not an index of task.targets (1 targets)");
  s = reach_scenario();
  s.controller.settings = ComputedTorqueSettings{.kp = {1, 2, 3}};
  CHECK_THROWS_WITH(build_run(s), "kp has 3 values but the arm has 2 joints");
  s = reach_scenario();
  s.task.settings = TrajectoryTrackingTaskSpec{};
  CHECK_THROWS_WITH(build_run(s), "task.file: no recording was loaded");
}
