#include "render/scene/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <optional>
#include <stdexcept>

#include "engine/model/kinematics.hpp"
#include "render/scene/palette.hpp"
#include "render/scene/path_plot.hpp"
#include "render/scene/plot_marks.hpp"

namespace skelarm::render {

namespace {

std::string title(const std::string& what, const RenderInput& in) {
  if (in.scenario_name.empty() && in.controller.empty()) return what;
  std::string t = what + " — " + in.scenario_name;
  if (!in.controller.empty())
    t += in.scenario_name.empty() ? in.controller : " (" + in.controller + ")";
  return t;
}

PlotSpec time_plot(const RenderInput& in, int width, int height, const std::string& what,
                   const std::string& y_label) {
  PlotSpec s;
  s.width = width;
  s.height = height;
  s.title = title(what, in);
  s.x_label = "time [s]";
  s.y_label = y_label;
  return s;
}

// The sign convention of every error plot, stated once in its subtitle.
constexpr const char* kErrorConvention = "error = reference − actual";

// Ends of the log's time span (0, 0 when empty).
std::pair<double, double> time_span(const StateLog& log) {
  if (log.time().empty()) return {0.0, 0.0};
  return {log.time().front(), log.time().back()};
}

// Each of the run's thresholds on a metric under `prefix`, drawn on `spec` against `curve`
// (the plotted norm); the crossing of its max-type metric (`max_metric`) is marked.
void add_thresholds(const RenderInput& in, const std::string& prefix, const std::string& max_metric,
                    BoundStyle style, std::span<const Vec2> curve, PlotSpec& spec) {
  const auto [t0, t1] = time_span(*in.log);
  for (const PlotThreshold& th : in.thresholds) {
    if (!metric_in(th.metric, prefix)) continue;
    style.mark_cross = th.metric == max_metric;
    add_bound(th, style, curve, t0, t1, spec);
  }
}

// Whether any of the run's thresholds is on a metric under `prefix`.
bool has_threshold(const RenderInput& in, const std::string& prefix) {
  for (const PlotThreshold& th : in.thresholds)
    if (metric_in(th.metric, prefix)) return true;
  return false;
}

std::string joint_name(int i) {
  return "joint " + std::to_string(i + 1);
}

// One value per frame: series.points = (t_k, value(k)).
template <class Value>
void sample_frames(const std::vector<double>& t, Series& series, Value value) {
  series.points.reserve(t.size());
  for (std::size_t k = 0; k < t.size(); ++k)
    series.points.push_back({t[k], value(k)});
}

// Whether the log has channel `index` with one column per joint.
bool per_joint(const StateLog& log, int index, int dof) {
  return index >= 0 && std::max(log.info(index).width, 1) == dof;
}

// Joint tracking error per joint (rad): the `error` channel, else q_ref − q; none without
// either.
std::optional<RunPlot> joint_error_plot(const RenderInput& in, int width, int height) {
  const StateLog& log = *in.log;
  const int n = in.arm.dof();
  const int qi = log.index("q"), ei = log.find("error"), ri = log.find("q_ref");
  const bool have_error = per_joint(log, ei, n);
  if (!have_error && !per_joint(log, ri, n)) return std::nullopt;
  RunPlot p{.file = "plots/joint_error.png",
            .spec = time_plot(in, width, height, "Joint tracking error", "joint error [rad]")};
  p.spec.subtitle = kErrorConvention;
  const auto error_at = [&](std::size_t k) -> Eigen::VectorXd {
    return have_error ? Eigen::VectorXd(log.at(ei, k))
                      : Eigen::VectorXd(log.at(ri, k) - log.at(qi, k));
  };
  for (int j = 0; j < n; ++j) {
    Series s{.label = joint_name(j), .color = palette::cycle(j), .width_px = 1.5};
    sample_frames(log.time(), s, [&](std::size_t k) {
      return have_error ? log.at(ei, k)[j] : log.at(ri, k)[j] - log.at(qi, k)[j];
    });
    p.spec.series.push_back(std::move(s));
  }
  // The norm the joint_error.* metrics bound, drawn only when a threshold names one.
  if (has_threshold(in, "joint_error.")) {
    Series norm{.label = "|q_ref − q|", .color = colors::black, .width_px = 1.8};
    sample_frames(log.time(), norm, [&](std::size_t k) { return error_at(k).norm(); });
    add_thresholds(in, "joint_error.", "joint_error.max_norm", {}, norm.points, p.spec);
    p.spec.series.push_back(std::move(norm));
  }
  return p;
}

// The target tolerance as a dotted line on the endpoint error plot (every distinct one; only a
// legend row when far above the error curve).
void add_tolerance(const RenderInput& in, std::span<const Vec2> norm, PlotSpec& spec) {
  const auto [t0, t1] = time_span(*in.log);
  std::vector<double> drawn;
  for (const TargetMark& m : in.targets) {
    if (std::find(drawn.begin(), drawn.end(), m.tolerance) != drawn.end()) continue;
    drawn.push_back(m.tolerance);
    add_level("target tolerance " + format_bound(m.tolerance) + " m", m.tolerance,
              {.color = m.color, .width_px = 1.2, .dash_px = 2.0, .gap_px = 3.0}, norm, t0, t1,
              spec);
  }
}

// Endpoint tracking error p_r(t) − p (m): its x and y components and its norm; none without a
// reference of one point per frame.
std::optional<RunPlot> endpoint_error_plot(const RenderInput& in, int width, int height) {
  const StateLog& log = *in.log;
  if (in.reference.empty() || in.reference.size() != log.frames()) return std::nullopt;
  RunPlot p{.file = "plots/endpoint_error.png",
            .spec = time_plot(in, width, height, "Endpoint tracking error", "endpoint error [m]")};
  p.spec.subtitle = kErrorConvention;
  Series norm{.label = "|p_r − p|", .color = colors::black, .width_px = 1.8};
  Series ex{.label = "x component", .color = palette::cycle(0), .width_px = 1.2};
  Series ey{.label = "y component", .color = palette::cycle(1), .width_px = 1.2};
  for (Series* s : {&norm, &ex, &ey})
    s->points.reserve(log.frames());
  const std::vector<double>& t = log.time();
  const int qi = log.index("q");
  Kinematics kin(in.arm);
  for (std::size_t k = 0; k < log.frames(); ++k) {
    forward_kinematics(in.arm, kin, log.at(qi, k));
    const Eigen::Vector2d e = in.reference[k] - kin.endpoint();
    norm.points.push_back({t[k], e.norm()});
    ex.points.push_back({t[k], e.x()});
    ey.points.push_back({t[k], e.y()});
  }
  p.spec.series = {std::move(ex), std::move(ey), std::move(norm)};
  const std::vector<Vec2> norm_points = p.spec.series.back().points;
  add_thresholds(in, "endpoint_error.", "endpoint_error.max_norm", {}, norm_points, p.spec);
  add_tolerance(in, norm_points, p.spec);
  return p;
}

// Dashed ±tau_max lines over the whole time span, one pair per joint with a finite bound (the
// upper one labelled).
void add_torque_bounds(const RenderInput& in, std::vector<Series>& series) {
  const std::vector<double>& t = in.log->time();
  if (in.tau_max.empty() || t.empty()) return;
  for (int j = 0; j < in.arm.dof(); ++j) {
    const double b = in.tau_max.size() == 1 ? in.tau_max[0] : in.tau_max[j];
    if (!std::isfinite(b)) continue;
    for (const double sign : {1.0, -1.0})
      series.push_back({.label = sign > 0 ? joint_name(j) + " bound" : std::string(),
                        .points = {{t.front(), sign * b}, {t.back(), sign * b}},
                        .color = palette::cycle(j),
                        .width_px = 1.0,
                        .dash_px = 6.0,
                        .gap_px = 4.0});
  }
}

// Joint torques (N·m) with the controller's bounds; none without a per-joint `tau` channel.
std::optional<RunPlot> torque_plot(const RenderInput& in, int width, int height) {
  const StateLog& log = *in.log;
  const int n = in.arm.dof();
  const int ti = log.find("tau");
  if (!per_joint(log, ti, n)) return std::nullopt;
  if (!in.tau_max.empty() && in.tau_max.size() != 1 &&
      in.tau_max.size() != static_cast<std::size_t>(n))
    throw std::invalid_argument("tau_max has " + std::to_string(in.tau_max.size()) +
                                " values but the arm has " + std::to_string(n) + " joints");
  RunPlot p{.file = "plots/torque.png",
            .spec = time_plot(in, width, height, "Joint torque", "torque [N·m]")};
  for (int j = 0; j < n; ++j) {
    Series s{.label = joint_name(j), .color = palette::cycle(j), .width_px = 1.5};
    sample_frames(log.time(), s, [&](std::size_t k) { return log.at(ti, k)[j]; });
    p.spec.series.push_back(std::move(s));
  }
  add_torque_bounds(in, p.spec.series);
  if (has_threshold(in, "torque.")) {
    // The torque of largest magnitude at each sample (signed): what torque.peak_abs bounds.
    std::vector<Vec2> peak;
    peak.reserve(log.frames());
    for (std::size_t k = 0; k < log.frames(); ++k) {
      const auto tau = log.at(ti, k);
      Eigen::Index j = 0;
      tau.cwiseAbs().maxCoeff(&j);
      peak.push_back({log.time()[k], tau[j]});
    }
    const auto [t0, t1] = time_span(log);
    for (const PlotThreshold& th : in.thresholds)
      if (th.metric == "torque.peak_abs" || th.metric == "torque.rms")
        add_bound(th, {.symmetric = true, .mark_cross = th.metric == "torque.peak_abs"}, peak, t0,
                  t1, p.spec);
  }
  return p;
}

// Degrees per radian: the joint-angle plot reads in degrees like the scenario files.
constexpr double kDegPerRad = 180.0 / std::numbers::pi;
// A joint limit is drawn when it lies within this many degrees of the joint's plotted values
// (a stop far from the motion would only squash the curves).
constexpr double kLimitNearDeg = 20.0;

// Joint j's limits near its curves: the region beyond each shaded, a thin line at it, and the
// times the joint sits at it (|q − limit| < kAtStopTolerance) shaded in the joint's colour.
void add_joint_limits(const RenderInput& in, int j, const std::vector<Series>& curves,
                      PlotSpec& spec) {
  double lo = std::numeric_limits<double>::infinity(), hi = -lo;
  for (const Series& c : curves)
    for (const Vec2& p : c.points) {
      lo = std::min(lo, p.y);
      hi = std::max(hi, p.y);
    }
  const auto [t0, t1] = time_span(*in.log);
  const double inf = std::numeric_limits<double>::infinity();
  bool labelled = false;
  for (const double limit_rad : {in.arm.q_min()[j], in.arm.q_max()[j]}) {
    const double limit = kDegPerRad * limit_rad;
    if (!std::isfinite(limit) || limit < lo - kLimitNearDeg || limit > hi + kLimitNearDeg) continue;
    const bool upper = limit_rad == in.arm.q_max()[j];
    spec.bands.push_back({.lo = upper ? limit : -inf,
                          .hi = upper ? inf : limit,
                          .color = palette::limit_band,
                          .along_x = false});
    spec.series.push_back({.label = labelled ? std::string() : joint_name(j) + " limit",
                           .points = {{t0, limit}, {t1, limit}},
                           .color = mix(palette::cycle(j), colors::black, 0.3),
                           .width_px = 1.0});
    labelled = true;
    const std::vector<TimeWindow> at_stop =
        windows_near(curves.front().points, limit, kDegPerRad * kAtStopTolerance);
    add_time_windows(at_stop, mix(palette::cycle(j), colors::white, 0.75),
                     joint_name(j) + " at its stop", spec);
  }
}

// Joint angles q (solid) against q_ref (dashed) per joint (degrees), with the joint limits near
// the motion and the time at a stop; every run has one (q is required).
std::optional<RunPlot> joint_angle_plot(const RenderInput& in, int width, int height) {
  const StateLog& log = *in.log;
  const int n = in.arm.dof();
  const int qi = log.index("q"), ri = log.find("q_ref");
  const bool have_ref = per_joint(log, ri, n);
  RunPlot p{.file = "plots/joint_angle.png",
            .spec = time_plot(in, width, height, "Joint angles", "joint angle [deg]")};
  p.spec.subtitle = have_ref ? "solid: q, dashed: q_ref" : "q";
  std::vector<Series> limits_and_curves;
  for (int j = 0; j < n; ++j) {
    std::vector<Series> curves;
    curves.push_back({.label = joint_name(j), .color = palette::cycle(j), .width_px = 1.5});
    sample_frames(log.time(), curves.back(),
                  [&](std::size_t k) { return kDegPerRad * log.at(qi, k)[j]; });
    if (have_ref) {
      curves.push_back({.label = joint_name(j) + " q_ref",
                        .color = palette::cycle(j),
                        .width_px = 1.2,
                        .dash_px = 6.0,
                        .gap_px = 4.0});
      sample_frames(log.time(), curves.back(),
                    [&](std::size_t k) { return kDegPerRad * log.at(ri, k)[j]; });
    }
    add_joint_limits(in, j, curves, p.spec);
    for (Series& c : curves)
      limits_and_curves.push_back(std::move(c));
  }
  for (Series& c : limits_and_curves)
    p.spec.series.push_back(std::move(c));
  return p;
}

// The external force f_ext (N): x, y and its norm; none without a 2-column f_ext channel.
std::optional<RunPlot> f_ext_plot(const RenderInput& in, int width, int height) {
  const StateLog& log = *in.log;
  const int fi = log.find("f_ext");
  if (fi < 0 || log.info(fi).width != 2) return std::nullopt;
  RunPlot p{.file = "plots/f_ext.png",
            .spec = time_plot(in, width, height, "External force at the endpoint", "force [N]")};
  Series fx{.label = "x component", .color = palette::cycle(0), .width_px = 1.2};
  Series fy{.label = "y component", .color = palette::cycle(1), .width_px = 1.2};
  Series norm{.label = "|f_ext|", .color = colors::black, .width_px = 1.8};
  sample_frames(log.time(), fx, [&](std::size_t k) { return log.at(fi, k)[0]; });
  sample_frames(log.time(), fy, [&](std::size_t k) { return log.at(fi, k)[1]; });
  sample_frames(log.time(), norm, [&](std::size_t k) { return log.at(fi, k).norm(); });
  p.spec.series = {std::move(fx), std::move(fy), std::move(norm)};
  return p;
}

// MPC solve time per control step (ms); none without the `mpc_solve_time` channel.
std::optional<RunPlot> mpc_solve_time_plot(const RenderInput& in, int width, int height) {
  const StateLog& log = *in.log;
  const int mi = log.find("mpc_solve_time");
  if (mi < 0) return std::nullopt;
  const double to_ms = log.info(mi).unit == "ms" ? 1.0 : 1e3;
  RunPlot p{.file = "plots/mpc_solve_time.png",
            .spec = time_plot(in, width, height, "MPC solve time", "solve time [ms]")};
  Series s{.label = "solve time", .color = palette::cycle(0), .width_px = 1.2};
  sample_frames(log.time(), s, [&](std::size_t k) { return to_ms * log.at(mi, k)[0]; });
  p.spec.series.push_back(std::move(s));
  const std::vector<Vec2> curve = p.spec.series.back().points;
  add_thresholds(in, "mpc.solve_time_", "mpc.solve_time_max", {.scale = 1e3}, curve, p.spec);
  return p;
}

}  // namespace

const std::vector<std::filesystem::path>& run_plot_files() {
  static const std::vector<std::filesystem::path> files{
      "plots/joint_error.png",    "plots/endpoint_error.png", "plots/torque.png",
      "plots/mpc_solve_time.png", "plots/joint_angle.png",    "plots/f_ext.png",
      "plots/path_error.png"};
  return files;
}

std::vector<RunPlot> run_plots(const RenderInput& in, int width, int height) {
  if (in.log == nullptr) throw std::invalid_argument("render input has no log");
  std::vector<RunPlot> plots;
  for (const auto plot : {joint_error_plot, endpoint_error_plot, torque_plot, mpc_solve_time_plot,
                          joint_angle_plot, f_ext_plot})
    if (std::optional<RunPlot> p = plot(in, width, height)) {
      add_time_windows(disturbance_windows(in), palette::disturbance, "disturbance", p->spec);
      plots.push_back(std::move(*p));
    }
  if (std::optional<PlotSpec> spec = path_error_spec(in, {.width = width, .height = height}))
    plots.push_back({.file = "plots/path_error.png", .spec = std::move(*spec)});
  return plots;
}

}  // namespace skelarm::render
