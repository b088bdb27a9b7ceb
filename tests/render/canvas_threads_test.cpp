// Canvases on the threads of a pool, the way batch and sweep use them: each job makes its own
// canvas on a worker thread, draws, destroys it, and a worker thread ends while the other
// still draws. A stress test for races in the GL libraries' per-thread state (a context made,
// released and a thread's EGL state torn down beside a live context); it fails by a wrong
// pixel, an exception or a crash of the test program.

#include <atomic>
#include <catch2/catch.hpp>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <vector>

#include "render/canvas.hpp"
#include "support/skip.hpp"

using namespace skelarm::render;

namespace {

constexpr int kWidth = 160;
constexpr int kHeight = 120;
constexpr Color kBg{250, 248, 240};
constexpr Color kRed{220, 20, 30};

// A wide red band across the middle: pixel (80, 60) is fully covered.
Scene band_scene() {
  Scene s;
  s.width = kWidth;
  s.height = kHeight;
  s.background = kBg;
  s.add(Polyline{.points = {{10.0, 60.0}, {150.0, 60.0}},
                 .width_px = 20.0,
                 .color = kRed,
                 .space = Space::pixel});
  return s;
}

bool near(Color a, Color b) {
  return std::abs(a.r - b.r) <= 1 && std::abs(a.g - b.g) <= 1 && std::abs(a.b - b.b) <= 1;
}

// What the worker threads saw; Catch2's assertions are not thread-safe, so the test thread
// checks these after the join.
struct Tally {
  std::atomic<int> frames{0};
  std::atomic<int> wrong_pixels{0};
  std::atomic<int> errors{0};
  std::atomic<bool> unavailable{false};
};

// One job: a fresh canvas on this thread, `frames` draws with a pixel check each, then the
// canvas is destroyed.
void canvas_job(int frames, Tally& tally) {
  try {
    Canvas canvas(Backend::automatic, kWidth, kHeight);
    const Scene scene = band_scene();
    Image image;
    for (int k = 0; k < frames; ++k) {
      canvas.draw(scene, image);
      ++tally.frames;
      if (!near(image.at(80, 60), kRed) || !near(image.at(80, 5), kBg)) ++tally.wrong_pixels;
    }
  } catch (const GlUnavailable&) {
    tally.unavailable = true;
  } catch (const std::exception&) {
    ++tally.errors;
  }
}

}  // namespace

TEST_CASE("canvases made and destroyed on ending threads beside a drawing one", "[canvas]") {
  constexpr int kRounds = 6;
  Tally tally;
  for (int round = 0; round < kRounds && !tally.unavailable; ++round) {
    // One long job on one worker; on the other, short jobs, and the thread ends while the
    // long job still draws (the end of a batch: one worker has no job left).
    std::thread long_worker([&] { canvas_job(24, tally); });
    std::thread short_worker([&] {
      for (int j = 0; j < 3; ++j)
        canvas_job(2, tally);
    });
    short_worker.join();
    std::thread late_worker([&] { canvas_job(1, tally); });  // a new thread while one draws
    late_worker.join();
    long_worker.join();
  }
  if (tally.unavailable) {
    SKELARM_SKIP("no GL backend can make a context here");
    return;
  }
  CHECK(tally.errors == 0);
  CHECK(tally.wrong_pixels == 0);
  CHECK(tally.frames == kRounds * (24 + 3 * 2 + 1));
}
