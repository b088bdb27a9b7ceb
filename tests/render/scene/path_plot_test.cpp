// Tests of render/scene/path_plot.cpp: path.png's equal-aspect plot, ghosts, markers and
// legend. No GL.

#include "render/scene/path_plot.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "engine/sim/state_log.hpp"
#include "render/scene/frame_sequence.hpp"
#include "render/scene/palette.hpp"
#include "scene_support.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using namespace skelarm;
using namespace skelarm::render;
using namespace skelarm::render::test;

namespace {

// q1 rising, q2 falling for 2 s: a short stroke of the tip far from the base.
StateLog reach_log(const ArmModel& arm) {
  return make_log(arm, 2.0, [](double t) { return q2(0.6 + 0.1 * t, 1.0 - 0.2 * t); });
}

// The log with a straight reference to (0.55, 1.21) and a target there.
RenderInput reach_input(const StateLog& log, const ArmModel& arm) {
  RenderInput in = input_for(log);
  in.reference = line_reference(log, arm);
  in.targets.push_back({Eigen::Vector2d(0.55, 1.21), 0.02, "", colors::purple});
  return in;
}

}  // namespace

TEST_CASE("path.png: equal aspect, metres, ghosts, markers and legend", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = reach_log(arm);
  const RenderInput in = reach_input(log, arm);
  SceneOptions opt;
  opt.ghosts = 4;
  const PlotSpec spec = path_plot_spec(in, opt);
  CHECK(spec.equal_aspect);
  CHECK(spec.x_label == "x [m]");
  CHECK(spec.y_label == "y [m]");
  CHECK_THAT(spec.title, Contains("reach") && Contains("computed_torque"));
  REQUIRE(spec.legend);
  std::vector<std::string> labels;
  for (const LegendEntry& e : *spec.legend)
    labels.push_back(e.label);
  CHECK(labels ==
        std::vector<std::string>{"reference", "endpoint path", "start", "target", "arm poses"});

  // ghosts: 4 poses × 2 links, light tints of the link colours, first and last pose included
  std::vector<const Polyline*> ghosts;
  for (const Item& i : spec.underlay)
    if (const Polyline* p = std::get_if<Polyline>(&i)) ghosts.push_back(p);
  REQUIRE(ghosts.size() == 8);
  for (std::size_t g = 0; g < ghosts.size(); ++g) {
    const Color base = palette::cycle(static_cast<int>(g % 2));
    const Color c = ghosts[g]->color;
    CHECK(c != base);
    CHECK((c.r >= base.r && c.g >= base.g && c.b >= base.b));
  }
  const Eigen::Vector2d first_tip = endpoint_position(arm, q2(0.6, 1.0));
  const double t_end = log.time().back();
  const Eigen::Vector2d last_tip = endpoint_position(arm, q2(0.6 + 0.1 * t_end, 1.0 - 0.2 * t_end));
  CHECK_THAT(ghosts[1]->points[1].x, WithinAbs(first_tip.x(), kFkTol));
  CHECK_THAT(ghosts[7]->points[1].y, WithinAbs(last_tip.y(), kFkTol));

  // the endpoint path is FK of every logged q; the start marker at its first point
  const auto path = std::find_if(spec.series.begin(), spec.series.end(),
                                 [](const Series& s) { return s.label == "endpoint path"; });
  REQUIRE(path != spec.series.end());
  CHECK(path->points.size() == log.frames());
  const auto start = std::find_if(spec.series.begin(), spec.series.end(),
                                  [](const Series& s) { return s.label == "start"; });
  REQUIRE(start != spec.series.end());
  CHECK(start->points == std::vector<Vec2>{{first_tip.x(), first_tip.y()}});
  // the target ring in world units
  bool ring = false;
  for (const Item& i : spec.overlay)
    if (const Ring* r = std::get_if<Ring>(&i)) ring = ring || r->radius_world == 0.02;
  CHECK(ring);

  // and the drawn plot contains the ring and every ghost
  PlotLayout L;
  const Scene scene = plot_scene(spec, ApproxTextMetrics{}, &L);
  CHECK(L.x_min <= 0.55 - 0.02);
  CHECK(L.y_max >= 1.21 + 0.02);
}

TEST_CASE("path.png zooms to the motion and clips the ghosts", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = reach_log(arm);
  const RenderInput in = reach_input(log, arm);
  SceneOptions opt;
  opt.ghosts = 4;
  const PlotSpec spec = path_plot_spec(in, opt);
  PlotLayout L;
  const Scene scene = plot_scene(spec, ApproxTextMetrics{}, &L);
  // zoomed to the motion: the base (0, 0) is outside, the box hugs path, reference and target
  // with a margin of 10 % of the motion's larger side (plus the 5 % axis padding)
  CHECK(L.x_min > 0.0);
  double x0 = 1e9, x1 = -1e9, y0 = 1e9, y1 = -1e9;
  for (const Series& s : spec.series)
    for (const Vec2& p : s.points) {
      x0 = std::min(x0, p.x);
      x1 = std::max(x1, p.x);
      y0 = std::min(y0, p.y);
      y1 = std::max(y1, p.y);
    }
  x0 = std::min(x0, 0.55 - 0.02);
  x1 = std::max(x1, 0.55 + 0.02);
  y0 = std::min(y0, 1.21 - 0.02);
  y1 = std::max(y1, 1.21 + 0.02);
  const double span = std::max(x1 - x0, y1 - y0);
  CHECK(L.x_min <= x0 - 0.1 * span);
  CHECK(L.y_min <= y0 - 0.1 * span);
  CHECK(L.x_max >= x1 + 0.1 * span);
  // the tighter axis hugs the margin (equal aspect widens only the other one)
  const bool x_tight = std::abs((L.x_max - L.x_min) - (x1 - x0 + 0.2 * span) * 1.1) < 1e-9;
  const bool y_tight = std::abs((L.y_max - L.y_min) - (y1 - y0 + 0.2 * span) * 1.1) < 1e-9;
  CHECK((x_tight || y_tight));

  // the ghosts are clipped to the axes: every drawn ghost link lies inside the data box, and
  // the ones reaching the base are cut at its edge
  int ghost_links = 0;
  for (const Item& i : scene.items)
    if (const Polyline* p = std::get_if<Polyline>(&i); p && p->space == Space::world) {
      for (const Vec2& v : p->points) {
        CHECK(v.x >= L.x_min - 1e-12);
        CHECK(v.x <= L.x_max + 1e-12);
        CHECK(v.y >= L.y_min - 1e-12);
        CHECK(v.y <= L.y_max + 1e-12);
      }
      ++ghost_links;
    }
  CHECK(ghost_links >= 4);  // at least the outer link of every pose is in view
  for (const Item& i : scene.items)
    if (const Disk* d = std::get_if<Disk>(&i); d && d->space == Space::world)
      CHECK(!(d->center == Vec2{0.0, 0.0}));  // the base joint is dropped
}

TEST_CASE("path_error.png: the deviation magnified by a power of ten when below a pixel",
          "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = reach_log(arm);
  RenderInput in = input_for(log);
  SceneOptions opt;
  // The reference is the path itself shifted by d along y: a deviation of exactly d.
  const auto shifted = [&](double d) {
    std::vector<Eigen::Vector2d> ref;
    for (std::size_t k = 0; k < log.frames(); ++k)
      ref.push_back(endpoint_position(arm, log.at(log.index("q"), k)) + Eigen::Vector2d(0, d));
    return ref;
  };
  PlotLayout L;
  in.reference = shifted(0.0);
  (void)plot_scene(path_plot_spec(in, opt), kMetrics, &L);
  const double px = L.view().scale;  // px per metre in path.png

  SECTION("no deviation: no plot") {
    CHECK(!path_error_spec(in, opt));
  }
  SECTION("a deviation of two pixels: no plot") {
    in.reference = shifted(2.0 / px);
    CHECK(!path_error_spec(in, opt));
  }
  SECTION("a deviation of 1/300 px: ×1e4, the magnified path 1e4·d off the reference") {
    const double d = 1.0 / 300.0 / px;
    in.reference = shifted(d);
    const std::optional<PlotSpec> spec = path_error_spec(in, opt);
    REQUIRE(spec);
    // 50 px / (1/300 px) = 15000 → 10^round(4.18) = 1e4
    CHECK_THAT(spec->title, Contains("×1e4"));
    CHECK_THAT(spec->subtitle, Contains("reference − actual"));
    REQUIRE(spec->series.size() == 2);
    const Series& mag = spec->series[1];
    REQUIRE(mag.points.size() == log.frames());
    for (std::size_t k = 0; k < log.frames(); k += 100) {
      CHECK_THAT(mag.points[k].x, WithinAbs(in.reference[k].x(), 1e-9));
      CHECK_THAT(mag.points[k].y, WithinAbs(in.reference[k].y() - 1e4 * d, 1e-9));
    }
  }
}
