// Report benchmarks: metrics of a 15 000-frame reach log (budget 20 ms in Release), the
// metrics.json text of it, and the JUnit document.
#include <benchmark/benchmark.h>

#include <filesystem>

#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "report/junit.hpp"
#include "report/metrics.hpp"
#include "report/metrics_json.hpp"
#include "report/products.hpp"
#include "report/thresholds.hpp"

using namespace skelarm;

namespace {

constexpr long kFrames = 15000;

/// scenarios/reach.toml with the step chosen so that the log has kFrames frames.
struct LongReach {
  Scenario scenario;
  BuiltRun built;
  ControlledRun run;
  report::RunFacts facts;
  LongReach()
      : scenario(io::load_scenario(std::filesystem::path(SKELARM_SOURCE_DIR) / "scenarios" /
                                   "reach.toml")),
        built(prepare(scenario)),
        run(simulate_controlled(built.plant, built.initial, *built.controller, built.options)),
        facts(report::run_facts(scenario, built, run.log)) {}
  static BuiltRun prepare(Scenario& s) {
    s.simulator.dt = s.task.duration / static_cast<double>(kFrames - 1);
    return build_run(s);
  }
};

const LongReach& long_reach() {
  static const LongReach reach;
  return reach;
}

void BM_ComputeMetrics15k(benchmark::State& state) {
  const LongReach& r = long_reach();
  report::ReportContext ctx;
  ctx.scenario_toml = io::save_scenario(r.scenario);
  ctx.created_at = "2026-01-01T00:00:00+00:00";
  const report::MetricsInput in = report::metrics_input(r.facts, r.run.log, ctx);
  if (r.run.log.frames() != static_cast<std::size_t>(kFrames))
    state.SkipWithError("the log does not have 15 000 frames");
  for (auto _ : state) {
    report::Metrics m = report::compute_metrics(in);
    benchmark::DoNotOptimize(m);
  }
  state.counters["frames"] = static_cast<double>(r.run.log.frames());
}
BENCHMARK(BM_ComputeMetrics15k)->Unit(benchmark::kMillisecond);

void BM_MetricsJsonText15k(benchmark::State& state) {
  const LongReach& r = long_reach();
  report::ReportContext ctx;
  ctx.created_at = "2026-01-01T00:00:00+00:00";
  const report::Metrics m = report::compute_metrics(report::metrics_input(r.facts, r.run.log, ctx));
  const auto results =
      report::check_thresholds(m, report::thresholds_from_scenario(r.scenario.report));
  for (auto _ : state) {
    std::string text = report::to_json(m, results).dump(2);
    benchmark::DoNotOptimize(text);
    text = report::junit_xml(r.scenario.name, results, report::divergence(m));
    benchmark::DoNotOptimize(text);
  }
}
BENCHMARK(BM_MetricsJsonText15k)->Unit(benchmark::kMicrosecond);

}  // namespace
