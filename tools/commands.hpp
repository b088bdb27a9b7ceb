#pragma once
/// @file The JSON results of `skelarm inspect` and `skelarm ik`, computed by the engine.

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "engine/model/arm_model.hpp"
#include "engine/model/ik.hpp"

namespace skelarm::cli {

using Json = nlohmann::ordered_json;

/// Kinematics and dynamics at one state (SI, radians), under `gravity` for bias, inverse and
/// forward dynamics. Keys: the inputs q, dq, ddq, tau, gravity, then endpoint,
/// joint_positions, com_positions, jacobian, coriolis_basis, endpoint_velocity,
/// endpoint_acceleration, mass_matrix, bias, inverse_dynamics_tau, forward_dynamics_ddq,
/// kinetic_energy, kinetic_energy_rate (the per-state fields of the reference dynamics.json).
/// Forward dynamics and the energy rate are null when the mass matrix is singular.
Json inspect_json(const ArmModel& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                  const Eigen::VectorXd& ddq, const Eigen::VectorXd& tau,
                  const Eigen::Vector2d& gravity);

/// The inputs (target, q0, method) and the IkResult fields of one solve (attempts and the seed
/// of the returned attempt last).
Json ik_json(const Eigen::Vector2d& target, const Eigen::VectorXd& q0, const IkOptions& options,
             const IkResult& result);

/// False when some number in `j` is NaN or infinite (printed as null).
bool all_finite(const Json& j);

}  // namespace skelarm::cli
