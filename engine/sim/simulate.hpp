#pragma once
/// @file The fixed-step controlled simulation loop that records a StateLog.

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

#include "engine/control/controller.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/sim/integrators.hpp"
#include "engine/sim/state_log.hpp"

namespace skelarm {

/// An external force at the endpoint (base frame, N), active for start <= t < stop (s).
struct Disturbance {
  double start{0.0};
  double stop{0.0};
  Eigen::Vector2d force{Eigen::Vector2d::Zero()};
  bool operator==(const Disturbance&) const = default;
};

/// Settings of simulate_controlled. Gravity is the plant model's.
struct ControlledOptions {
  double duration{2.0};       ///< simulated time (s), > 0
  double dt{0.002};           ///< control and integration step (s), > 0
  bool enforce_limits{true};  ///< joint limits are hard stops (clamp angle, zero velocity)
  std::vector<Disturbance> disturbances;
  /// Called about every 1 % of the steps with (steps done, steps in all); may throw to abort.
  std::function<void(long, long)> progress;
};

enum class RunStatus { ok, diverged };
const char* to_string(RunStatus status);

/// Outcome of a controlled run: the log (up to the divergence, if any) and its status.
struct ControlledRun {
  StateLog log;
  RunStatus status{RunStatus::ok};
  double diverged_at{0.0};  ///< time of the first non-finite state or torque (s)
  std::string reason;       ///< why the run diverged; empty when ok
  int limit_contacts{0};    ///< steps in which a hard stop clamped at least one joint
};

/// Run `controller` against `plant` from `initial`: reset, then per step update → control →
/// record → semi-implicit Euler (hard stops when enforced) → t += dt, for round(duration/dt)
/// steps, then a final frame with the torque that would be applied next. Channels: q, dq, tau,
/// the controller's channels, tip (endpoint) and f_ext when there are disturbances. A non-finite
/// state or torque (or a singular mass matrix) stops the run with status diverged.
/// Throws std::invalid_argument for bad options or a wrong initial state size.
ControlledRun simulate_controlled(const ArmModel& plant, const RobotState& initial,
                                  Controller& controller, const ControlledOptions& options);

/// Sum of the disturbance forces active at time t.
Eigen::Vector2d disturbance_force(const std::vector<Disturbance>& disturbances, double t);

}  // namespace skelarm
