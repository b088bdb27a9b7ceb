// Google Benchmark of the per-step dynamics: forward dynamics, inverse dynamics (RNEA) and the
// mass matrix (CRBA) for 2-, 4- and 7-link arms. The 2- and 4-link arms are the reference
// implementation's simple_robot and four_dof_robot, so the figures compare with its timings.
//
// Run: skelarm_bench --benchmark_filter=Dynamics --benchmark_repetitions=7
//      --benchmark_report_aggregates_only=true

#include <benchmark/benchmark.h>

#include <Eigen/Core>
#include <numbers>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/model/dynamics.hpp"

namespace {

skelarm::Link make_link(double length, double mass, double inertia, double com_x, double q_min,
                        double q_max) {
  skelarm::Link l;
  l.length = length;
  l.mass = mass;
  l.inertia = inertia;
  l.com = {com_x, 0.0};
  l.q_min = q_min;
  l.q_max = q_max;
  return l;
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

}  // namespace

BENCHMARK(BM_ForwardDynamics)->Arg(2)->Arg(4)->Arg(7);
BENCHMARK(BM_InverseDynamics)->Arg(2)->Arg(4)->Arg(7);
BENCHMARK(BM_MassMatrix)->Arg(2)->Arg(4)->Arg(7);
