// The tracking controllers: each torque law against a hand computation at one state, their
// (no-op) reset/update hooks, their extra log channels, and their input checks.
#include "engine/control/controllers.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <memory>
#include <string>
#include <vector>

#include "engine/plan/trajectory.hpp"
#include "engine/sim/state_log.hpp"
#include "support/common.hpp"
#include "support/fixed_reference.hpp"

using namespace skelarm;
using Catch::Matchers::WithinRel;

namespace {

// The hand computations below multiply a handful of terms: they agree to a few ulps.
constexpr double kHandRelTol = 1e-14;
constexpr double kGravity = 9.81;

// One link of length 1 m, mass 2 kg, inertia 0.1 kg·m² about a COM 0.4 m along it, under
// gravity −9.81 ŷ: H = I + m c², gravity torque m g c cos q, no Coriolis term.
constexpr double kMass = 2.0, kInertia = 0.1, kCom = 0.4;
ArmModel pendulum() {
  return ArmModel(0.0,
                  {Link{.length = 1.0, .mass = kMass, .inertia = kInertia, .com = {kCom, 0.0}}},
                  Eigen::Vector2d(0.0, -kGravity));
}

Eigen::VectorXd one(double v) {
  return Eigen::VectorXd::Constant(1, v);
}

// The state and reference every hand computation uses.
constexpr double kQ = 0.3, kDq = -0.5, kQr = 0.7, kDqr = 0.2, kDdqr = 1.5;
constexpr double kKp = 40.0, kKd = 6.0;
const RobotState kState{one(kQ), one(kDq)};

std::shared_ptr<const JointReference> fixed_reference() {
  return std::make_shared<test::FixedJointReference>(one(kQr), one(kDqr), one(kDdqr));
}

double torque_of(Controller& c) {
  Eigen::VectorXd tau(1);
  c.control(0.0, kState, tau);
  return tau[0];
}

}  // namespace

TEST_CASE("joint PD: tau = Kp e + Kd de", "[controllers]") {
  JointPD pd(fixed_reference(), one(kKp), one(kKd));
  CHECK_THAT(torque_of(pd), WithinRel(kKp * (kQr - kQ) + kKd * (kDqr - kDq), kHandRelTol));
  CHECK(pd.name() == "JointPD");
}

TEST_CASE("ID feedforward + PD: tau = ID(q_r, dq_r, ddq_r) + Kp e + Kd de", "[controllers]") {
  InverseDynamicsFeedforwardPD ff(pendulum(), fixed_reference(), one(kKp), one(kKd));
  // One link: ID(q, q̇, q̈) = (I + m c²) q̈ + m g c cos q, evaluated at the reference.
  const double feedforward =
      (kInertia + kMass * kCom * kCom) * kDdqr + kMass * kGravity * kCom * std::cos(kQr);
  const double feedback = kKp * (kQr - kQ) + kKd * (kDqr - kDq);
  CHECK_THAT(torque_of(ff), WithinRel(feedforward + feedback, kHandRelTol));
  CHECK(ff.name() == "InverseDynamicsFeedforwardPD");
}

TEST_CASE("computed torque: tau = H(q) v + b(q, dq), v = ddq_r + Kd de + Kp e", "[controllers]") {
  ComputedTorque ct(pendulum(), fixed_reference(), one(kKp), one(kKd));
  const double v = kDdqr + kKd * (kDqr - kDq) + kKp * (kQr - kQ);
  // H and b at the measured state, not the reference.
  const double expected =
      (kInertia + kMass * kCom * kCom) * v + kMass * kGravity * kCom * std::cos(kQ);
  CHECK_THAT(torque_of(ct), WithinRel(expected, kHandRelTol));
  CHECK(ct.name() == "ComputedTorque");
}

TEST_CASE("tracking controllers are stateless: reset and update change nothing", "[controllers]") {
  JointPD pd(fixed_reference(), one(kKp), one(kKd));
  InverseDynamicsFeedforwardPD ff(pendulum(), fixed_reference(), one(kKp), one(kKd));
  ComputedTorque ct(pendulum(), fixed_reference(), one(kKp), one(kKd));
  for (Controller* c : std::vector<Controller*>{&pd, &ff, &ct}) {
    INFO(c->name());
    const double before = torque_of(*c);
    c->reset(0.0, RobotState{one(-1.0), one(3.0)});
    c->update(0.5, RobotState{one(2.0), one(-4.0)});
    CHECK(torque_of(*c) == before);
  }
}

TEST_CASE("tracking controllers record q_ref and the error", "[controllers][channels]") {
  const Eigen::Vector2d q_ref(0.4, -0.2), q(0.1, 0.3);
  auto reference = std::make_shared<test::FixedJointReference>(q_ref, Eigen::Vector2d::Zero());
  JointPD pd(reference, Eigen::Vector2d(1, 1), Eigen::Vector2d(0, 0));
  const std::vector<ChannelInfo> channels = pd.channels();
  REQUIRE(channels.size() == 2);
  CHECK(channels[0] == ChannelInfo{.name = "q_ref",
                                   .width = 2,
                                   .unit = "rad",
                                   .label = "joint reference",
                                   .columns = {"j1", "j2"}});
  CHECK(channels[1].name == "error");
  CHECK(channels[1].width == 2);
  CHECK(channels[1].unit == "rad");

  StateLog log;
  const int first = log.add_channel(ChannelInfo{.name = "other", .width = 0});
  for (ChannelInfo c : channels)
    log.add_channel(std::move(c));
  log.begin_frame(0.0);
  Eigen::VectorXd tau(2);
  pd.control(0.0, RobotState{q, Eigen::Vector2d::Zero()}, tau);
  pd.record(log, first + 1);
  CHECK(log.at(log.index("q_ref"), 0) == q_ref);
  CHECK(log.at(log.index("error"), 0) == q_ref - q);
  CHECK(log.at(first, 0)[0] == 0.0);  // channels before first_index are left alone
}

TEST_CASE("expand_gain takes one value or one per joint", "[controllers][gains]") {
  CHECK(expand_gain("kp", {7}, 3) == Eigen::Vector3d::Constant(7));
  CHECK(expand_gain("kp", {1.0, 2.0, 3.0}, 3) == Eigen::Vector3d(1, 2, 3));
  CHECK_THROWS_WITH(expand_gain("kp", {1, 2, 3}, 2), "kp has 3 values but the arm has 2 joints");
  CHECK_THROWS_WITH(expand_gain("kd", {-1}, 2), "kd: expected finite gains >= 0, got -1");
  CHECK_THROWS_WITH(expand_gain("kd", {NAN}, 2), "kd: expected finite gains >= 0, got nan");
}

TEST_CASE("tracking controllers check their inputs", "[controllers][errors]") {
  CHECK_THROWS_WITH(JointPD(nullptr, one(1), one(1)),
                    "tracking controller: no joint reference given");
  CHECK_THROWS_WITH(JointPD(fixed_reference(), one(1), Eigen::Vector2d(1, 1)),
                    "kd has 2 values but the arm has 1 joints");
  CHECK_THROWS_WITH(ComputedTorque(pendulum(), fixed_reference(), Eigen::Vector2d(1, 1), one(1)),
                    "kp has 2 values but the arm has 1 joints");
  CHECK_THROWS_WITH(
      InverseDynamicsFeedforwardPD(default_two_link_arm(), fixed_reference(), one(1), one(1)),
      "joint reference has 1 values but the arm has 2 joints");
  auto three_joints = std::make_shared<PointToPointJointReference>(
      Eigen::Vector3d::Zero(), Eigen::Vector3d::Ones(), 1.0, Schedule::linear);
  CHECK_THROWS_WITH(ComputedTorque(default_two_link_arm(), three_joints, Eigen::Vector2d::Ones(),
                                   Eigen::Vector2d::Ones()),
                    "joint reference has 3 values but the arm has 2 joints");
}
