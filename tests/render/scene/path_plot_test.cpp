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

TEST_CASE("path.png: equal aspect, metres, ghosts, markers and legend", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log =
      make_log(arm, 2.0, [](double t) { return q2(0.6 + 0.1 * t, 1.0 - 0.2 * t); });
  RenderInput in = input_for(log);
  in.reference = line_reference(log, arm);
  in.targets.push_back({Eigen::Vector2d(0.55, 1.21), 0.02, "", colors::purple});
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
  CHECK(L.x_min <= 0.0);  // the base
}
