#pragma once
/// @file Rigid-body dynamics of the planar arm: RNEA, CRBA, forward dynamics, energy.

#include <Eigen/Core>
#include <span>

#include "engine/model/arm_model.hpp"
#include "engine/model/kinematics.hpp"

namespace skelarm {

/// An external force (N, world frame) applied at a point fixed in a link.
struct PointForce {
  int link{0};  ///< 0-based link index
  Eigen::Vector2d point{
      Eigen::Vector2d::Zero()};  ///< application point from the link's joint, link frame (m)
  Eigen::Vector2d force{Eigen::Vector2d::Zero()};  ///< force in the base frame (N)
  bool operator==(const PointForce&) const = default;
};

/// A force at the endpoint (tip of the last link).
PointForce endpoint_force(const ArmModel& model, const Eigen::Vector2d& force);

/// Scratch for every dynamics algorithm, sized once from the model. Nothing here allocates
/// after construction.
struct Workspace {
  explicit Workspace(const ArmModel& model);

  Kinematics kin;
  Eigen::MatrixXd mass_matrix;        ///< H(q), n×n (filled by mass_matrix())
  Eigen::VectorXd bias;               ///< b(q, q̇) (filled by bias())
  Eigen::VectorXd rhs;                ///< τ − b
  Eigen::VectorXd zeros;              ///< n zeros
  Eigen::VectorXd composite_mass;     ///< CRBA: mass of links i..n−1
  Eigen::Matrix2Xd composite_moment;  ///< CRBA: Σ m_k (c_k − p_i) over k ≥ i
  Eigen::VectorXd composite_inertia;  ///< CRBA: Σ m_k |c_k − p_i|² + I_k over k ≥ i
  /// Lower Cholesky factor L of H = L Lᵀ (lower triangle only), filled by forward dynamics and
  /// kinetic_energy_rate; meaningful when they succeeded.
  Eigen::MatrixXd mass_matrix_factor;
};

/// τ = ID(q, q̇, q̈) by recursive Newton–Euler on any scalar (double, or Dual for its
/// derivatives) under gravity g, with external forces; the kinematics stay in `kin`. The one
/// RNEA behind inverse_dynamics, bias and inverse_dynamics_derivatives.
template <class Scalar>
void rnea(const ArmModel& model, KinematicsT<Scalar>& kin, const VecRefT<Scalar>& q,
          const VecRefT<Scalar>& dq, const VecRefT<Scalar>& ddq, const Eigen::Vector2d& g,
          std::span<const PointForce> external, Eigen::Ref<VectorT<Scalar>> tau);

/// τ = ID(q, q̇, q̈) by recursive Newton–Euler, with the model's gravity and external forces.
void inverse_dynamics(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                      const VecRef& ddq, std::span<const PointForce> external,
                      Eigen::Ref<Eigen::VectorXd> tau);

/// H(q) into ws.mass_matrix by the composite-rigid-body algorithm.
void mass_matrix(const ArmModel& model, Workspace& ws, const VecRef& q);

/// b(q, q̇) = ID(q, q̇, 0) into ws.bias: Coriolis/centrifugal + gravity − external forces' torques.
void bias(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
          std::span<const PointForce> external = {});

/// bias() into ws.bias and mass_matrix() into ws.mass_matrix from one kinematic pass: the same
/// values as calling both, for about half the kinematics.
void bias_and_mass_matrix(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                          std::span<const PointForce> external = {});

/// q̈ = H⁻¹(τ − b) via Cholesky. Returns false (leaving ddq unchanged) when H is not positive
/// definite, e.g. a link with zero mass and inertia at the tip. Never throws, never allocates.
bool try_forward_dynamics(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                          const VecRef& tau, std::span<const PointForce> external,
                          Eigen::Ref<Eigen::VectorXd> ddq);

/// As try_forward_dynamics, but a singular mass matrix throws std::domain_error saying so.
void forward_dynamics(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                      const VecRef& tau, std::span<const PointForce> external,
                      Eigen::Ref<Eigen::VectorXd> ddq);

/// Kinetic energy Σ ½ m |v_c|² + ½ I ω² (J).
double kinetic_energy(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq);

/// dKE/dt = q̇ · (H q̈ + b) with q̈ the forward dynamics of τ under zero gravity (W); matches
/// the reference implementation's compute_kinetic_energy_rate.
double kinetic_energy_rate(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                           const VecRef& tau);

}  // namespace skelarm
