#include "engine/dynamics.hpp"

#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skelarm {

PointForce endpoint_force(const ArmModel& model, const Eigen::Vector2d& force) {
  const int last = model.dof() - 1;
  return PointForce{last, Eigen::Vector2d(model.link(last).length, 0.0), force};
}

Workspace::Workspace(const ArmModel& model)
    : kin(model),
      mass_matrix(Eigen::MatrixXd::Zero(model.dof(), model.dof())),
      llt(model.dof()),
      bias(Eigen::VectorXd::Zero(model.dof())),
      rhs(Eigen::VectorXd::Zero(model.dof())),
      zeros(Eigen::VectorXd::Zero(model.dof())),
      composite_mass(Eigen::VectorXd::Zero(model.dof())),
      composite_moment(Eigen::Matrix2Xd::Zero(2, model.dof())),
      composite_inertia(Eigen::VectorXd::Zero(model.dof())) {}

namespace {

// Backward Newton–Euler pass over kinematics already in ws.kin (with accelerations).
void backward_pass(const ArmModel& model, const Kinematics& kin,
                   std::span<const PointForce> external, Eigen::Ref<Eigen::VectorXd> tau) {
  const int n = model.dof();
  const Eigen::Vector2d g = model.gravity();
  Eigen::Vector2d f_next = Eigen::Vector2d::Zero();  // force of link i on link i+1
  double n_next = 0;                                  // moment of link i on link i+1
  for (int i = n - 1; i >= 0; --i) {
    const Link& link = model.link(i);
    const Eigen::Vector2d rc = kin.com_offset.col(i);
    const Eigen::Vector2d d = kin.joint_pos.col(i + 1) - kin.joint_pos.col(i);
    // F_i = m_i (a_ci − g): net force the link needs besides its neighbours and gravity.
    const Eigen::Vector2d inertial = link.mass * (kin.com_acc.col(i) - g);
    Eigen::Vector2d f = inertial + f_next;
    // Moments about joint i: n_i = n_{i+1} + d × f_{i+1} + r_c × F_i + I α − Σ r_e × F_e.
    double m = n_next + cross(d, f_next) + cross(rc, inertial) + link.inertia * kin.alpha[i];
    for (const PointForce& e : external) {
      if (e.link != i) continue;
      const double c = std::cos(kin.theta[i]), s = std::sin(kin.theta[i]);
      const Eigen::Vector2d re(c * e.point.x() - s * e.point.y(), s * e.point.x() + c * e.point.y());
      f -= e.force;
      m -= cross(re, e.force);
    }
    tau[i] = m;
    f_next = f;
    n_next = m;
  }
}

}  // namespace

void inverse_dynamics(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                      const VecRef& ddq, std::span<const PointForce> external,
                      Eigen::Ref<Eigen::VectorXd> tau) {
  assert(tau.size() == model.dof());
  forward_kinematics(model, ws.kin, q, dq, ddq);
  backward_pass(model, ws.kin, external, tau);
}

void mass_matrix(const ArmModel& model, Workspace& ws, const VecRef& q) {
  const int n = model.dof();
  forward_kinematics(model, ws.kin, q);
  const Kinematics& kin = ws.kin;
  Eigen::MatrixXd& H = ws.mass_matrix;
  // Composite bodies from the tip: mass M_j, first moment s_j and inertia Ic_j about joint j,
  // shifted from joint j+1 by d = p_{j+1} − p_j.
  double M_next = 0, I_next = 0;
  Eigen::Vector2d s_next = Eigen::Vector2d::Zero();
  for (int j = n - 1; j >= 0; --j) {
    const Link& link = model.link(j);
    const Eigen::Vector2d rc = kin.com_offset.col(j);
    const Eigen::Vector2d d = kin.joint_pos.col(j + 1) - kin.joint_pos.col(j);
    const double M = link.mass + M_next;
    const Eigen::Vector2d s = link.mass * rc + s_next + M_next * d;
    const double Ic = link.mass * rc.squaredNorm() + link.inertia + I_next +
                      2.0 * d.dot(s_next) + M_next * d.squaredNorm();
    ws.composite_mass[j] = M;
    ws.composite_moment.col(j) = s;
    ws.composite_inertia[j] = Ic;
    M_next = M;
    s_next = s;
    I_next = Ic;
  }
  // H_ij = Ic_j + (p_j − p_i)·s_j for i ≤ j (perpendicular motion subspaces of revolute joints).
  for (int j = 0; j < n; ++j) {
    const Eigen::Vector2d pj = kin.joint_pos.col(j);
    const Eigen::Vector2d sj = ws.composite_moment.col(j);
    H(j, j) = ws.composite_inertia[j];
    for (int i = 0; i < j; ++i) {
      const double h = ws.composite_inertia[j] + (pj - kin.joint_pos.col(i)).dot(sj);
      H(i, j) = h;
      H(j, i) = h;
    }
  }
}

void bias(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
          std::span<const PointForce> external) {
  forward_kinematics(model, ws.kin, q, dq, ws.zeros);
  backward_pass(model, ws.kin, external, ws.bias);
}

bool try_forward_dynamics(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                          const VecRef& tau, std::span<const PointForce> external,
                          Eigen::Ref<Eigen::VectorXd> ddq) {
  bias(model, ws, q, dq, external);
  mass_matrix(model, ws, q);
  ws.llt.compute(ws.mass_matrix);
  if (ws.llt.info() != Eigen::Success) return false;
  ws.rhs = tau - ws.bias;
  ws.llt.solveInPlace(ws.rhs);
  ddq = ws.rhs;
  return true;
}

void forward_dynamics(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                      const VecRef& tau, std::span<const PointForce> external,
                      Eigen::Ref<Eigen::VectorXd> ddq) {
  if (try_forward_dynamics(model, ws, q, dq, tau, external, ddq)) return;
  std::ostringstream os;
  os.precision(17);
  os << "forward dynamics: the mass matrix is singular (not positive definite) at q = [";
  for (Eigen::Index i = 0; i < q.size(); ++i) os << (i ? ", " : "") << q[i];
  os << "]; a link with zero mass and zero inertia cannot be accelerated";
  throw std::domain_error(os.str());
}

double kinetic_energy(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq) {
  forward_kinematics(model, ws.kin, q, dq);
  double ke = 0;
  for (int i = 0; i < model.dof(); ++i) {
    const Link& link = model.link(i);
    ke += 0.5 * link.mass * ws.kin.com_vel.col(i).squaredNorm() +
          0.5 * link.inertia * ws.kin.omega[i] * ws.kin.omega[i];
  }
  return ke;
}

double kinetic_energy_rate(const ArmModel& model, Workspace& ws, const VecRef& q,
                           const VecRef& dq, const VecRef& tau) {
  const ArmModel flat = model.gravity().isZero(0) ? model : model.with_gravity({0, 0});
  Eigen::VectorXd ddq(model.dof());
  forward_dynamics(flat, ws, q, dq, tau, {}, ddq);
  // ws.bias and ws.mass_matrix now hold b and H of the zero-gravity model.
  return dq.dot(ws.mass_matrix * ddq + ws.bias);
}

}  // namespace skelarm
