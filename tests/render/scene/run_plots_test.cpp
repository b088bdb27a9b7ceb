// Tests of render/scene/run_plots.cpp: which time-series plots a run has, their labels,
// values and torque bounds. No GL.

#include "render/scene/run_plots.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "render/scene/palette.hpp"
#include "scene_support.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using namespace skelarm;
using namespace skelarm::render;
using namespace skelarm::render::test;

TEST_CASE("run plots: joint error, endpoint error, torque bounds, MPC time", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const auto names = [](const std::vector<RunPlot>& plots) {
    std::vector<std::string> out;
    for (const RunPlot& p : plots)
      out.push_back(p.file.string());
    return out;
  };
  const auto count_dashed = [](const PlotSpec& s) {
    int n = 0;
    for (const Series& x : s.series)
      n += x.dash_px > 0;
    return n;
  };
  const StateLog log = make_log(arm, 1.0, [](double t) { return q2(t, -t); });
  RenderInput in = input_for(log);

  SECTION("without reference, bounds or MPC") {
    const auto plots = run_plots(in, 640, 480);
    CHECK(names(plots) == std::vector<std::string>{"plots/joint_error.png", "plots/torque.png"});
    CHECK(count_dashed(plots[1].spec) == 0);
    CHECK(plots[0].spec.y_label == "joint error [rad]");
    CHECK(plots[0].spec.x_label == "time [s]");
    CHECK(plots[1].spec.y_label == "torque [N·m]");
    // joint error values from the error channel
    REQUIRE(plots[0].spec.series.size() == 2);
    CHECK(plots[0].spec.series[1].points[500].y == log.at(log.index("error"), 500)[1]);
    CHECK_THAT(plots[0].spec.title, Contains("reach") && Contains("computed_torque"));
  }
  SECTION("with reference, tau_max and MPC") {
    const StateLog mpc_log = make_log(
        arm, 1.0, [](double t) { return q2(t, -t); }, nullptr, true);
    in.log = &mpc_log;
    in.reference = line_reference(mpc_log, arm);
    in.tau_max = {1.5, 2.5};
    const auto plots = run_plots(in, 640, 480);
    CHECK(names(plots) == std::vector<std::string>{"plots/joint_error.png",
                                                   "plots/endpoint_error.png", "plots/torque.png",
                                                   "plots/mpc_solve_time.png"});
    const PlotSpec& torque = plots[2].spec;
    CHECK(count_dashed(torque) == 4);
    for (const Series& s : torque.series)
      if (s.dash_px > 0) {
        CHECK(std::abs(s.points.front().y) == (s.color == palette::cycle(0) ? 1.5 : 2.5));
        CHECK(s.points.front().y == s.points.back().y);
      }
    CHECK(plots[1].spec.y_label == "endpoint error [m]");
    // |p − p_r| at frame 0 is 0 (the reference starts at the start endpoint)
    CHECK(plots[1].spec.series[2].points[0].y == 0.0);
    CHECK(plots[3].spec.y_label == "solve time [ms]");
    CHECK_THAT(plots[3].spec.series[0].points[0].y, WithinAbs(1.0, 1e-12));  // 1e-3 s = 1 ms
  }
  SECTION("tau_max of the wrong size") {
    in.tau_max = {1.0, 2.0, 3.0};
    CHECK_THROWS_WITH(run_plots(in, 640, 480), "tau_max has 3 values but the arm has 2 joints");
  }
  SECTION("q_ref − q when there is no error channel") {
    StateLog l2;
    const int qi = l2.add_channel({"q", 2, "rad", "", joint_columns(2)});
    const int ri = l2.add_channel({"q_ref", 2, "rad", "", joint_columns(2)});
    l2.begin_frame(0.0);
    l2.set(qi, q2(0.1, 0.2));
    l2.set(ri, q2(0.4, 0.1));
    l2.begin_frame(0.1);
    l2.set(qi, q2(0.1, 0.2));
    l2.set(ri, q2(0.4, 0.1));
    in.log = &l2;
    const auto plots = run_plots(in, 640, 480);
    REQUIRE(names(plots) == std::vector<std::string>{"plots/joint_error.png"});
    CHECK_THAT(plots[0].spec.series[0].points[0].y, WithinAbs(0.3, 1e-15));
    CHECK_THAT(plots[0].spec.series[1].points[0].y, WithinAbs(-0.1, 1e-15));
  }
}
