#include "engine/control/controller.hpp"

namespace skelarm {

TorqueFunction as_torque_function(Controller& controller, int dof) {
  return [&controller, dof](double t, const RobotState& state) {
    Eigen::VectorXd tau(dof);
    controller.control(t, state, tau);
    return tau;
  };
}

}  // namespace skelarm
