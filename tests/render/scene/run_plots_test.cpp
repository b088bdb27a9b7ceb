// Tests of render/scene/run_plots.cpp: which time-series plots a run has, their labels,
// values and torque bounds. No GL.

#include "render/scene/run_plots.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "render/scene/palette.hpp"
#include "render/scene/plot_marks.hpp"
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
    CHECK(names(plots) == std::vector<std::string>{"plots/joint_error.png", "plots/torque.png",
                                                   "plots/joint_angle.png"});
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
                                                   "plots/mpc_solve_time.png",
                                                   "plots/joint_angle.png"});
    const PlotSpec& torque = plots[2].spec;
    CHECK(count_dashed(torque) == 4);
    for (const Series& s : torque.series)
      if (s.dash_px > 0) {
        CHECK(std::abs(s.points.front().y) == (s.color == palette::cycle(0) ? 1.5 : 2.5));
        CHECK(s.points.front().y == s.points.back().y);
      }
    CHECK(plots[1].spec.y_label == "endpoint error [m]");
    // |p_r − p| at frame 0 is 0 (the reference starts at the start endpoint)
    CHECK(plots[1].spec.series[2].points[0].y == 0.0);
    // reference minus actual: at the end the reference is at (0.55, 1.21)
    const std::size_t last = mpc_log.frames() - 1;
    const Eigen::Vector2d p_end = endpoint_position(arm, mpc_log.at(mpc_log.index("q"), last));
    CHECK_THAT(plots[1].spec.series[0].points[last].y, WithinAbs(0.55 - p_end.x(), 1e-12));
    CHECK_THAT(plots[1].spec.series[1].points[last].y, WithinAbs(1.21 - p_end.y(), 1e-12));
    CHECK(plots[1].spec.subtitle == "error = reference − actual");
    CHECK(plots[0].spec.subtitle == "error = reference − actual");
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
    REQUIRE(names(plots) ==
            std::vector<std::string>{"plots/joint_error.png", "plots/joint_angle.png"});
    CHECK_THAT(plots[0].spec.series[0].points[0].y, WithinAbs(0.3, 1e-15));
    CHECK_THAT(plots[0].spec.series[1].points[0].y, WithinAbs(-0.1, 1e-15));
  }
}

namespace {

// The series of `spec` labelled `label` (fails the test when there is none).
const Series& series_named(const PlotSpec& spec, const std::string& label) {
  for (const Series& s : spec.series)
    if (s.label == label) return s;
  FAIL("no series labelled " << label);
  return spec.series.front();
}

const RunPlot& plot_named(const std::vector<RunPlot>& plots, const std::string& file) {
  for (const RunPlot& p : plots)
    if (p.file == file) return p;
  FAIL("no plot " << file);
  return plots.front();
}

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

TEST_CASE("joint_angle.png: q against q_ref in degrees, limits as bands, time at a stop",
          "[scene]") {
  // Joint 2's stop at 60°; it rises at 100°/s and sits on the stop (1e-6 rad short) from 0.6 s,
  // while q_ref goes on to 100°.
  ArmModel arm(
      0.0,
      {Link{.length = 1.0, .mass = 1.0, .inertia = 0.1},
       Link{.length = 0.8, .mass = 0.8, .inertia = 0.05, .q_min = -90 * kDeg, .q_max = 60 * kDeg}});
  StateLog log;
  const int qi = log.add_channel({"q", 2, "rad", "", joint_columns(2)});
  const int ri = log.add_channel({"q_ref", 2, "rad", "", joint_columns(2)});
  for (int k = 0; k <= 1000; ++k) {
    const double t = k * 1e-3;
    log.begin_frame(t);
    log.set(qi, q2(30 * kDeg - 20 * kDeg * t, std::min(100 * kDeg * t, 60 * kDeg - 1e-6)));
    log.set(ri, q2(30 * kDeg - 20 * kDeg * t, 100 * kDeg * std::min(t, 1.0)));
  }
  log.arm = arm;
  RenderInput in = input_for(log);
  const std::vector<RunPlot> plots = run_plots(in, 640, 480);
  const RunPlot& p = plot_named(plots, "plots/joint_angle.png");
  CHECK(p.spec.y_label == "joint angle [deg]");
  const Series& q2s = series_named(p.spec, "joint 2");
  const Series& r2s = series_named(p.spec, "joint 2 q_ref");
  CHECK(q2s.dash_px == 0.0);
  CHECK(r2s.dash_px > 0.0);
  CHECK(r2s.color == q2s.color);
  CHECK(q2s.color != series_named(p.spec, "joint 1").color);
  CHECK_THAT(q2s.points[300].y, WithinAbs(30.0, 1e-9));  // degrees
  CHECK_THAT(r2s.points[1000].y, WithinAbs(100.0, 1e-9));
  // joint 2's upper limit: a line at 60° and the region above it shaded; its lower limit
  // (-90°, 90° below the motion) and joint 1's (±180°) are not drawn
  const Series& limit = series_named(p.spec, "joint 2 limit");
  CHECK_THAT(limit.points.front().y, WithinAbs(60.0, 1e-9));
  int y_bands = 0;
  for (const PlotBand& b : p.spec.bands)
    if (!b.along_x) {
      ++y_bands;
      CHECK_THAT(b.lo, WithinAbs(60.0, 1e-9));
      CHECK(b.hi == std::numeric_limits<double>::infinity());
    }
  CHECK(y_bands == 1);
  // at the stop from 0.6 s (|q − limit| < 1e-3 rad from 60° − 0.057° on) to the end
  const double t_in = (60.0 - kAtStopTolerance / kDeg) / 100.0;
  int x_bands = 0;
  for (const PlotBand& b : p.spec.bands)
    if (b.along_x) {
      ++x_bands;
      CHECK_THAT(b.lo, WithinAbs(t_in, 1.5e-3));
      CHECK_THAT(b.hi, WithinAbs(1.0, 1e-12));
    }
  CHECK(x_bands == 1);
  (void)series_named(p.spec, "joint 2 at its stop");
  // and the drawn plot shows the shading inside the axes box
  PlotLayout L;
  const Scene scene = plot_scene(p.spec, kMetrics, &L);
  CHECK(L.y_max > 60.0);
  int rects = 0;
  for (const Rect* r : items_of<Rect>(scene))
    if (r->fill == palette::limit_band) {
      ++rects;
      CHECK(r->min.y == L.box_min.y);
      CHECK_THAT(r->max.y, WithinAbs(L.to_pixel({0, 60.0}).y, 1e-9));
    }
  CHECK(rects == 1);
}

TEST_CASE("run plots: threshold bounds, tolerance and the first crossing", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  // error = 0.01·q, q1 = t: |error| grows linearly; tau = q
  const StateLog log = make_log(arm, 1.0, [](double t) { return q2(t, 0.0); });
  RenderInput in = input_for(log);
  in.reference = line_reference(log, arm);
  in.targets.push_back({Eigen::Vector2d(0.55, 1.21), 0.02, "", colors::purple});
  in.thresholds = {{.metric = "joint_error.max_norm", .bound = 0.004},
                   {.metric = "endpoint_error.rms_norm", .bound = 0.3},
                   {.metric = "torque.peak_abs", .bound = 0.75},
                   {.metric = "endpoint.final_error", .bound = 0.01}};
  const std::vector<RunPlot> plots = run_plots(in, 640, 480);

  // joint error: the norm |q_ref − q| = 0.01·t appears, with its bound at 0.004 and the
  // crossing at t = 0.4 s marked
  const PlotSpec& je = plot_named(plots, "plots/joint_error.png").spec;
  const Series& norm = series_named(je, "|q_ref − q|");
  CHECK_THAT(norm.points[250].y, WithinAbs(0.01 * log.time()[250], 1e-15));
  const Series& bound = series_named(je, "joint_error.max_norm ≤ 0.004");
  CHECK(bound.points.front().y == 0.004);
  CHECK(bound.points.back().y == 0.004);
  CHECK(bound.color == palette::threshold);
  REQUIRE(je.notes.size() == 1);
  CHECK_THAT(je.notes[0].at.x, WithinAbs(0.4, 1e-9));
  CHECK(je.notes[0].at.y == 0.004);
  CHECK(je.notes[0].text == "exceeds at t = 0.400 s");

  // endpoint error: the rms bound drawn, not marked (only max metrics cross); the target's
  // tolerance as a line; endpoint.final_error is no curve here
  const PlotSpec& ee = plot_named(plots, "plots/endpoint_error.png").spec;
  CHECK(series_named(ee, "endpoint_error.rms_norm ≤ 0.3").points.front().y == 0.3);
  CHECK(series_named(ee, "target tolerance 0.02 m").points.front().y == 0.02);
  CHECK(ee.notes.empty());
  for (const Series& s : ee.series)
    CHECK_THAT(s.label, !Contains("final_error"));

  // torque: ±0.75 from the threshold alone (no tau_max), crossing at t = 0.75 s
  const PlotSpec& tq = plot_named(plots, "plots/torque.png").spec;
  int at_bound = 0;
  for (const Series& s : tq.series)
    if (s.color == palette::threshold && std::abs(s.points.front().y) == 0.75) ++at_bound;
  CHECK(at_bound == 2);
  REQUIRE(tq.notes.size() == 1);
  CHECK_THAT(tq.notes[0].at.x, WithinAbs(0.75, 1e-9));

  // the marker and its label are drawn, the label inside the axes box
  PlotLayout L;
  const Scene scene = plot_scene(je, kMetrics, &L);
  const Vec2 at = L.to_pixel({0.4, 0.004});
  bool disk = false, label = false;
  for (const Disk* d : items_of<Disk>(scene))
    disk = disk || (std::hypot(d->center.x - at.x, d->center.y - at.y) < 1e-9 &&
                    d->color == palette::threshold);
  for (const Text* t : items_of<Text>(scene))
    if (t->text == "exceeds at t = 0.400 s") {
      label = true;
      CHECK(t->anchor.x > L.box_min.x);
      CHECK(t->anchor.x < L.box_max.x);
    }
  CHECK(disk);
  CHECK(label);

  SECTION("a curve below its bound gets no mark") {
    in.thresholds = {{.metric = "joint_error.max_norm", .bound = 1.0}};
    const std::vector<RunPlot> below = run_plots(in, 640, 480);
    const PlotSpec& low = plot_named(below, "plots/joint_error.png").spec;
    CHECK(low.notes.empty());
    // 1.0 is 100× the curve's peak (0.01): a legend row only, the axes stay on the data
    CHECK(series_named(low, "joint_error.max_norm ≤ 1 (off the scale)").points.empty());
    CHECK(plot_layout(low, kMetrics).y_max < 0.05);
  }
  SECTION("a bound within 3× the curve's peak is drawn") {
    in.thresholds = {{.metric = "joint_error.max_norm", .bound = 0.029}};
    const std::vector<RunPlot> near = run_plots(in, 640, 480);
    const PlotSpec& spec = plot_named(near, "plots/joint_error.png").spec;
    CHECK(series_named(spec, "joint_error.max_norm ≤ 0.029").points.size() == 2);
  }
}

TEST_CASE("run plots: disturbance windows on every time plot and f_ext.png", "[scene]") {
  const ArmModel arm = default_two_link_arm();
  // f_ext (3, −4) N from 0.2 s to 0.5 s
  const StateLog log = make_log(
      arm, 1.0, [](double t) { return q2(t, -t); },
      [](double t) {
        return t >= 0.2 - 1e-9 && t < 0.5 - 1e-9 ? Eigen::Vector2d(3, -4) : Eigen::Vector2d(0, 0);
      });
  RenderInput in = input_for(log);
  in.reference = line_reference(log, arm);

  const auto check_windows = [](const std::vector<RunPlot>& plots, double lo, double hi) {
    for (const RunPlot& p : plots) {
      INFO(p.file.string());
      REQUIRE(!p.spec.bands.empty());
      const PlotBand& b = p.spec.bands.back();
      CHECK(b.along_x);
      CHECK(b.color == palette::disturbance);
      CHECK_THAT(b.lo, WithinAbs(lo, 1e-9));
      CHECK_THAT(b.hi, WithinAbs(hi, 1e-9));
      (void)series_named(p.spec, "disturbance");
    }
  };
  SECTION("from the log's f_ext when the scenario's windows are not given") {
    const auto plots = run_plots(in, 640, 480);
    const RunPlot& f = plot_named(plots, "plots/f_ext.png");
    CHECK(f.spec.y_label == "force [N]");
    CHECK_THAT(series_named(f.spec, "|f_ext|").points[150].y, WithinAbs(5.0, 1e-12));
    CHECK(series_named(f.spec, "x component").points[150].y == 3.0);
    CHECK(series_named(f.spec, "y component").points[50].y == 0.0);
    // the first and last samples with the force on: 0.2 s and 0.498 s
    check_windows(plots, log.time()[100], log.time()[249]);
  }
  SECTION("the scenario's windows when given") {
    in.disturbances = {{.start = 0.2, .stop = 0.5}};
    check_windows(run_plots(in, 640, 480), 0.2, 0.5);
  }
}

TEST_CASE("plot marks: first crossing and windows near a level", "[scene]") {
  const std::vector<Vec2> c{{0, 0}, {1, 1}, {2, 3}, {3, 1}};
  CHECK(first_crossing(c, 2.0) == 1.5);
  CHECK(first_crossing(c, -1.0) == 0.0);
  CHECK(!first_crossing(c, 3.0));  // reaching the bound is not exceeding it
  const std::vector<TimeWindow> w = windows_near(c, 1.0, 0.5);
  REQUIRE(w.size() == 2);
  CHECK((w[0].start == 1 && w[0].stop == 1 && w[1].start == 3 && w[1].stop == 3));
}
