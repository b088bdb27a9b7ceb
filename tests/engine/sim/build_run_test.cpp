// Tests of engine/sim/build_run.cpp: a RunSpec (SI, radians) becomes the references, the
// controller and the simulation options, for every task and controller type; bad input
// throws std::invalid_argument naming it.

#include "engine/sim/build_run.hpp"

#include <catch2/catch.hpp>
#include <stdexcept>
#include <string>

#include "engine/model/kinematics.hpp"

namespace {

using namespace skelarm;

RunSpec reach_spec() {
  return RunSpec{.arm = default_two_link_arm(),
                 .initial = {.q = Eigen::Vector2d(0.6, 1.0), .dq = Eigen::Vector2d::Zero()},
                 .task = {.duration = 0.2,
                          .settings = ReachingTask{.target = {0.55, 1.21},
                                                   .schedule = Schedule::minimum_jerk,
                                                   .to_joints = {}}},
                 .controller = {},
                 .simulation = {.dt = 0.01, .enforce_limits = true},
                 .disturbances = {}};
}

/// A recording with `tip` (2 columns) and `q` (n columns), 3 frames.
StateLog recording(int n) {
  StateLog log;
  const int tip = log.add_channel({"tip", 2, "m", "", {"x", "y"}});
  const int q = log.add_channel({"q", n, "rad", "", joint_columns(n)});
  for (int k = 0; k < 3; ++k) {
    log.begin_frame(0.1 * k);
    log.set(tip, Eigen::Vector2d(0.8 + 0.01 * k, 0.9));
    log.set(q, Eigen::VectorXd::Constant(n, 0.5 + 0.01 * k));
  }
  return log;
}

}  // namespace

TEST_CASE("build_run: a reaching RunSpec gives the IK joint reference and the options",
          "[build_run]") {
  const RunSpec spec = reach_spec();
  const BuiltRun b = build_run(spec);
  CHECK(b.plant == spec.arm);
  CHECK(b.initial == spec.initial);
  REQUIRE(b.task != nullptr);
  CHECK((b.task->sample(0.0).p - endpoint_position(spec.arm, spec.initial.q)).norm() < 1e-15);
  CHECK((b.task->sample(0.2).p - Eigen::Vector2d(0.55, 1.21)).norm() < 1e-15);
  REQUIRE(b.joint_reference != nullptr);
  CHECK(b.ik_health.samples == 11);  // round(0.2 / 0.02) + 1
  CHECK(b.options.duration == 0.2);
  CHECK(b.options.dt == 0.01);
  CHECK(b.options.enforce_limits);
  const ControlledRun run = simulate_run(spec);
  CHECK(run.status == RunStatus::ok);
  CHECK(run.log.frames() == 21);
  CHECK(run.log.producer == "ComputedTorque");
}

TEST_CASE("build_run: every task and controller type builds and runs", "[build_run]") {
  const StateLog rec = recording(2);
  const TaskToJoints rr{.method = ResolvedRateConversion{.damping = 1e-3, .k_task = 10.0},
                        .reference_dt = 0.02};
  const TaskSettings tasks[] = {
      ReachingTask{.target = {0.55, 1.21}},
      MultiTargetReachingTask{.targets = {{1.2, 0.4}, {0.3, 1.2}}, .active = 1, .to_joints = rr},
      PeriodicCurveTask{.curve = CurveParams{.center = {0.8, 0.8}, .radius = 0.3, .period = 0.2}},
      TrajectoryTrackingTask{.interpolator = Interpolator::linear},
      JointTrajectoryTrackingTask{},
      JointReachingTask{.q_target = Eigen::Vector2d(0.2, 1.4)}};
  const ControllerSettings controllers[] = {ComputedTorqueSettings{}, InverseDynamicsPdSettings{},
                                            JointPdSettings{},
                                            MpcSettings{.horizon = 3, .max_iter = 5}};
  for (const TaskSettings& task : tasks)
    for (const ControllerSettings& controller : controllers) {
      RunSpec spec = reach_spec();
      spec.task.settings = task;
      spec.controller.settings = controller;
      INFO("task " << to_string(spec.task.type()) << ", controller "
                   << to_string(spec.controller.type()));
      const BuiltRun b = build_run(spec, &rec);
      const bool task_space = spec.task.type() != TaskType::joint_trajectory_tracking &&
                              spec.task.type() != TaskType::joint_reaching;
      CHECK((b.task != nullptr) == task_space);
      CHECK(simulate_run(spec, &rec).status == RunStatus::ok);
    }
}

TEST_CASE("build_run: MPC's endpoint term on a joint task uses the FK of q_r", "[build_run]") {
  RunSpec spec = reach_spec();
  spec.task.settings = JointReachingTask{.q_target = Eigen::Vector2d(0.2, 1.4)};
  spec.controller.settings = MpcSettings{.horizon = 3, .max_iter = 5, .endpoint_weight = 1.0};
  const BuiltRun b = build_run(spec);
  REQUIRE(b.task != nullptr);
  Eigen::VectorXd q_end(2), dq(2), ddq(2);
  b.joint_reference->sample(0.2, q_end, dq, ddq);
  CHECK((b.task->sample(0.2).p - endpoint_position(spec.arm, q_end)).norm() < 1e-15);
}

TEST_CASE("build_run: errors name the problem", "[build_run][errors]") {
  RunSpec spec = reach_spec();
  spec.task.settings = MultiTargetReachingTask{.targets = {{1.2, 0.4}}, .active = 3};
  CHECK_THROWS_WITH(build_run(spec), "task.active = 3 is not an index of task.targets (1 targets)");
  spec = reach_spec();
  spec.task.settings = TrajectoryTrackingTask{};
  CHECK_THROWS_WITH(build_run(spec), "task.file: no recording was loaded");
  StateLog no_tip;
  no_tip.add_channel({"q", 2, "", "", {}});
  CHECK_THROWS_WITH(build_run(spec, &no_tip), "the recording has no 'tip' channel");
  spec.task.settings = JointTrajectoryTrackingTask{};
  const StateLog three = recording(3);
  CHECK_THROWS_WITH(build_run(spec, &three),
                    "the recording's 'q' channel has 3 columns, expected 2");
  spec = reach_spec();
  spec.task.settings = JointReachingTask{.q_target = Eigen::Vector3d(0.1, 0.2, 0.3)};
  CHECK_THROWS_WITH(build_run(spec), "task.q_target has 3 values but the arm has 2 joints");
  spec = reach_spec();
  spec.controller.settings = ComputedTorqueSettings{.kp = {1, 2, 3}};
  CHECK_THROWS_WITH(build_run(spec), "kp has 3 values but the arm has 2 joints");
  spec = reach_spec();
  spec.initial.dq = Eigen::Vector3d::Zero();
  CHECK_THROWS_WITH(build_run(spec), "initial.dq has 3 values but the arm has 2 joints");
}

TEST_CASE("build_run: the endpoint controllers drive to the task's target, without references",
          "[build_run][reaching]") {
  const ControllerSettings endpoint[] = {
      VirtualSpringDamperSettings{}, TimeVaryingStiffnessSettings{}, OnlineShapingSettings{},
      PositionDependentShapingSettings{}, AdaptiveShapingSettings{}};
  const char* producers[] = {"VirtualSpringDamper", "TimeVaryingStiffness",
                             "OnlineReferenceShaping", "PositionDependentShaping",
                             "AdaptiveReferenceShaping"};
  for (std::size_t i = 0; i < std::size(endpoint); ++i) {
    RunSpec spec = reach_spec();
    spec.controller.settings = endpoint[i];
    INFO(to_string(spec.controller.type()));
    CHECK(is_endpoint_controller(spec.controller.type()));
    const BuiltRun b = build_run(spec);
    CHECK(b.task == nullptr);  // no planned path, no IK
    CHECK(b.joint_reference == nullptr);
    CHECK(b.ik_health.samples == 0);
    REQUIRE(b.endpoint != nullptr);
    CHECK(b.endpoint == b.controller.get());
    CHECK(b.endpoint->target() == Eigen::Vector2d(0.55, 1.21));
    const ControlledRun run = simulate_run(spec);
    CHECK(run.status == RunStatus::ok);
    CHECK(run.log.producer == producers[i]);
    CHECK(run.log.find("endpoint") >= 0);
    CHECK(run.log.find("equilibrium") >= 0);
    CHECK(run.log.find("q_ref") < 0);
  }
  CHECK_FALSE(is_endpoint_controller(ControllerType::mpc));
  // The shaped equilibrium is advanced on every step but the final frame (ReachingTiming).
  RunSpec spec = reach_spec();
  spec.controller.settings = OnlineShapingSettings{};
  const ControlledRun run = simulate_run(spec);
  const int eq = run.log.index("equilibrium");
  const std::size_t last = run.log.frames() - 1;
  CHECK(run.log.at(eq, last) == run.log.at(eq, last - 1));
  CHECK(run.log.at(eq, last - 1) != run.log.at(eq, last - 2));
}

TEST_CASE("build_run: select_target retargets an endpoint controller of a multi-target task",
          "[build_run][reaching]") {
  RunSpec spec = reach_spec();
  spec.task.settings = MultiTargetReachingTask{.targets = {{1.2, 0.4}, {0.3, 1.2}}, .active = 1};
  spec.controller.settings = VirtualSpringDamperSettings{};
  BuiltRun b = build_run(spec);
  REQUIRE(b.endpoint != nullptr);
  CHECK(b.endpoint->target() == Eigen::Vector2d(0.3, 1.2));  // the active one
  select_target(b, spec, 0);
  CHECK(b.endpoint->target() == Eigen::Vector2d(1.2, 0.4));
  CHECK(b.endpoint->equilibrium() == Eigen::Vector2d(1.2, 0.4));  // a fixed equilibrium moves
  CHECK_THROWS_WITH(select_target(b, spec, 2),
                    "task.active = 2 is not an index of task.targets (2 targets)");
  // Not for a joint-space controller, nor for a single-target task.
  RunSpec ct = spec;
  ct.controller.settings = ComputedTorqueSettings{};
  BuiltRun tracking = build_run(ct);
  CHECK(tracking.endpoint == nullptr);
  CHECK_THROWS_WITH(select_target(tracking, ct, 0),
                    Catch::Contains("needs an endpoint controller"));
  RunSpec single = reach_spec();
  single.controller.settings = VirtualSpringDamperSettings{};
  BuiltRun one = build_run(single);
  CHECK_THROWS_WITH(select_target(one, single, 0), Catch::Contains("multi_target_reaching"));
  // An endpoint controller needs a target.
  RunSpec curve = reach_spec();
  curve.task.settings =
      PeriodicCurveTask{.curve = CurveParams{.center = {0.8, 0.8}, .radius = 0.3, .period = 0.2}};
  curve.controller.settings = AdaptiveShapingSettings{};
  CHECK_THROWS_WITH(build_run(curve), Catch::Contains("needs a task with a target"));
}
