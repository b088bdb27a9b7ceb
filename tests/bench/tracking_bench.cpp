// Whole-run benchmarks of the tracking layer: computed-torque reach, MPC reach and MPC solves.
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "engine/control/controllers.hpp"
#include "engine/control/mpc.hpp"
#include "engine/plan/conversion.hpp"
#include "engine/plan/trajectory.hpp"
#include "engine/sim/simulate.hpp"

using namespace skelarm;

namespace {

// The reach.toml scenario: 2-link arm from (34.4°, 57.3°) to (0.55, 1.21) m in 2 s.
struct Reach {
  ArmModel arm = default_two_link_arm();
  RobotState start{Eigen::Vector2d(34.4 * (M_PI / 180.0), 57.3 * (M_PI / 180.0)),
                   Eigen::Vector2d::Zero()};
  std::shared_ptr<SampledJointReference> reference;
  Reach() {
    const PointToPointTaskReference task(endpoint_position(arm, start.q), {0.55, 1.21}, 2.0,
                                         Schedule::minimum_jerk);
    reference = std::make_shared<SampledJointReference>(
        ik_joint_reference(arm, task, start.q, 2.0, 0.02).reference);
  }
};

void BM_ComputedTorqueReach(benchmark::State& state) {
  const Reach reach;
  ControlledOptions o;
  o.duration = 2.0;
  o.dt = 0.002;
  for (auto _ : state) {
    ComputedTorque ct(reach.arm, reach.reference, Eigen::Vector2d::Constant(200),
                      Eigen::Vector2d::Constant(30));
    ControlledRun run = simulate_controlled(reach.arm, reach.start, ct, o);
    benchmark::DoNotOptimize(run.log.raw(0).data());
  }
}
BENCHMARK(BM_ComputedTorqueReach)->Unit(benchmark::kMillisecond);

// Whole MPC reach at dt = 0.002 (1001 solves); reports the median solve time as a counter.
void BM_MpcReach(benchmark::State& state) {
  const Reach reach;
  ControlledOptions o;
  o.duration = 2.0;
  o.dt = 0.002;
  MpcOptions m = default_mpc_options(2, o.dt);
  m.horizon = static_cast<int>(state.range(0));
  std::vector<double> solve_times;
  for (auto _ : state) {
    JointSpaceMPC mpc(reach.arm, reach.reference, m);
    ControlledRun run = simulate_controlled(reach.arm, reach.start, mpc, o);
    const int ch = run.log.index("mpc_solve_time");
    for (std::size_t k = 0; k < run.log.frames(); ++k)
      solve_times.push_back(run.log.at(ch, k)[0]);
  }
  std::nth_element(solve_times.begin(), solve_times.begin() + solve_times.size() / 2,
                   solve_times.end());
  state.counters["median_solve_us"] = solve_times[solve_times.size() / 2] * 1e6;
}
BENCHMARK(BM_MpcReach)->Arg(6)->Arg(20)->Unit(benchmark::kMillisecond);

}  // namespace
