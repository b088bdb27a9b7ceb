#pragma once
/// @file Forward kinematics, endpoint Jacobian and its time derivative.

#include <Eigen/Core>
#include <cmath>

#include "engine/model/arm_model.hpp"

namespace skelarm {

using VecRef = Eigen::Ref<const Eigen::VectorXd>;

/// A joint-space vector of any scalar (double, or Dual for derivatives).
template <class Scalar>
using VectorT = Eigen::Matrix<Scalar, Eigen::Dynamic, 1>;
/// A read-only reference to one.
template <class Scalar>
using VecRefT = Eigen::Ref<const VectorT<Scalar>>;
/// A planar vector of any scalar.
template <class Scalar>
using Vec2T = Eigen::Matrix<Scalar, 2, 1>;

/// Kinematic state of every link at (q, q̇, q̈), on any scalar. Sized once from the model;
/// filled in place.
template <class Scalar>
struct KinematicsT {
  /// n links' state, all zero.
  explicit KinematicsT(const ArmModel& model)
      : theta(VectorT<Scalar>::Zero(model.dof())),
        omega(VectorT<Scalar>::Zero(model.dof())),
        alpha(VectorT<Scalar>::Zero(model.dof())),
        joint_pos(Points::Zero(2, model.dof() + 1)),
        joint_vel(Points::Zero(2, model.dof() + 1)),
        joint_acc(Points::Zero(2, model.dof() + 1)),
        com_pos(Points::Zero(2, model.dof())),
        com_vel(Points::Zero(2, model.dof())),
        com_acc(Points::Zero(2, model.dof())),
        com_offset(Points::Zero(2, model.dof())) {}

  /// 2×k points of the scalar.
  using Points = Eigen::Matrix<Scalar, 2, Eigen::Dynamic>;
  VectorT<Scalar> theta;                   ///< absolute link angle (rad)
  VectorT<Scalar> omega;                   ///< absolute angular velocity (rad/s)
  VectorT<Scalar> alpha;                   ///< absolute angular acceleration (rad/s²)
  Points joint_pos, joint_vel, joint_acc;  ///< 2×(n+1): joints 1..n, then the endpoint
  Points com_pos, com_vel, com_acc;        ///< 2×n, world frame
  Points com_offset;                       ///< 2×n, COM minus its joint, world frame

  /// Endpoint position (m), velocity (m/s) and acceleration (m/s²).
  Vec2T<Scalar> endpoint() const { return joint_pos.col(joint_pos.cols() - 1); }
  Vec2T<Scalar> endpoint_velocity() const { return joint_vel.col(joint_vel.cols() - 1); }
  Vec2T<Scalar> endpoint_acceleration() const { return joint_acc.col(joint_acc.cols() - 1); }
};

/// The kinematics the simulation uses.
using Kinematics = KinematicsT<double>;

/// What the dynamics read, on any scalar (double, Dual): θ, joint positions, COM offsets, ω, α
/// and the linear accelerations — not com_pos, com_vel or joint_vel, which RNEA and CRBA do
/// not use. The same base-to-tip recursion as forward_kinematics.
template <class Scalar>
void forward_kinematics_for_dynamics(const ArmModel& model, KinematicsT<Scalar>& kin,
                                     const VecRefT<Scalar>& q, const VecRefT<Scalar>& dq,
                                     const VecRefT<Scalar>& ddq);

/// Positions only (theta, joint_pos, com_pos, com_offset).
void forward_kinematics(const ArmModel& model, Kinematics& kin, const VecRef& q);
/// Positions and velocities.
void forward_kinematics(const ArmModel& model, Kinematics& kin, const VecRef& q, const VecRef& dq);
/// Positions, velocities and accelerations.
void forward_kinematics(const ArmModel& model, Kinematics& kin, const VecRef& q, const VecRef& dq,
                        const VecRef& ddq);

/// Endpoint position p(q) (m), computed without a workspace.
Eigen::Vector2d endpoint_position(const ArmModel& model, const VecRef& q);

/// Endpoint position p(q) (m), returned, and the 2×n endpoint Jacobian at q into `jacobian`, in
/// one pass without a workspace: the joint positions of forward_kinematics and the Jacobian of
/// endpoint_jacobian, bit for bit, without the COM positions. Never allocates.
Eigen::Vector2d endpoint_and_jacobian(const ArmModel& model, const VecRef& q,
                                      Eigen::Ref<Eigen::Matrix2Xd> jacobian);

/// 2×n endpoint Jacobian from positions in `kin`: column i = perp(p_tip − p_i).
void endpoint_jacobian(const Kinematics& kin, Eigen::Ref<Eigen::Matrix2Xd> jacobian);
/// 2×n time derivative J̇ from velocities in `kin`, so that ẍ = J q̈ + J̇ q̇.
void endpoint_jacobian_dot(const Kinematics& kin, Eigen::Ref<Eigen::Matrix2Xd> jacobian_dot);

/// Rotate a vector by +90°: perp(x, y) = (−y, x); ω × r in the plane is ω·perp(r).
inline Eigen::Vector2d perp(const Eigen::Vector2d& v) {
  return {-v.y(), v.x()};
}
/// perp() on any scalar.
template <class Scalar>
Vec2T<Scalar> perp(const Vec2T<Scalar>& v) {
  return {-v.y(), v.x()};
}
/// z component of the planar cross product a × b.
inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}
/// cross() on any scalar.
template <class Scalar>
Scalar cross(const Vec2T<Scalar>& a, const Vec2T<Scalar>& b) {
  return a.x() * b.y() - a.y() * b.x();
}
/// The unit vector (cos θ, sin θ) of a link angle.
inline Eigen::Vector2d direction(double theta) {
  return {std::cos(theta), std::sin(theta)};
}

}  // namespace skelarm
