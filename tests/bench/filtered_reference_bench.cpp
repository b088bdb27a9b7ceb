// Benchmark of issue 13's wiring: building the joint reference of a joint_trajectory_tracking
// task from a 10 000-sample, 2-channel recording with each filter (zero-phase smoothing, then
// the natural spline's derivatives at the recording times) — build_run's whole reference path.
// Goal: <= 1 ms per channel, i.e. <= 2 ms per build. Run: skelarm_bench
// --benchmark_filter=FilteredReference
#include <benchmark/benchmark.h>

#include <cmath>

#include "engine/sim/build_run.hpp"
#include "engine/sim/run_spec.hpp"

using namespace skelarm;

namespace {

// 10 000 samples at 100 Hz of 2 joints: a slow motion plus deterministic jitter.
StateLog long_recording() {
  StateLog log;
  const int q = log.add_channel({.name = "q", .width = 2, .unit = "rad"});
  log.reserve(10000);
  for (int i = 0; i < 10000; ++i) {
    log.begin_frame(0.01 * i);
    log.set(q, Eigen::Vector2d(std::sin(0.01 * i) + 0.01 * std::cos(7.3 * i),
                               0.3 * std::sin(0.0031 * i) + 0.01 * std::sin(5.1 * i)));
  }
  return log;
}

void run_reference(benchmark::State& state, const FilterSpec& filter) {
  const StateLog recording = long_recording();
  RunSpec spec{
      .arm = ArmModel(0.0, {Link{.length = 1.0, .mass = 1.0, .inertia = 0.1},
                            Link{.length = 0.8, .mass = 0.8, .inertia = 0.05}}),
      .initial = {Eigen::Vector2d::Zero(), Eigen::Vector2d::Zero()},
      .task = {.duration = 100.0, .settings = JointTrajectoryTrackingTask{.filter = filter}},
      .controller = {.settings = ComputedTorqueSettings{}}};
  for (auto _ : state) {
    BuiltRun built = build_run(spec, &recording);
    benchmark::DoNotOptimize(built.joint_reference.get());
  }
}

void BM_FilteredReferenceNone(benchmark::State& s) {
  run_reference(s, NoFilter{});
}
void BM_FilteredReferenceLowpass(benchmark::State& s) {
  run_reference(s, LowpassFilter{.cutoff_hz = 5.0});
}
void BM_FilteredReferenceButterworth4(benchmark::State& s) {
  run_reference(s, ButterworthFilter{.cutoff_hz = 8.0, .order = 4});
}
void BM_FilteredReferenceMovingAverage5(benchmark::State& s) {
  run_reference(s, MovingAverageFilter{.window = 5});
}
void BM_FilteredReferenceSavgol7(benchmark::State& s) {
  run_reference(s, SavgolFilter{.window = 7, .polyorder = 2});
}
BENCHMARK(BM_FilteredReferenceNone)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FilteredReferenceLowpass)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FilteredReferenceButterworth4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FilteredReferenceMovingAverage5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FilteredReferenceSavgol7)->Unit(benchmark::kMicrosecond);

}  // namespace
