// Benchmarks of issue 13's engine parts: the 4-DoF 5 s adaptive-shaping reach (simulation only;
// goal <= 1 ms, and as fast as the computed-torque run of the same reach and length, measured
// side by side) and each reference filter on a 10 000-sample channel (goal <= 1 ms per channel).
#include <benchmark/benchmark.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <vector>

#include "engine/control/controllers.hpp"
#include "engine/control/reference_shaping.hpp"
#include "engine/plan/conversion.hpp"
#include "engine/plan/filters.hpp"
#include "engine/plan/trajectory.hpp"
#include "engine/sim/simulate.hpp"

using namespace skelarm;

namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

// The arm of reference/reaching/reach4__*.toml.
ArmModel reach4_arm() {
  auto link = [](double length, double mass, double inertia, double com, double lo, double hi) {
    return Link{.length = length,
                .mass = mass,
                .inertia = inertia,
                .com = Eigen::Vector2d(com, 0.0),
                .q_min = lo * kDeg,
                .q_max = hi * kDeg};
  };
  return ArmModel(0.05,
                  {link(0.1, 0.5, 0.005, 0.05, -20, 30), link(0.25, 1.0, 0.01, 0.1, 0, 120),
                   link(0.25, 1.0, 0.007, 0.1, 0, 150), link(0.15, 0.5, 0.003, 0.05, -20, 90)});
}

// The start of reach4__*.toml: 15° at every joint, at rest.
RobotState reach4_start() {
  return RobotState{Eigen::Vector4d::Constant(15.0 * kDeg), Eigen::Vector4d::Zero()};
}

// The reach of reach4__*.toml: from 15° at every joint to (0, 0.4) m in 5 s at dt = 2 ms. The
// controller's construction is timed with the run (it is part of every run).
template <class MakeController>
void run_reach4(benchmark::State& state, MakeController make_controller) {
  const ArmModel arm = reach4_arm();
  const RobotState start = reach4_start();
  ControlledOptions options;
  options.duration = 5.0;
  options.dt = 0.002;
  for (auto _ : state) {
    auto controller = make_controller(arm);
    ControlledRun run = simulate_controlled(arm, start, controller, options);
    benchmark::DoNotOptimize(run.log.raw(0).data());
  }
}

void BM_AdaptiveShapingReach4(benchmark::State& state) {
  run_reach4(state, [](const ArmModel& arm) {
    return AdaptiveShaping(arm, Eigen::Vector2d(0.0, 0.4), AdaptiveShapingSettings{},
                           ReachingTiming{.dt = 0.002, .steps = 2500});
  });
}
BENCHMARK(BM_AdaptiveShapingReach4)->Unit(benchmark::kMillisecond);

// The same run with the stateless spring-damper: the cost of the loop without the shaper.
void BM_VirtualSpringDamperReach4(benchmark::State& state) {
  run_reach4(state, [](const ArmModel& arm) {
    return VirtualSpringDamper(arm, Eigen::Vector2d(0.0, 0.4), VirtualSpringDamperSettings{});
  });
}
BENCHMARK(BM_VirtualSpringDamperReach4)->Unit(benchmark::kMillisecond);

// The same reach and length under computed torque: a minimum-jerk endpoint line from the start
// to (0, 0.4) m in 5 s, converted to joints by IK at 20 ms samples (planned once, not timed),
// tracked with K_p = 200, K_d = 30 at every joint. The yardstick of "as fast as computed torque".
void BM_ComputedTorqueReach4(benchmark::State& state) {
  const ArmModel arm = reach4_arm();
  const RobotState start = reach4_start();
  const PointToPointTaskReference task(endpoint_position(arm, start.q), Eigen::Vector2d(0.0, 0.4),
                                       5.0, Schedule::minimum_jerk);
  const auto reference = std::make_shared<SampledJointReference>(
      ik_joint_reference(arm, task, start.q, 5.0, 0.02).reference);
  run_reach4(state, [&reference](const ArmModel& model) {
    return ComputedTorque(model, reference, Eigen::Vector4d::Constant(200.0),
                          Eigen::Vector4d::Constant(30.0));
  });
}
BENCHMARK(BM_ComputedTorqueReach4)->Unit(benchmark::kMillisecond);

// One channel of 10 000 samples at 100 Hz: a slow motion plus deterministic jitter.
Eigen::MatrixXd recording() {
  Eigen::MatrixXd x(10000, 1);
  for (int i = 0; i < x.rows(); ++i)
    x(i, 0) = std::sin(0.01 * i) + 0.3 * std::sin(0.0031 * i) + 0.01 * std::cos(7.3 * i);
  return x;
}

void run_filter(benchmark::State& state, const FilterSpec& spec) {
  const Eigen::MatrixXd x = recording();
  for (auto _ : state) {
    Eigen::MatrixXd y = apply_zero_phase(spec, 0.01, x);
    benchmark::DoNotOptimize(y.data());
  }
}

void BM_FilterLowpass(benchmark::State& s) {
  run_filter(s, LowpassFilter{.cutoff_hz = 5.0});
}
void BM_FilterButterworth4(benchmark::State& s) {
  run_filter(s, ButterworthFilter{.cutoff_hz = 8.0, .order = 4});
}
void BM_FilterMovingAverage5(benchmark::State& s) {
  run_filter(s, MovingAverageFilter{.window = 5});
}
void BM_FilterSavgol7(benchmark::State& s) {
  run_filter(s, SavgolFilter{.window = 7, .polyorder = 2});
}
BENCHMARK(BM_FilterLowpass)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FilterButterworth4)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FilterMovingAverage5)->Unit(benchmark::kMicrosecond);
BENCHMARK(BM_FilterSavgol7)->Unit(benchmark::kMicrosecond);

}  // namespace
