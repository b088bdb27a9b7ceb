#include "engine/model/kinematics.hpp"

#include <cassert>
#include <cmath>

#include "engine/model/dual.hpp"

namespace skelarm {

namespace {

// position: θ, joint and COM positions. velocity: + ω and the linear velocities.
// acceleration: + α and the linear accelerations. dynamics: what RNEA and CRBA read — all of
// acceleration but the COM positions and the linear velocities.
enum class Level { position, velocity, acceleration, dynamics };

// One pass from base to tip; the level decides how many derivatives are propagated. The
// scalar is double for the simulation and Dual for the derivatives of inverse dynamics.
template <Level level, class Scalar>
void propagate(const ArmModel& model, KinematicsT<Scalar>& kin, const VecRefT<Scalar>& q,
               const VecRefT<Scalar>* dq, const VecRefT<Scalar>* ddq) {
  using Vec2 = Vec2T<Scalar>;
  const int n = model.dof();
  assert(q.size() == n);
  assert(dq == nullptr || dq->size() == n);
  assert(ddq == nullptr || ddq->size() == n);
  constexpr bool linear_velocity = level == Level::velocity || level == Level::acceleration;
  constexpr bool accelerations = level == Level::acceleration || level == Level::dynamics;
  Scalar th = 0, w = 0, a = 0;
  Vec2 p(model.base_length(), 0.0), v = Vec2::Zero(), acc = Vec2::Zero();
  kin.joint_pos.col(0) = p;
  if constexpr (linear_velocity) kin.joint_vel.col(0).setZero();
  if constexpr (accelerations) kin.joint_acc.col(0).setZero();
  for (int i = 0; i < n; ++i) {
    const Link& link = model.link(i);
    th += q[i];
    const Vec2 u = direction(th);
    const Vec2 un = perp(u);
    // COM offset rotated into the world frame; link span d = l·u.
    const Vec2 rc = link.com.x() * u + link.com.y() * un;
    const Vec2 d = link.length * u;
    kin.theta[i] = th;
    kin.com_offset.col(i) = rc;
    if constexpr (level != Level::dynamics) kin.com_pos.col(i) = p + rc;
    p += d;
    kin.joint_pos.col(i + 1) = p;
    if constexpr (level == Level::position) continue;
    w += (*dq)[i];
    kin.omega[i] = w;
    // v_point = v_joint + ω·perp(r)
    if constexpr (linear_velocity) kin.com_vel.col(i) = v + w * perp(rc);
    if constexpr (accelerations) {
      a += (*ddq)[i];
      kin.alpha[i] = a;
      // a_point = a_joint + α·perp(r) − ω²·r
      kin.com_acc.col(i) = acc + a * perp(rc) - w * w * rc;
      acc += a * perp(d) - w * w * d;
      kin.joint_acc.col(i + 1) = acc;
    }
    if constexpr (linear_velocity) {
      v += w * perp(d);
      kin.joint_vel.col(i + 1) = v;
    }
  }
}

}  // namespace

void forward_kinematics(const ArmModel& model, Kinematics& kin, const VecRef& q) {
  propagate<Level::position, double>(model, kin, q, nullptr, nullptr);
}

void forward_kinematics(const ArmModel& model, Kinematics& kin, const VecRef& q, const VecRef& dq) {
  propagate<Level::velocity, double>(model, kin, q, &dq, nullptr);
}

void forward_kinematics(const ArmModel& model, Kinematics& kin, const VecRef& q, const VecRef& dq,
                        const VecRef& ddq) {
  propagate<Level::acceleration>(model, kin, q, &dq, &ddq);
}

template <class Scalar>
void forward_kinematics_for_dynamics(const ArmModel& model, KinematicsT<Scalar>& kin,
                                     const VecRefT<Scalar>& q, const VecRefT<Scalar>& dq,
                                     const VecRefT<Scalar>& ddq) {
  propagate<Level::dynamics>(model, kin, q, &dq, &ddq);
}

template void forward_kinematics_for_dynamics<double>(const ArmModel&, Kinematics&, const VecRef&,
                                                      const VecRef&, const VecRef&);
template void forward_kinematics_for_dynamics<Dual>(const ArmModel&, KinematicsT<Dual>&,
                                                    const VecRefT<Dual>&, const VecRefT<Dual>&,
                                                    const VecRefT<Dual>&);

Eigen::Vector2d endpoint_position(const ArmModel& model, const VecRef& q) {
  Eigen::Vector2d p(model.base_length(), 0.0);
  double th = 0;
  for (int i = 0; i < model.dof(); ++i) {
    th += q[i];
    p += model.link(i).length * direction(th);
  }
  return p;
}

Eigen::Vector2d endpoint_and_jacobian(const ArmModel& model, const VecRef& q,
                                      Eigen::Ref<Eigen::Matrix2Xd> jacobian) {
  const int n = model.dof();
  assert(q.size() == n && jacobian.cols() == n);
  // Column i first holds joint i's position p_i, as propagate() accumulates it.
  Eigen::Vector2d p(model.base_length(), 0.0);
  double th = 0;
  for (int i = 0; i < n; ++i) {
    jacobian.col(i) = p;
    th += q[i];
    const Eigen::Vector2d d = model.link(i).length * direction(th);
    p += d;
  }
  for (int i = 0; i < n; ++i)
    jacobian.col(i) = perp(p - jacobian.col(i));
  return p;
}

void endpoint_jacobian(const Kinematics& kin, Eigen::Ref<Eigen::Matrix2Xd> jacobian) {
  const Eigen::Index n = kin.theta.size();
  const Eigen::Vector2d tip = kin.joint_pos.col(n);
  for (Eigen::Index i = 0; i < n; ++i)
    jacobian.col(i) = perp(tip - kin.joint_pos.col(i));
}

void endpoint_jacobian_dot(const Kinematics& kin, Eigen::Ref<Eigen::Matrix2Xd> jacobian_dot) {
  const Eigen::Index n = kin.theta.size();
  const Eigen::Vector2d tip_vel = kin.joint_vel.col(n);
  for (Eigen::Index i = 0; i < n; ++i)
    jacobian_dot.col(i) = perp(tip_vel - kin.joint_vel.col(i));
}

}  // namespace skelarm
