// Scene-building benchmarks of render/: one animation frame and one time-series plot of a
// simulated reach run (no GL: what render_run spends outside the canvas).
#include <benchmark/benchmark.h>

#include <memory>

#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "render/scene/frame_sequence.hpp"
#include "render/scene/path_plot.hpp"
#include "render/scene/plot.hpp"
#include "render/scene/run_plots.hpp"

using namespace skelarm;
using namespace skelarm::render;

namespace {

// The reach scenario simulated once, with its reference and target as render input.
struct ReachRun {
  ControlledRun run;
  std::unique_ptr<RenderInput> input;
  ApproxTextMetrics metrics;

  ReachRun() {
    const Scenario s = io::load_scenario(SKELARM_SOURCE_DIR "/scenarios/reach.toml");
    run = run_scenario(s);
    const BuiltRun built = build_run(s);
    input = std::make_unique<RenderInput>(RenderInput{.log = &run.log,
                                                      .arm = built.plant,
                                                      .reference = {},
                                                      .targets = {},
                                                      .scenario_name = {},
                                                      .controller = {},
                                                      .tau_max = {},
                                                      .disturbances = {},
                                                      .thresholds = {}});
    for (double t : run.log.time())
      input->reference.push_back(built.task->sample(t).p);
    input->targets.push_back({{0.55, 1.21}, 0.02, "", colors::purple});
    input->scenario_name = s.name;
    input->controller = "computed_torque";
  }
};

const ReachRun& reach() {
  static const ReachRun r;
  return r;
}

// One frame at every log frame (fps 500), the scene reused as render_run does.
void BM_FrameScene(benchmark::State& state) {
  const ReachRun& r = reach();
  SceneOptions opt;
  opt.fps = 500;
  opt.show_com = true;
  FrameSequence seq(*r.input, opt, r.metrics);
  Scene scene;
  std::size_t j = 0;
  for (auto _ : state) {
    seq.build(j, scene);
    benchmark::DoNotOptimize(scene.items.data());
    if (++j == seq.times().size()) j = 0;  // wraps: one trail rebuild per 1001 frames
  }
  state.SetItemsProcessed(state.iterations());
}
BENCHMARK(BM_FrameScene);

// The torque plot of 1001 samples per joint: spec and laid-out scene.
void BM_PlotScene(benchmark::State& state) {
  const ReachRun& r = reach();
  for (auto _ : state) {
    const std::vector<RunPlot> plots = run_plots(*r.input, 640, 480);
    const Scene scene = plot_scene(plots.back().spec, r.metrics);
    benchmark::DoNotOptimize(scene.items.data());
  }
}
BENCHMARK(BM_PlotScene)->Unit(benchmark::kMicrosecond);

// path.png's spec and scene (FK of every logged pose, ghosts, legend placement).
void BM_PathScene(benchmark::State& state) {
  const ReachRun& r = reach();
  const SceneOptions opt;
  for (auto _ : state) {
    const Scene scene = plot_scene(path_plot_spec(*r.input, opt), r.metrics);
    benchmark::DoNotOptimize(scene.items.data());
  }
}
BENCHMARK(BM_PathScene)->Unit(benchmark::kMicrosecond);

}  // namespace
