// The controller interface's adapter for simulate_robot: as_torque_function.
#include "engine/control/controller.hpp"

#include <catch2/catch.hpp>
#include <string>

using namespace skelarm;

namespace {

// τ_i = t + i + q_i: shows which time and state reached control().
class Probe final : public Controller {
 public:
  std::string name() const override { return "Probe"; }
  void control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) override {
    for (Eigen::Index i = 0; i < tau.size(); ++i)
      tau[i] = t + static_cast<double>(i) + state.q[i];
    ++calls;
  }
  int calls{0};
};

}  // namespace

TEST_CASE("as_torque_function calls control with the time and state", "[controller]") {
  Probe probe;
  const TorqueIntoFunction f = as_torque_function(probe, 3);
  const RobotState state{Eigen::Vector3d(0.5, -1.0, 2.0), Eigen::Vector3d::Zero()};
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(3);
  f(0.25, state, tau);
  CHECK(tau == Eigen::Vector3d(0.75, 0.25, 4.25));
  CHECK(probe.calls == 1);
  // The caller's vector is written in place.
  f(1.0, state, tau);
  CHECK(tau == Eigen::Vector3d(1.5, 1.0, 5.0));
  CHECK(probe.calls == 2);
}

TEST_CASE("as_torque_function rejects a negative dof", "[controller]") {
  Probe probe;
  CHECK_THROWS_WITH(as_torque_function(probe, -1), "as_torque_function: dof must be >= 0, got -1");
}

TEST_CASE("the default controller hooks do nothing", "[controller]") {
  Probe probe;
  const RobotState state{Eigen::Vector2d(0.1, 0.2), Eigen::Vector2d::Zero()};
  probe.reset(0.0, state);
  probe.update(0.0, state);
  CHECK(probe.channels().empty());
  StateLog log;
  log.add_channel(ChannelInfo{.name = "x"});
  log.begin_frame(0.0);
  probe.record(log, 0);
  CHECK(log.at(0, 0)[0] == 0.0);
  CHECK(probe.calls == 0);
}
