// Google Benchmark of the per-step dynamics: forward dynamics, inverse dynamics (RNEA) and the
// mass matrix (CRBA) for 2-, 4- and 7-link arms. The 2- and 4-link arms are the reference
// implementation's simple_robot and four_dof_robot, so the figures compare with its timings.
//
// Run: skelarm_bench --benchmark_filter=Dynamics --benchmark_repetitions=7
//      --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <numbers>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/model/cholesky.hpp"
#include "engine/model/dynamics.hpp"
#include "engine/model/dynamics_derivatives.hpp"

namespace {

skelarm::Link make_link(double length, double mass, double inertia, double com_x, double q_min,
                        double q_max) {
  return skelarm::Link{.length = length,
                       .mass = mass,
                       .inertia = inertia,
                       .com = {com_x, 0.0},
                       .q_min = q_min,
                       .q_max = q_max};
}

// simple_robot (2 links), four_dof_robot (4 links), and a 7-link arm of similar proportions.
skelarm::ArmModel bench_arm(int n) {
  constexpr double deg = std::numbers::pi / 180.0;
  if (n == 2) return skelarm::default_two_link_arm();
  if (n == 4)
    return skelarm::ArmModel(0.05, {make_link(0.10, 0.5, 0.005, 0.05, -20 * deg, 30 * deg),
                                    make_link(0.25, 1.0, 0.010, 0.10, 0, 120 * deg),
                                    make_link(0.25, 1.0, 0.007, 0.10, 0, 150 * deg),
                                    make_link(0.15, 0.5, 0.003, 0.05, -20 * deg, 90 * deg)});
  std::vector<skelarm::Link> links;
  for (int i = 0; i < n; ++i)
    links.push_back(make_link(0.3 - 0.02 * i, 1.2 - 0.1 * i, 0.01, 0.12 - 0.008 * i, -2.5, 2.5));
  return skelarm::ArmModel(0.05, std::move(links));
}

struct Fixture {
  explicit Fixture(int n, const Eigen::Vector2d& gravity)
      : arm(bench_arm(n).with_gravity(gravity)),
        ws(arm),
        q(Eigen::VectorXd::LinSpaced(n, 0.3, -0.6)),
        dq(Eigen::VectorXd::LinSpaced(n, 1.2, -0.8)),
        ddq(Eigen::VectorXd::LinSpaced(n, -2.0, 3.0)),
        tau(Eigen::VectorXd::LinSpaced(n, 1.5, -0.5)),
        out(Eigen::VectorXd::Zero(n)) {}
  skelarm::ArmModel arm;
  skelarm::Workspace ws;
  Eigen::VectorXd q, dq, ddq, tau, out;
};

const Eigen::Vector2d kGravity(0.0, -9.81);

void BM_ForwardDynamics(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)), kGravity);
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.q.data());
    const bool ok = skelarm::try_forward_dynamics(f.arm, f.ws, f.q, f.dq, f.tau, {}, f.out);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(f.out.data());
    benchmark::ClobberMemory();
  }
}

void BM_InverseDynamics(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)), kGravity);
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.q.data());
    skelarm::inverse_dynamics(f.arm, f.ws, f.q, f.dq, f.ddq, {}, f.out);
    benchmark::DoNotOptimize(f.out.data());
    benchmark::ClobberMemory();
  }
}

void BM_MassMatrix(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)), kGravity);
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.q.data());
    skelarm::mass_matrix(f.arm, f.ws, f.q);
    benchmark::DoNotOptimize(f.ws.mass_matrix.data());
    benchmark::ClobberMemory();
  }
}

// ∂τ/∂q and ∂τ/∂q̇ by the dual-number RNEA (2n passes), as each MPC gradient step needs.
void BM_InverseDynamicsDerivatives(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)), kGravity);
  const auto n = static_cast<Eigen::Index>(state.range(0));
  skelarm::DerivativeWorkspace dws(f.arm);
  Eigen::MatrixXd dtau_dq(n, n), dtau_dv(n, n);
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.q.data());
    skelarm::inverse_dynamics_derivatives(f.arm, dws, f.q, f.dq, f.ddq, {}, dtau_dq, dtau_dv);
    benchmark::DoNotOptimize(dtau_dq.data());
    benchmark::DoNotOptimize(dtau_dv.data());
    benchmark::ClobberMemory();
  }
}

// The two Cholesky factorisations of H(q) = L Lᵀ plus one solve: the engine's unblocked one
// (forward dynamics) and Eigen's dynamic-size LLT (the MPC rollout), on the same mass matrix.
void BM_CholeskySolve_Engine(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)), kGravity);
  skelarm::mass_matrix(f.arm, f.ws, f.q);
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.ws.mass_matrix.data());
    const bool ok = skelarm::cholesky_factor(f.ws.mass_matrix, f.ws.mass_matrix_factor);
    f.out = f.tau;
    skelarm::cholesky_solve_in_place(f.ws.mass_matrix_factor, f.out);
    benchmark::DoNotOptimize(ok);
    benchmark::DoNotOptimize(f.out.data());
    benchmark::ClobberMemory();
  }
}

void BM_CholeskySolve_EigenLlt(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)), kGravity);
  skelarm::mass_matrix(f.arm, f.ws, f.q);
  Eigen::LLT<Eigen::MatrixXd> llt(f.arm.dof());
  for (auto _ : state) {
    benchmark::DoNotOptimize(f.ws.mass_matrix.data());
    llt.compute(f.ws.mass_matrix);
    f.out = f.tau;
    llt.solveInPlace(f.out);
    benchmark::DoNotOptimize(f.out.data());
    benchmark::ClobberMemory();
  }
}

}  // namespace

BENCHMARK(BM_ForwardDynamics)->Arg(2)->Arg(4)->Arg(7);
BENCHMARK(BM_InverseDynamics)->Arg(2)->Arg(4)->Arg(7);
BENCHMARK(BM_MassMatrix)->Arg(2)->Arg(4)->Arg(7);
BENCHMARK(BM_InverseDynamicsDerivatives)->Arg(2)->Arg(4)->Arg(7);
BENCHMARK(BM_CholeskySolve_Engine)->Arg(2)->Arg(4)->Arg(7);
BENCHMARK(BM_CholeskySolve_EigenLlt)->Arg(2)->Arg(4)->Arg(7);
