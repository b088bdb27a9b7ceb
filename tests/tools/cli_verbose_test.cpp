// --verbose on run, rerun and render through the built binary: the per-frame render split
// (scene, draw, read-back, PNG encode in ms per frame) and the fraction of the frame-rate limit.

#include <catch2/catch.hpp>
#include <filesystem>
#include <regex>
#include <string>

#include "cli_run.hpp"

using namespace skelarm;
namespace fs = std::filesystem;

namespace {

// The --verbose line's numbers: ms per frame of each stage, the limit and the rate reached.
struct Split {
  long frames{0};
  double scene{0}, draw{0}, readback{0}, encode{0}, limit{0}, reached{0}, percent{0};
};

bool parse_split(const std::string& err, Split& s) {
  static const std::regex line(
      R"(render: (\d+) frames, per frame: scene ([0-9.]+) ms, draw ([0-9.]+) ms, read-back )"
      R"(([0-9.]+) ms, PNG encode ([0-9.]+) ms on \d+ threads? \([0-9.]+ ms per frame\); limit )"
      R"(([0-9.]+) frames/s \(the slowest stage at full overlap: [^)]+\); reached ([0-9.]+) )"
      R"(frames/s = ([0-9.]+) % of it)");
  std::smatch m;
  if (!std::regex_search(err, m, line)) return false;
  s = {.frames = std::stol(m[1]),
       .scene = std::stod(m[2]),
       .draw = std::stod(m[3]),
       .readback = std::stod(m[4]),
       .encode = std::stod(m[5]),
       .limit = std::stod(m[6]),
       .reached = std::stod(m[7]),
       .percent = std::stod(m[8])};
  return true;
}

void check_split(const test::RunResult& r, long frames) {
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  Split s;
  REQUIRE(parse_split(r.err, s));
  CHECK(s.frames == frames);
  CHECK(s.draw > 0.0);
  CHECK(s.readback > 0.0);
  CHECK(s.encode > 0.0);
  // The limit is the slowest stage's rate: never above the GL thread's own.
  CHECK(s.limit <= 1000.0 / (s.scene + s.draw + s.readback) * 1.01 + 1.0);
  CHECK(s.reached > 0.0);
  CHECK(s.percent > 0.0);
}

}  // namespace

TEST_CASE("verbose: --verbose prints the per-frame render split on run, rerun and render",
          "[cli][verbose]") {
  const fs::path dir = test::fresh_dir("verbose");
  const auto run = test::run_skelarm(
      {"run", test::scenario_path("reach.toml"), "--out", "reach", "--fps", "20", "--verbose"},
      dir);
  // 2 s at 20 frames per simulated second: 41 frames.
  check_split(run, 41);
  const auto rerun = test::run_skelarm(
      {"rerun", "reach/run.sklog.npz", "--out", "again", "--fps", "10", "--verbose"}, dir);
  check_split(rerun, 21);
  const auto render = test::run_skelarm(
      {"render", "reach/run.sklog.npz", "--out", "pictures", "--fps", "10", "--verbose"}, dir);
  check_split(render, 21);

  // Without the flag, or without frames, no split.
  const auto quiet = test::run_skelarm(
      {"run", test::scenario_path("reach.toml"), "--out", "plain", "--fps", "10"}, dir);
  REQUIRE(quiet.exit_code == 0);
  CHECK(quiet.err.find("per frame:") == std::string::npos);
  const auto no_frames = test::run_skelarm(
      {"render", "reach/run.sklog.npz", "--out", "still", "--no-frames", "--verbose"}, dir);
  REQUIRE(no_frames.exit_code == 0);
  CHECK(no_frames.err.find("per frame:") == std::string::npos);
}
