// Work limits and input-file checks under hostile input (issue 11, "Bounded resources"): every
// case runs the real binary under a 512 MB address space and a 5 s deadline and checks the exit
// code, the located message, the peak memory and that nothing in the sandbox changed.

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bounded_run.hpp"
#include "cli_run.hpp"
#include "support/skip.hpp"

namespace fs = std::filesystem;
using Catch::Contains;
using Catch::Matches;
using skelarm::test::BoundedResult;
using skelarm::test::run_bounded;

namespace {

/// A sandbox folder holding the default scenario and a note.
struct Sandbox {
  fs::path root;
  std::string reach;  ///< the text of scenarios/reach.toml
  explicit Sandbox(const std::string& name)
      : root(skelarm::test::fresh_dir("hostile_limits_" + name)),
        reach(skelarm::test::read_text(skelarm::test::scenario_path("reach.toml"))) {
    std::ofstream(root / "reach.toml") << reach;
    std::ofstream(root / "notes.txt") << "keep me\n";
  }
  /// reach.toml with its first `find` replaced by `replace`, written to `rel`.
  void write_reach_with(const std::string& rel, const std::string& find,
                        const std::string& replace) const {
    std::string text = reach;
    const std::size_t at = text.find(find);
    REQUIRE(at != std::string::npos);
    text.replace(at, find.size(), replace);
    std::ofstream(root / rel, std::ios::binary) << text;
  }
};

/// A refusal: exit 2 within 5 s and 512 MB, the message holding `part`, no crash text, and no
/// entry of the sandbox changed. Returns the run for further checks.
BoundedResult check_refused(const Sandbox& box, const std::vector<std::string>& args,
                            const std::string& part) {
  const auto before = skelarm::test::snapshot(box.root);
  const BoundedResult r = run_bounded(args, box.root);
  INFO("stderr: " << r.err);
  INFO("time " << r.seconds << " s, peak " << r.peak_rss_kib << " KiB");
  CHECK_FALSE(r.timed_out);
  CHECK(r.exit_code == 2);
  CHECK(r.seconds < 5.0);
  CHECK(r.peak_rss_kib < 512 * 1024);
  CHECK_THAT(r.err, Contains(part));
  CHECK_THAT(r.err,
             !Contains("internal error") && !Contains("bad_alloc") && !Contains("vector::reserve"));
  CHECK(skelarm::test::changed_entries(before, skelarm::test::snapshot(box.root)).empty());
  return r;
}

}  // namespace

TEST_CASE("hostile: work limits are checked at load, located, before any work", "[cli][hostile]") {
  const Sandbox box("work");
  struct Case {
    std::string find, replace, located, limit;
  };
  const std::vector<Case> cases{
      {"duration = 2.0", "duration = 1e5", "render.fps: the animation would have 3000001 frames",
       "--max-frames"},
      {"duration = 2.0", "duration = 1e9",
       "simulator.dt: the run would take 500000000000 simulation", "--max-steps"},
      {"dt = 0.002 ", "dt = 1e-300 ", "simulator.dt: the run would take 2e+300 simulation",
       "--max-steps"},
      {"dt = 0.002 ", "dt = 2e-8 ", "simulator.dt: the run's log would take at least",
       "--max-log-gib"},
      {"ghosts = 5", "ghosts = 2000000000", "render.ghosts: expected at most 1000 ghosts",
       "--max-ghosts"},
      {"size = [640, 480]", "size = [640, 100000]", "render.size[1]: expected at most 8192",
       "pixels"},
  };
  for (const Case& c : cases) {
    INFO(c.replace);
    box.write_reach_with("bad.toml", c.find, c.replace);
    const BoundedResult r = check_refused(box, {"run", "bad.toml", "--out", "bad"}, c.located);
    CHECK_THAT(r.err, Matches("(.|\n)*bad\\.toml:[0-9]+:[0-9]+: (.|\n)*"));
    CHECK_THAT(r.err, Contains(c.limit));
  }
}

TEST_CASE("hostile: --fps is a positive finite number and counts against the frame limit",
          "[cli][hostile]") {
  const Sandbox box("fps");
  for (const std::string fps : {"nan", "inf", "-inf", "-1", "0", "1e400", "30x"}) {
    INFO("--fps " << fps);
    check_refused(box, {"run", "reach.toml", "--out", "r", "--fps", fps},
                  "--fps: expected a positive finite number of frames per second");
  }
  check_refused(box, {"render", "reach.toml", "--fps", "nan"}, "--fps");
  // 1000 s at --fps 200 plans 200001 frames: refused at the duration, naming --fps.
  box.write_reach_with("long.toml", "duration = 2.0", "duration = 1000");
  check_refused(box, {"run", "long.toml", "--out", "r", "--fps", "200"},
                "long.toml:37:12: task.duration: the animation would have 200001 frames "
                "(task.duration 1000 s at --fps 200)");
}

TEST_CASE("hostile: scenario and override inputs must be regular files", "[cli][hostile]") {
  const Sandbox box("devices");
  check_refused(box, {"run", "/dev/zero", "--out", "z"},
                "/dev/zero: the file is a character device; skelarm reads regular files only");
  check_refused(box, {"run", "reach.toml", "--out", "z", "--controller", "/dev/zero"},
                "character device");
  box.write_reach_with("zero.toml", "type = \"reaching\"",
                       "type = \"trajectory_tracking\"\nfile = \"/dev/zero\"");
  check_refused(box, {"run", "zero.toml", "--out", "z"}, "/dev/zero");
}

TEST_CASE("hostile: an unknown colour name is refused with close names", "[cli][hostile]") {
  const Sandbox box("colour");
  box.write_reach_with("colour.toml", "tolerance = 0.02 }",
                       "tolerance = 0.02, color = \"purpel\" }");
  const BoundedResult r =
      check_refused(box, {"run", "colour.toml", "--out", "c", "--no-render"},
                    "colour.toml:36:58: task.target.color: unknown colour \"purpel\"");
  CHECK_THAT(r.err, Contains("did you mean \"purple\"?"));
}

TEST_CASE("hostile: the command line sets the caps, the scenario cannot", "[cli][hostile]") {
  const Sandbox box("raise");
  // reach.toml is 1000 steps of 2 ms.
  check_refused(box, {"run", "reach.toml", "--out", "r", "--no-render", "--max-steps", "999"},
                "reach.toml:41:6: simulator.dt: the run would take 1000 simulation steps "
                "(task.duration 2 s / simulator.dt 0.002 s), more than the limit of 999");
  const BoundedResult ok = run_bounded(
      {"run", "reach.toml", "--out", "r", "--no-render", "--max-steps", "1000"}, box.root);
  INFO(ok.err);
  CHECK(ok.exit_code == 0);
  // The same caps hold for the scenario a log embeds when it is run again.
  check_refused(box,
                {"rerun", "r/run.sklog.npz", "--out", "r2", "--no-render", "--max-steps", "10"},
                "simulator.dt: the run would take 1000 simulation steps");
  // A key of that name in the file is unknown: the caps are not the file's to raise.
  box.write_reach_with("own.toml", "enforce_limits = true",
                       "enforce_limits = true\nmax_steps = 1e12");
  check_refused(box, {"run", "own.toml", "--out", "o", "--no-render"},
                "simulator.max_steps: unknown key");
}

TEST_CASE("hostile: render of a log whose last time plans too many frames is refused first",
          "[cli][hostile]") {
  const std::string python = "/usr/bin/python3";
  if (!fs::exists(python)) {
    SKELARM_SKIP("no " << python << " (numpy) to edit a log");
    return;
  }
  const Sandbox box("log_frames");
  REQUIRE(run_bounded({"run", "reach.toml", "--out", "r", "--no-render"}, box.root).exit_code == 0);
  // The same log with its last time moved to 1e7 s: at 30 fps, 3e8 frames.
  std::ofstream(box.root / "stretch.py") << "import numpy as np\n"
                                            "d = dict(np.load('r/run.sklog.npz'))\n"
                                            "d['time'][-1] = 1e7\n"
                                            "np.savez('long.sklog.npz', **d)\n";
  REQUIRE(std::system(("cd " + skelarm::test::shell_quote(box.root.string()) + " && " + python +
                       " stretch.py")
                          .c_str()) == 0);
  const BoundedResult r =
      check_refused(box, {"render", "long.sklog.npz", "--out", "drawn"}, "frames");
  CHECK_THAT(r.err, Contains("--max-frames"));
}
