// Tests of render/scene/scene.cpp: colours, the text estimate, view fitting. No GL.

#include "render/scene/scene.hpp"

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

TEST_CASE("mix blends per channel with rounding", "[scene]") {
  const Color c{10, 100, 250};
  CHECK(mix(c, colors::white, 0.0) == c);
  CHECK(mix(c, colors::white, 1.0) == colors::white);
  CHECK(mix(colors::black, colors::white, 0.5) == Color{128, 128, 128});  // 127.5 rounds up
  CHECK(mix(c, colors::black, 0.25) == Color{8, 75, 188});                // 7.5, 75, 187.5
  CHECK(mix(c, colors::white, 2.0) == colors::white);                     // clamped
}

TEST_CASE("parse_color knows CSS names, tab10 names and hex", "[scene]") {
  CHECK(parse_color("purple") == colors::purple);
  CHECK(parse_color("Orange") == Color{255, 165, 0});
  CHECK(parse_color("grey") == parse_color("gray"));
  CHECK(parse_color("#1f77b4") == palette::cycle(0));
  CHECK(parse_color("tab:blue") == palette::cycle(0));
  CHECK(parse_color("tab:cyan") == palette::cycle(9));
  CHECK(parse_color("tab:grey") == palette::cycle(7));
  CHECK(parse_color("#f80") == Color{255, 136, 0});
  for (const char* name :
       {"black", "silver", "gray", "white", "maroon", "red", "purple", "fuchsia", "green", "lime",
        "olive", "yellow", "navy", "blue", "teal", "aqua", "orange", "brown", "pink"}) {
    INFO(name);
    CHECK(parse_color(name).has_value());
  }
  CHECK_FALSE(parse_color("notacolor"));
  CHECK_FALSE(parse_color("#12345"));
  CHECK_FALSE(parse_color("#gg0000"));
  CHECK_FALSE(parse_color(""));
  CHECK(to_string(Color{31, 119, 180}) == "#1f77b4");
  CHECK(parse_color(to_string(Color{1, 2, 254})) == Color{1, 2, 254});
}

TEST_CASE("ApproxTextMetrics counts UTF-8 code points", "[scene]") {
  const ApproxTextMetrics m;
  CHECK_THAT(m.width("abc", 10.0), WithinAbs(18.0, 1e-12));
  CHECK_THAT(m.width("N\xc2\xb7m", 10.0), WithinAbs(18.0, 1e-12));   // "N·m": · is 2 bytes
  CHECK_THAT(m.width("\xe2\x80\x94", 10.0), WithinAbs(6.0, 1e-12));  // "—": 3 bytes
}

TEST_CASE("fit_view contains the box with the margin, centred, at one scale", "[scene]") {
  std::mt19937_64 rng(kSeed);
  std::uniform_real_distribution<double> pos(-3.0, 3.0), size(0.01, 4.0);
  for (int trial = 0; trial < 50; ++trial) {
    Box b = Box::none();
    const Vec2 c{pos(rng), pos(rng)};
    b.add(c);
    b.add({c.x + size(rng), c.y + size(rng)});
    const int W = 640, H = 480;
    const double margin = 20.0;
    const View v = fit_view(b, W, H, margin);
    const Vec2 lo = v.to_pixel(b.min), hi = v.to_pixel(b.max);  // y flips: lo is bottom-left
    CHECK(lo.x >= margin - kPixelTol);
    CHECK(hi.x <= W - margin + kPixelTol);
    CHECK(hi.y >= margin - kPixelTol);
    CHECK(lo.y <= H - margin + kPixelTol);
    // tight along one axis
    const bool tight_x = std::abs(lo.x - margin) < 1e-6 && std::abs(hi.x - (W - margin)) < 1e-6;
    const bool tight_y = std::abs(hi.y - margin) < 1e-6 && std::abs(lo.y - (H - margin)) < 1e-6;
    CHECK((tight_x || tight_y));
    // centred
    CHECK_THAT((lo.x + hi.x) / 2, WithinAbs(W / 2.0, 1e-6));
    CHECK_THAT((lo.y + hi.y) / 2, WithinAbs(H / 2.0, 1e-6));
    // equal aspect: a unit step is as long along x as along y
    const Vec2 o = v.to_pixel({0, 0}), ex = v.to_pixel({1, 0}), ey = v.to_pixel({0, 1});
    CHECK_THAT(ex.x - o.x, WithinRel(o.y - ey.y, 1e-12));
    CHECK(v.to_world(v.to_pixel(c)).x == Approx(c.x).margin(1e-12));
  }
  SECTION("a point gets a 1 m span") {
    Box p = Box::none();
    p.add({2.0, 3.0});
    const View v = fit_view(p, 100, 80, 10.0);
    CHECK_THAT(v.scale, WithinAbs(60.0, 1e-12));
    CHECK_THAT(v.to_pixel({2.0, 3.0}).x, WithinAbs(50.0, 1e-9));
    CHECK_THAT(v.to_pixel({2.0, 3.0}).y, WithinAbs(40.0, 1e-9));
  }
  SECTION("Box::add with a radius adds the disk's square") {
    Box d = Box::none();
    d.add({1.0, 1.0}, 0.5);
    CHECK(d.min == Vec2{0.5, 0.5});
    CHECK(d.max == Vec2{1.5, 1.5});
    CHECK(Box::none().empty());
  }
}
