// Tests of engine/io/work_limits.cpp and the checks the scenario loader makes with it: a
// scenario planning absurd work (steps, frames, ghosts, frame size) is a located input error at
// load time, its message naming the key, the value, the limit and the flag that raises it.

#include "engine/io/work_limits.hpp"

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include "engine/io/detail/table_reader.hpp"
#include "engine/io/input_error.hpp"
#include "engine/io/scenario_file.hpp"
#include "scenario_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using Catch::Contains;
using skelarm::io::WorkLimits;
using skelarm::test::kMinimal;
using skelarm::test::scenario_error;

/// Sets the work limits for one scope and restores the defaults after it.
struct ScopedLimits {
  explicit ScopedLimits(const WorkLimits& limits) { skelarm::io::set_work_limits(limits); }
  ~ScopedLimits() { skelarm::io::set_work_limits(WorkLimits{}); }
  ScopedLimits(const ScopedLimits&) = delete;
  ScopedLimits& operator=(const ScopedLimits&) = delete;
};

}  // namespace

TEST_CASE("work limits: counts print as digits, or three digits when huge", "[io][limits]") {
  using skelarm::io::count_text;
  CHECK(count_text(1e8) == "100000000");
  CHECK(count_text(3000001) == "3000001");
  CHECK(count_text(5e11) == "500000000000");
  CHECK(count_text(1.9999999999999998e300) == "2e+300");
  CHECK(count_text(2.5) == "2.5");
  CHECK(count_text(std::numeric_limits<double>::infinity()) == "inf");
}

TEST_CASE("work limits: the planned steps and frames", "[io][limits]") {
  using skelarm::io::planned_frames;
  using skelarm::io::planned_steps;
  CHECK(planned_steps(2.0, 0.002) == 1000.0);
  CHECK(skelarm::io::count_text(planned_steps(2.0, 1e-300)) == "2e+300");
  CHECK(planned_frames(2.0, 0.002, 30.0) == 61.0);      // floor(2 · 30) + 1
  CHECK(planned_frames(1e5, 1.0, 30.0) == 100001.0);    // one per logged step: fps ≥ 1 / dt
  CHECK(planned_frames(2.0, 0.002, 1000.0) == 1001.0);  // likewise
  CHECK(planned_frames(1e5, 0.002, 30.0) == 3000001.0);
}

TEST_CASE("work limits: too many simulation steps is a located error", "[io][limits]") {
  CHECK(scenario_error(kMinimal + "[simulator]\ndt = 1e-300\n") ==
        "bad.toml:19:6: simulator.dt: the run would take 2e+300 simulation steps (task.duration "
        "2 s / simulator.dt 1e-300 s), more than the limit of 100000000; use a larger dt or a "
        "shorter duration; raise the limit with --max-steps N");
  // Without a dt in the file the duration is the key to blame.
  const std::string long_task =
      skelarm::test::with_task("type = \"joint_reaching\"\nq_target = [10, 20]\nduration = 1e9\n");
  CHECK_THAT(
      scenario_error(long_task),
      Contains("bad.toml:14:12: task.duration: the run would take 500000000000 simulation steps "
               "(task.duration 1e+09 s / simulator.dt 0.002 s)"));
  const ScopedLimits raised(WorkLimits{.max_steps = 200'000'000, .max_log_gib = 16});
  CHECK(scenario_error(kMinimal + "[simulator]\ndt = 1e-8\n[render]\nframes = false\n") ==
        "(no error)");
}

TEST_CASE("work limits: a log too large for memory is a located error", "[io][limits]") {
  // 1e8 steps are within the step limit, but their log is not (8 bytes · (1 + 4 · 2) a step).
  CHECK(scenario_error(kMinimal + "[simulator]\ndt = 2e-8\n") ==
        "bad.toml:19:6: simulator.dt: the run's log would take at least 7200 MB of memory "
        "(100000000 steps of task.duration 2 s / simulator.dt 2e-08 s), more than the limit of 1 "
        "GiB; use a "
        "larger dt or a shorter duration; raise the limit with --max-log-gib N");
  CHECK(scenario_error(kMinimal + "[simulator]\ndt = 2e-7\n[render]\nframes = false\n") ==
        "(no error)");
  const ScopedLimits raised(WorkLimits{.max_log_gib = 8});
  CHECK(scenario_error(kMinimal + "[simulator]\ndt = 2e-8\n[render]\nframes = false\n") ==
        "(no error)");
}

TEST_CASE("work limits: too many animation frames is a located error", "[io][limits]") {
  CHECK(scenario_error(kMinimal + "[render]\nfps = 1e5\n[simulator]\ndt = 1e-5\n") ==
        "bad.toml:19:7: render.fps: the animation would have 200001 frames (task.duration 2 s at "
        "render.fps 1e+05), more than the limit of 100000; lower the fps, set [render] frames = "
        "false or pass --no-frames; raise the limit with --max-frames N");
  // Frames that are not drawn are not counted.
  CHECK(
      scenario_error(kMinimal + "[render]\nfps = 1e5\nframes = false\n[simulator]\ndt = 1e-5\n") ==
      "(no error)");
  {
    const ScopedLimits no_frames(WorkLimits{.frames = false});
    CHECK(scenario_error(kMinimal + "[render]\nfps = 1e5\n[simulator]\ndt = 1e-5\n") ==
          "(no error)");
  }
  {
    // --fps replaces [render].fps: blamed on the duration, named in the message.
    const ScopedLimits cli_fps(WorkLimits{.fps_override = 1e6});
    CHECK_THAT(scenario_error(kMinimal + "[simulator]\ndt = 1e-6\n"),
               Contains("bad.toml:12:1: task: the animation would have 2000001 frames "
                        "(task.duration 2 s at --fps 1e+06)"));
  }
  const ScopedLimits raised(WorkLimits{.max_frames = 300'000});
  CHECK(scenario_error(kMinimal + "[render]\nfps = 1e5\n[simulator]\ndt = 1e-5\n") == "(no error)");
}

TEST_CASE("work limits: ghosts and frame size are capped", "[io][limits]") {
  CHECK(scenario_error(kMinimal + "[render]\nghosts = 2000000000\n") ==
        "bad.toml:19:10: render.ghosts: expected at most 1000 ghosts, got 2000000000; raise the "
        "limit with --max-ghosts N");
  CHECK(scenario_error(kMinimal + "[render]\nghosts = 1000\n") == "(no error)");
  CHECK(scenario_error(kMinimal + "[render]\nsize = [640, 100000]\n") ==
        "bad.toml:19:14: render.size[1]: expected at most 8192 pixels, got 100000 (the largest "
        "frame side skelarm draws)");
  CHECK(scenario_error(kMinimal + "[render]\nsize = [8192, 16]\n") == "(no error)");
  const ScopedLimits raised(WorkLimits{.max_ghosts = 5000});
  CHECK(scenario_error(kMinimal + "[render]\nghosts = 2000\n") == "(no error)");
}

TEST_CASE("work limits: an override file is held to them too", "[io][limits]") {
  skelarm::test::TempDir dir("limits-override");
  skelarm::Scenario s = skelarm::io::parse_scenario(kMinimal, "base.toml");
  const fs::path task = dir.path() / "task.toml";
  std::ofstream(task) << "[task]\ntype = \"reaching\"\ntarget = [0.5, 1.0]\nduration = 1e9\n";
  CHECK_THROWS_WITH(skelarm::io::override_section(s, "task", task),
                    Contains("task.toml:4:12: task.duration: the run would take 500000000000 "
                             "simulation steps"));
}

TEST_CASE("scenario files: only bounded regular files are read", "[io][limits]") {
  CHECK_THROWS_WITH(skelarm::io::load_scenario("/dev/zero"),
                    "/dev/zero: the file is a character device; skelarm reads regular files only");
  skelarm::test::TempDir dir("limits-fifo");
  const fs::path fifo = dir.path() / "pipe.toml";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(skelarm::io::load_scenario(fifo), Contains("pipe.toml: the file is a FIFO"));
  const fs::path big = dir.path() / "big.toml";
  std::ofstream(big) << std::string((16u << 20) + 1, '#');
  CHECK_THROWS_WITH(skelarm::io::load_scenario(big),
                    Contains("big.toml: the file is 16777217 bytes, more than the limit of "
                             "16777216 bytes"));
}

TEST_CASE("scenario files: an unknown colour is an error with close names", "[io][limits]") {
  const std::string task =
      "type = \"reaching\"\ntarget = { pos = [0.5, 1.0], color = \"purpel\" }\n";
  CHECK(scenario_error(skelarm::test::with_task(task)) ==
        "bad.toml:13:38: task.target.color: unknown colour \"purpel\"; expected a CSS colour "
        "name, a tab10 name (\"tab:blue\" …) or \"#rrggbb\"; did you mean \"purple\"?");
  for (const char* good : {"Teal", "tab:grey", "#f80", "#1f77b4"})
    CHECK(scenario_error(skelarm::test::with_task("type = \"reaching\"\ntarget = { pos = [0.5, "
                                                  "1.0], color = \"" +
                                                  std::string(good) + "\" }\n")) == "(no error)");
  CHECK_THAT(scenario_error(skelarm::test::with_task(
                 "type = \"reaching\"\ntarget = { pos = [0.5, 1.0], color = \"#12345\" }\n")),
             Contains("unknown colour \"#12345\""));
}

TEST_CASE("range messages print readable bounds and values", "[io][limits]") {
  using skelarm::io::detail::NumberRule;
  CHECK(NumberRule::between(-1e300, 1e300).describe() == "a number in [-1e+300, 1e+300]");
  CHECK(NumberRule::at_least(1e-300).describe(true) == "an integer >= 1e-300");
  CHECK(NumberRule::between(0, 1.7976931348623157e308).describe() ==
        "a number in [0, 1.7976931348623157e+308]");
  CHECK(scenario_error(kMinimal + "[render]\nghosts = 1e300\n") ==
        "bad.toml:19:10: render.ghosts: expected an integer >= 0, got 1e+300");
  CHECK(scenario_error(kMinimal + "[simulator]\ndt = -1e300\n") ==
        "bad.toml:19:6: simulator.dt: expected a number > 0, got -1e+300");
}

TEST_CASE("work limits: the frames of a saved log", "[io][limits]") {
  using skelarm::io::log_frames_problem;
  CHECK_FALSE(log_frames_problem(100000, 30));
  CHECK(log_frames_problem(3e9 + 1, 30) ==
        "the animation of the log would have 3000000001 frames at 30 fps, more than the limit of "
        "100000; lower --fps or pass --no-frames; raise the limit with --max-frames N");
  const ScopedLimits no_frames(WorkLimits{.frames = false});
  CHECK_FALSE(log_frames_problem(3e9 + 1, 30));
}
