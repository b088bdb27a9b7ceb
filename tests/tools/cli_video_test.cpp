// --video through the built binary: .mp4 (fast-start), .webm, .gif (one palette) and animated
// .png, checked with ffprobe (container, frame count, size); with --no-frames the frames go
// only to ffmpeg; a relative path lands in the run folder, an absolute one where it says; any
// other extension or --no-render is a usage error that writes nothing.
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <map>
#include <sstream>
#include <string>

#include "cli_run.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

using namespace skelarm;
namespace fs = std::filesystem;
using Catch::Contains;

namespace {

using test::fresh_dir;
using test::scenario_path;

// Frame size and rate of the test videos: small and few, so four encodes stay quick.
const std::string kSize = "160x120";
const std::string kFps = "10";

bool have_ffmpeg() {
  if (fs::exists("/usr/bin/ffmpeg") && fs::exists("/usr/bin/ffprobe")) return true;
  SKELARM_SKIP("ffmpeg/ffprobe not installed: the --video formats are not tested");
  return false;
}

// ffprobe's view of a video: format_name, width, height, nb_read_frames (frames decoded).
std::map<std::string, std::string> probe(const fs::path& video) {
  const fs::path out = video.parent_path() / (video.filename().string() + ".probe");
  const std::string cmd =
      "/usr/bin/ffprobe -v error -count_frames -select_streams v:0 -show_entries "
      "stream=width,height,nb_read_frames:format=format_name -of default=noprint_wrappers=1 " +
      test::shell_quote(video.string()) + " > " + test::shell_quote(out.string()) + " 2>&1";
  const int status = std::system(cmd.c_str());
  std::map<std::string, std::string> r;
  std::istringstream in(test::read_text(out));
  for (std::string line; std::getline(in, line);)
    if (const auto eq = line.find('='); eq != std::string::npos)
      r[line.substr(0, eq)] = line.substr(eq + 1);
  fs::remove(out);
  if (status != 0) r["error"] = "ffprobe exit status " + std::to_string(status);
  return r;
}

long count_pngs(const fs::path& dir) {
  long n = 0;
  for (const auto& e : fs::directory_iterator(dir))
    n += e.path().extension() == ".png";
  return n;
}

// A saved run without pictures, rendered into `frames/` once to know how many frames a video
// of it must have.
struct Fixture {
  fs::path dir;
  long frames{0};
};

Fixture make_fixture(const std::string& name) {
  Fixture f{.dir = fresh_dir(name)};
  const auto run = test::run_skelarm(
      {"run", scenario_path("reach.toml"), "--out", "a", "--quiet", "--no-render"}, f.dir);
  REQUIRE(run.exit_code == 0);
  const auto frames = test::run_skelarm(
      {"render", "a/run.sklog.npz", "--out", "f", "--quiet", "--size", kSize, "--fps", kFps},
      f.dir);
  INFO(frames.err);
  REQUIRE(frames.exit_code == 0);
  f.frames = count_pngs(f.dir / "f/frames");
  REQUIRE(f.frames > 10);
  return f;
}

}  // namespace

TEST_CASE("video: mp4, webm, gif and animated png with every frame", "[cli][video]") {
  if (!have_ffmpeg()) return;
  const Fixture fx = make_fixture("video_formats");
  struct Case {
    std::string file, format;
  };
  for (const Case& c :
       {Case{"anim.mp4", "mov,mp4,m4a,3gp,3g2,mj2"}, Case{"anim.webm", "matroska,webm"},
        Case{"anim.gif", "gif"}, Case{"anim.png", "apng"}}) {
    INFO(c.file);
    const std::string folder = "v_" + fs::path(c.file).extension().string().substr(1);
    const auto r = test::run_skelarm({"render", "a/run.sklog.npz", "--out", folder, "--no-frames",
                                      "--quiet", "--size", kSize, "--fps", kFps, "--video", c.file},
                                     fx.dir);
    INFO(r.err);
    REQUIRE(r.exit_code == 0);
    // Relative to the run folder; no frames/ written, the pictures as usual.
    const fs::path video = fx.dir / folder / c.file;
    REQUIRE(fs::is_regular_file(video));
    CHECK_FALSE(fs::exists(fx.dir / c.file));
    CHECK_FALSE(fs::exists(fx.dir / folder / "frames"));
    CHECK(fs::exists(fx.dir / folder / "path.png"));
    const auto p = probe(video);
    CHECK(p.count("error") == 0);
    CHECK(p.at("format_name") == c.format);
    CHECK(p.at("width") == "160");
    CHECK(p.at("height") == "120");
    CHECK(p.at("nb_read_frames") == std::to_string(fx.frames));
    for (const auto& e : fs::directory_iterator(fx.dir / folder))  // no temporary left behind
      CHECK(e.path().filename().string().find(".tmp") == std::string::npos);
  }
}

TEST_CASE("the mp4 is fast-start: its moov index comes before the media data", "[cli][video]") {
  if (!have_ffmpeg()) return;
  const fs::path dir = fresh_dir("video_faststart");
  // run (not render), with --no-frames: the frames are piped to ffmpeg only.
  const auto r =
      test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "r", "--quiet", "--no-frames",
                         "--size", kSize, "--fps", kFps, "--video", "clips/reach.mp4"},
                        dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const std::string mp4 = test::read_text(dir / "r/clips/reach.mp4");
  REQUIRE(mp4.size() > 1000);
  CHECK(mp4.substr(4, 4) == "ftyp");
  const auto moov = mp4.find("moov"), mdat = mp4.find("mdat");
  REQUIRE(moov != std::string::npos);
  REQUIRE(mdat != std::string::npos);
  CHECK(moov < mdat);
  CHECK_FALSE(fs::exists(dir / "r/frames"));
  CHECK(fs::exists(dir / "r/report.html"));
}

TEST_CASE("an absolute --video path is used as it is", "[cli][video]") {
  if (!have_ffmpeg()) return;
  const fs::path dir = fresh_dir("video_absolute");
  const fs::path target = dir / "elsewhere" / "reach.gif";
  fs::create_directories(target.parent_path());
  const auto r =
      test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "r", "--quiet", "--no-frames",
                         "--size", kSize, "--fps", kFps, "--video", target.string()},
                        dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(fs::is_regular_file(target));
  CHECK(probe(target).at("format_name") == "gif");
  CHECK_FALSE(fs::exists(dir / "r/reach.gif"));
}

TEST_CASE("video: --video refuses other extensions and --no-render, writing nothing",
          "[cli][video]") {
  const fs::path dir = fresh_dir("video_usage");
  for (const std::string& bad : {"anim.avi", "anim", "anim.mp4.txt"}) {
    INFO(bad);
    const auto r = test::run_skelarm(
        {"run", scenario_path("reach.toml"), "--out", "r", "--quiet", "--video", bad}, dir);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Contains("--video: the video must end in .mp4, .webm, .gif or .png") &&
                          Contains(bad));
  }
  const auto no_render = test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "r",
                                            "--quiet", "--no-render", "--video", "a.mp4"},
                                           dir);
  CHECK(no_render.exit_code == 2);
  CHECK_THAT(no_render.err, Contains("--video needs the frames") && Contains("--no-render"));
  CHECK(fs::is_empty(dir));
}

TEST_CASE("video: frames piped to ffmpeg still count against --max-frames", "[cli][video]") {
  const fs::path dir = fresh_dir("video_frame_cap");
  // 61 frames at 30 fps: without a video --no-frames draws none, with one it draws them all.
  const auto no_video = test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "a",
                                           "--quiet", "--no-frames", "--max-frames", "5"},
                                          dir);
  CHECK(no_video.exit_code == 0);
  const auto video = test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "b", "--quiet",
                                        "--no-frames", "--max-frames", "5", "--video", "b.mp4"},
                                       dir);
  CHECK(video.exit_code == 2);
  CHECK_THAT(video.err, Contains("the animation would have 61 frames") &&
                            Contains("more than the limit of 5"));
  CHECK_FALSE(fs::exists(dir / "b"));
}
