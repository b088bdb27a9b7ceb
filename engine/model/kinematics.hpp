#pragma once
/// @file Forward kinematics, endpoint Jacobian and its time derivative.

#include <Eigen/Core>

#include "engine/model/arm_model.hpp"

namespace skelarm {

using VecRef = Eigen::Ref<const Eigen::VectorXd>;

/// Kinematic state of every link at (q, q̇, q̈). Sized once from the model; filled in place.
struct Kinematics {
  explicit Kinematics(const ArmModel& model);

  Eigen::VectorXd theta;   ///< absolute link angle (rad)
  Eigen::VectorXd omega;   ///< absolute angular velocity (rad/s)
  Eigen::VectorXd alpha;   ///< absolute angular acceleration (rad/s²)
  Eigen::Matrix2Xd joint_pos, joint_vel, joint_acc;  ///< 2×(n+1): joints 1..n, then the endpoint
  Eigen::Matrix2Xd com_pos, com_vel, com_acc;        ///< 2×n, world frame
  Eigen::Matrix2Xd com_offset;                       ///< 2×n, COM minus its joint, world frame

  Eigen::Vector2d endpoint() const { return joint_pos.col(joint_pos.cols() - 1); }
  Eigen::Vector2d endpoint_velocity() const { return joint_vel.col(joint_vel.cols() - 1); }
  Eigen::Vector2d endpoint_acceleration() const { return joint_acc.col(joint_acc.cols() - 1); }
};

/// Positions only (theta, joint_pos, com_pos, com_offset).
void forward_kinematics(const ArmModel& model, Kinematics& kin, const VecRef& q);
/// Positions and velocities.
void forward_kinematics(const ArmModel& model, Kinematics& kin, const VecRef& q, const VecRef& dq);
/// Positions, velocities and accelerations.
void forward_kinematics(const ArmModel& model, Kinematics& kin, const VecRef& q, const VecRef& dq,
                        const VecRef& ddq);

/// Endpoint position p(q) (m), computed without a workspace.
Eigen::Vector2d endpoint_position(const ArmModel& model, const VecRef& q);

/// 2×n endpoint Jacobian from positions in `kin`: column i = perp(p_tip − p_i).
void endpoint_jacobian(const Kinematics& kin, Eigen::Ref<Eigen::Matrix2Xd> jacobian);
/// 2×n time derivative J̇ from velocities in `kin`, so that ẍ = J q̈ + J̇ q̇.
void endpoint_jacobian_dot(const Kinematics& kin, Eigen::Ref<Eigen::Matrix2Xd> jacobian_dot);

/// Rotate a vector by +90°: perp(x, y) = (−y, x); ω × r in the plane is ω·perp(r).
inline Eigen::Vector2d perp(const Eigen::Vector2d& v) { return {-v.y(), v.x()}; }
/// z component of the planar cross product a × b.
inline double cross(const Eigen::Vector2d& a, const Eigen::Vector2d& b) {
  return a.x() * b.y() - a.y() * b.x();
}

}  // namespace skelarm
