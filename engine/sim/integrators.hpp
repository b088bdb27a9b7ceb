#pragma once
/// @file Time integration: one semi-implicit Euler step with hard joint stops, and the adaptive
/// Dormand–Prince simulation driven by a torque callback.

#include <Eigen/Core>
#include <functional>
#include <span>
#include <vector>

#include "engine/model/dynamics.hpp"

namespace skelarm {

/// Joint state of the arm.
struct RobotState {
  Eigen::VectorXd q;   ///< joint angles (rad)
  Eigen::VectorXd dq;  ///< joint velocities (rad/s)
  bool operator==(const RobotState&) const = default;
};

/// Scratch of one integration step (sized once).
struct StepWorkspace {
  explicit StepWorkspace(const ArmModel& model)
      : dyn(model), ddq(Eigen::VectorXd::Zero(model.dof())) {}
  Workspace dyn;
  Eigen::VectorXd ddq;
};

/// Semi-implicit Euler: q̇ += q̈ dt, then q += q̇ dt, with q̈ = FD(q, q̇, τ). With
/// `enforce_limits`, an angle past its limit is clamped and that joint's velocity zeroed.
/// Returns false (state unchanged) when forward dynamics fails (singular mass matrix).
bool semi_implicit_euler_step(const ArmModel& model, StepWorkspace& ws, RobotState& state,
                              const VecRef& tau, double dt, bool enforce_limits,
                              std::span<const PointForce> external = {});

/// Clamp each angle to its limits; zero the velocity of every joint that was clamped.
/// Returns the number of joints clamped.
int apply_joint_stops(const ArmModel& model, RobotState& state);

/// Torque callback of simulate_robot: τ = f(t, state).
using TorqueFunction = std::function<Eigen::VectorXd(double t, const RobotState& state)>;
/// Torque callback that writes τ = f(t, state) into the caller's vector (size dof), so a call
/// need not allocate.
using TorqueIntoFunction =
    std::function<void(double t, const RobotState& state, Eigen::Ref<Eigen::VectorXd> tau)>;

struct AdaptiveOptions {
  double dt{0.01};    ///< output interval (s)
  double rtol{1e-6};  ///< relative tolerance of the error control
  double atol{1e-8};  ///< absolute tolerance of the error control
};

/// Result of simulate_robot: the state at every output time.
struct SimulationResult {
  std::vector<double> time;
  std::vector<Eigen::VectorXd> q;
  std::vector<Eigen::VectorXd> dq;
};

/// Integrate the unconstrained dynamics from `initial` for `duration` seconds with adaptive
/// Dormand–Prince 5(4) (dense output), sampling every `options.dt`. Throws std::invalid_argument
/// for a non-positive duration/dt or wrong state size, std::domain_error on a singular mass matrix.
SimulationResult simulate_robot(const ArmModel& model, const RobotState& initial, double duration,
                                const TorqueIntoFunction& torque,
                                const AdaptiveOptions& options = {});
/// The same with a callback that returns τ; throws std::invalid_argument (from the integration)
/// when it returns a vector of the wrong size.
SimulationResult simulate_robot(const ArmModel& model, const RobotState& initial, double duration,
                                const TorqueFunction& torque, const AdaptiveOptions& options = {});

}  // namespace skelarm
