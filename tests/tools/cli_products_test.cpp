// The products of a run (pictures, metrics.json, junit.xml, report.html) through the built binary:
// run, render LOG, report LOG, thresholds, --video, batch index, a malformed [extra.run].
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "engine/io/statelog_file.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

using namespace skelarm;
namespace fs = std::filesystem;

namespace {

using test::fresh_dir;
using test::scenario_path;

long count_files(const fs::path& dir, const std::string& extension) {
  if (!fs::exists(dir)) return 0;
  long n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    if (e.path().extension() == extension) ++n;
  return n;
}

nlohmann::json read_json(const fs::path& p) {
  return nlohmann::json::parse(test::read_text(p));
}

// Relative agreement the issue asks of the statistics against scenarios.json.
constexpr double kStatisticsRel = 1e-6;

}  // namespace

TEST_CASE("run writes the whole folder: log, scenario, frames, path, plots, metrics, junit, report",
          "[cli][products]") {
  const fs::path dir = fresh_dir("products_run");
  const auto r = test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "reach"}, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const fs::path out = dir / "reach";
  for (const char* f :
       {"run.sklog.npz", "scenario.toml", "metrics.json", "junit.xml", "report.html", "path.png",
        "plots/joint_error.png", "plots/endpoint_error.png", "plots/torque.png"})
    CHECK(fs::exists(out / f));
  CHECK(!fs::exists(out / "plots/mpc_solve_time.png"));  // no MPC in this run
  // 2 s at 30 frames per simulated second: frames at 0, 1/30, …, 2 s.
  CHECK(count_files(out / "frames", ".png") == 61);
  CHECK(fs::exists(out / "frames/frame_00000.png"));
  CHECK(fs::exists(out / "frames/frame_00060.png"));
  const auto m = read_json(out / "metrics.json");
  CHECK(m["schema_version"] == 1);
  CHECK(m["passed"] == true);
  CHECK(m["endpoint"]["reached"] == true);
  CHECK(m["context"]["scenario"] == "reach");
  CHECK_FALSE(m["context"]["renderer"].get<std::string>().empty());
  for (const char* stage : {"load", "simulate", "log", "render", "metrics"}) {
    INFO(stage);
    CHECK(m["context"]["wall_time_s"].contains(stage));
    CHECK(m["context"]["wall_time_s"][stage].get<double>() >= 0.0);
  }
  CHECK_THAT(test::read_text(out / "junit.xml"), Catch::Contains("<testsuite"));
  CHECK_THAT(test::read_text(out / "report.html"), Catch::Contains("data:image/png;base64,"));
  // Nothing but the run folder is left beside it.
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 1);
}

TEST_CASE("run without pictures (--no-render) or without frames (--no-frames)", "[cli][products]") {
  const fs::path dir = fresh_dir("products_norender");
  REQUIRE(test::run_skelarm(
              {"run", scenario_path("reach.toml"), "--out", "a", "--no-render", "--quiet"}, dir)
              .exit_code == 0);
  CHECK(!fs::exists(dir / "a/frames"));
  CHECK(!fs::exists(dir / "a/path.png"));
  CHECK(fs::exists(dir / "a/metrics.json"));
  CHECK(fs::exists(dir / "a/report.html"));
  REQUIRE(test::run_skelarm(
              {"run", scenario_path("reach.toml"), "--out", "b", "--no-frames", "--quiet"}, dir)
              .exit_code == 0);
  CHECK(!fs::exists(dir / "b/frames"));
  CHECK(fs::exists(dir / "b/path.png"));
}

TEST_CASE("thresholds gate the exit code, an unknown metric is bad input and writes nothing",
          "[cli][products]") {
  const fs::path dir = fresh_dir("products_thresholds");
  const auto fail = test::run_skelarm(
      {"run", scenario_path("reach.toml"), "--out", "strict", "--no-render", "--threshold",
       "endpoint.final_error<=1e-12", "--threshold", "endpoint.reached==true"},
      dir);
  INFO(fail.err);
  CHECK(fail.exit_code == 1);
  CHECK_THAT(fail.err, Catch::Contains("FAILED") && Catch::Contains("endpoint.final_error"));
  // The run finished, so its folder is there, with the failure recorded.
  const std::string junit = test::read_text(dir / "strict/junit.xml");
  CHECK_THAT(junit, Catch::Contains("<failure"));
  const auto m = read_json(dir / "strict/metrics.json");
  CHECK(m["passed"] == false);
  bool saw_reached = false;
  for (const auto& t : m["thresholds"])
    if (t["metric"] == "endpoint.reached") saw_reached = t["passed"] == true;
  CHECK(saw_reached);

  const auto unknown = test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "nope",
                                          "--threshold", "endpoint.finall_error<=1"},
                                         dir);
  CHECK(unknown.exit_code == 2);
  CHECK_THAT(unknown.err, Catch::Contains("endpoint.finall_error"));
  CHECK(!fs::exists(dir / "nope"));
}

TEST_CASE("render LOG and report LOG work on the reference implementation's log",
          "[cli][products]") {
  const fs::path ref = test::reference_path("reach_computed_torque.sklog.npz");
  if (!fs::exists(ref)) {
    SKELARM_SKIP("reference log absent: skipped");
    return;
  }
  const auto scenarios = test::load_reference_json("scenarios.json");
  REQUIRE(scenarios);
  const fs::path dir = fresh_dir("products_reference");
  const auto rend = test::run_skelarm({"render", ref.string(), "--out", "ref", "--quiet"}, dir);
  INFO(rend.err);
  REQUIRE(rend.exit_code == 0);
  CHECK(count_files(dir / "ref/frames", ".png") == 61);
  CHECK(fs::exists(dir / "ref/path.png"));
  CHECK(!fs::exists(dir / "ref/metrics.json"));

  const auto rep = test::run_skelarm({"report", ref.string(), "--out", "ref", "--quiet"}, dir);
  INFO(rep.err);
  REQUIRE(rep.exit_code == 0);
  CHECK(fs::exists(dir / "ref/frames/frame_00000.png"));  // render's products stay
  const auto m = read_json(dir / "ref/metrics.json");
  const auto& run = (*scenarios)["runs"][0];
  using Catch::Matchers::WithinRel;
  CHECK_THAT(m["joint_error"]["rms_norm"].get<double>(),
             WithinRel(run["joint_tracking_error"]["rms_norm"].get<double>(), kStatisticsRel));
  CHECK_THAT(m["endpoint_error"]["rms_norm"].get<double>(),
             WithinRel(run["endpoint_tracking_error"]["rms_norm"].get<double>(), kStatisticsRel));
  CHECK_THAT(m["endpoint"]["final_error"].get<double>(),
             WithinRel(run["final_endpoint_error"].get<double>(), kStatisticsRel));
  CHECK_THAT(m["endpoint"]["settle_time"].get<double>(),
             WithinRel(run["settle_time_within_tolerance"].get<double>(), kStatisticsRel));
  // The report embeds the pictures render wrote into the same folder.
  CHECK_THAT(test::read_text(dir / "ref/report.html"), Catch::Contains("data:image/png;base64,"));
}

TEST_CASE("render is deterministic and takes --fps and --size", "[cli][products]") {
  const fs::path dir = fresh_dir("products_determinism");
  REQUIRE(test::run_skelarm(
              {"run", scenario_path("reach.toml"), "--out", "a", "--quiet", "--no-render"}, dir)
              .exit_code == 0);
  REQUIRE(test::run_skelarm({"render", "a/run.sklog.npz", "--out", "x", "--fps", "10", "--size",
                             "320x240", "--quiet"},
                            dir)
              .exit_code == 0);
  REQUIRE(test::run_skelarm({"render", "a/run.sklog.npz", "--out", "y", "--fps", "10", "--size",
                             "320x240", "--quiet"},
                            dir)
              .exit_code == 0);
  CHECK(count_files(dir / "x/frames", ".png") == 21);
  for (const char* f :
       {"frames/frame_00000.png", "frames/frame_00013.png", "path.png", "plots/torque.png"}) {
    INFO(f);
    CHECK(test::read_text(dir / "x" / f) == test::read_text(dir / "y" / f));
  }
  // 320×240: the PNG header's IHDR width/height (big-endian at bytes 16..23).
  const std::string png = test::read_text(dir / "x/frames/frame_00000.png");
  REQUIRE(png.size() > 24);
  const auto be32 = [&](std::size_t at) {
    return (static_cast<unsigned char>(png[at]) << 24) |
           (static_cast<unsigned char>(png[at + 1]) << 16) |
           (static_cast<unsigned char>(png[at + 2]) << 8) | static_cast<unsigned char>(png[at + 3]);
  };
  CHECK(be32(16) == 320);
  CHECK(be32(20) == 240);
  // `render run.sklog.npz` without --out re-renders the run's own folder.
  REQUIRE(
      test::run_skelarm({"render", "a/run.sklog.npz", "--fps", "5", "--quiet"}, dir).exit_code ==
      0);
  CHECK(count_files(dir / "a/frames", ".png") == 11);
  CHECK(fs::exists(dir / "a/run.sklog.npz"));

  const auto bad_size = test::run_skelarm({"render", "a/run.sklog.npz", "--size", "320"}, dir);
  CHECK(bad_size.exit_code == 2);
  CHECK_THAT(bad_size.err, Catch::Contains("--size: expected WIDTHxHEIGHT"));
  const auto bad_backend =
      test::run_skelarm({"render", "a/run.sklog.npz", "--backend", "vulkan"}, dir);
  CHECK(bad_backend.exit_code == 2);
  CHECK_THAT(bad_backend.err, Catch::Contains("--backend"));
}

TEST_CASE("render --video pipes the frames to ffmpeg, and says so when ffmpeg is missing",
          "[cli][products]") {
  const fs::path dir = fresh_dir("products_video");
  REQUIRE(test::run_skelarm(
              {"run", scenario_path("reach.toml"), "--out", "a", "--quiet", "--no-render"}, dir)
              .exit_code == 0);
  const auto missing = test::run_skelarm(
      {"render", "a/run.sklog.npz", "--out", "v", "--video", "v.mp4"}, dir, {"PATH=/nonexistent"});
  CHECK(missing.exit_code == 3);
  CHECK_THAT(missing.err, Catch::Contains("ffmpeg") && Catch::Contains("not installed"));
  CHECK(!fs::exists(dir / "v/v.mp4"));
  if (!fs::exists("/usr/bin/ffmpeg")) {
    SKELARM_SKIP("ffmpeg is not installed: the video itself is not tested");
    return;
  }
  const auto r = test::run_skelarm({"render", "a/run.sklog.npz", "--out", "v", "--video", "v.mp4",
                                    "--quiet", "--size", "320x240"},
                                   dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  // A relative --video path is inside the run folder (--out).
  CHECK_FALSE(fs::exists(dir / "v.mp4"));
  const std::string mp4 = test::read_text(dir / "v/v.mp4");
  REQUIRE(mp4.size() > 1000);
  CHECK(mp4.substr(4, 4) == "ftyp");  // an ISO-BMFF (MP4) file
  // ffmpeg wrote a hidden temporary file that was renamed into place.
  for (const auto& e : fs::directory_iterator(dir / "v"))
    CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
}

TEST_CASE("batch writes index.html and summary.json comparing the runs", "[cli][products][batch]") {
  const fs::path dir = fresh_dir("products_batch");
  const fs::path pd = dir / "pd.toml";
  std::ofstream(pd) << "[controller]\ntype = \"joint_pd\"\n";
  const fs::path ct = dir / "ct.toml";
  std::ofstream(ct) << "[controller]\ntype = \"computed_torque\"\n";
  const auto r =
      test::run_skelarm({"batch", scenario_path("reach.toml"), "--controller", pd.string(),
                         "--controller", ct.string(), "--out", "cmp", "--no-frames", "--quiet"},
                        dir);
  INFO(r.err);
  CHECK((r.exit_code == 0 || r.exit_code == 1));  // PD may miss reach.toml's thresholds
  const auto summary = read_json(dir / "cmp/summary.json");
  CHECK(summary["schema_version"] == 1);
  REQUIRE(summary["runs"].size() == 2);
  const std::string index = test::read_text(dir / "cmp/index.html");
  CHECK_THAT(index,
             Catch::Contains("reach-pd/report.html") && Catch::Contains("reach-ct/report.html"));
  CHECK(fs::exists(dir / "cmp/reach-ct/report.html"));
}

TEST_CASE("an MPC run gets the solve-time plot", "[cli][products]") {
  const fs::path dir = fresh_dir("products_mpc");
  const auto r = test::run_skelarm(
      {"run", scenario_path("mpc_reach.toml"), "--out", "m", "--no-frames", "--quiet"}, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(fs::exists(dir / "m/plots/mpc_solve_time.png"));
  const auto m = read_json(dir / "m/metrics.json");
  CHECK(m["mpc"]["solves"].get<long>() > 0);
}

TEST_CASE("without an off-screen GL context run says so, suggests --no-render and writes nothing",
          "[cli][products]") {
  const fs::path dir = fresh_dir("products_nogl");
  // No EGL vendor library, and an OpenGL version too old for framebuffer objects for OSMesa.
  const std::vector<std::string> no_gl{
      "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json",
      "MESA_GL_VERSION_OVERRIDE=2.1"};
  const auto r = test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "a"}, dir, no_gl);
  CHECK(r.exit_code == 3);
  CHECK_THAT(r.err, Catch::Contains("no off-screen GL context") && Catch::Contains("egl:") &&
                        Catch::Contains("osmesa:") && Catch::Contains("--no-render"));
  CHECK(!fs::exists(dir / "a"));
  CHECK(std::distance(fs::directory_iterator(dir), fs::directory_iterator{}) == 0);
  // The same environment with --no-render runs and reports.
  const auto ok = test::run_skelarm(
      {"run", scenario_path("reach.toml"), "--out", "a", "--no-render", "--quiet"}, dir, no_gl);
  CHECK(ok.exit_code == 0);
  CHECK(fs::exists(dir / "a/report.html"));
}

TEST_CASE("a diverging run is reported as diverged: exit 1, pictures, metrics, junit, report",
          "[cli][products]") {
  const fs::path dir = fresh_dir("products_diverged");
  // reach.toml with an absurd gain, a coarse step and no joint stops: the torque overflows.
  std::string text = test::read_text(scenario_path("reach.toml"));
  const auto replace = [&](const std::string& from, const std::string& to) {
    const auto at = text.find(from);
    REQUIRE(at != std::string::npos);
    text.replace(at, from.size(), to);
  };
  replace("kp = 200.0", "kp = 1e200");
  replace("dt = 0.002", "dt = 0.05");
  replace("enforce_limits = true", "enforce_limits = false");
  std::ofstream(dir / "div.toml") << text;
  const auto r =
      test::run_skelarm({"run", (dir / "div.toml").string(), "--out", "div", "--fps", "10"}, dir);
  INFO(r.err);
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Catch::Contains("DIVERGED: non-finite torque"));
  const auto m = read_json(dir / "div/metrics.json");
  CHECK(m["run"]["diverged"] == true);
  CHECK(m["passed"] == false);
  CHECK(m["torque"]["peak_abs"].is_null());
  CHECK(m["unavailable"].contains("torque.peak_abs"));
  const std::string junit = test::read_text(dir / "div/junit.xml");
  CHECK_THAT(junit, Catch::Contains("run completes") && Catch::Contains("non-finite torque"));
  CHECK(fs::exists(dir / "div/plots/torque.png"));
  CHECK(fs::exists(dir / "div/frames/frame_00000.png"));
  CHECK_THAT(test::read_text(dir / "div/report.html"), Catch::Contains("diverged"));
}

TEST_CASE("a log without an embedded scenario is drawn and measured from its arm and channels",
          "[cli][products]") {
  const fs::path demo = test::reference_path("demo_recording.sklog.npz");
  if (!fs::exists(demo)) {
    SKELARM_SKIP("reference recording absent: skipped");
    return;
  }
  const fs::path dir = fresh_dir("products_log_only");
  const auto rend =
      test::run_skelarm({"render", demo.string(), "--out", "demo", "--fps", "10"}, dir);
  INFO(rend.err);
  REQUIRE(rend.exit_code == 0);
  CHECK_THAT(rend.err, Catch::Contains("no embedded scenario"));
  CHECK(count_files(dir / "demo/frames", ".png") == 21);
  CHECK(fs::exists(dir / "demo/path.png"));
  // no error, reference or torque channel to plot: only the joint angles, which every log has
  CHECK(count_files(dir / "demo/plots", ".png") == 1);
  CHECK(fs::exists(dir / "demo/plots/joint_angle.png"));
  const auto rep = test::run_skelarm({"report", demo.string(), "--out", "demo", "--quiet"}, dir);
  INFO(rep.err);
  REQUIRE(rep.exit_code == 0);
  const auto m = read_json(dir / "demo/metrics.json");
  CHECK(m["run"]["controller"] == "trajectory_recorder");  // the log's producer
  CHECK(m["joint_error"]["rms_norm"].is_null());
  CHECK_THAT(m["unavailable"]["joint_error.rms_norm"].get<std::string>(), Catch::Contains("q_ref"));
  CHECK(m["endpoint"]["final"].size() == 2);
  // rerun still needs the scenario.
  const auto rerun = test::run_skelarm({"rerun", demo.string(), "--out", "again"}, dir);
  CHECK(rerun.exit_code == 2);
  CHECK_THAT(rerun.err, Catch::Contains("no [extra.source_config] scenario"));
}

TEST_CASE("report LOG with a malformed [extra.run] is bad input, located at the key",
          "[cli][products]") {
  const fs::path dir = fresh_dir("products_bad_run_record");
  REQUIRE(test::run_skelarm(
              {"run", scenario_path("reach.toml"), "--out", "r", "--no-render", "--quiet"}, dir)
              .exit_code == 0);
  StateLog log = io::read_state_log(dir / "r/run.sklog.npz");
  log.extra["run"]["status"] = "completed";
  // With its arm the log is refused when read; without one, when its report is computed.
  io::write_state_log(log, dir / "with_arm.sklog.npz");
  log.arm.reset();
  io::write_state_log(log, dir / "no_arm.sklog.npz");
  const std::string what = "extra.run.status: expected \"ok\" or \"diverged\", got \"completed\"";
  for (const char* name : {"with_arm", "no_arm"})
    for (const char* command : {"report", "render"}) {
      INFO(name << " " << command);
      const std::string out = std::string(name) + "_" + command;
      const auto r = test::run_skelarm(
          {command, (dir / (std::string(name) + ".sklog.npz")).string(), "--out", out}, dir);
      CHECK(r.exit_code == 2);
      CHECK_THAT(r.err, Catch::Contains(what));
      CHECK(!fs::exists(dir / out));  // nothing written
    }
}
