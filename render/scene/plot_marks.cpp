// Bounds, crossings and shaded windows of the run plots.

#include "render/scene/plot_marks.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "render/scene/palette.hpp"

namespace skelarm::render {

namespace {

// Legend rows of bands are drawn as a wide line sample with no points (nothing is plotted).
constexpr double kBandSamplePx = 8.0;
// A level more than this many times the curve's peak |y| is not drawn (it would flatten the
// curve): its legend row says "(off the scale)" instead.
constexpr double kFarAbove = 3.0;

// The windows where the log's 2-column f_ext is non-zero.
std::vector<TimeWindow> windows_of_f_ext(const StateLog& log) {
  std::vector<TimeWindow> out;
  const int fi = log.find("f_ext");
  if (fi < 0 || log.info(fi).width != 2) return out;
  const std::vector<double>& t = log.time();
  bool on = false;
  for (std::size_t k = 0; k < log.frames(); ++k) {
    const bool now = log.at(fi, k).norm() > 0.0;
    if (now && !on) out.push_back({.start = t[k], .stop = t[k]});
    if (now) out.back().stop = t[k];
    on = now;
  }
  return out;
}

}  // namespace

std::vector<TimeWindow> disturbance_windows(const RenderInput& input) {
  if (!input.disturbances.empty()) return input.disturbances;
  return windows_of_f_ext(*input.log);
}

void add_time_windows(const std::vector<TimeWindow>& windows, Color color, const std::string& label,
                      PlotSpec& spec) {
  if (windows.empty()) return;
  for (const TimeWindow& w : windows)
    spec.bands.push_back({.lo = w.start, .hi = w.stop, .color = color, .along_x = true});
  spec.series.push_back({.label = label, .color = color, .width_px = kBandSamplePx});
}

std::optional<double> first_crossing(std::span<const Vec2> curve, double bound) {
  for (std::size_t k = 0; k < curve.size(); ++k) {
    if (!(curve[k].y > bound)) continue;
    if (k == 0) return curve[0].x;
    const Vec2 a = curve[k - 1], b = curve[k];
    return a.x + (bound - a.y) / (b.y - a.y) * (b.x - a.x);
  }
  return std::nullopt;
}

std::vector<TimeWindow> windows_near(std::span<const Vec2> curve, double level, double tolerance) {
  std::vector<TimeWindow> out;
  bool on = false;
  for (const Vec2& p : curve) {
    const bool now = std::abs(p.y - level) < tolerance;
    if (now && !on) out.push_back({.start = p.x, .stop = p.x});
    if (now) out.back().stop = p.x;
    on = now;
  }
  return out;
}

bool metric_in(const std::string& metric, const std::string& prefix) {
  return metric.compare(0, prefix.size(), prefix) == 0;
}

std::string format_bound(double value) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%g", value);
  return buf;
}

bool far_above(double level, std::span<const Vec2> curve) {
  double peak = 0.0;
  for (const Vec2& p : curve)
    if (std::isfinite(p.y)) peak = std::max(peak, std::abs(p.y));
  return peak > 0.0 && std::abs(level) > kFarAbove * peak;
}

void add_level(const std::string& label, double level, const Series& style,
               std::span<const Vec2> curve, double t0, double t1, PlotSpec& spec) {
  Series line = style;
  line.label = label;
  if (far_above(level, curve))
    line.label += " (off the scale)";
  else
    line.points = {{t0, level}, {t1, level}};
  spec.series.push_back(std::move(line));
}

void add_bound(const PlotThreshold& threshold, const BoundStyle& style, std::span<const Vec2> curve,
               double t0, double t1, PlotSpec& spec) {
  const double b = style.scale * threshold.bound;
  const std::string label = threshold.metric + " ≤ " + format_bound(threshold.bound);
  const Series line{.color = palette::threshold, .width_px = 1.2, .dash_px = 7.0, .gap_px = 3.0};
  if (far_above(b, curve)) {
    add_level(label, b, line, curve, t0, t1, spec);
    return;
  }
  for (const double sign : {1.0, -1.0}) {
    if (sign < 0 && !style.symmetric) break;
    spec.series.push_back({.label = sign > 0 ? label : std::string(),
                           .points = {{t0, sign * b}, {t1, sign * b}},
                           .color = palette::threshold,
                           .width_px = 1.2,
                           .dash_px = 7.0,
                           .gap_px = 3.0});
  }
  if (!style.mark_cross) return;
  std::vector<Vec2> magnitude(curve.begin(), curve.end());
  for (Vec2& p : magnitude)
    p.y = std::abs(p.y);
  const std::optional<double> t = first_crossing(magnitude, b);
  if (!t) return;
  double sign = 1.0;
  for (const Vec2& p : curve)
    if (p.x >= *t) {
      sign = p.y < 0 ? -1.0 : 1.0;
      break;
    }
  char text[64];
  std::snprintf(text, sizeof text, "exceeds at t = %.3f s", *t);
  spec.notes.push_back({.at = {*t, sign * b}, .text = text, .color = palette::threshold});
}

}  // namespace skelarm::render
