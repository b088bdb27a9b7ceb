#include "engine/sim/integrators.hpp"
#include "engine/base/text.hpp"

#include <array>
#include <boost/numeric/odeint.hpp>
#include <charconv>
#include <cmath>
#include <stdexcept>
#include <string>

namespace skelarm {
namespace {}  // namespace

int apply_joint_stops(const ArmModel& model, RobotState& state) {
  int clamped = 0;
  for (int i = 0; i < model.dof(); ++i) {
    const double lo = model.q_min()[i], hi = model.q_max()[i];
    if (state.q[i] < lo || state.q[i] > hi) {
      state.q[i] = state.q[i] < lo ? lo : hi;
      state.dq[i] = 0.0;
      ++clamped;
    }
  }
  return clamped;
}

bool semi_implicit_euler_step(const ArmModel& model, StepWorkspace& ws, RobotState& state,
                              const VecRef& tau, double dt, bool enforce_limits,
                              std::span<const PointForce> external) {
  if (!try_forward_dynamics(model, ws.dyn, state.q, state.dq, tau, external, ws.ddq)) return false;
  // q̇_{k+1} = q̇_k + q̈ dt;  q_{k+1} = q_k + q̇_{k+1} dt
  state.dq.noalias() += dt * ws.ddq;
  state.q.noalias() += dt * state.dq;
  if (enforce_limits) apply_joint_stops(model, state);
  return true;
}

SimulationResult simulate_robot(const ArmModel& model, const RobotState& initial, double duration,
                                const TorqueIntoFunction& torque, const AdaptiveOptions& options) {
  const int n = model.dof();
  check_size("initial q", initial.q.size(), n);
  check_size("initial dq", initial.dq.size(), n);
  if (!(duration > 0) || !std::isfinite(duration))
    throw std::invalid_argument("simulate_robot: duration must be > 0, got " +
                                format_number(duration));
  if (!(options.dt > 0) || !std::isfinite(options.dt))
    throw std::invalid_argument("simulate_robot: dt must be > 0, got " + format_number(options.dt));
  // With no step the output grid duration·k/steps would be 0/0.
  const long steps = std::lround(duration / options.dt);
  if (steps < 1)
    throw std::invalid_argument(
        "simulate_robot: duration / dt must round to at least one step, got duration " +
        format_number(duration) + " and dt " + format_number(options.dt));
  if (!torque) throw std::invalid_argument("simulate_robot: no torque callback given");

  using State = std::vector<double>;  // [q; q̇], odeint's default range algebra
  namespace odeint = boost::numeric::odeint;
  using Stepper = odeint::runge_kutta_dopri5<State>;

  Workspace ws(model);
  RobotState s{.q = Eigen::VectorXd(n), .dq = Eigen::VectorXd(n)};
  Eigen::VectorXd ddq(n);
  Eigen::VectorXd tau = Eigen::VectorXd::Zero(n);
  auto rhs = [&](const State& x, State& dxdt, double t) {
    const Eigen::Map<const Eigen::VectorXd> xs(x.data(), 2 * n);
    s.q = xs.head(n);
    s.dq = xs.tail(n);
    torque(t, s, tau);
    forward_dynamics(model, ws, s.q, s.dq, tau, {}, ddq);
    dxdt.resize(static_cast<std::size_t>(2 * n));
    Eigen::Map<Eigen::VectorXd> dx(dxdt.data(), 2 * n);
    dx.head(n) = s.dq;
    dx.tail(n) = ddq;
  };

  State x(static_cast<std::size_t>(2 * n));
  Eigen::Map<Eigen::VectorXd>(x.data(), n) = initial.q;
  Eigen::Map<Eigen::VectorXd>(x.data() + n, n) = initial.dq;
  SimulationResult out;
  out.time.reserve(static_cast<std::size_t>(steps) + 1);
  auto observe = [&](const State& xv, double t) {
    const Eigen::Map<const Eigen::VectorXd> xs(xv.data(), 2 * n);
    out.time.push_back(t);
    out.q.emplace_back(xs.head(n));
    out.dq.emplace_back(xs.tail(n));
  };
  auto dense = odeint::make_dense_output(options.atol, options.rtol, Stepper());
  // Output at t_k = k·dt for k = 0..round(duration/dt), computed as numpy.linspace does (k times
  // the step duration/steps, the last one exactly duration), not accumulated.
  std::vector<double> times(static_cast<std::size_t>(steps) + 1);
  const double step = duration / static_cast<double>(steps);
  for (long k = 0; k < steps; ++k)
    times[static_cast<std::size_t>(k)] = static_cast<double>(k) * step;
  times.back() = duration;
  odeint::integrate_times(dense, rhs, x, times.begin(), times.end(), options.dt, observe);
  return out;
}

SimulationResult simulate_robot(const ArmModel& model, const RobotState& initial, double duration,
                                const TorqueFunction& torque, const AdaptiveOptions& options) {
  // An empty callback stays empty, so the overload above reports it in its order of checks.
  if (!torque) return simulate_robot(model, initial, duration, TorqueIntoFunction{}, options);
  const int n = model.dof();
  const TorqueIntoFunction into = [&torque, n](double t, const RobotState& state,
                                               Eigen::Ref<Eigen::VectorXd> tau) {
    const Eigen::VectorXd value = torque(t, state);
    check_size("torque callback result", value.size(), n);
    tau = value;
  };
  return simulate_robot(model, initial, duration, into, options);
}

}  // namespace skelarm
