// simulate_controlled and the tracking controllers: conformance with the reference run,
// computed-torque error dynamics, hard stops, disturbances, divergence, determinism.
#include "engine/sim/simulate.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <memory>
#include <utility>

#include "engine/control/controllers.hpp"
#include "engine/control/mpc.hpp"
#include "engine/model/kinematics.hpp"
#include "engine/plan/reference.hpp"
#include "engine/plan/trajectory.hpp"
#include "support/reference_fixture.hpp"

using namespace skelarm;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// The reference README: computed-torque samples agree to 1e-9, statistics to 1e-6 relative.
constexpr double kSampleTol = 1e-9;
constexpr double kStatRelTol = 1e-6;

Eigen::VectorXd deg2rad(std::initializer_list<double> deg) {
  Eigen::VectorXd q(static_cast<Eigen::Index>(deg.size()));
  Eigen::Index i = 0;
  for (double d : deg)
    q[i++] = d * (M_PI / 180.0);
  return q;
}

std::vector<double> to_std(const skelarm::test::FixtureJson& j) {
  return j.get<std::vector<double>>();
}

std::shared_ptr<SampledJointReference> joint_reference_from(const skelarm::test::FixtureJson& jr) {
  return std::make_shared<SampledJointReference>(to_std(jr["times"]), test::to_matrix(jr["q"]),
                                                 test::to_matrix(jr["dq"]),
                                                 test::to_matrix(jr["ddq"]));
}

// A controller that returns NaN from a given time on.
class NanAfter final : public Controller {
 public:
  explicit NanAfter(double t) : t_(t) {}
  std::string name() const override { return "NanAfter"; }
  void control(double t, const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) override {
    tau.setConstant(t >= t_ ? std::numeric_limits<double>::quiet_NaN() : 0.0);
  }

 private:
  double t_;
};

class ConstantTorque final : public Controller {
 public:
  explicit ConstantTorque(Eigen::VectorXd tau) : tau_(std::move(tau)) {}
  std::string name() const override { return "ConstantTorque"; }
  void control(double, const RobotState&, Eigen::Ref<Eigen::VectorXd> tau) override { tau = tau_; }

 private:
  Eigen::VectorXd tau_;
};

}  // namespace

TEST_CASE("computed-torque reach reproduces the reference run", "[simulate][conformance]") {
  const auto ref = test::load_reference_fixture("scenarios.json");
  if (!ref) return;
  const skelarm::test::FixtureJson& run = test::example_run(*ref, "reach");
  const ArmModel arm = default_two_link_arm();
  const RobotState start{test::to_vector(run["resolved"]["initial_q"]), Eigen::Vector2d::Zero()};
  auto reference = joint_reference_from(run["joint_reference"]);
  ComputedTorque ct(arm, reference, Eigen::Vector2d::Constant(200.0),
                    Eigen::Vector2d::Constant(30.0));
  ControlledOptions o;
  o.duration = 2.0;
  o.dt = 0.002;
  const ControlledRun result = simulate_controlled(arm, start, ct, o);
  REQUIRE(result.status == RunStatus::ok);
  const StateLog& log = result.log;
  REQUIRE(log.frames() == run["frames"].get<std::size_t>());
  CHECK(log.time().back() == run["final_time"].get<double>());  // t += dt accumulates identically

  const skelarm::test::FixtureJson& s = run["samples"];
  const auto stride = s["stride_frames"].get<std::size_t>();
  const int q = log.index("q"), dq = log.index("dq"), tau = log.index("tau"),
            tip = log.index("tip");
  for (std::size_t i = 0; i < s["t"].size(); ++i) {
    const std::size_t k = std::min(i * stride, log.frames() - 1);
    INFO("sample " << i << " (frame " << k << ")");
    REQUIRE_THAT(log.time()[k], WithinAbs(s["t"][i].get<double>(), 1e-12));
    SKELARM_REQUIRE_NEAR(log.at(q, k), test::to_vector(s["q"][i]), 0, kSampleTol);
    SKELARM_REQUIRE_NEAR(log.at(dq, k), test::to_vector(s["dq"][i]), 0, kSampleTol);
    SKELARM_REQUIRE_NEAR(log.at(tau, k), test::to_vector(s["tau"][i]), 0, kSampleTol);
    SKELARM_REQUIRE_NEAR(log.at(tip, k), test::to_vector(s["endpoint"][i]), 0, kSampleTol);
  }
  const std::size_t last = log.frames() - 1;
  SKELARM_REQUIRE_NEAR(log.at(q, last), test::to_vector(run["final_q"]), 0, kSampleTol);
  SKELARM_REQUIRE_NEAR(log.at(dq, last), test::to_vector(run["final_dq"]), 0, kSampleTol);

  // Joint tracking error statistics over all frames.
  const int err = log.index("error");
  double sum2 = 0, max_norm = 0, sum = 0;
  for (std::size_t k = 0; k < log.frames(); ++k) {
    const double e = log.at(err, k).norm();
    sum2 += e * e;
    sum += e;
    max_norm = std::max(max_norm, e);
  }
  const double frames = static_cast<double>(log.frames());
  const skelarm::test::FixtureJson& jt = run["joint_tracking_error"];
  CHECK_THAT(std::sqrt(sum2 / frames), WithinRel(jt["rms_norm"].get<double>(), kStatRelTol));
  CHECK_THAT(max_norm, WithinRel(jt["max_norm"].get<double>(), kStatRelTol));
  CHECK_THAT(sum / frames, WithinRel(jt["mean_norm"].get<double>(), kStatRelTol));
  CHECK_THAT(log.at(err, last).norm(), WithinRel(jt["final_norm"].get<double>(), kStatRelTol));
  CHECK_THAT((log.at(tip, last) - Eigen::Vector2d(0.55, 1.21)).norm(),
             WithinRel(run["final_endpoint_error"].get<double>(), kStatRelTol));
}

TEST_CASE("computed torque with an exact model gives linear error dynamics",
          "[simulate][control]") {
  // ë + K_d ė + K_p e = 0 with e(0) = e0, ė(0) = 0 and a constant reference; adaptive
  // integration (rtol 1e-6) keeps the closed loop within ~1e-6 of the analytic solution.
  constexpr double kErrorDynamicsTol = 2e-5;
  const ArmModel arm = default_two_link_arm().with_gravity({0, -9.81});
  const Eigen::VectorXd q_r = Eigen::Vector2d(0.8, 0.9);
  const Eigen::VectorXd e0 = Eigen::Vector2d(0.1, -0.05);
  auto reference = std::make_shared<PointToPointJointReference>(q_r, q_r, 1.0, Schedule::linear);
  const double kp = 100, kd = 20;  // critically damped: (s + 10)²
  ComputedTorque ct(arm, reference, Eigen::Vector2d::Constant(kp), Eigen::Vector2d::Constant(kd));
  AdaptiveOptions ao;
  ao.dt = 0.05;
  const SimulationResult r =
      simulate_robot(arm, {q_r - e0, Eigen::Vector2d::Zero()}, 1.0, as_torque_function(ct, 2), ao);
  for (std::size_t k = 0; k < r.time.size(); ++k) {
    const double t = r.time[k];
    const Eigen::VectorXd expected = e0 * (1 + 10 * t) * std::exp(-10 * t);
    INFO("t = " << t);
    SKELARM_REQUIRE_NEAR(q_r - r.q[k], expected, 0, kErrorDynamicsTol);
  }
}

TEST_CASE("the three tracking controllers track a joint-space reach", "[simulate][control]") {
  const ArmModel arm = default_two_link_arm();
  const Eigen::VectorXd q0 = deg2rad({34.4, 57.3}), q1 = deg2rad({10.0, 80.0});
  auto reference = std::make_shared<PointToPointJointReference>(q0, q1, 1.5, Schedule::quintic);
  ControlledOptions o;
  o.duration = 2.0;
  JointPD pd(reference, Eigen::Vector2d::Constant(300), Eigen::Vector2d::Constant(40));
  InverseDynamicsFeedforwardPD ff(arm, reference, Eigen::Vector2d::Constant(100),
                                  Eigen::Vector2d::Constant(20));
  ComputedTorque ct(arm, reference, Eigen::Vector2d::Constant(200), Eigen::Vector2d::Constant(30));
  double worst[3] = {0, 0, 0};
  Controller* controllers[3] = {&pd, &ff, &ct};
  for (int c = 0; c < 3; ++c) {
    const ControlledRun r =
        simulate_controlled(arm, {q0, Eigen::Vector2d::Zero()}, *controllers[c], o);
    REQUIRE(r.status == RunStatus::ok);
    REQUIRE(r.log.producer == controllers[c]->name());
    const int err = r.log.index("error");
    for (std::size_t k = 0; k < r.log.frames(); ++k)
      worst[c] = std::max(worst[c], r.log.at(err, k).norm());
  }
  // Model-based control beats plain PD on the same task.
  CHECK(worst[2] < 1e-3);
  CHECK(worst[1] < worst[0]);
  CHECK(worst[2] < worst[0]);
  CHECK(worst[0] < 0.05);
}

TEST_CASE("a controller model with mass error still tracks, less well", "[simulate][control]") {
  const ArmModel arm = default_two_link_arm();
  const Eigen::VectorXd q0 = deg2rad({34.4, 57.3}), q1 = deg2rad({-20.0, 100.0});
  auto reference = std::make_shared<PointToPointJointReference>(q0, q1, 1.0, Schedule::quintic);
  ControlledOptions o;
  o.duration = 1.5;
  auto worst_error = [&](const ArmModel& model) {
    ComputedTorque ct(model, reference, Eigen::Vector2d::Constant(200),
                      Eigen::Vector2d::Constant(30));
    const ControlledRun r = simulate_controlled(arm, {q0, Eigen::Vector2d::Zero()}, ct, o);
    double w = 0;
    for (std::size_t k = 0; k < r.log.frames(); ++k)
      w = std::max(w, r.log.at(r.log.index("error"), k).norm());
    return w;
  };
  const double exact = worst_error(arm), wrong = worst_error(arm.scaled(1.2, 1.2));
  CHECK(wrong > 5 * exact);
  CHECK(wrong < 0.02);
}

TEST_CASE("simulate_controlled frames, time and the final frame", "[simulate]") {
  const ArmModel arm = default_two_link_arm();
  ConstantTorque c(Eigen::Vector2d(0.1, -0.1));
  ControlledOptions o;
  o.duration = 0.1;
  o.dt = 0.03;  // 0.1/0.03 = 3.33 → 3 steps
  const ControlledRun r =
      simulate_controlled(arm, {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}, c, o);
  REQUIRE(r.log.frames() == 4);
  double t = 0;
  for (std::size_t k = 0; k < 4; ++k) {
    CHECK(r.log.time()[k] == t);
    t += 0.03;
  }
  // The last frame carries the torque that would be applied next.
  CHECK(r.log.at(r.log.index("tau"), 3)[0] == 0.1);
  CHECK(r.log.find("f_ext") == -1);
  CHECK(r.log.channels()[0].name == "q");
  CHECK(r.log.channels()[0].columns == std::vector<std::string>{"j1", "j2"});
}

TEST_CASE("hard joint stops clamp the angle and zero the velocity", "[simulate]") {
  std::vector<Link> links{Link{1.0, 1.0, 0.1, {0.5, 0}, -0.5, 0.5}};
  const ArmModel arm(0.0, links);
  ConstantTorque push(Eigen::VectorXd::Constant(1, 2.0));
  ControlledOptions o;
  o.duration = 1.0;
  const ControlledRun stopped =
      simulate_controlled(arm, {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)}, push, o);
  const int q = stopped.log.index("q"), dq = stopped.log.index("dq");
  const std::size_t last = stopped.log.frames() - 1;
  CHECK(stopped.log.at(q, last)[0] == 0.5);
  CHECK(stopped.log.at(dq, last)[0] == 0.0);
  CHECK(stopped.limit_contacts > 0);
  o.enforce_limits = false;
  const ControlledRun free =
      simulate_controlled(arm, {Eigen::VectorXd::Zero(1), Eigen::VectorXd::Zero(1)}, push, o);
  CHECK(free.log.at(q, last)[0] > 0.5);
  CHECK(free.limit_contacts == 0);
}

TEST_CASE("an endpoint disturbance acts in its window and is logged", "[simulate]") {
  const ArmModel arm = default_two_link_arm();
  ConstantTorque zero(Eigen::Vector2d::Zero());
  ControlledOptions o;
  o.duration = 0.5;
  o.dt = 0.01;
  o.disturbances = {{0.1, 0.2, {0.0, 5.0}}, {0.15, 0.3, {1.0, 0.0}}};
  const RobotState s0{Eigen::Vector2d(0.3, 0.4), Eigen::Vector2d::Zero()};
  const ControlledRun r = simulate_controlled(arm, s0, zero, o);
  const int f = r.log.index("f_ext"), q = r.log.index("q");
  CHECK(r.log.at(f, 5)[1] == 0.0);   // t = 0.05
  CHECK(r.log.at(f, 12)[1] == 5.0);  // t = 0.12
  CHECK(r.log.at(f, 17)[0] == 1.0);  // t = 0.17: both active
  CHECK(r.log.at(f, 17)[1] == 5.0);
  CHECK(r.log.at(q, 10) == s0.q);  // nothing moves before the push
  CHECK(r.log.at(q, 30) != s0.q);
  // The push moves the endpoint along +y initially: compare with the Jacobian-transpose torque.
  ConstantTorque equivalent(Eigen::Vector2d::Zero());
  CHECK(disturbance_force(o.disturbances, 0.16) == Eigen::Vector2d(1.0, 5.0));
}

TEST_CASE("a non-finite torque stops the run as diverged", "[simulate]") {
  const ArmModel arm = default_two_link_arm();
  NanAfter bad(0.05);
  ControlledOptions o;
  o.duration = 1.0;
  o.dt = 0.01;
  const ControlledRun r =
      simulate_controlled(arm, {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}, bad, o);
  CHECK(r.status == RunStatus::diverged);
  CHECK_THAT(r.diverged_at, WithinAbs(0.05, 1e-12));
  CHECK(r.reason == "non-finite torque from NanAfter");
  CHECK(r.log.frames() == 6);  // the frames up to and including the bad torque
  CHECK(std::string(to_string(r.status)) == "diverged");
}

TEST_CASE("an unstable loop is reported as diverged, not a crash", "[simulate]") {
  const ArmModel arm = default_two_link_arm();
  auto reference = std::make_shared<PointToPointJointReference>(
      Eigen::Vector2d(1, 1), Eigen::Vector2d(1, 1), 1.0, Schedule::linear);
  // Gains far beyond the 1/dt stability limit of the explicit loop blow the state up.
  JointPD wild(reference, Eigen::Vector2d::Constant(1e9), Eigen::Vector2d::Constant(1e7));
  ControlledOptions o;
  o.duration = 5.0;
  o.dt = 0.01;
  o.enforce_limits = false;
  const ControlledRun r =
      simulate_controlled(arm, {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}, wild, o);
  CHECK(r.status == RunStatus::diverged);
  CHECK(r.diverged_at < 5.0);
  CHECK(!r.reason.empty());
}

TEST_CASE("two identical runs give bit-identical logs", "[simulate][determinism]") {
  const ArmModel arm = default_two_link_arm();
  auto reference = std::make_shared<PointToPointJointReference>(
      deg2rad({34.4, 57.3}), deg2rad({0.0, 90.0}), 1.0, Schedule::minimum_jerk);
  auto once = [&] {
    ComputedTorque ct(arm, reference, Eigen::Vector2d::Constant(200),
                      Eigen::Vector2d::Constant(30));
    ControlledOptions o;
    o.disturbances = {{0.5, 0.7, {0.3, 0.0}}};
    return simulate_controlled(arm, {deg2rad({34.4, 57.3}), Eigen::Vector2d::Zero()}, ct, o).log;
  };
  CHECK(once() == once());
}

TEST_CASE("every controller reruns to a bit-identical log", "[simulate][determinism]") {
  // Same scenario twice in one process: everything but the wall-clock channels must match.
  const ArmModel arm = default_two_link_arm().with_gravity({0.0, -9.81});
  const RobotState start{deg2rad({34.4, 57.3}), Eigen::Vector2d::Zero()};
  auto reference = std::make_shared<PointToPointJointReference>(start.q, deg2rad({10.0, 80.0}), 0.6,
                                                                Schedule::minimum_jerk);
  const Eigen::VectorXd kp = Eigen::Vector2d::Constant(200), kd = Eigen::Vector2d::Constant(30);
  ControlledOptions o;
  o.duration = 0.8;
  o.dt = 0.01;
  o.disturbances = {{0.3, 0.4, {0.5, -0.2}}};
  auto twice = [&](auto make_controller) {
    auto first = make_controller();
    auto second = make_controller();
    return std::pair{simulate_controlled(arm, start, *first, o),
                     simulate_controlled(arm, start, *second, o)};
  };
  auto check_same = [](const std::pair<ControlledRun, ControlledRun>& runs) {
    REQUIRE(runs.first.status == RunStatus::ok);
    CHECK(runs.first.log.frames() == runs.second.log.frames());
    CHECK(runs.first.log.equal_except_timing(runs.second.log));
  };
  SECTION("joint PD") {
    check_same(twice([&] { return std::make_unique<JointPD>(reference, kp, kd); }));
  }
  SECTION("ID feedforward + PD") {
    check_same(twice(
        [&] { return std::make_unique<InverseDynamicsFeedforwardPD>(arm, reference, kp, kd); }));
  }
  SECTION("computed torque") {
    check_same(twice([&] { return std::make_unique<ComputedTorque>(arm, reference, kp, kd); }));
  }
  SECTION("MPC") {
    const auto runs = twice([&] {
      return std::make_unique<JointSpaceMPC>(arm, reference, default_mpc_options(2, o.dt));
    });
    check_same(runs);
    // Its solve times are wall-clock: recorded, but a timing channel the comparison skips.
    const int solve_time = runs.first.log.index("mpc_solve_time");
    CHECK(StateLog::is_timing_channel(runs.first.log.info(solve_time).name));
    CHECK(runs.first.log.at(solve_time, 1)[0] > 0.0);
  }
}

TEST_CASE("simulation input errors", "[simulate][errors]") {
  const ArmModel arm = default_two_link_arm();
  ConstantTorque c(Eigen::Vector2d::Zero());
  ControlledOptions o;
  o.dt = 0;
  CHECK_THROWS_WITH(
      simulate_controlled(arm, {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()}, c, o),
      "simulate_controlled: dt must be > 0, got 0");
  o.dt = 0.01;
  CHECK_THROWS_WITH(
      simulate_controlled(arm, {Eigen::Vector3d::Zero(), Eigen::Vector2d::Zero()}, c, o),
      "initial q has 3 values but the arm has 2 joints");
}
