// Writing the state log (issue 12, item 6): zlib's methods on real float64 logs (MB/s of NPY
// bytes in, and the ratio out/in), and write_zip on 1 and 2 threads. The logs: scenarios/
// reach.toml as it is (2 s at 1 kHz) and the same reach over 200 s at 1 kHz.

#include <zlib.h>

#include <benchmark/benchmark.h>

#include <filesystem>
#include <string>
#include <vector>

#include "engine/io/npz_writer.hpp"
#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/sim/build_run.hpp"

namespace {

using skelarm::io::NpzMember;

/// The NPY members of the reach's log when it lasts `duration` seconds at 1 kHz.
std::vector<NpzMember> reach_members(double duration) {
  skelarm::Scenario s = skelarm::io::load_scenario(std::filesystem::path(SKELARM_SOURCE_DIR) /
                                                   "scenarios" / "reach.toml");
  s.task.duration = duration;
  s.simulator.dt = 1e-3;
  skelarm::StateLog log = skelarm::simulate_run(skelarm::to_run_spec(s)).log;
  log.created_at = "2026-12-18T00:00:00.000000+00:00";
  return skelarm::io::read_npz(skelarm::io::write_state_log_bytes(log), "reach");
}

const std::vector<NpzMember>& log_members(int which) {
  static const std::vector<NpzMember> reach = reach_members(2.0);
  static const std::vector<NpzMember> long_reach = reach_members(200.0);
  return which == 0 ? reach : long_reach;
}

std::vector<skelarm::io::ZipMemberInput> zip_inputs(const std::vector<NpzMember>& members) {
  std::vector<skelarm::io::ZipMemberInput> inputs;
  for (const NpzMember& m : members)
    inputs.push_back({.name = m.name, .body = m.bytes});
  return inputs;
}

/// One zlib method over every member: args (log 0 = reach, 1 = 200 s; level; strategy).
void BM_LogDeflateMethod(benchmark::State& state) {
  const std::vector<NpzMember>& members = log_members(static_cast<int>(state.range(0)));
  const int level = static_cast<int>(state.range(1));
  const int strategy = static_cast<int>(state.range(2));
  std::size_t in = 0;
  std::size_t out = 0;
  for (auto _ : state) {
    in = out = 0;
    for (const NpzMember& m : members) {
      const skelarm::io::DeflatedBytes d = skelarm::io::raw_deflate({}, m.bytes, level, strategy);
      benchmark::DoNotOptimize(d.data.get());
      in += m.bytes.size();
      out += d.size;
    }
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in));
  state.counters["ratio"] = static_cast<double>(out) / static_cast<double>(in);
  state.counters["MB_in"] = static_cast<double>(in) / 1e6;
}
BENCHMARK(BM_LogDeflateMethod)
    ->ArgNames({"log", "level", "strategy"})
    ->ArgsProduct({{0, 1}, {1, 6}, {Z_DEFAULT_STRATEGY, Z_FILTERED, Z_HUFFMAN_ONLY, Z_RLE}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

/// The whole archive as skelarm writes it: args (log; threads, 0 = zip_deflate_threads).
void BM_LogWriteZip(benchmark::State& state) {
  const std::vector<NpzMember>& members = log_members(static_cast<int>(state.range(0)));
  const auto inputs = zip_inputs(members);
  std::size_t in = 0;
  for (const NpzMember& m : members)
    in += m.bytes.size();
  std::size_t out = 0;
  for (auto _ : state) {
    const std::vector<std::uint8_t> zip =
        skelarm::io::write_zip(inputs, {.threads = static_cast<unsigned>(state.range(1))});
    benchmark::DoNotOptimize(zip.data());
    out = zip.size();
  }
  state.SetBytesProcessed(static_cast<std::int64_t>(state.iterations() * in));
  state.counters["ratio"] = static_cast<double>(out) / static_cast<double>(in);
}
BENCHMARK(BM_LogWriteZip)
    ->ArgNames({"log", "threads"})
    ->ArgsProduct({{0, 1}, {1, 2, 0}})
    ->Unit(benchmark::kMillisecond)
    ->UseRealTime();

}  // namespace
