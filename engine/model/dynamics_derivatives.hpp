#pragma once
/// @file Exact partial derivatives of inverse dynamics, ∂τ/∂q and ∂τ/∂q̇, by forward-mode
/// automatic differentiation of the one recursive Newton–Euler algorithm (rnea on Dual
/// numbers); and from them the derivatives of forward dynamics (∂q̈/∂x = −H⁻¹ ∂ID/∂x at
/// q̈ = FD(q, q̇, τ)).

#include <Eigen/Core>
#include <span>

#include "engine/model/arm_model.hpp"
#include "engine/model/dual.hpp"
#include "engine/model/dynamics.hpp"
#include "engine/model/kinematics.hpp"

namespace skelarm {

/// Scratch of inverse_dynamics_derivatives, sized once from the model.
struct DerivativeWorkspace {
  /// Dual vectors and kinematics of the model's size.
  explicit DerivativeWorkspace(const ArmModel& model);
  KinematicsT<Dual> kin;          ///< the dual kinematics of the last pass
  VectorT<Dual> q, dq, ddq, tau;  ///< seeded inputs and the dual torque of the last pass
};

/// ∂ID/∂q (dtau_dq) and ∂ID/∂q̇ (dtau_dv), n×n each (column j = derivative w.r.t. joint j), at
/// (q, q̇, q̈) with the model's gravity and the external forces, exactly as inverse_dynamics
/// computes τ. Allocation-free.
void inverse_dynamics_derivatives(const ArmModel& model, DerivativeWorkspace& ws, const VecRef& q,
                                  const VecRef& dq, const VecRef& ddq,
                                  std::span<const PointForce> external,
                                  Eigen::Ref<Eigen::MatrixXd> dtau_dq,
                                  Eigen::Ref<Eigen::MatrixXd> dtau_dv);

}  // namespace skelarm
