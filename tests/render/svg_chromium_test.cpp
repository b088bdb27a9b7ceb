// The SVG twin of a picture looks like its PNG: a plot scene (and a path-style scene with
// rings, disks, an arrow and dashes) drawn by the GL canvas and written by scene_svg, the SVG
// rendered by headless chromium; the pixels that are not background must largely coincide.

#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "render/canvas.hpp"
#include "render/png.hpp"
#include "render/scene/plot.hpp"
#include "render/scene/svg.hpp"
#include "support/chromium.hpp"
#include "support/skip.hpp"

using namespace skelarm::render;
namespace fs = std::filesystem;

namespace {

// A pixel "has ink" when some channel is this far below the white background: antialiased
// fringes fainter than that are left out of both pictures.
constexpr int kInkThreshold = 60;
// The pictures are rasterised by different engines (llvmpipe with FreeType glyphs vs Skia with
// its own hinting), so edges and glyph shapes differ by a pixel here and there; the issue asks
// for a loose bound on how much of the ink coincides.
constexpr double kMinIoU = 0.6;

bool ink(const Image& img, int x, int y) {
  const Color c = img.at(x, y);
  return std::min({c.r, c.g, c.b}) < 255 - kInkThreshold;
}

long ink_count(const Image& img) {
  long n = 0;
  for (int y = 0; y < img.height; ++y)
    for (int x = 0; x < img.width; ++x)
      n += ink(img, x, y);
  return n;
}

// Intersection over union of the inked pixels of two images of the same size.
double ink_iou(const Image& a, const Image& b) {
  long both = 0, either = 0;
  for (int y = 0; y < a.height; ++y)
    for (int x = 0; x < a.width; ++x) {
      const bool ia = ink(a, x, y), ib = ink(b, x, y);
      both += ia && ib;
      either += ia || ib;
    }
  return either == 0 ? 0.0 : static_cast<double>(both) / static_cast<double>(either);
}

PlotSpec sample_plot() {
  PlotSpec spec{.width = 640,
                .height = 480,
                .title = "Joint tracking error",
                .x_label = "time [s]",
                .y_label = "error [rad]"};
  std::vector<Vec2> a, b;
  for (int k = 0; k <= 500; ++k) {
    const double t = 0.004 * k;
    a.push_back({t, 1e-4 * std::sin(4.0 * t) * std::exp(-t)});
    b.push_back({t, 6e-5 * std::cos(3.0 * t)});
  }
  spec.series.push_back(Series{.label = "j1", .points = a, .color = Color{31, 119, 180}});
  spec.series.push_back(Series{.label = "j2",
                               .points = b,
                               .color = Color{255, 127, 14},
                               .width_px = 2.0,
                               .dash_px = 6.0,
                               .gap_px = 4.0});
  return spec;
}

Scene shapes_scene() {
  Scene s{.width = 400, .height = 300, .view = View{.scale = 100.0, .offset = {40.0, 260.0}}};
  s.add(Polyline{
      .points = {{0, 0}, {1, 1}, {2, 0.5}, {3, 2}}, .width_px = 4.0, .color = Color{44, 160, 44}});
  s.add(Polyline{.points = {{0, 2}, {3.2, 2.3}},
                 .width_px = 2.0,
                 .color = Color{100, 100, 100},
                 .dash_px = 8.0,
                 .gap_px = 5.0});
  s.add(Ring{.center = {2.5, 1.0}, .radius_world = 0.3, .width_px = 3.0, .color = colors::purple});
  s.add(Disk{.center = {1, 1}, .radius_px = 8.0, .color = colors::black});
  s.add(Arrow{.from = {0.2, 1.5},
              .to = {1.2, 1.8},
              .width_px = 3.0,
              .head_px = 14.0,
              .color = Color{214, 39, 40}});
  s.add(Rect{.min = {250, 20},
             .max = {380, 70},
             .fill = Color{255, 240, 200},
             .outline = Color{38, 38, 38}});
  s.add(Text{.anchor = {315, 45},
             .text = "target 0.55, 1.21",
             .size_px = 13.0,
             .color = colors::black,
             .halign = HAlign::center,
             .valign = VAlign::middle});
  s.add(Text{.anchor = {14, 150},
             .text = "y [m]",
             .size_px = 14.0,
             .halign = HAlign::center,
             .valign = VAlign::top,
             .rotate_90 = true});
  return s;
}

// Draws `scene` with the GL canvas and with chromium from its SVG; both images, or nullopt
// (skipped) when GL or chromium is missing.
std::optional<std::pair<Image, Image>> both_ways(const Scene& scene, Canvas& canvas,
                                                 const fs::path& dir, const std::string& name) {
  Image gl;
  canvas.draw(scene, gl);
  write_png(gl, dir / (name + "_gl.png"));  // kept for a look with KEEP=1
  const fs::path svg = dir / (name + ".svg");
  std::ofstream(svg, std::ios::binary) << scene_svg(scene, scene.width, scene.height);
  const fs::path shot = dir / (name + "_chromium.png");
  const auto b =
      skelarm::test::run_chromium(svg, "--screenshot=" + skelarm::test::shell_quote(shot.string()),
                                  std::to_string(scene.width) + "," + std::to_string(scene.height));
  INFO("chromium stderr:\n" << b.log.substr(0, 3000));
  REQUIRE(b.exit_code == 0);
  REQUIRE(fs::exists(shot));
  Image web = read_png(shot);
  REQUIRE(web.width == scene.width);
  REQUIRE(web.height == scene.height);
  return std::pair{std::move(gl), std::move(web)};
}

}  // namespace

TEST_CASE("an SVG rendered by chromium covers the same pixels as the canvas's PNG",
          "[svg][chromium]") {
  if (!fs::exists(skelarm::test::kChromium)) {
    SKELARM_SKIP(skelarm::test::kChromium << " not found: SVG rendering comparison skipped");
    return;
  }
  std::optional<Canvas> canvas;
  try {
    canvas.emplace(Backend::automatic, 640, 480);
  } catch (const GlUnavailable& e) {
    SKELARM_SKIP("no GL context: " << e.what());
    return;
  }
  const fs::path dir =
      fs::temp_directory_path() / ("skelarm_svg_chromium_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const Scene plot = plot_scene(sample_plot(), canvas->text_metrics());
  for (const auto& [name, scene] : {std::pair<std::string, Scene>{"plot", plot},
                                    std::pair<std::string, Scene>{"shapes", shapes_scene()}}) {
    INFO(name);
    const auto images = both_ways(scene, *canvas, dir, name);
    REQUIRE(images);
    const double iou = ink_iou(images->first, images->second);
    INFO("ink IoU " << iou << " of " << ink_count(images->first) << " GL and "
                    << ink_count(images->second) << " chromium ink pixels");
    CHECK(iou >= kMinIoU);
    // The background is the background in both.
    CHECK(images->second.at(scene.width - 2, scene.height - 2) ==
          images->first.at(scene.width - 2, scene.height - 2));
  }
  if (std::getenv("KEEP") == nullptr) fs::remove_all(dir);
}
