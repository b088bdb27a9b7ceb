// Tests of render/canvas.cpp with each GL backend this build has: pixels read back at known
// places (STYLE.md rule 12), scene order, anti-aliasing, text placement, determinism, errors.

#include "render/canvas.hpp"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <functional>
#include <memory>
#include <sstream>
#include <string>
#include <utility>
#include <vector>

#include "render/png.hpp"
#include "support/skip.hpp"

extern char** environ;

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using namespace skelarm::render;

namespace {

// A fully covered pixel is drawn in its colour exactly; allow for one rounding step of the
// blending anyway.
constexpr int kColorTol = 1;
constexpr Color kBg{250, 248, 240};
constexpr Color kRed{220, 20, 30};
constexpr Color kBlue{20, 40, 200};

bool near(Color a, Color b, int tol = kColorTol) {
  return std::abs(a.r - b.r) <= tol && std::abs(a.g - b.g) <= tol && std::abs(a.b - b.b) <= tol;
}

std::string describe(Color c) {
  std::ostringstream s;
  s << "(" << int(c.r) << ", " << int(c.g) << ", " << int(c.b) << ")";
  return s.str();
}

#define CHECK_PIXEL(img, x, y, color)                                               \
  do {                                                                              \
    INFO("pixel (" << (x) << ", " << (y) << ") is " << describe((img).at((x), (y))) \
                   << ", expected " << describe(color));                            \
    CHECK(near((img).at((x), (y)), (color)));                                       \
  } while (0)

const Backend kBackends[] = {Backend::egl, Backend::osmesa};

// A backend that cannot make a context while another can: a warning naming it, and a failure
// under CI=true, where both are installed.
void backend_unavailable(Backend b, const std::string& why) {
  if (skelarm::test::running_in_ci())
    FAIL_CHECK("backend " << to_string(b) << " unavailable under CI=true: " << why);
  else
    WARN("backend " << to_string(b) << " unavailable, testing the others: " << why);
}

// A canvas of one backend.
struct OpenCanvas {
  Backend backend;
  std::unique_ptr<Canvas> canvas;
};

// A canvas of every backend that can make a context here (the unavailable ones reported by
// backend_unavailable). When none can, the test is skipped (SKELARM_SKIP) and the list is
// empty: a loop over it checks nothing, and the test must do nothing else.
std::vector<OpenCanvas> open_backends(int w = 320, int h = 240) {
  std::vector<OpenCanvas> opened;
  std::vector<std::pair<Backend, std::string>> failed;
  for (const Backend b : kBackends) {
    try {
      opened.push_back({b, std::make_unique<Canvas>(b, w, h)});
    } catch (const GlUnavailable& e) {
      failed.emplace_back(b, e.what());
    }
  }
  if (opened.empty()) {
    std::string why;
    for (const auto& [b, what] : failed)
      why += (why.empty() ? "" : "; ") + what;
    SKELARM_SKIP("no GL backend can make a context here: " << why);
    return opened;
  }
  for (const auto& [b, what] : failed)
    backend_unavailable(b, what);
  return opened;
}

// The automatic backend's canvas, or nullptr after SKELARM_SKIP when no backend can make a
// context here (the test must then return).
std::unique_ptr<Canvas> open_any(int w = 320, int h = 240) {
  try {
    return std::make_unique<Canvas>(Backend::automatic, w, h);
  } catch (const GlUnavailable& e) {
    SKELARM_SKIP("no GL backend can make a context here: " << e.what());
    return nullptr;
  }
}

Scene blank(int w = 320, int h = 240) {
  Scene s;
  s.width = w;
  s.height = h;
  s.background = kBg;
  return s;
}

Polyline line_px(std::vector<Vec2> pts, double width, Color c) {
  Polyline p;
  p.points = std::move(pts);
  p.width_px = width;
  p.color = c;
  p.space = Space::pixel;
  return p;
}

bool dark(Color c) {
  return c.r + c.g + c.b < 3 * 128;
}

}  // namespace

TEST_CASE("canvas: background, thick line, round caps, disk, ring", "[render_core][canvas]") {
  for (const auto& [b, canvas] : open_backends()) {
    INFO("renderer " << canvas->renderer());
    CHECK(canvas->backend() == b);
    CHECK_THAT(canvas->renderer(), Contains(to_string(b)));
    Scene s = blank();
    // Horizontal 10 px line over rows 70..79, x 40..160, caps of radius 5.
    s.add(line_px({{40, 75}, {160, 75}}, 10.0, kRed));
    s.add(Disk{{250, 60}, 20.0, kBlue, Space::pixel});
    Ring ring;
    ring.center = {250, 170};
    ring.radius_px = 40.0;
    ring.width_px = 6.0;
    ring.color = kRed;
    ring.space = Space::pixel;
    s.add(ring);
    Image img;
    canvas->draw(s, img);
    REQUIRE(img.width == 320);
    REQUIRE(img.height == 240);
    CHECK_PIXEL(img, 0, 0, kBg);
    CHECK_PIXEL(img, 319, 0, kBg);
    CHECK_PIXEL(img, 0, 239, kBg);
    CHECK_PIXEL(img, 319, 239, kBg);
    CHECK_PIXEL(img, 100, 75, kRed);  // midpoint
    CHECK_PIXEL(img, 100, 70, kRed);  // first row inside the width
    CHECK_PIXEL(img, 100, 68, kBg);   // just outside the width
    CHECK_PIXEL(img, 100, 81, kBg);
    CHECK_PIXEL(img, 163, 75, kRed);  // beyond the end, inside the cap radius (3.5 px)
    CHECK_PIXEL(img, 36, 75, kRed);
    CHECK_PIXEL(img, 164, 79, kBg);  // corner of a square cap: 6.4 px from the end point
    CHECK_PIXEL(img, 35, 70, kBg);
    CHECK_PIXEL(img, 250, 60, kBlue);  // disk centre
    CHECK_PIXEL(img, 250, 84, kBg);    // 4.5 px outside
    CHECK_PIXEL(img, 210, 170, kRed);  // ring, on its radius
    CHECK_PIXEL(img, 250, 209, kRed);
    CHECK_PIXEL(img, 250, 170, kBg);  // ring centre
    // Inside the stroke's inner edge (37 px), a pixel clear of its antialiasing band (which
    // reaches ½ px past the edge, ±0.05 px for the circle's polygon).
    CHECK_PIXEL(img, 250, 134, kBg);
    CHECK(canvas->timings().images == 1);
    CHECK(canvas->timings().draw > 0.0);
  }
}

TEST_CASE("canvas: world items land at View::to_pixel (y up)", "[render_core][canvas]") {
  for (const auto& [b, canvas] : open_backends()) {
    Scene s = blank();
    s.view = View{200.0, {20.0, 140.0}};
    s.add(Disk{{0.5, 0.25}, 6.0, kBlue, Space::world});
    Ring ring;
    ring.center = {0.0, 0.0};
    ring.radius_world = 0.2;  // 40 px
    ring.width_px = 4.0;
    ring.color = kRed;
    s.add(ring);
    Image img;
    canvas->draw(s, img);
    const Vec2 p = s.view.to_pixel({0.5, 0.25});  // (120, 90)
    CHECK_PIXEL(img, int(p.x), int(p.y), kBlue);
    CHECK_PIXEL(img, int(p.x), int(140 + 0.25 * 200), kBg);  // where a y-down mapping would put it
    CHECK_PIXEL(img, 20 + 40, 140, kRed);
    CHECK_PIXEL(img, 20, 140 - 40, kRed);
    CHECK_PIXEL(img, 20, 140, kBg);
  }
}

TEST_CASE("canvas: dashes leave gaps, later items cover earlier ones", "[render_core][canvas]") {
  for (const auto& [b, canvas] : open_backends()) {
    Scene s = blank();
    Polyline dashed = line_px({{10, 30}, {300, 30}}, 4.0, kRed);
    dashed.dash_px = 20.0;
    dashed.gap_px = 20.0;
    s.add(dashed);
    s.add(Disk{{100, 120}, 20.0, kRed, Space::pixel});
    s.add(Disk{{100, 120}, 10.0, kBlue, Space::pixel});
    s.add(Disk{{200, 120}, 10.0, kBlue, Space::pixel});
    s.add(Disk{{200, 120}, 20.0, kRed, Space::pixel});
    Image img;
    canvas->draw(s, img);
    // Dashes over x 10..30, 50..70, …; the round caps reach 2 px into each gap.
    CHECK_PIXEL(img, 20, 30, kRed);
    CHECK_PIXEL(img, 60, 30, kRed);
    CHECK_PIXEL(img, 40, 30, kBg);
    CHECK_PIXEL(img, 80, 30, kBg);
    CHECK_PIXEL(img, 100, 120, kBlue);
    CHECK_PIXEL(img, 100, 135, kRed);
    CHECK_PIXEL(img, 200, 120, kRed);
  }
}

TEST_CASE("canvas: antialiasing gives intermediate colours on a diagonal edge",
          "[render_core][canvas]") {
  for (const auto& [b, canvas] : open_backends()) {
    // The coverage bands antialias; multisampling is only an opt-in.
    CHECK(canvas->samples() == 1);
    Scene s = blank();
    s.background = colors::white;
    s.add(line_px({{20, 20}, {300, 200}}, 12.0, colors::black));
    Image img;
    canvas->draw(s, img);
    int intermediate = 0;
    for (int x = 0; x < 320; ++x) {
      const Color c = img.at(x, 110);
      if (c.r > 10 && c.r < 245) ++intermediate;
    }
    // The row crosses two slanted edges; each blends over at least one pixel.
    CHECK(intermediate >= 2);
  }
}

namespace {

// Exact coverage of pixel (x, y), the square [x, x+1] × [y, y+1], by a shape given as an
// inside test, from 16 × 16 samples (error ≤ 1/256 per sample row on a straight edge).
template <class Inside>
double exact_coverage(int x, int y, Inside inside) {
  constexpr int kSub = 16;
  int in = 0;
  for (int j = 0; j < kSub; ++j)
    for (int i = 0; i < kSub; ++i)
      in += inside(x + (i + 0.5) / kSub, y + (j + 0.5) / kSub) ? 1 : 0;
  return static_cast<double>(in) / (kSub * kSub);
}

// How far a black-on-white picture's pixels are from the exact coverage of its shape, over
// the pixels of its edge (partly covered, or drawn as partly covered).
struct EdgeError {
  double mean{0.0}, max{0.0};
  int pixels{0};
};

template <class Inside>
EdgeError edge_error(const Image& img, Inside inside) {
  EdgeError e;
  double sum = 0.0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x) {
      const double cov = exact_coverage(x, y, inside);
      const double drawn = 1.0 - img.at(x, y).r / 255.0;
      if ((cov <= 0.0 || cov >= 1.0) && (drawn <= 0.0 || drawn >= 1.0) && cov == drawn) continue;
      const double err = std::abs(drawn - cov);
      sum += err;
      e.max = std::max(e.max, err);
      ++e.pixels;
    }
  e.mean = e.pixels > 0 ? sum / e.pixels : 0.0;
  return e;
}

// A disk and a slanted capsule at sub-pixel positions, black on white, with inside tests.
struct EdgeScene {
  Scene scene;
  std::function<bool(double, double)> inside;
};

std::vector<EdgeScene> edge_scenes() {
  constexpr Vec2 c{160.37, 120.21};
  constexpr double r = 50.3;
  constexpr Vec2 a{20.3, 40.6}, b{300.2, 190.9};
  constexpr double half = 4.6;
  Scene disk = blank();
  disk.background = colors::white;
  disk.add(Disk{c, r, colors::black, Space::pixel});
  Scene line = blank();
  line.background = colors::white;
  line.add(line_px({a, b}, 2 * half, colors::black));
  auto in_disk = [=](double x, double y) { return std::hypot(x - c.x, y - c.y) <= r; };
  auto in_capsule = [=](double x, double y) {
    const double abx = b.x - a.x, aby = b.y - a.y;
    const double t =
        std::clamp(((x - a.x) * abx + (y - a.y) * aby) / (abx * abx + aby * aby), 0.0, 1.0);
    return std::hypot(x - a.x - t * abx, y - a.y - t * aby) <= half;
  };
  return {{disk, in_disk}, {line, in_capsule}};
}

}  // namespace

TEST_CASE("canvas: edges are closer to the exact coverage than 4x MSAA, and monotone",
          "[render_core][canvas]") {
  auto canvas = open_any();
  if (!canvas) return;
  ::setenv("SKELARM_MSAA_SAMPLES", "4", 1);
  std::unique_ptr<Canvas> msaa;
  try {
    msaa = std::make_unique<Canvas>(Backend::automatic, 320, 240);
  } catch (...) {
    ::unsetenv("SKELARM_MSAA_SAMPLES");
    throw;
  }
  ::unsetenv("SKELARM_MSAA_SAMPLES");
  REQUIRE(canvas->samples() == 1);
  for (const EdgeScene& edge : edge_scenes()) {
    Image img, ref;
    canvas->draw(edge.scene, img);
    msaa->draw(edge.scene, ref);
    const EdgeError mine = edge_error(img, edge.inside);
    const EdgeError multi = edge_error(ref, edge.inside);
    INFO("coverage bands: mean " << mine.mean << " max " << mine.max << " over " << mine.pixels
                                 << " px; " << msaa->samples() << "x MSAA: mean " << multi.mean
                                 << " max " << multi.max << " over " << multi.pixels << " px");
    // A one-pixel box filter's ramp is exact along the axes and off by < 0.05 at 45°, and a
    // round edge's polygon adds ±0.05 px (measured: disk mean 0.029 max 0.087, line 0.019 and
    // 0.068; 4× MSAA 0.039 / 0.136 and 0.034 / 0.121).
    CHECK(mine.mean <= 0.035);
    CHECK(mine.max <= 0.1);
    if (msaa->samples() >= 4) {
      CHECK(mine.mean <= multi.mean);
      CHECK(mine.max <= multi.max);
    } else {
      WARN("no 4x MSAA here (" << msaa->samples() << " samples): compared with the bounds only");
    }
  }
  // No jaggies: across the slanted line every row darkens steadily to the core and lightens
  // steadily after it.
  Image img;
  canvas->draw(edge_scenes()[1].scene, img);
  for (int y = 60; y < 180; ++y) {
    int darkest = 0;
    for (int x = 0; x < img.width; ++x)
      if (img.at(x, y).r < img.at(darkest, y).r) darkest = x;
    bool monotone = true;
    for (int x = 1; x <= darkest; ++x)
      monotone = monotone && img.at(x, y).r <= img.at(x - 1, y).r;
    for (int x = darkest + 1; x < img.width; ++x)
      monotone = monotone && img.at(x, y).r >= img.at(x - 1, y).r;
    INFO("row " << y);
    CHECK(monotone);
  }
}

TEST_CASE("canvas: text lies inside its metrics box, in scene order", "[render_core][canvas]") {
  for (const auto& [b, canvas] : open_backends()) {
    const TextMetrics& m = canvas->text_metrics();
    struct Case {
      HAlign h;
      VAlign v;
    };
    for (const Case c : {Case{HAlign::left, VAlign::baseline}, Case{HAlign::center, VAlign::middle},
                         Case{HAlign::right, VAlign::top}, Case{HAlign::left, VAlign::bottom}}) {
      Scene s = blank();
      s.background = colors::white;
      Text t;
      t.anchor = {160, 120};
      t.text = "Hxg τµ²°·– Ab";
      t.size_px = 20.0;
      t.color = colors::black;
      t.halign = c.h;
      t.valign = c.v;
      s.add(t);
      Image img;
      canvas->draw(s, img);
      const double w = m.width(t.text, t.size_px), asc = m.ascent(t.size_px),
                   desc = m.descent(t.size_px);
      const double x0 = c.h == HAlign::left ? 160 : c.h == HAlign::center ? 160 - w / 2 : 160 - w;
      const double base = c.v == VAlign::baseline ? 120
                          : c.v == VAlign::middle ? 120 + (asc - desc) / 2
                          : c.v == VAlign::top    ? 120 + asc
                                                  : 120 - desc;
      // Glyphs may overhang their advance box by a pixel or two (hinting, side bearings).
      constexpr double kMarginPx = 2.0;
      int inside = 0, outside = 0;
      for (int y = 0; y < img.height; ++y)
        for (int x = 0; x < img.width; ++x) {
          if (!dark(img.at(x, y))) continue;
          const bool in = x + 0.5 >= x0 - kMarginPx && x + 0.5 <= x0 + w + kMarginPx &&
                          y + 0.5 >= base - asc - kMarginPx && y + 0.5 <= base + desc + kMarginPx;
          ++(in ? inside : outside);
        }
      INFO("halign " << int(c.h) << " valign " << int(c.v) << ": " << inside << " dark inside, "
                     << outside << " outside");
      CHECK(inside > 100);
      CHECK(outside == 0);
    }

    // Rotated: a tall box; a rectangle drawn after the text hides it, one drawn before does not.
    Scene s = blank();
    s.background = colors::white;
    Text t;
    t.anchor = {60, 120};
    t.text = "rotated label";
    t.size_px = 16.0;
    t.color = colors::black;
    t.halign = HAlign::center;
    t.valign = VAlign::middle;
    t.rotate_90 = true;
    s.add(t);
    Text covered = t;
    covered.anchor = {200, 120};
    covered.rotate_90 = false;
    s.add(Rect{{150, 90}, {300, 150}, Color{200, 230, 255}, std::nullopt, 1.0, Space::pixel});
    s.add(covered);  // over the rectangle: visible
    s.add(Rect{{150, 90}, {200, 150}, Color{200, 230, 255}, std::nullopt, 1.0, Space::pixel});
    Image img;
    canvas->draw(s, img);
    int xmin = 1000, xmax = -1, ymin = 1000, ymax = -1;
    for (int y = 0; y < img.height; ++y)
      for (int x = 0; x < 120; ++x)
        if (dark(img.at(x, y))) {
          xmin = std::min(xmin, x);
          xmax = std::max(xmax, x);
          ymin = std::min(ymin, y);
          ymax = std::max(ymax, y);
        }
    INFO("rotated text bounding box x " << xmin << ".." << xmax << ", y " << ymin << ".." << ymax);
    REQUIRE(xmax >= xmin);
    CHECK(ymax - ymin > 3 * (xmax - xmin));
    CHECK(std::abs(0.5 * (ymin + ymax) - 120) < 3);
    CHECK(std::abs(0.5 * (xmin + xmax) - 60) < 4);
    int under = 0, over = 0;
    for (int y = 90; y < 150; ++y)
      for (int x = 150; x < 300; ++x)
        if (dark(img.at(x, y))) ++(x < 200 ? under : over);
    CHECK(under == 0);
    CHECK(over > 50);
  }
}

TEST_CASE("canvas: same scene, same bytes, whatever the pool's thread count",
          "[render_core][canvas][png]") {
  auto canvas = open_any();
  if (!canvas) return;
  Scene s = blank();
  s.add(line_px({{10, 10}, {300, 200}, {40, 220}}, 7.0, kRed));
  s.add(Disk{{160, 120}, 33.3, kBlue, Space::pixel});
  s.add(Text{{20, 40}, "t = 1.25 s", 14.0, colors::black});
  Image a, b;
  canvas->draw(s, a);
  canvas->draw(s, b);
  CHECK(a == b);
  CHECK(encode_png(a) == encode_png(b));

  const auto dir = std::filesystem::temp_directory_path() /
                   ("skelarm_render_core_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::vector<std::vector<std::uint8_t>> bytes[2];
  for (const int threads : {1, 2}) {
    PngWriterPool pool(threads);
    for (int k = 0; k < 6; ++k) {
      s.items.push_back(Disk{{20.0 + 40 * k, 200}, 8.0, kRed, Space::pixel});
      Image frame;
      canvas->draw(s, frame);
      pool.submit(std::move(frame),
                  dir / ("f" + std::to_string(threads) + "_" + std::to_string(k) + ".png"));
    }
    pool.wait();
    CHECK(pool.files_written() == 6);
    s.items.resize(3);
    for (int k = 0; k < 6; ++k) {
      std::ifstream in(dir / ("f" + std::to_string(threads) + "_" + std::to_string(k) + ".png"),
                       std::ios::binary);
      bytes[threads - 1].emplace_back(std::istreambuf_iterator<char>(in),
                                      std::istreambuf_iterator<char>());
    }
  }
  CHECK(bytes[0] == bytes[1]);
  std::filesystem::remove_all(dir);
}

TEST_CASE("canvas: both backends draw the same picture", "[render_core][canvas]") {
  const std::vector<OpenCanvas> opened = open_backends();
  if (opened.empty()) return;  // skipped
  if (opened.size() < 2) {
    SKELARM_SKIP("only " << to_string(opened[0].backend)
                         << " can make a context: nothing to compare");
    return;
  }
  Scene s = blank();
  s.add(line_px({{10, 10}, {300, 200}}, 5.0, kRed));
  s.add(Text{{20, 40}, "µ²", 14.0, colors::black});
  Image a, b;
  opened[0].canvas->draw(s, a);
  opened[1].canvas->draw(s, b);
  // Same Mesa llvmpipe behind both.
  CHECK(a == b);
}

TEST_CASE("canvas: sizes beyond the canvas or the GL limits are rejected",
          "[render_core][canvas]") {
  CHECK_THROWS_WITH(Canvas(Backend::automatic, 0, 10), "canvas size must be positive, got 0x10");
  auto canvas = open_any(100, 80);
  if (!canvas) return;
  try {
    Canvas huge(Backend::automatic, 100000, 100);
    FAIL("a 100000 px wide canvas was created");
  } catch (const std::invalid_argument& e) {
    CHECK_THAT(e.what(), StartsWith("canvas size 100000x100 exceeds the GL limit"));
    CHECK_THAT(e.what(), Contains("GL_MAX_RENDERBUFFER_SIZE"));
  }
  Scene s = blank(101, 80);
  Image img;
  CHECK_THROWS_WITH(canvas->draw(s, img),
                    "scene size 101x80 is outside this canvas' 1x1 to 100x80");
}

TEST_CASE("canvas: a backend missing from the build is named in the error",
          "[render_core][canvas]") {
  for (const Backend b : kBackends) {
    INFO("backend " << to_string(b));
    if (!backend_available(b)) {
      CHECK_THROWS_WITH(Canvas(b, 10, 10),
                        StartsWith(std::string("no off-screen GL context: ") + to_string(b) +
                                   ": not built into this skelarm"));
      continue;
    }
    // Built in: it makes a context, or fails for a reason other than the build.
    try {
      const Canvas canvas(b, 10, 10);
      CHECK(canvas.backend() == b);
    } catch (const GlUnavailable& e) {
      CHECK_THAT(e.what(), !Contains("not built into this skelarm"));
    }
  }
}

// Child mode for the test below: creates a canvas under the environment the parent chose and
// writes the outcome to $SKELARM_TEST_CHILD_OUT.
TEST_CASE("render_core child: create a canvas", "[.render_core_child]") {
  const char* out = std::getenv("SKELARM_TEST_CHILD_OUT");
  const char* backend = std::getenv("SKELARM_TEST_CHILD_BACKEND");
  REQUIRE(out != nullptr);
  REQUIRE(backend != nullptr);
  std::ofstream file(out);
  try {
    Canvas canvas(parse_backend(backend), 16, 16);
    file << "ok: " << canvas.renderer();
  } catch (const GlUnavailable& e) {
    file << "GlUnavailable: " << e.what();
  }
}

TEST_CASE("canvas: context-creation failures list each backend and why", "[render_core][canvas]") {
  // A fresh process, so EGL and Mesa read the broken environment at their first use:
  // glvnd finds no EGL vendor, and Mesa is told to offer only OpenGL 2.1 (no framebuffer
  // objects), which the canvas must refuse.
  const auto out = std::filesystem::temp_directory_path() /
                   ("skelarm_render_core_child_" + std::to_string(::getpid()) + ".txt");
  auto run_child = [&](const char* backend, std::vector<std::string> env_text) {
    for (char** e = environ; *e != nullptr; ++e)
      env_text.emplace_back(*e);
    env_text.push_back("SKELARM_TEST_CHILD_OUT=" + out.string());
    env_text.push_back(std::string("SKELARM_TEST_CHILD_BACKEND=") + backend);
    std::vector<char*> envp;
    for (auto& s : env_text)
      envp.push_back(s.data());
    envp.push_back(nullptr);
    std::string self = std::filesystem::read_symlink("/proc/self/exe").string();
    std::string tag = "[.render_core_child]";
    char* argv[] = {self.data(), tag.data(), nullptr};
    posix_spawn_file_actions_t quiet;
    posix_spawn_file_actions_init(&quiet);
    posix_spawn_file_actions_addopen(&quiet, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&quiet, 2, "/dev/null", O_WRONLY, 0);
    pid_t pid = 0;
    const int spawned = posix_spawn(&pid, self.c_str(), &quiet, nullptr, argv, envp.data());
    posix_spawn_file_actions_destroy(&quiet);
    REQUIRE(spawned == 0);
    int status = 0;
    REQUIRE(waitpid(pid, &status, 0) == pid);
    CHECK(WIFEXITED(status));
    std::ifstream in(out);
    std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    std::filesystem::remove(out);
    return text;
  };
  const std::string no_vendor = "__EGL_VENDOR_LIBRARY_FILENAMES=/nonexistent/egl_vendor.json";
  const std::string gl_2_1 = "MESA_GL_VERSION_OVERRIDE=2.1";
  const std::string too_old = "OpenGL 3.0 or newer needed for framebuffer objects, got ";
  for (const Backend b : kBackends) {
    if (!backend_available(b)) continue;
    const std::string text = run_child(to_string(b), {gl_2_1});
    CHECK_THAT(text, StartsWith(std::string("GlUnavailable: no off-screen GL context: ") +
                                to_string(b) + ": " + too_old));
    CHECK_THAT(text, Contains("2.1"));
  }
  const std::string text = run_child("auto", {no_vendor, gl_2_1});
  const std::string egl_reason = backend_available(Backend::egl)
                                     ? "egl: EGL_MESA_platform_surfaceless not supported"
                                     : "egl: not built into this skelarm";
  const std::string osmesa_reason = backend_available(Backend::osmesa)
                                        ? "osmesa: " + too_old
                                        : "osmesa: not built into this skelarm";
  CHECK_THAT(text, StartsWith("GlUnavailable: no off-screen GL context: " + egl_reason));
  CHECK_THAT(text, Contains("; " + osmesa_reason));
}

TEST_CASE("canvas: smaller scenes and a refilled glyph atlas draw the same pixels",
          "[render_core][canvas]") {
  auto canvas = open_any(640, 480);
  if (!canvas) return;
  auto fresh = open_any(640, 480);
  if (!fresh) return;
  // A scene smaller than the canvas: rows still come out top to bottom.
  Scene small = blank(100, 50);
  small.add(Disk{{20, 10}, 4.0, kBlue, Space::pixel});
  Image img;
  canvas->draw(small, img);
  REQUIRE(img.width == 100);
  REQUIRE(img.height == 50);
  CHECK_PIXEL(img, 20, 10, kBlue);
  CHECK_PIXEL(img, 20, 39, kBg);

  // Big glyphs at many sizes overflow the 1024² atlas during the second scene, which is then
  // redrawn from an emptied atlas: it must match a canvas that never saw the first scene.
  auto alphabet = [](int first_size, int last_size) {
    Scene s = blank(640, 480);
    for (int size = first_size; size <= last_size; ++size) {
      s.add(Text{{5.0, 10.0 + 4 * (size - first_size)},
                 "ABCDEFGHIJKLMNOPQRSTUVWXYZ",
                 static_cast<double>(size),
                 colors::black});
    }
    return s;
  };
  const Scene first = alphabet(40, 52), second = alphabet(53, 65);
  Image a, b;
  canvas->draw(first, a);
  canvas->draw(second, a);
  fresh->draw(second, b);
  CHECK(a == b);
}
