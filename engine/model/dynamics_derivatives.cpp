#include "engine/model/dynamics_derivatives.hpp"

namespace skelarm {

DerivativeWorkspace::DerivativeWorkspace(const ArmModel& model)
    : kin(model),
      q(VectorT<Dual>::Zero(model.dof())),
      dq(VectorT<Dual>::Zero(model.dof())),
      ddq(VectorT<Dual>::Zero(model.dof())),
      tau(VectorT<Dual>::Zero(model.dof())) {}

void inverse_dynamics_derivatives(const ArmModel& model, DerivativeWorkspace& ws, const VecRef& q,
                                  const VecRef& dq, const VecRef& ddq,
                                  std::span<const PointForce> external,
                                  Eigen::Ref<Eigen::MatrixXd> dtau_dq,
                                  Eigen::Ref<Eigen::MatrixXd> dtau_dv) {
  const int n = model.dof();
  for (int i = 0; i < n; ++i) {
    ws.q[i] = Dual(q[i]);
    ws.dq[i] = Dual(dq[i]);
    ws.ddq[i] = Dual(ddq[i]);
  }
  // Column j of each matrix: one RNEA pass with joint j's angle (or velocity) seeded.
  auto derivative_column = [&](VectorT<Dual>& seeded, int j, Eigen::Ref<Eigen::MatrixXd> out) {
    seeded[j].d = 1;
    rnea<Dual>(model, ws.kin, ws.q, ws.dq, ws.ddq, model.gravity(), external, ws.tau);
    seeded[j].d = 0;
    for (int i = 0; i < n; ++i)
      out(i, j) = ws.tau[i].d;
  };
  for (int j = 0; j < n; ++j) {
    derivative_column(ws.q, j, dtau_dq);
    derivative_column(ws.dq, j, dtau_dv);
  }
}

}  // namespace skelarm
