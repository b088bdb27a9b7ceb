// One IK solve (default method, lm_sugihara) on arms of 2, 4 and 7 links.
#include <benchmark/benchmark.h>

#include <numbers>
#include <vector>

#include "engine/model/ik.hpp"
#include "engine/model/kinematics.hpp"

namespace {

using skelarm::ArmModel;
using skelarm::IkSolver;
using skelarm::Link;

constexpr double kDeg = std::numbers::pi / 180.0;

// An n-link arm of total reach 1.8 m (like the default arm) with ±170° limits.
ArmModel chain(int n) {
  std::vector<Link> links;
  for (int i = 0; i < n; ++i) {
    const double length = 1.8 / n;
    links.push_back(
        Link{length, 1.0, 0.1 * length * length, {0.5 * length, 0.0}, -170 * kDeg, 170 * kDeg});
  }
  return ArmModel(0.0, links);
}

void run(benchmark::State& state, const ArmModel& model, const Eigen::Vector2d& target,
         const Eigen::VectorXd& q0) {
  IkSolver solver(model);
  int iterations = solver.solve(target, q0).iterations;
  for (auto _ : state) {
    const skelarm::IkResult& r = solver.solve(target, q0);
    benchmark::DoNotOptimize(r.q.data());
    benchmark::ClobberMemory();
  }
  state.counters["ik_iterations"] = iterations;
  state.counters["success"] = solver.result().success ? 1 : 0;
}

// reach.toml: target (0.55, 1.21) from q0 = (34.4°, 57.3°) on the default arm.
void BM_IkSolve_2Link_Reach(benchmark::State& state) {
  const Eigen::Vector2d q0(34.4 * kDeg, 57.3 * kDeg);
  run(state, skelarm::default_two_link_arm(), Eigen::Vector2d(0.55, 1.21), q0);
}
BENCHMARK(BM_IkSolve_2Link_Reach);

// Target = p(q*) for a bent pose q*, seeded from a pose about 0.3 rad per joint away.
void BM_IkSolve_NLink(benchmark::State& state) {
  const int n = static_cast<int>(state.range(0));
  const ArmModel model = chain(n);
  Eigen::VectorXd q_star(n), q0(n);
  for (int i = 0; i < n; ++i) {
    q_star[i] = (i % 2 ? 25.0 : 40.0) * kDeg;
    q0[i] = q_star[i] + (i % 2 ? -0.3 : 0.3);
  }
  run(state, model, skelarm::endpoint_position(model, q_star), q0);
}
BENCHMARK(BM_IkSolve_NLink)->Arg(4)->Arg(7);

}  // namespace
