#pragma once
/// @file Building a controlled run's parts (task reference, joint reference, controller,
/// simulation options) from a RunSpec, and running it.

#include <memory>

#include "engine/control/controller.hpp"
#include "engine/control/reaching_controllers.hpp"
#include "engine/model/arm_model.hpp"
#include "engine/plan/conversion.hpp"
#include "engine/plan/reference.hpp"
#include "engine/sim/run_spec.hpp"
#include "engine/sim/simulate.hpp"
#include "engine/sim/state_log.hpp"

namespace skelarm {

/// Everything a run needs, built from a RunSpec.
struct BuiltRun {
  ArmModel plant;
  RobotState initial;
  std::shared_ptr<const TaskReference> task;  ///< null for joint-space tasks (without MPC's
                                              ///< endpoint term)
  std::shared_ptr<const JointReference> joint_reference;
  IkReferenceHealth ik_health;  ///< samples = 0 unless converted by IK
  std::unique_ptr<Controller> controller;
  /// `controller` as an endpoint (reaching) controller, null for the others: select_target
  /// retargets it.
  EndpointController* endpoint{nullptr};
  ControlledOptions options;
};

/// Build the run. `recording` is the log a trajectory_tracking / joint_trajectory_tracking
/// task follows; it must carry `tip` resp. `q`. Throws std::invalid_argument naming the
/// problem (a missing recording or channel, a vector of the wrong size, an invalid gain).
BuiltRun build_run(const RunSpec& spec, const StateLog* recording = nullptr);

/// Make target `active` of the spec's multi_target_reaching task the one an endpoint controller
/// drives to (its shaped state stays continuous; see EndpointController::set_target). Throws
/// std::invalid_argument without an endpoint controller, for another task type or an index
/// out of range.
void select_target(BuiltRun& run, const RunSpec& spec, int active);

/// Build and simulate.
ControlledRun simulate_run(const RunSpec& spec, const StateLog* recording = nullptr);

}  // namespace skelarm
