// The GL canvas and the PNG encoder on a typical 640×480 animation frame: white background,
// a three-link arm (capsules and joint disks), a dashed reference path, a ~1000-point trail,
// a target ring and a few labels. Draw + read-back per backend; encode_png per setting.
#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <numbers>
#include <string>

#include "render/canvas.hpp"
#include "render/png.hpp"

namespace {

using namespace skelarm::render;

Scene typical_frame() {
  Scene s;
  s.width = 640;
  s.height = 480;
  s.background = colors::white;
  s.view = View{180.0, {320.0, 300.0}};
  // Reference path (dashed) and the endpoint trail (1000 points) as world polylines.
  Polyline ref;
  ref.width_px = 2.0;
  ref.color = {150, 150, 150};
  ref.dash_px = 8.0;
  ref.gap_px = 6.0;
  Polyline trail;
  trail.width_px = 2.0;
  trail.color = {31, 119, 180};
  for (int k = 0; k < 1000; ++k) {
    const double t = k / 999.0;
    const double a = 0.3 + 1.6 * t;
    ref.points.push_back({1.2 * std::cos(a), 1.2 * std::sin(a) - 0.3});
    trail.points.push_back({1.2 * std::cos(a) + 0.02 * std::sin(9 * a),
                            1.2 * std::sin(a) - 0.3 + 0.02 * std::cos(7 * a)});
  }
  s.add(ref);
  s.add(trail);
  Ring target;
  target.center = {-0.4, 0.8};
  target.radius_world = 0.05;
  target.width_px = 2.0;
  target.color = colors::purple;
  s.add(target);
  s.add(Disk{{-0.4, 0.8}, 3.0, colors::purple});
  // A three-link arm: capsules with joint disks on top.
  const Vec2 joints[] = {{0.0, 0.0}, {0.6, 0.5}, {0.3, 1.1}, {-0.3, 0.9}};
  const Color link_colors[] = {{70, 110, 160}, {90, 140, 190}, {110, 170, 210}};
  for (int i = 0; i < 3; ++i) {
    Polyline link;
    link.points = {joints[i], joints[i + 1]};
    link.width_px = 16.0;
    link.color = link_colors[i];
    s.add(link);
  }
  for (const Vec2& j : joints) {
    s.add(Disk{j, 6.0, colors::white});
    s.add(Disk{j, 3.0, colors::black});
  }
  s.add(Rect{{-0.2, -0.1}, {0.2, 0.0}, Color{80, 80, 80}, colors::black, 1.0, Space::world});
  s.add(Text{{12, 24},
             "reach — computed_torque",
             16.0,
             colors::black,
             HAlign::left,
             VAlign::baseline,
             false,
             true});
  s.add(Text{{628, 24}, "t = 1.250 s", 14.0, colors::black, HAlign::right});
  s.add(Text{{12, 468}, "|e| = 2.3 mm · τ₁ = 4.1 N·m", 13.0, {60, 60, 60}});
  return s;
}

void BM_CanvasDraw(benchmark::State& state, Backend backend) {
  std::unique_ptr<Canvas> canvas;
  try {
    canvas = std::make_unique<Canvas>(backend, 640, 480);
  } catch (const GlUnavailable& e) {
    state.SkipWithError(e.what());
    return;
  }
  const Scene scene = typical_frame();
  Image image;
  canvas->draw(scene, image);  // warm: glyphs rasterised, buffers grown
  if (const char* dump = std::getenv("SKELARM_BENCH_FRAME_PNG")) write_png(image, dump);
  const CanvasTimings before = canvas->timings();
  for (auto _ : state) {
    canvas->draw(scene, image);
    benchmark::DoNotOptimize(image.pixels.data());
  }
  const CanvasTimings& t = canvas->timings();
  const double n = static_cast<double>(t.images - before.images);
  state.counters["draw_ms"] = 1e3 * (t.draw - before.draw) / n;
  state.counters["readback_ms"] = 1e3 * (t.readback - before.readback) / n;
  state.counters["samples"] = canvas->samples();
  state.SetLabel(canvas->renderer());
}
// Process CPU time (all llvmpipe threads) is the cost that competes with the PNG encoders.
BENCHMARK_CAPTURE(BM_CanvasDraw, egl, Backend::egl)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();
BENCHMARK_CAPTURE(BM_CanvasDraw, osmesa, Backend::osmesa)
    ->Unit(benchmark::kMillisecond)
    ->MeasureProcessCPUTime()
    ->UseRealTime();

// Draw + read-back on this thread and encode + write on a PngWriterPool (2 threads), as the
// frame writer does: the wall time per frame is what bounds a whole run's rendering.
void BM_DrawAndWriteFrames(benchmark::State& state) {
  std::unique_ptr<Canvas> canvas;
  try {
    canvas = std::make_unique<Canvas>(Backend::automatic, 640, 480);
  } catch (const GlUnavailable& e) {
    state.SkipWithError(e.what());
    return;
  }
  const auto dir = std::filesystem::temp_directory_path() / "skelarm_render_core_bench";
  std::filesystem::create_directories(dir);
  const Scene scene = typical_frame();
  PngWriterPool pool(2);
  long k = 0;
  for (auto _ : state) {
    Image image;
    canvas->draw(scene, image);
    pool.submit(std::move(image), dir / ("frame_" + std::to_string(k++ % 64) + ".png"));
  }
  pool.wait();
  state.counters["samples"] = canvas->samples();
  std::filesystem::remove_all(dir);
}
BENCHMARK(BM_DrawAndWriteFrames)->Unit(benchmark::kMillisecond)->UseRealTime();

// Arguments: zlib level, zlib strategy (0 default, 1 filtered, 3 RLE), PNG filter mask.
void BM_EncodePng(benchmark::State& state) {
  Image image;
  try {
    Canvas canvas(Backend::automatic, 640, 480);
    canvas.draw(typical_frame(), image);
  } catch (const GlUnavailable& e) {
    state.SkipWithError(e.what());
    return;
  }
  const PngOptions options{static_cast<int>(state.range(0)), static_cast<int>(state.range(1)),
                           static_cast<int>(state.range(2))};
  std::size_t bytes = 0;
  for (auto _ : state) {
    const auto png = encode_png(image, options);
    bytes = png.size();
    benchmark::DoNotOptimize(png.data());
  }
  state.counters["kB"] = bytes / 1000.0;
}
// Filters: 0x08 none, 0x10 sub, 0x20 up, 0x80 paeth, 0xf8 all (adaptive).
BENCHMARK(BM_EncodePng)
    ->ArgsProduct({{1, 3, 6}, {0, 1, 3}, {0x08, 0x10, 0x20, 0x80, 0xf8}})
    ->Unit(benchmark::kMillisecond);
// The defaults (-1 = the measured choice).
BENCHMARK(BM_EncodePng)->Args({1, -1, -1})->Unit(benchmark::kMillisecond);

}  // namespace
