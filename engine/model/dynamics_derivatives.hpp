#pragma once
/// @file Exact partial derivatives of inverse dynamics, ∂τ/∂q and ∂τ/∂q̇, by forward-mode
/// automatic differentiation of the recursive Newton–Euler algorithm; and from them the
/// derivatives of forward dynamics (∂q̈/∂x = −H⁻¹ ∂ID/∂x at q̈ = FD(q, q̇, τ)).

#include <Eigen/Core>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/model/kinematics.hpp"

namespace skelarm {

/// A number with one directional derivative (forward-mode AD).
struct Dual {
  double v{0};  ///< value
  double d{0};  ///< derivative along the seeded direction
};

/// Scratch of inverse_dynamics_derivatives, sized once from the model.
struct DerivativeWorkspace {
  explicit DerivativeWorkspace(const ArmModel& model);
  std::vector<Dual> q, dq, ddq, tau;
  std::vector<Dual> alpha, acx, acy, dx, dy, rcx, rcy;
};

/// ∂ID/∂q (dtau_dq) and ∂ID/∂q̇ (dtau_dv), n×n each, column j = derivative w.r.t. joint j) at (q, q̇, q̈), with the
/// model's gravity and no external forces. Allocation-free.
void inverse_dynamics_derivatives(const ArmModel& model, DerivativeWorkspace& ws, const VecRef& q,
                                  const VecRef& dq, const VecRef& ddq,
                                  Eigen::Ref<Eigen::MatrixXd> dtau_dq,
                                  Eigen::Ref<Eigen::MatrixXd> dtau_dv);

}  // namespace skelarm
