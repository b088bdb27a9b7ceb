#include "engine/model/dynamics_derivatives.hpp"

#include <cmath>

namespace skelarm {
namespace {

inline Dual operator+(Dual a, Dual b) { return {a.v + b.v, a.d + b.d}; }
inline Dual operator-(Dual a, Dual b) { return {a.v - b.v, a.d - b.d}; }
inline Dual operator*(Dual a, Dual b) { return {a.v * b.v, a.d * b.v + a.v * b.d}; }
inline Dual operator*(double a, Dual b) { return {a * b.v, a * b.d}; }

// One RNEA pass in dual numbers: fills ws.tau (value = τ, derivative = directional derivative).
void rnea_dual(const ArmModel& model, DerivativeWorkspace& ws) {
  const int n = model.dof();
  const double gx = model.gravity().x(), gy = model.gravity().y();
  Dual th, w, al;
  Dual ax{0, 0}, ay{0, 0};  // acceleration of the current joint
  for (int i = 0; i < n; ++i) {
    const Link& link = model.link(i);
    const auto k = static_cast<std::size_t>(i);
    th = th + ws.q[k];
    w = w + ws.dq[k];
    al = al + ws.ddq[k];
    const Dual c{std::cos(th.v), -std::sin(th.v) * th.d};
    const Dual s{std::sin(th.v), std::cos(th.v) * th.d};
    // r_c = R(θ) com, d = l (cos θ, sin θ)
    const Dual rcx = link.com.x() * c - link.com.y() * s;
    const Dual rcy = link.com.x() * s + link.com.y() * c;
    const Dual dx = link.length * c, dy = link.length * s;
    const Dual w2 = w * w;
    // a_c = a_joint + α perp(r_c) − ω² r_c ; a_next = a_joint + α perp(d) − ω² d
    ws.acx[k] = ax - al * rcy - w2 * rcx;
    ws.acy[k] = ay + al * rcx - w2 * rcy;
    ax = ax - al * dy - w2 * dx;
    ay = ay + al * dx - w2 * dy;
    ws.alpha[k] = al;
    ws.rcx[k] = rcx;
    ws.rcy[k] = rcy;
    ws.dx[k] = dx;
    ws.dy[k] = dy;
  }
  Dual fx{0, 0}, fy{0, 0}, m{0, 0};
  for (int i = n - 1; i >= 0; --i) {
    const Link& link = model.link(i);
    const auto k = static_cast<std::size_t>(i);
    const Dual ix = link.mass * (ws.acx[k] - Dual{gx, 0});
    const Dual iy = link.mass * (ws.acy[k] - Dual{gy, 0});
    // n_i = n_{i+1} + d × f_{i+1} + r_c × F_i + I α
    m = m + (ws.dx[k] * fy - ws.dy[k] * fx) + (ws.rcx[k] * iy - ws.rcy[k] * ix) +
        link.inertia * ws.alpha[k];
    fx = fx + ix;
    fy = fy + iy;
    ws.tau[k] = m;
  }
}

}  // namespace

DerivativeWorkspace::DerivativeWorkspace(const ArmModel& model) {
  const auto n = static_cast<std::size_t>(model.dof());
  for (auto* v : {&q, &dq, &ddq, &tau, &alpha, &acx, &acy, &dx, &dy, &rcx, &rcy})
    v->resize(n);
}

void inverse_dynamics_derivatives(const ArmModel& model, DerivativeWorkspace& ws, const VecRef& q,
                                  const VecRef& dq, const VecRef& ddq,
                                  Eigen::Ref<Eigen::MatrixXd> dtau_dq,
                                  Eigen::Ref<Eigen::MatrixXd> dtau_dv) {
  const int n = model.dof();
  for (int i = 0; i < n; ++i) {
    const auto k = static_cast<std::size_t>(i);
    ws.q[k] = {q[i], 0};
    ws.dq[k] = {dq[i], 0};
    ws.ddq[k] = {ddq[i], 0};
  }
  for (int j = 0; j < n; ++j) {
    const auto kj = static_cast<std::size_t>(j);
    ws.q[kj].d = 1;
    rnea_dual(model, ws);
    ws.q[kj].d = 0;
    for (int i = 0; i < n; ++i) dtau_dq(i, j) = ws.tau[static_cast<std::size_t>(i)].d;
    ws.dq[kj].d = 1;
    rnea_dual(model, ws);
    ws.dq[kj].d = 0;
    for (int i = 0; i < n; ++i) dtau_dv(i, j) = ws.tau[static_cast<std::size_t>(i)].d;
  }
}

}  // namespace skelarm
