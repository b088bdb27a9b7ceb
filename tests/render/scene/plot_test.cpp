// Tests of render/scene/plot.cpp: 1-2-5 ticks, plot layout and mapping, equal aspect,
// per-column and distance decimation. No GL.

#include "render/scene/plot.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "render/scene/palette.hpp"
#include "scene_support.hpp"

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using namespace skelarm::render;
using namespace skelarm::render::test;

TEST_CASE("nice_ticks picks 1-2-5 steps with clean labels", "[scene]") {
  SECTION("[0, 2]") {
    const AxisTicks t = nice_ticks(0.0, 2.0, 6);
    CHECK(t.step == 0.5);
    REQUIRE(t.values.size() == 5);
    for (std::size_t i = 0; i < 5; ++i)
      CHECK_THAT(t.values[i], WithinAbs(0.5 * i, 1e-15));
    CHECK(t.labels == std::vector<std::string>{"0.0", "0.5", "1.0", "1.5", "2.0"});
    CHECK(t.exponent == 0);
  }
  SECTION("[-0.013, 0.027]") {
    const AxisTicks t = nice_ticks(-0.013, 0.027, 6);
    CHECK_THAT(t.step, WithinRel(0.01, 1e-15));
    CHECK(t.labels == std::vector<std::string>{"-0.01", "0.00", "0.01", "0.02"});
  }
  SECTION("no float noise") {
    const AxisTicks t = nice_ticks(0.0, 1.0, 10);
    REQUIRE(t.values.size() == 11);
    // 3 × 0.1 is 0.30000000000000004; the ticks are the doubles nearest k/10.
    CHECK(t.values[3] == 0.3);
    CHECK(t.values[7] == 0.7);
    CHECK(t.labels[3] == "0.3");
    for (const std::string& l : t.labels)
      CHECK(l.size() <= 3);
  }
  SECTION("integers and large steps") {
    const AxisTicks t = nice_ticks(-37.0, 112.0, 6);
    CHECK(t.step == 50.0);
    CHECK(t.labels == std::vector<std::string>{"0", "50", "100"});
  }
  SECTION("tiny values get a multiplier") {
    const AxisTicks t = nice_ticks(0.0, 7.5e-5, 8);
    CHECK_THAT(t.step, WithinRel(1e-5, 1e-15));
    CHECK(t.exponent == -5);
    CHECK(t.labels.front() == "0");
    CHECK(t.labels.back() == "7");
  }
}

TEST_CASE("plot data at the axis limits lands on the axes box edges", "[scene]") {
  PlotSpec spec;
  spec.title = "t";
  spec.x_label = "time [s]";
  spec.y_label = "v [m]";
  Series s{"a", {{0.0, -1.0}, {1.0, 3.0}, {2.0, 0.5}}, palette::cycle(0)};
  spec.series.push_back(s);
  const ApproxTextMetrics m;
  PlotLayout L;
  const Scene scene = plot_scene(spec, m, &L);
  const Vec2 lo = L.to_pixel({L.x_min, L.y_min}), hi = L.to_pixel({L.x_max, L.y_max});
  CHECK_THAT(lo.x, WithinAbs(L.box_min.x, kPixelTol));
  CHECK_THAT(lo.y, WithinAbs(L.box_max.y, kPixelTol));
  CHECK_THAT(hi.x, WithinAbs(L.box_max.x, kPixelTol));
  CHECK_THAT(hi.y, WithinAbs(L.box_min.y, kPixelTol));
  // the data lies inside the limits, the box inside the image
  CHECK(L.x_min < 0.0);
  CHECK(L.x_max > 2.0);
  CHECK(L.y_min < -1.0);
  CHECK(L.y_max > 3.0);
  CHECK(L.box_min.x > 0);
  CHECK(L.box_max.x < spec.width);
  CHECK(L.box_min.y > 0);
  CHECK(L.box_max.y < spec.height);
  // the axes box is drawn through those corners
  bool box_found = false;
  for (const Polyline* p : items_of<Polyline>(scene))
    if (p->closed && p->points.size() == 4 && p->points[0] == L.box_min &&
        p->points[2] == L.box_max)
      box_found = true;
  CHECK(box_found);
  // tick labels, axis labels, title, legend entry
  std::vector<std::string> texts;
  for (const Text* t : items_of<Text>(scene))
    texts.push_back(t->text);
  for (const char* want : {"time [s]", "v [m]", "t", "a", "0", "1", "2"})
    CHECK(std::find(texts.begin(), texts.end(), want) != texts.end());
  // the series polyline goes through the mapped points
  const auto lines = items_of<Polyline>(scene);
  const auto series_line = std::find_if(lines.begin(), lines.end(), [](const Polyline* p) {
    return p->color == palette::cycle(0) && p->points.size() == 3;
  });
  REQUIRE(series_line != lines.end());
  CHECK((*series_line)->points[1] == L.to_pixel({1.0, 3.0}));
  CHECK((*series_line)->space == Space::pixel);
}

TEST_CASE("equal-aspect plots map both axes at one scale and carry the view", "[scene]") {
  PlotSpec spec;
  spec.equal_aspect = true;
  spec.series.push_back({"path", {{0.0, 0.0}, {0.3, 1.2}}, colors::black});
  const ApproxTextMetrics m;
  PlotLayout L;
  const Scene scene = plot_scene(spec, m, &L);
  const double sx = (L.box_max.x - L.box_min.x) / (L.x_max - L.x_min);
  const double sy = (L.box_max.y - L.box_min.y) / (L.y_max - L.y_min);
  CHECK_THAT(sx, WithinRel(sy, 1e-12));
  const Vec2 p = L.to_pixel({0.3, 1.2}), q = scene.view.to_pixel({0.3, 1.2});
  CHECK_THAT(p.x, WithinAbs(q.x, 1e-9));
  CHECK_THAT(p.y, WithinAbs(q.y, 1e-9));
}

TEST_CASE("per-column decimation keeps each column's extremes", "[scene]") {
  std::mt19937_64 rng(kSeed);
  std::normal_distribution<double> noise(0.0, 30.0);
  std::vector<Vec2> px;
  const int n = 15000;
  for (int i = 0; i < n; ++i)
    px.push_back({50.0 + 500.0 * i / (n - 1), 240.0 + noise(rng)});
  std::vector<Vec2> out;
  decimate_columns(px, out);
  CHECK(out.size() <= 4 * 501);
  CHECK(out.front() == px.front());
  CHECK(out.back() == px.back());
  // per column: the same min and max y
  for (int col = 50; col <= 550; col += 37) {
    double lo = 1e9, hi = -1e9, dlo = 1e9, dhi = -1e9;
    for (const Vec2& p : px)
      if (std::floor(p.x) == col) lo = std::min(lo, p.y), hi = std::max(hi, p.y);
    for (const Vec2& p : out)
      if (std::floor(p.x) == col) dlo = std::min(dlo, p.y), dhi = std::max(dhi, p.y);
    INFO("column " << col);
    CHECK(dlo == lo);
    CHECK(dhi == hi);
  }
  // order is kept
  for (std::size_t i = 1; i < out.size(); ++i)
    CHECK(out[i].x >= out[i - 1].x);

  SECTION("a plot of 15000 samples draws at most 4 points per column") {
    PlotSpec spec;
    Series s{"x", {}, colors::black};
    for (int i = 0; i < n; ++i)
      s.points.push_back({i * 0.001, std::sin(i * 0.05)});
    spec.series.push_back(s);
    PlotLayout L;
    const Scene scene = plot_scene(spec, ApproxTextMetrics{}, &L);
    std::size_t longest = 0;
    for (const Polyline* p : items_of<Polyline>(scene))
      longest = std::max(longest, p->points.size());
    CHECK(longest <= 4 * static_cast<std::size_t>(L.box_max.x - L.box_min.x + 2));
    CHECK(longest > 100);
  }
}

TEST_CASE("decimate_distance drops sub-threshold steps and keeps the ends", "[scene]") {
  const std::vector<Vec2> px{{0, 0}, {0.1, 0}, {0.2, 0}, {5, 0}, {5.1, 0}, {5.2, 0}};
  std::vector<Vec2> out;
  decimate_distance(px, 0.5, out);
  // (5, 0) is within 0.5 px of the last point, which replaces it
  CHECK(out == std::vector<Vec2>{{0, 0}, {5.2, 0}});
}
