// GL integration tests of render/render_run.cpp: the reference implementation's reach log
// rendered into a temporary folder, then probed pixel by pixel (STYLE.md rule 12).

#include <unistd.h>
#include <Eigen/Core>
#include <catch2/catch.hpp>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "engine/model/kinematics.hpp"
#include "render/canvas.hpp"
#include "render/png.hpp"
#include "render/render_run.hpp"
#include "render/scene/frame_sequence.hpp"
#include "render/scene/palette.hpp"
#include "render/scene/path_plot.hpp"
#include "render/scene/run_plots.hpp"
#include "render/scene/svg.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

using namespace skelarm;
using namespace skelarm::render;
namespace fs = std::filesystem;

namespace {

// Per-channel distance a probed pixel may have from the colour drawn there: the centre of a
// wide shape is exact; 8-bit rounding of the MSAA resolve adds at most 1.
constexpr int kSolidTol = 3;
// A thin ring or line blends with the background at its edges: it must still be nearer its
// colour than white.
constexpr int kStrokeTol = 60;
// "Dark" = the axes colour (38, 38, 38) or text after anti-aliasing.
constexpr int kDarkMax = 110;

bool near(Color a, Color b, int tol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}
bool dark(Color c) {
  return c.r <= kDarkMax && c.g <= kDarkMax && c.b <= kDarkMax;
}

struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() / ("skelarm_" + name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

std::vector<char> bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return {std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
}

// The reference log, the reach scenario's task reference at its frame times and the target.
struct ReachFixture {
  StateLog log;
  std::vector<Eigen::Vector2d> reference;
  RenderInput input;

  static ReachFixture load() {
    StateLog log = io::read_state_log(test::reference_path("reach_computed_torque.sklog.npz"));
    REQUIRE(log.arm);
    const Scenario s = io::load_scenario(fs::path(SKELARM_SOURCE_DIR) / "scenarios/reach.toml");
    const BuiltRun built = build_run(s);
    std::vector<Eigen::Vector2d> ref;
    for (double t : log.time())
      ref.push_back(built.task->sample(t).p);
    return ReachFixture(std::move(log), std::move(ref));
  }

  ReachFixture(StateLog l, std::vector<Eigen::Vector2d> ref)
      : log(std::move(l)),
        reference(std::move(ref)),
        input{.log = &log,
              .arm = *log.arm,
              .reference = {},
              .targets = {},
              .scenario_name = {},
              .controller = {},
              .tau_max = {}} {
    input.reference = reference;
    input.targets.push_back({Eigen::Vector2d(0.55, 1.21), 0.02, "", colors::purple});
    input.scenario_name = "reach";
    input.controller = "computed_torque";
  }
  ReachFixture(const ReachFixture&) = delete;
};

bool have_reference_log() {
  if (fs::exists(test::reference_path("reach_computed_torque.sklog.npz"))) return true;
  SKELARM_SKIP("reference log not found: render_run integration test skipped");
  return false;
}

// Whether a GL context can be made here; when not, the test is skipped (SKELARM_SKIP).
bool have_gl() {
  try {
    const Canvas probe(Backend::automatic, 16, 16);
    return true;
  } catch (const GlUnavailable& e) {
    SKELARM_SKIP("no GL context for render_run: " << e.what());
    return false;
  }
}

// Dark pixels along the four edges of a plot's axes box, as a fraction of the edge pixels.
double axes_darkness(const Image& img, const PlotLayout& L) {
  long n = 0, d = 0;
  const int x0 = static_cast<int>(L.box_min.x), x1 = static_cast<int>(L.box_max.x);
  const int y0 = static_cast<int>(L.box_min.y), y1 = static_cast<int>(L.box_max.y);
  for (int x = x0 + 3; x <= x1 - 3; ++x)
    for (int y : {y0, y1})
      n += 1, d += dark(img.at(x, y));
  for (int y = y0 + 3; y <= y1 - 3; ++y)
    for (int x : {x0, x1})
      n += 1, d += dark(img.at(x, y));
  return static_cast<double>(d) / static_cast<double>(n);
}

}  // namespace

TEST_CASE("render_run draws the reach log: frames, path and plots", "[render_run]") {
  if (!have_reference_log() || !have_gl()) return;
  const ReachFixture fx = ReachFixture::load();
  TempDir dir("render_run");
  RenderOptions opt;  // 640×480, 30 fps
  opt.threads = 2;
  long progress_calls = 0, progress_total = 0;
  opt.progress = [&](long k, long total) {
    ++progress_calls;
    CHECK(k == progress_calls);
    progress_total = total;
  };
  const RenderResult r = render_run(fx.input, opt, dir.path);
  CHECK(r.frames == 61);
  CHECK(progress_calls == 61);
  CHECK(progress_total == 61);
  // Frames, then each picture as PNG and SVG (the same scene written twice).
  REQUIRE(r.files.size() == 61 + 2 * (1 + 5));
  CHECK(r.files.front() == "frames/frame_00000.png");
  CHECK(r.files[60] == "frames/frame_00060.png");
  CHECK(r.files[61] == "path.png");
  CHECK(r.files[62] == "path.svg");
  CHECK(r.files[63] == "plots/joint_error.png");
  CHECK(r.files[64] == "plots/joint_error.svg");
  CHECK(r.files[65] == "plots/endpoint_error.png");
  CHECK(r.files[66] == "plots/endpoint_error.svg");
  CHECK(r.files[67] == "plots/torque.png");
  CHECK(r.files[68] == "plots/torque.svg");
  CHECK(r.files[69] == "plots/joint_angle.png");
  CHECK(r.files[71] == "plots/path_error.png");  // the reach tracks within a pixel of path.png
  for (const fs::path& f : r.files)
    CHECK(fs::is_regular_file(dir.path / f));
  // The figures' SVG markup handed back for the report is what their files hold, in file order.
  REQUIRE(r.svgs.size() == 1 + 5);
  for (std::size_t i = 0; i < r.svgs.size(); ++i) {
    CHECK(r.svgs[i].file == r.files[62 + 2 * i]);
    CHECK(r.svgs[i].markup == read_text(dir.path / r.svgs[i].file));
  }
  CHECK_FALSE(fs::exists(dir.path / "plots/mpc_solve_time.png"));
  CHECK_FALSE(fs::exists(dir.path / "plots/mpc_solve_time.svg"));
  CHECK_FALSE(r.renderer.empty());
  CHECK(r.canvas.images == 67);
  CHECK(r.wall_seconds > 0.0);

  // The same layout the renderer used: its view depends on the canvas font's metrics.
  Canvas canvas(opt.backend, opt.width, opt.height);
  const FrameSequence seq(fx.input, opt, canvas.text_metrics());
  const View v = seq.setup().view;

  SECTION("frame 0: background, link colours, target ring, caption text") {
    const Image img = read_png(dir.path / "frames/frame_00000.png");
    REQUIRE(img.width == 640);
    REQUIRE(img.height == 480);
    for (const auto& [x, y] : {std::pair{0, 0}, {639, 0}, {0, 479}, {639, 479}})
      CHECK(img.at(x, y) == colors::white);
    Kinematics kin(fx.input.arm);
    forward_kinematics(fx.input.arm, kin, fx.log.at(fx.log.index("q"), 0));
    for (int i = 0; i < 2; ++i) {
      const Eigen::Vector2d mid = 0.5 * (kin.joint_pos.col(i) + kin.joint_pos.col(i + 1));
      const Vec2 p = v.to_pixel({mid.x(), mid.y()});
      INFO("link " << i + 1 << " midpoint pixel " << p.x << ", " << p.y);
      CHECK(
          near(img.at(static_cast<int>(p.x), static_cast<int>(p.y)), palette::cycle(i), kSolidTol));
    }
    // the ring, probed across the start→target line (the dashed reference runs along it)
    const Eigen::Vector2d target(0.55, 1.21);
    const Eigen::Vector2d along = (target - fx.reference.front()).normalized();
    for (const double side : {1.0, -1.0}) {
      const Eigen::Vector2d on_ring = target + side * 0.02 * Eigen::Vector2d(-along.y(), along.x());
      const Vec2 p = v.to_pixel({on_ring.x(), on_ring.y()});
      INFO("ring pixel " << p.x << ", " << p.y);
      CHECK(near(img.at(static_cast<int>(std::lround(p.x - 0.5)),
                        static_cast<int>(std::lround(p.y - 0.5))),
                 colors::purple, kStrokeTol));
    }
    long text_pixels = 0;
    for (int y = 10; y < 40; ++y)
      for (int x = 10; x < 400; ++x)
        text_pixels += dark(img.at(x, y));
    CHECK(text_pixels > 100);
  }
  SECTION("path.png and the plots show their axes boxes") {
    PlotLayout L;
    plot_scene(path_plot_spec(fx.input, opt), canvas.text_metrics(), &L);
    const Image path = read_png(dir.path / "path.png");
    CHECK(axes_darkness(path, L) > 0.9);
    for (const RunPlot& p : run_plots(fx.input, opt.width, opt.height)) {
      INFO(p.file);
      plot_scene(p.spec, canvas.text_metrics(), &L);
      const Image img = read_png(dir.path / p.file);
      CHECK(axes_darkness(img, L) > 0.9);
      // and something inside the box is neither white nor grid grey: the data
      long coloured = 0;
      for (int y = static_cast<int>(L.box_min.y) + 2; y < L.box_max.y - 2; ++y)
        for (int x = static_cast<int>(L.box_min.x) + 2; x < L.box_max.x - 2; ++x) {
          const Color c = img.at(x, y);
          coloured += c.r != c.g || c.g != c.b;
        }
      CHECK(coloured > 200);
    }
  }
}

TEST_CASE("render_run writes each picture's SVG from the scene of its PNG", "[render_run][svg]") {
  if (!have_reference_log() || !have_gl()) return;
  const ReachFixture fx = ReachFixture::load();
  TempDir dir("render_svg");
  RenderOptions opt;
  opt.frames = false;
  render_run(fx.input, opt, dir.path);
  Canvas canvas(opt.backend, opt.width, opt.height);
  PlotLayout L;
  const Scene path_scene = plot_scene(path_plot_spec(fx.input, opt), canvas.text_metrics(), &L);
  CHECK(read_text(dir.path / "path.svg") ==
        scene_svg(path_scene, path_scene.width, path_scene.height));
  for (const RunPlot& p : run_plots(fx.input, opt.width, opt.height)) {
    INFO(p.file);
    const Scene scene = plot_scene(p.spec, canvas.text_metrics());
    const std::string svg = read_text(dir.path / fs::path(p.file).replace_extension(".svg"));
    CHECK(svg == scene_svg(scene, scene.width, scene.height));
    CHECK(svg.find("font-family=\"DejaVu Sans\"") != std::string::npos);
  }
}

TEST_CASE("render_run is deterministic and counts frames by fps", "[render_run]") {
  if (!have_reference_log() || !have_gl()) return;
  const ReachFixture fx = ReachFixture::load();
  TempDir a("render_det_a"), b("render_det_b");
  RenderOptions opt;
  opt.width = 320;
  opt.height = 240;
  opt.threads = 2;
  const RenderResult ra = render_run(fx.input, opt, a.path);
  opt.threads = 1;  // the bytes must not depend on the encoder threads
  const RenderResult rb = render_run(fx.input, opt, b.path);
  REQUIRE(ra.files == rb.files);
  for (const fs::path& f : ra.files) {
    INFO(f);
    CHECK(bytes(a.path / f) == bytes(b.path / f));
  }

  SECTION("every log frame at fps 500; stale frames of a longer run are removed") {
    opt.fps = 500;
    opt.width = 96;
    opt.height = 72;
    const RenderResult r = render_run(fx.input, opt, a.path);
    CHECK(r.frames == 1001);
    CHECK(fs::exists(a.path / "frames/frame_01000.png"));
    opt.fps = 30;
    render_run(fx.input, opt, a.path);
    CHECK_FALSE(fs::exists(a.path / "frames/frame_00061.png"));
    long n = 0;
    for (const auto& e : fs::directory_iterator(a.path / "frames"))
      n += e.is_regular_file();
    CHECK(n == 61);
  }
  SECTION("frames off: only path and plots") {
    opt.frames = false;
    TempDir c("render_noframes");
    const RenderResult r = render_run(fx.input, opt, c.path);
    CHECK(r.frames == 0);
    CHECK(r.files.size() == 2 * 6);
    CHECK_FALSE(fs::exists(c.path / "frames"));
    // A plot this log has no data for, left by an earlier rendering, goes in both forms.
    std::ofstream(c.path / "plots/mpc_solve_time.png") << "old";
    std::ofstream(c.path / "plots/mpc_solve_time.svg") << "old";
    render_run(fx.input, opt, c.path);
    CHECK_FALSE(fs::exists(c.path / "plots/mpc_solve_time.png"));
    CHECK_FALSE(fs::exists(c.path / "plots/mpc_solve_time.svg"));
    CHECK(fs::exists(c.path / "plots/torque.svg"));
  }
}

TEST_CASE("render_run --video pipes frames to ffmpeg or says it is missing", "[render_run]") {
  if (!have_reference_log()) return;
  const ReachFixture fx = ReachFixture::load();
  TempDir dir("render_video");
  RenderOptions opt;
  opt.width = 64;
  opt.height = 48;
  opt.frames = false;
  opt.video = dir.path / "run.mp4";

  SECTION("an unknown extension is refused before any work") {
    opt.video = dir.path / "run.avi";
    CHECK_THROWS_AS(render_run(fx.input, opt, dir.path), std::invalid_argument);
    CHECK_FALSE(fs::exists(dir.path));
    CHECK(video_format_of("a/b.MP4") == VideoFormat::mp4);
    CHECK(video_format_of("b.webm") == VideoFormat::webm);
    CHECK(video_format_of("b.gif") == VideoFormat::gif);
    CHECK(video_format_of("b.png") == VideoFormat::apng);
    CHECK(video_format_of("b.apng") == VideoFormat::apng);
    CHECK_FALSE(video_format_of("b.mkv"));
    CHECK_FALSE(video_format_of("mp4"));
  }
  SECTION("ffmpeg missing") {
    const std::string old_path = std::getenv("PATH") ? std::getenv("PATH") : "";
    ::setenv("PATH", "/nonexistent", 1);
    CHECK_THROWS_WITH(
        render_run(fx.input, opt, dir.path),
        "--video needs the ffmpeg program (Debian package ffmpeg), which is not installed");
    ::setenv("PATH", old_path.c_str(), 1);
    CHECK_FALSE(fs::exists(dir.path));  // nothing drawn or written
  }
  SECTION("ffmpeg present") {
    if (!fs::exists("/usr/bin/ffmpeg")) {
      SKELARM_SKIP("ffmpeg not installed: video test skipped");
      return;
    }
    if (!have_gl()) return;
    const RenderResult r = render_run(fx.input, opt, dir.path);
    CHECK(r.frames == 61);
    REQUIRE(fs::exists(*opt.video));
    const std::vector<char> mp4 = bytes(*opt.video);
    REQUIRE(mp4.size() > 1000);
    CHECK(std::string(mp4.begin() + 4, mp4.begin() + 8) == "ftyp");
    CHECK(std::find(r.files.begin(), r.files.end(), fs::path("run.mp4")) != r.files.end());
  }
}
