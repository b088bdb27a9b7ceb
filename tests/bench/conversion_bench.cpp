// Task-to-joint reference conversion of reach.toml's 2 s minimum-jerk reach.
#include <benchmark/benchmark.h>

#include <numbers>

#include "engine/model/kinematics.hpp"
#include "engine/plan/conversion.hpp"
#include "engine/plan/trajectory.hpp"

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// ik_joint_reference at sample_dt = 1 ms (2001 warm-started IK solves plus numpy_gradient twice).
void BM_IkJointReference_Reach_1kHz(benchmark::State& state) {
  const skelarm::ArmModel model = skelarm::default_two_link_arm();
  const Eigen::Vector2d q_start(34.4 * kDeg, 57.3 * kDeg);
  const skelarm::PointToPointTaskReference task(skelarm::endpoint_position(model, q_start),
                                                Eigen::Vector2d(0.55, 1.21), 2.0,
                                                skelarm::Schedule::minimum_jerk);
  int not_converged = 0;
  for (auto _ : state) {
    const skelarm::IkJointReference r =
        skelarm::ik_joint_reference(model, task, q_start, 2.0, 0.001);
    not_converged = r.health.not_converged;
    benchmark::DoNotOptimize(r.reference.q().data());
  }
  state.counters["not_converged"] = not_converged;
}
BENCHMARK(BM_IkJointReference_Reach_1kHz)->Unit(benchmark::kMillisecond);

// The same path by resolved rate with task feedback, for comparison.
void BM_ResolvedRateReference_Reach_1kHz(benchmark::State& state) {
  const skelarm::ArmModel model = skelarm::default_two_link_arm();
  const Eigen::Vector2d q_start(34.4 * kDeg, 57.3 * kDeg);
  const skelarm::PointToPointTaskReference task(skelarm::endpoint_position(model, q_start),
                                                Eigen::Vector2d(0.55, 1.21), 2.0,
                                                skelarm::Schedule::minimum_jerk);
  for (auto _ : state) {
    const skelarm::SampledJointReference r =
        skelarm::resolved_rate_joint_reference(model, task, q_start, 2.0, 0.001, 1e-3, 20.0);
    benchmark::DoNotOptimize(r.q().data());
  }
}
BENCHMARK(BM_ResolvedRateReference_Reach_1kHz)->Unit(benchmark::kMillisecond);

}  // namespace
