#include "commands.hpp"

#include <cmath>

#include "engine/model/dynamics.hpp"
#include "engine/model/kinematics.hpp"

namespace skelarm::cli {
namespace {

Json vector_json(const Eigen::VectorXd& v) {
  Json j = Json::array();
  for (Eigen::Index i = 0; i < v.size(); ++i)
    j.push_back(v[i]);
  return j;
}

Json vector_json(const Eigen::Vector2d& v) {
  return Json::array({v.x(), v.y()});
}

/// A matrix as a list of rows.
Json rows_json(const Eigen::MatrixXd& m) {
  Json j = Json::array();
  for (Eigen::Index r = 0; r < m.rows(); ++r) {
    Json row = Json::array();
    for (Eigen::Index c = 0; c < m.cols(); ++c)
      row.push_back(m(r, c));
    j.push_back(std::move(row));
  }
  return j;
}

/// The first `count` columns of a 2×k matrix as a list of [x, y] points.
Json points_json(const Eigen::Matrix2Xd& m, Eigen::Index count) {
  Json j = Json::array();
  for (Eigen::Index c = 0; c < count; ++c)
    j.push_back(Json::array({m(0, c), m(1, c)}));
  return j;
}

}  // namespace

Json inspect_json(const ArmModel& model, const Eigen::VectorXd& q, const Eigen::VectorXd& dq,
                  const Eigen::VectorXd& ddq, const Eigen::VectorXd& tau,
                  const Eigen::Vector2d& gravity) {
  const int n = model.dof();
  check_size("q", q.size(), n);
  check_size("dq", dq.size(), n);
  check_size("ddq", ddq.size(), n);
  check_size("tau", tau.size(), n);
  const ArmModel arm = model.with_gravity(gravity);
  Workspace ws(arm);

  Json j;
  j["q"] = vector_json(q);
  j["dq"] = vector_json(dq);
  j["ddq"] = vector_json(ddq);
  j["tau"] = vector_json(tau);
  j["gravity"] = vector_json(gravity);

  forward_kinematics(arm, ws.kin, q, dq, ddq);
  Eigen::Matrix2Xd jac(2, n), jac_dot(2, n);
  endpoint_jacobian(ws.kin, jac);
  endpoint_jacobian_dot(ws.kin, jac_dot);
  j["endpoint"] = vector_json(ws.kin.endpoint());
  j["joint_positions"] = points_json(ws.kin.joint_pos, n);
  j["com_positions"] = points_json(ws.kin.com_pos, n);
  j["jacobian"] = rows_json(jac);
  j["coriolis_basis"] = rows_json(jac_dot);
  // ẋ = J q̇ and ẍ = J q̈ + J̇ q̇, as the reference defines them.
  const Eigen::Vector2d velocity = jac * dq;
  const Eigen::Vector2d acceleration = jac * ddq + jac_dot * dq;
  j["endpoint_velocity"] = vector_json(velocity);
  j["endpoint_acceleration"] = vector_json(acceleration);

  mass_matrix(arm, ws, q);
  j["mass_matrix"] = rows_json(ws.mass_matrix);
  bias(arm, ws, q, dq);
  j["bias"] = vector_json(ws.bias);
  Eigen::VectorXd tau_id(n);
  inverse_dynamics(arm, ws, q, dq, ddq, {}, tau_id);
  j["inverse_dynamics_tau"] = vector_json(tau_id);
  Eigen::VectorXd ddq_fd(n);
  const bool regular = try_forward_dynamics(arm, ws, q, dq, tau, {}, ddq_fd);
  j["forward_dynamics_ddq"] = regular ? vector_json(ddq_fd) : Json(nullptr);
  j["kinetic_energy"] = kinetic_energy(arm, ws, q, dq);
  // The rate uses the zero-gravity forward dynamics, which fails exactly when the above did.
  j["kinetic_energy_rate"] =
      regular ? Json(kinetic_energy_rate(arm, ws, q, dq, tau)) : Json(nullptr);
  return j;
}

Json ik_json(const Eigen::Vector2d& target, const Eigen::VectorXd& q0, const IkOptions& options,
             const IkResult& result) {
  Json j;
  j["target"] = vector_json(target);
  j["q0"] = vector_json(q0);
  j["method"] = to_string(options.method);
  j["q"] = vector_json(result.q);
  j["position"] = vector_json(result.position);
  j["residual"] = vector_json(result.residual);
  j["residual_norm"] = result.residual_norm;
  j["iterations"] = result.iterations;
  j["status"] = to_string(result.status);
  j["joint_limits_hit"] = result.joint_limits_hit;
  j["success"] = result.success;
  j["attempts"] = result.attempts;
  j["seed"] = to_string(result.seed);
  return j;
}

bool all_finite(const Json& j) {
  if (j.is_number_float()) return std::isfinite(j.get<double>());
  if (j.is_array() || j.is_object()) {
    for (const Json& e : j)
      if (!all_finite(e)) return false;
  }
  return true;
}

}  // namespace skelarm::cli
