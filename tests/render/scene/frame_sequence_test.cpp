// Tests of render/scene/frame_sequence.cpp: frame times, interpolation, the trail, one-frame
// logs and bad input. No GL.

#include "render/scene/frame_sequence.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdio>
#include <functional>
#include <numbers>
#include <string>
#include <vector>

#include "engine/control/reference_shaping.hpp"
#include "engine/model/kinematics.hpp"
#include "engine/sim/simulate.hpp"
#include "engine/sim/state_log.hpp"
#include "render/scene/palette.hpp"
#include "render/scene/path_plot.hpp"
#include "render/scene/run_plots.hpp"
#include "scene_support.hpp"

using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using namespace skelarm;
using namespace skelarm::render;
using namespace skelarm::render::test;

TEST_CASE("frame_times: every log frame at the log rate, t0 + j/fps below it", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = make_log(arm, 2.0, [](double) { return q2(0, 0); });
  REQUIRE(log.frames() == 1001);
  const std::vector<double> all = frame_times(log.time(), 500.0);
  CHECK(all == log.time());
  CHECK(frame_times(log.time(), 1000.0) == log.time());
  const std::vector<double> t30 = frame_times(log.time(), 30.0);
  REQUIRE(t30.size() == 61);
  CHECK(t30.front() == 0.0);
  CHECK_THAT(t30[30], WithinAbs(1.0, 1e-15));
  CHECK_THAT(t30.back(), WithinAbs(2.0, 1e-15));
  CHECK(frame_times({0.5}, 30.0) == std::vector<double>{0.5});
  CHECK_THROWS_WITH(frame_times(log.time(), 0.0), "fps must be a positive number, got 0");
}

TEST_CASE("the state between two log frames is interpolated linearly", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = make_log(arm, 0.1, [](double t) { return q2(t * t, -3 * t); });
  const int qi = log.index("q");
  const std::vector<double>& t = log.time();
  const double mid = 0.25 * t[10] + 0.75 * t[11];
  const TimeCursor c = locate(t, mid, 3);
  CHECK(c.k == 10);
  CHECK_THAT(c.a, WithinAbs(0.75, 1e-9));
  Eigen::VectorXd q(2);
  interpolate_row(log, qi, c, q);
  const Eigen::VectorXd want = 0.25 * log.at(qi, 10) + 0.75 * log.at(qi, 11);
  CHECK_THAT(q[0], WithinAbs(want[0], 1e-15));
  CHECK_THAT(q[1], WithinAbs(want[1], 1e-15));
  // held outside the log
  interpolate_row(log, qi, locate(t, 5.0), q);
  CHECK(q == Eigen::VectorXd(log.at(qi, log.frames() - 1)));
  interpolate_row(log, qi, locate(t, -1.0), q);
  CHECK(q == Eigen::VectorXd(log.at(qi, 0)));
}

TEST_CASE("Trail thins points closer than min_px and keeps the newest", "[scene]") {
  View v;
  v.scale = 100.0;  // 1 cm = 1 px
  Trail t(v, 0.5);
  t.add({0.0, 0.0});
  t.add({0.001, 0.0});  // 0.1 px
  t.add({0.002, 0.0});
  CHECK(t.points().size() == 2);
  CHECK(t.points().back() == Vec2{0.002, 0.0});
  t.add({0.1, 0.0});  // replaces the too-close (0.002, 0)
  t.add({0.2, 0.0});
  CHECK(t.points().size() == 3);
  CHECK(std::vector<Vec2>(t.points().begin(), t.points().end()) ==
        std::vector<Vec2>{{0.0, 0.0}, {0.1, 0.0}, {0.2, 0.0}});
}

TEST_CASE("a one-frame log still gives a frame, a path plot and plots", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = make_log(arm, 0.0, [](double) { return q2(0.3, 0.3); });
  REQUIRE(log.frames() == 1);
  RenderInput in = input_for(log);
  SceneOptions opt;
  FrameSequence seq(in, opt, kMetrics);
  REQUIRE(seq.times().size() == 1);
  Scene scene;
  seq.build(0, scene);
  CHECK_FALSE(scene.items.empty());
  const Scene path = plot_scene(path_plot_spec(in, opt), kMetrics);
  CHECK_FALSE(path.items.empty());
  for (const RunPlot& p : run_plots(in, 320, 240))
    CHECK_FALSE(plot_scene(p.spec, kMetrics).items.empty());
}

TEST_CASE("bad render input is rejected with a message", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = make_log(arm, 0.1, [](double) { return q2(0.3, 0.3); });
  RenderInput in = input_for(log);
  in.reference.resize(3);
  CHECK_THROWS_WITH(FrameSequence(in, SceneOptions{}, kMetrics),
                    "the reference has 3 points but the log has 51 frames");
  const ArmModel three(0.0, {Link{}, Link{}, Link{}});
  RenderInput wrong = input_for(log);
  wrong.arm = three;
  CHECK_THROWS_WITH(FrameSequence(wrong, SceneOptions{}, kMetrics),
                    "the log's q has 2 columns but the arm has 3 joints");
}

TEST_CASE("planned_frame_count is the size of frame_times, without making the list",
          "[scene][frames]") {
  std::vector<double> steps(1001);
  for (std::size_t k = 0; k < steps.size(); ++k)
    steps[k] = 0.002 * static_cast<double>(k);
  for (double fps : {1.0, 30.0, 499.0, 500.0, 1e6}) {
    INFO("fps " << fps);
    CHECK(planned_frame_count(steps, fps) == static_cast<double>(frame_times(steps, fps).size()));
  }
  CHECK(planned_frame_count({0.0}, 30.0) == 1.0);
  CHECK(planned_frame_count({}, 30.0) == 0.0);
  // A log with a huge last time plans billions of frames; counted, not listed.
  CHECK(planned_frame_count({0.0, 0.01, 0.02, 1e8}, 30.0) == 3e9 + 1.0);
  CHECK_THROWS_WITH(planned_frame_count(steps, std::nan("")), Contains("fps must be a positive"));
}

namespace {

/// The disks of `scene` in the spring equilibrium's colour.
std::vector<Disk> equilibrium_disks(const Scene& scene) {
  std::vector<Disk> out;
  for (const Item& item : scene.items)
    if (const auto* d = std::get_if<Disk>(&item); d && d->color == palette::equilibrium)
      out.push_back(*d);
  return out;
}

}  // namespace

TEST_CASE("frames of an endpoint-controlled run mark the moving spring equilibrium", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const Eigen::Vector2d target(0.55, 1.21);
  OnlineShaping shaper(arm, target, OnlineShapingSettings{},
                       ReachingTiming{.dt = kDt, .steps = 250});
  ControlledOptions o;
  o.duration = 0.5;
  o.dt = kDt;
  const ControlledRun run =
      simulate_controlled(arm, RobotState{q2(0.6, 1.0), Eigen::VectorXd::Zero(2)}, shaper, o);
  RenderInput in = input_for(run.log);
  in.targets = {TargetMark{.pos = target, .tolerance = 0.02}};
  FrameSequence seq(in, SceneOptions{}, kMetrics);
  const int eq = run.log.index("equilibrium");
  // Frame j at a log frame's time: the marker is at that frame's equilibrium, and it moves.
  std::vector<Eigen::Vector2d> seen;
  for (std::size_t j : {std::size_t{0}, seq.times().size() / 2, seq.times().size() - 1}) {
    Scene scene;
    seq.build(j, scene);
    const std::vector<Disk> disks = equilibrium_disks(scene);
    REQUIRE(disks.size() == 1);
    // The log's equilibrium, linearly interpolated at the frame's time.
    const double t = seq.times()[j];
    const std::vector<double>& lt = run.log.time();
    const std::size_t k = std::min<std::size_t>(
        static_cast<std::size_t>(std::upper_bound(lt.begin(), lt.end(), t) - lt.begin()) - 1,
        lt.size() - 2);
    const double a = (t - lt[k]) / (lt[k + 1] - lt[k]);
    const Eigen::Vector2d expected = (1 - a) * run.log.at(eq, k) + a * run.log.at(eq, k + 1);
    CHECK_THAT(disks[0].center.x, WithinAbs(expected.x(), 1e-9));
    CHECK_THAT(disks[0].center.y, WithinAbs(expected.y(), 1e-9));
    CHECK((expected - target).norm() > 1e-6);  // distinct from the target's own marks
    seen.push_back(expected);
  }
  CHECK((seen.front() - seen.back()).norm() > 0.01);
}

TEST_CASE("frames of a run without an equilibrium channel have no equilibrium marker", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  const StateLog log = make_log(arm, 0.2, [](double t) { return q2(t, 0.5); });
  RenderInput in = input_for(log);
  in.targets = {TargetMark{.pos = Eigen::Vector2d(0.55, 1.21), .tolerance = 0.02}};
  FrameSequence seq(in, SceneOptions{}, kMetrics);
  for (std::size_t j = 0; j < seq.times().size(); ++j) {
    Scene scene;
    seq.build(j, scene);
    CHECK(equilibrium_disks(scene).empty());
  }
}
