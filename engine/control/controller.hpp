#pragma once
/// @file The controller interface: reset at onset, update once per control step, torque out.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/sim/integrators.hpp"
#include "engine/sim/state_log.hpp"

namespace skelarm {

/// A torque controller. Stateless controllers also work as a simulate_robot callback through
/// as_torque_function(); stateful ones (MPC) run in the fixed-step simulate_controlled.
class Controller {
 public:
  virtual ~Controller() = default;
  /// Short name recorded as the log's producer (e.g. "ComputedTorque").
  virtual std::string name() const = 0;
  /// Called once at movement onset with the initial state.
  virtual void reset(double /*t*/, const RobotState& /*state*/) {}
  /// Called once per fixed control step, before control().
  virtual void update(double /*t*/, const RobotState& /*state*/) {}
  /// τ for the state at time t, written into `tau` (size dof). Must not allocate.
  virtual void control(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau) = 0;
  /// Extra log channels this controller records (q_ref, error, solver statistics).
  virtual std::vector<ChannelInfo> channels() const { return {}; }
  /// Write the extra channels of the last control() call into the current frame of `log`;
  /// `first_index` is the index of the first of channels() in the log.
  virtual void record(StateLog& /*log*/, int /*first_index*/) const {}
};

/// Adapter for simulate_robot: τ into the caller's vector by controller.control(); allocates
/// nothing per call. Throws std::invalid_argument for a negative dof (the size τ must have);
/// the controller must outlive the returned function.
TorqueIntoFunction as_torque_function(Controller& controller, int dof);

}  // namespace skelarm
