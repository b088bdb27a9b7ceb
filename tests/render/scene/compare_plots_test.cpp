// Tests of render/scene/compare_plots.cpp: which overlays a comparison has, one colour per run,
// the legend by label, the values drawn, and the reference under the paths. No GL.

#include "render/scene/compare_plots.hpp"

#include <catch2/catch.hpp>
#include <string>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "render/scene/palette.hpp"
#include "scene_support.hpp"

using Catch::Matchers::WithinAbs;
using namespace skelarm;
using namespace skelarm::render;
using namespace skelarm::render::test;

namespace {

CompareCurve curve(const std::string& label, const StateLog& log) {
  return {.label = label, .log = &log, .arm = *log.arm, .reference = {}};
}

std::vector<std::string> files(const std::vector<RunPlot>& plots) {
  std::vector<std::string> out;
  for (const RunPlot& p : plots)
    out.push_back(p.file.string());
  return out;
}

}  // namespace

TEST_CASE("compare plots: paths, joint errors and torques of each run in its own colour",
          "[scene][compare]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog a = make_log(arm, 0.5, [](double t) { return q2(t, -t); });
  const StateLog b = make_log(arm, 0.5, [](double t) { return q2(0.5 * t, t); });
  std::vector<CompareCurve> curves = {curve("ct", a), curve("pd", b)};
  curves[0].reference = line_reference(a, arm);

  const auto plots = compare_plots(curves, 900, 560);
  REQUIRE(files(plots) == std::vector<std::string>{"plots/endpoint_path_compare.png",
                                                   "plots/joint_error_compare.png",
                                                   "plots/torque_compare.png"});
  CHECK(files(plots) ==
        std::vector<std::string>(compare_plot_files().begin(), compare_plot_files().end()));
  for (const RunPlot& p : plots) {
    CHECK(p.spec.width == 900);
    CHECK(p.spec.height == 560);
  }

  // Paths: the reference (dashed) first, then FK of each run's q in its colour.
  const PlotSpec& paths = plots[0].spec;
  CHECK(paths.equal_aspect);
  REQUIRE(paths.series.size() == 3);
  CHECK(paths.series[0].label == "reference");
  CHECK(paths.series[0].dash_px > 0);
  CHECK(paths.series[1].color == palette::cycle(0));
  CHECK(paths.series[2].color == palette::cycle(1));
  const Eigen::Vector2d end_b = endpoint_position(arm, b.at(b.index("q"), b.frames() - 1));
  CHECK_THAT(paths.series[2].points.back().x, WithinAbs(end_b.x(), kFkTol));
  CHECK_THAT(paths.series[2].points.back().y, WithinAbs(end_b.y(), kFkTol));
  REQUIRE(paths.legend);
  REQUIRE(paths.legend->size() == 3);
  CHECK((*paths.legend)[1].label == "ct");
  CHECK((*paths.legend)[2].label == "pd");

  // Joint errors: one series per run and joint, joint 2 dashed; the legend names the runs in
  // their colours and the joints in grey.
  const PlotSpec& errors = plots[1].spec;
  REQUIRE(errors.series.size() == 4);
  CHECK(errors.series[0].color == palette::cycle(0));
  CHECK(errors.series[3].color == palette::cycle(1));
  CHECK(errors.series[0].dash_px == 0);
  CHECK(errors.series[1].dash_px > 0);
  CHECK(errors.series[3].points[100].y == b.at(b.index("error"), 100)[1]);
  REQUIRE(errors.legend);
  REQUIRE(errors.legend->size() == 4);
  CHECK((*errors.legend)[0].label == "ct");
  CHECK((*errors.legend)[0].color == palette::cycle(0));
  CHECK((*errors.legend)[1].label == "pd");
  CHECK((*errors.legend)[3].label == "joint 2");
  CHECK((*errors.legend)[3].color == palette::reference);

  const PlotSpec& torque = plots[2].spec;
  REQUIRE(torque.series.size() == 4);
  CHECK(torque.series[2].points[50].y == b.at(b.index("tau"), 50)[0]);
  CHECK(torque.y_label == "torque [N·m]");

  // Curves from the log's samples at full resolution.
  CHECK(torque.series[0].points.size() == a.frames());
}

TEST_CASE("compare plots need two runs with logs", "[scene][compare]") {
  const StateLog a = make_log(default_two_link_arm(), 0.1, [](double t) { return q2(t, t); });
  CHECK_THROWS_WITH(compare_plots({curve("a", a)}, 640, 480),
                    "compare plots need two or more runs, got 1");
  CompareCurve empty = curve("b", a);
  empty.log = nullptr;
  CHECK_THROWS_WITH(compare_plots({curve("a", a), empty}, 640, 480), "compare curve b has no log");
}
