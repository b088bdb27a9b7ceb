// The batch's schedule: the cost estimate that orders its jobs longest first, the thread budget
// shared among concurrent jobs, and (through the built binary) that the order the jobs run in
// leaves index.html and summary.json in the order the user gave.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "../../tools/batch_schedule.hpp"
#include "cli_run.hpp"
#include "engine/io/scenario_file.hpp"
#include "test_support.hpp"

using namespace skelarm;
namespace fs = std::filesystem;

namespace {

const cli::JobPictures kNoPictures{.render = false};

Scenario scenario_file(const std::string& name) {
  return io::load_scenario(test::scenario_path(name));
}

// summary.json without the one timing column (MPC solve time), which differs between runs.
nlohmann::json summary_without_timings(const fs::path& file) {
  nlohmann::json s = nlohmann::json::parse(test::read_text(file));
  for (nlohmann::json& run : s["runs"])
    run["metrics"].erase("mpc.solve_time_mean");
  return s;
}

}  // namespace

TEST_CASE("batch cost: steps, links, the MPC horizon x iterations and the pixels drawn",
          "[cli][batch][schedule]") {
  Scenario s;  // computed torque, 2 s at dt 2 ms
  s.skeleton.links.resize(2);
  const double base = cli::estimated_job_cost(s, kNoPictures);
  CHECK(base > 0);
  Scenario longer = s;
  longer.task.duration = 4.0;
  CHECK(cli::estimated_job_cost(longer, kNoPictures) == Approx(2 * base));
  Scenario more_links = s;
  more_links.skeleton.links.resize(4);
  CHECK(cli::estimated_job_cost(more_links, kNoPictures) == Approx(2 * base));

  Scenario mpc = s;
  MpcSettings settings;
  settings.horizon = 6;
  settings.max_iter = 20;
  mpc.controller.settings = settings;
  const double mpc_cost = cli::estimated_job_cost(mpc, kNoPictures);
  CHECK(mpc_cost == Approx(40 * base));  // horizon 6 x 20 iterations / 3
  std::get<MpcSettings>(mpc.controller.settings).horizon = 12;
  CHECK(cli::estimated_job_cost(mpc, kNoPictures) == Approx(2 * mpc_cost));
  std::get<MpcSettings>(mpc.controller.settings).hard_limits = true;
  CHECK(cli::estimated_job_cost(mpc, kNoPictures) == Approx(16 * mpc_cost));

  // Pictures: 61 frames (2 s at 30 fps) plus the still pictures, each of width x height pixels.
  const double with_frames = cli::estimated_job_cost(s, {});
  const double stills = cli::estimated_job_cost(s, {.frames = false});
  CHECK(stills > base);
  CHECK(with_frames > stills);
  CHECK(cli::estimated_job_cost(s, {.width = 1280, .height = 960}) - base ==
        Approx(4 * (with_frames - base)));
  // 60 fps: 121 frames instead of 61.
  CHECK(cli::estimated_job_cost(s, {.fps = 60}) - stills ==
        Approx(121.0 / 61.0 * (with_frames - stills)));
}

TEST_CASE("batch cost of the example scenarios: the long animation and the hard-limit MPC first",
          "[cli][batch][schedule]") {
  const Scenario reach = scenario_file("reach.toml");
  const Scenario rose = scenario_file("rose_4dof.toml");  // 30 s, 451 frames
  const Scenario mpc_hard = scenario_file("mpc_hard_limits.toml");
  const auto rendered = [](const Scenario& s) {
    return cli::estimated_job_cost(s, {.frames = s.render.frames, .fps = s.render.fps});
  };
  CHECK(rendered(rose) > 5 * rendered(reach));
  // Without pictures the simulation decides: the SLSQP MPC outweighs 1000 computed-torque steps.
  CHECK(cli::estimated_job_cost(mpc_hard, kNoPictures) >
        10 * cli::estimated_job_cost(reach, kNoPictures));
}

TEST_CASE("longest_first orders by decreasing cost and keeps ties in the given order",
          "[cli][batch][schedule]") {
  CHECK(cli::longest_first({}).empty());
  CHECK(cli::longest_first({1.0, 3.0, 2.0, 3.0, 0.5}) == std::vector<std::size_t>{1, 3, 2, 0, 4});
  CHECK(cli::longest_first({2.0, 2.0, 2.0}) == std::vector<std::size_t>{0, 1, 2});
}

TEST_CASE("the batch's thread budget: one rasteriser of the cores, jobs x encoders within them",
          "[cli][batch][schedule]") {
  for (unsigned cores : {1u, 2u, 3u, 4u, 8u, 16u})
    for (unsigned workers : {1u, 2u, 3u, 4u, 8u}) {
      const cli::JobThreads t = cli::job_threads(cores, workers);
      INFO(cores << " cores, " << workers << " workers");
      CHECK(t.raster == static_cast<int>(cores));
      CHECK(t.encoder >= 1);
      if (workers <= cores) CHECK(workers * static_cast<unsigned>(t.encoder) <= cores);
    }
  // Two jobs on two cores: one encoder each; one job keeps both cores for its encoders.
  CHECK(cli::job_threads(2, 2).encoder == 1);
  CHECK(cli::job_threads(2, 1).encoder == 2);
  CHECK(cli::job_threads(8, 3).encoder == 2);
  CHECK(cli::job_threads(0, 2).raster == 1);
}

TEST_CASE(
    "batch runs the costly job first but writes index.html and summary.json in the "
    "given order",
    "[cli][batch][schedule]") {
  const fs::path dir = test::fresh_dir("batch_schedule");
  const std::vector<std::string> scenarios{test::scenario_path("reach.toml"),
                                           test::scenario_path("mpc_hard_limits.toml")};
  const auto batch = [&](const std::string& jobs, const std::string& out) {
    std::vector<std::string> args{"batch"};
    args.insert(args.end(), scenarios.begin(), scenarios.end());
    args.insert(args.end(), {"--jobs", jobs, "--out", out, "--no-render"});
    return test::run_skelarm(args, dir);
  };
  const auto serial = batch("1", "one");
  INFO(serial.err);
  REQUIRE(serial.exit_code == 0);
  // One worker runs the jobs in the schedule's order: the MPC job, given second, ran first.
  const std::size_t first_done = serial.err.find("[1/2] ");
  REQUIRE(first_done != std::string::npos);
  CHECK(serial.err.compare(first_done, 21, "[1/2] mpc_hard_limits") == 0);

  const nlohmann::json summary = summary_without_timings(dir / "one/summary.json");
  REQUIRE(summary["runs"].size() == 2);
  CHECK(summary["runs"][0]["name"] == "reach");
  CHECK(summary["runs"][1]["name"] == "mpc_hard_limits");
  const std::string index = test::read_text(dir / "one/index.html");
  const std::size_t reach_row = index.find("<tr data-run=\"reach\">");
  const std::size_t mpc_row = index.find("<tr data-run=\"mpc_hard_limits\">");
  REQUIRE(reach_row != std::string::npos);
  REQUIRE(mpc_row != std::string::npos);
  CHECK(reach_row < mpc_row);

  // Two workers finish in another order; the summary is the same.
  const auto parallel = batch("2", "two");
  INFO(parallel.err);
  REQUIRE(parallel.exit_code == 0);
  CHECK(summary_without_timings(dir / "two/summary.json") == summary);
}
