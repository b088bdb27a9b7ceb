#pragma once
/// @file What the run plots mark besides their curves: CI bounds as horizontal lines with the
/// first crossing of a failing curve, disturbance windows and times at a joint stop as shaded
/// bands. No GL here.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "render/scene/plot.hpp"
#include "render/scene/render_input.hpp"

namespace skelarm::render {

/// |q − limit| below this (rad) counts as "at the stop" in the joint-angle plot's shading
/// (looser than the metrics' 1e-9 so that a controller holding the arm 1e-6 rad short of its
/// stop, as MPC with hard limits does, shows as flattened on it).
inline constexpr double kAtStopTolerance = 1e-3;

/// The run's disturbance windows: RenderInput::disturbances, else the stretches where the
/// log's f_ext is non-zero (from its first such sample to its last consecutive one).
std::vector<TimeWindow> disturbance_windows(const RenderInput& input);

/// Shade `windows` on a time plot and add a legend row "disturbance" (nothing when empty).
void add_time_windows(const std::vector<TimeWindow>& windows, Color color, const std::string& label,
                      PlotSpec& spec);

/// The first time at which `curve` (x = time, increasing) rises above `bound`, interpolated
/// linearly between the last sample at or below it and the first above; nullopt when it never
/// does. A curve that starts above the bound crosses at its first sample.
std::optional<double> first_crossing(std::span<const Vec2> curve, double bound);

/// The stretches of `curve` where |y − level| < tolerance, as windows of x.
std::vector<TimeWindow> windows_near(std::span<const Vec2> curve, double level, double tolerance);

/// How a threshold's bound is drawn on a plot.
struct BoundStyle {
  double scale{1.0};       ///< plot units per metric unit (e.g. 1e3 for s → ms)
  bool symmetric{false};   ///< draw ±bound (torques)
  bool mark_cross{false};  ///< mark where `curve` first exceeds the bound
};

/// A dashed horizontal line labelled "METRIC ≤ BOUND" across [t0, t1] for `threshold` (only a
/// legend row when far_above the curve), and,
/// when style.mark_cross and |curve| (curve's y, in plot units) exceeds the bound, a note at
/// the first crossing "exceeds at t = T s" (at −bound when the curve is negative there).
void add_bound(const PlotThreshold& threshold, const BoundStyle& style, std::span<const Vec2> curve,
               double t0, double t1, PlotSpec& spec);

/// Whether |level| is more than 3 × the largest |y| of `curve` (a non-zero curve): drawn, it
/// would flatten the curve.
bool far_above(double level, std::span<const Vec2> curve);

/// A horizontal line at `level` over [t0, t1] styled as `style` and labelled `label`; when
/// far_above(level, curve) only its legend row, labelled "LABEL (off the scale)".
void add_level(const std::string& label, double level, const Series& style,
               std::span<const Vec2> curve, double t0, double t1, PlotSpec& spec);

/// Whether `metric` begins with `prefix` (e.g. "endpoint_error.").
bool metric_in(const std::string& metric, const std::string& prefix);

/// "%g" of a bound, e.g. 0.05, 1e-06.
std::string format_bound(double value);

}  // namespace skelarm::render
