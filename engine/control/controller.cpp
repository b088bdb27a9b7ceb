#include "engine/control/controller.hpp"

#include <cassert>
#include <stdexcept>
#include <string>

namespace skelarm {

TorqueIntoFunction as_torque_function(Controller& controller, int dof) {
  if (dof < 0)
    throw std::invalid_argument("as_torque_function: dof must be >= 0, got " + std::to_string(dof));
  return [&controller, dof](double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) {
    assert(tau.size() == dof);
    static_cast<void>(dof);
    controller.control(t, state, tau);
  };
}

}  // namespace skelarm
