#include "engine/model/dynamics.hpp"

#include "engine/model/cholesky.hpp"
#include "engine/model/dual.hpp"

#include <cassert>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace skelarm {

PointForce endpoint_force(const ArmModel& model, const Eigen::Vector2d& force) {
  const int last = model.dof() - 1;
  return PointForce{
      .link = last, .point = Eigen::Vector2d(model.link(last).length, 0.0), .force = force};
}

Workspace::Workspace(const ArmModel& model)
    : kin(model),
      mass_matrix(Eigen::MatrixXd::Zero(model.dof(), model.dof())),
      bias(Eigen::VectorXd::Zero(model.dof())),
      rhs(Eigen::VectorXd::Zero(model.dof())),
      zeros(Eigen::VectorXd::Zero(model.dof())),
      composite_mass(Eigen::VectorXd::Zero(model.dof())),
      composite_moment(Eigen::Matrix2Xd::Zero(2, model.dof())),
      composite_inertia(Eigen::VectorXd::Zero(model.dof())),
      mass_matrix_factor(Eigen::MatrixXd::Zero(model.dof(), model.dof())) {}

namespace {

// Backward Newton–Euler pass over kinematics already in `kin` (with accelerations), under
// gravity g (the model's, or zero for the kinetic-energy rate).
template <class Scalar>
void backward_pass(const ArmModel& model, const KinematicsT<Scalar>& kin, const Eigen::Vector2d& g,
                   std::span<const PointForce> external, Eigen::Ref<VectorT<Scalar>> tau) {
  using Vec2 = Vec2T<Scalar>;
  using std::cos;
  using std::sin;
  const int n = model.dof();
  const Vec2 gravity = g.cast<Scalar>();
  Vec2 f_next = Vec2::Zero();  // force of link i on link i+1
  Scalar n_next = 0;           // moment of link i on link i+1
  for (int i = n - 1; i >= 0; --i) {
    const Link& link = model.link(i);
    const Vec2 rc = kin.com_offset.col(i);
    const Vec2 d = kin.joint_pos.col(i + 1) - kin.joint_pos.col(i);
    // F_i = m_i (a_ci − g): net force the link needs besides its neighbours and gravity.
    const Vec2 inertial = link.mass * (kin.com_acc.col(i) - gravity);
    Vec2 f = inertial + f_next;
    // Moments about joint i: n_i = n_{i+1} + d × f_{i+1} + r_c × F_i + I α − Σ r_e × F_e.
    Scalar m = n_next + cross(d, f_next) + cross(rc, inertial) + link.inertia * kin.alpha[i];
    for (const PointForce& e : external) {
      assert(e.link >= 0 && e.link < n);
      if (e.link != i) continue;
      const Scalar c = cos(kin.theta[i]), s = sin(kin.theta[i]);
      const Vec2 re(c * e.point.x() - s * e.point.y(), s * e.point.x() + c * e.point.y());
      const Vec2 fe = e.force.cast<Scalar>();
      f -= fe;
      m -= cross(re, fe);
    }
    tau[i] = m;
    f_next = f;
    n_next = m;
  }
}

// CRBA over the positions already in ws.kin.
void composite_rigid_body(const ArmModel& model, Workspace& ws) {
  const int n = model.dof();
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
    const double Ic = link.mass * rc.squaredNorm() + link.inertia + I_next + 2.0 * d.dot(s_next) +
                      M_next * d.squaredNorm();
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

// b into ws.bias and H into ws.mass_matrix from one kinematic pass at (q, q̇, q̈ = 0): the CRBA
// needs only the positions, which that pass computes exactly as a positions-only pass would.
void bias_and_mass_matrix_under(const ArmModel& model, Workspace& ws, const VecRef& q,
                                const VecRef& dq, const Eigen::Vector2d& g,
                                std::span<const PointForce> external) {
  rnea<double>(model, ws.kin, q, dq, ws.zeros, g, external, ws.bias);
  composite_rigid_body(model, ws);
}

// q̈ = H⁻¹(τ − b) into ws.rhs from ws.mass_matrix and ws.bias, factoring H into
// ws.mass_matrix_factor; false when H is not positive definite.
bool solve_accelerations(Workspace& ws, const VecRef& tau) {
  assert(tau.size() == ws.mass_matrix.rows());
  if (!cholesky_factor(ws.mass_matrix, ws.mass_matrix_factor)) return false;
  ws.rhs = tau - ws.bias;
  cholesky_solve_in_place(ws.mass_matrix_factor, ws.rhs);
  return true;
}

[[noreturn]] void throw_singular(const VecRef& q) {
  std::ostringstream os;
  os.precision(17);
  os << "forward dynamics: the mass matrix is singular (not positive definite) at q = [";
  for (Eigen::Index i = 0; i < q.size(); ++i)
    os << (i ? ", " : "") << q[i];
  os << "]; a link with zero mass and zero inertia cannot be accelerated";
  throw std::domain_error(os.str());
}

}  // namespace

template <class Scalar>
void rnea(const ArmModel& model, KinematicsT<Scalar>& kin, const VecRefT<Scalar>& q,
          const VecRefT<Scalar>& dq, const VecRefT<Scalar>& ddq, const Eigen::Vector2d& g,
          std::span<const PointForce> external, Eigen::Ref<VectorT<Scalar>> tau) {
  assert(tau.size() == model.dof());
  forward_kinematics_all<Scalar>(model, kin, q, dq, ddq);
  backward_pass<Scalar>(model, kin, g, external, tau);
}

template void rnea<double>(const ArmModel&, Kinematics&, const VecRef&, const VecRef&,
                           const VecRef&, const Eigen::Vector2d&, std::span<const PointForce>,
                           Eigen::Ref<Eigen::VectorXd>);
template void rnea<Dual>(const ArmModel&, KinematicsT<Dual>&, const VecRefT<Dual>&,
                         const VecRefT<Dual>&, const VecRefT<Dual>&, const Eigen::Vector2d&,
                         std::span<const PointForce>, Eigen::Ref<VectorT<Dual>>);

void inverse_dynamics(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                      const VecRef& ddq, std::span<const PointForce> external,
                      Eigen::Ref<Eigen::VectorXd> tau) {
  rnea<double>(model, ws.kin, q, dq, ddq, model.gravity(), external, tau);
}

void mass_matrix(const ArmModel& model, Workspace& ws, const VecRef& q) {
  forward_kinematics(model, ws.kin, q);
  composite_rigid_body(model, ws);
}

void bias(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
          std::span<const PointForce> external) {
  rnea<double>(model, ws.kin, q, dq, ws.zeros, model.gravity(), external, ws.bias);
}

void bias_and_mass_matrix(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                          std::span<const PointForce> external) {
  bias_and_mass_matrix_under(model, ws, q, dq, model.gravity(), external);
}

bool try_forward_dynamics(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                          const VecRef& tau, std::span<const PointForce> external,
                          Eigen::Ref<Eigen::VectorXd> ddq) {
  bias_and_mass_matrix_under(model, ws, q, dq, model.gravity(), external);
  if (!solve_accelerations(ws, tau)) return false;
  ddq = ws.rhs;
  return true;
}

void forward_dynamics(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                      const VecRef& tau, std::span<const PointForce> external,
                      Eigen::Ref<Eigen::VectorXd> ddq) {
  if (!try_forward_dynamics(model, ws, q, dq, tau, external, ddq)) throw_singular(q);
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

double kinetic_energy_rate(const ArmModel& model, Workspace& ws, const VecRef& q, const VecRef& dq,
                           const VecRef& tau) {
  // Zero gravity by definition; b and H of that case stay in ws.bias and ws.mass_matrix.
  bias_and_mass_matrix_under(model, ws, q, dq, Eigen::Vector2d::Zero(), {});
  if (!solve_accelerations(ws, tau)) throw_singular(q);
  const Eigen::VectorXd& ddq = ws.rhs;
  // dKE/dt = q̇ · (H q̈ + b), summed in place (a product expression would need a temporary).
  const int n = model.dof();
  double rate = 0;
  for (int i = 0; i < n; ++i) {
    double h = 0;
    for (int j = 0; j < n; ++j)
      h += ws.mass_matrix(i, j) * ddq[j];
    rate += dq[i] * (h + ws.bias[i]);
  }
  return rate;
}

}  // namespace skelarm
