#pragma once
/// @file Generic 2-D line plots as scenes: axes box, 1-2-5 ticks with labels, grid, legend,
/// title and axis labels, optionally with equal aspect (then world = data coordinates, so
/// world-space items such as tolerance rings can be added). No GL here.

#include <optional>
#include <span>
#include <string>
#include <vector>

#include "render/scene/scene.hpp"

namespace skelarm::render {

/// A marker drawn at points of a series or in a legend entry.
enum class Marker {
  none,
  disk,      ///< filled disk of radius marker_px
  ring,      ///< circle outline of radius marker_px
  ring_dot,  ///< circle outline with a small filled centre
};

/// One data series: a polyline through `points` (data coordinates) and/or a marker at each.
struct Series {
  std::string label{};          ///< legend text; empty = no legend entry
  std::vector<Vec2> points{};   ///< data coordinates (x, y)
  Color color{};                ///< line and marker colour
  double width_px{1.5};         ///< line width; 0 = markers only
  double dash_px{0.0};          ///< > 0: dashed line (dash_px drawn, gap_px skipped)
  double gap_px{0.0};           ///< gap between dashes (px)
  Marker marker{Marker::none};  ///< marker drawn at each point
  double marker_px{4.0};        ///< marker radius (px)
};

/// One legend row: a line sample and/or a marker, then the label.
struct LegendEntry {
  std::string label{};          ///< the row's text
  Color color{};                ///< sample and marker colour
  double width_px{1.5};         ///< 0 = no line sample
  double dash_px{0.0};          ///< > 0: dashed sample (px)
  double gap_px{0.0};           ///< gap between dashes (px)
  Marker marker{Marker::none};  ///< marker in the middle of the sample
  double marker_px{4.0};        ///< marker radius (px)
};

/// A shaded band across the axes box in data coordinates: x in [lo, hi] over the box's full
/// height (along_x, e.g. a time window) or y in [lo, hi] over its full width (e.g. the region
/// beyond a joint limit). Infinite ends reach the box edge; bands do not widen the axes.
struct PlotBand {
  double lo{0.0};      ///< lower data coordinate
  double hi{0.0};      ///< upper data coordinate
  Color color{};       ///< fill colour (drawn under the series)
  bool along_x{true};  ///< true: an x interval; false: a y interval
};

/// A labelled point of a plot: a filled disk at `at` (data coordinates) and `text` beside it,
/// on the side towards the box's centre so that it stays inside.
struct PlotNote {
  Vec2 at{};           ///< data coordinates of the marked point
  std::string text{};  ///< e.g. "crosses 0.05 at t = 0.412 s"
  Color color{};       ///< marker and text colour
};

/// Everything a plot shows.
struct PlotSpec {
  int width{640};                ///< image width (px)
  int height{480};               ///< image height (px)
  std::string title{};           ///< bold, centred at the top; empty = none
  std::string subtitle{};        ///< one plain line under the title (e.g. a sign convention)
  std::string x_label{};         ///< with the unit, e.g. "time [s]"
  std::string y_label{};         ///< with the unit, turned upright
  std::vector<Series> series{};  ///< drawn in order
  std::vector<Vec2> include{};   ///< extra data points the axis ranges must contain
  bool equal_aspect{false};      ///< one data unit is as long on both axes (x–y paths)
  bool grid{true};               ///< grid lines at the ticks
  /// Legend rows; nullopt = one row per series with a label, in series order; empty = none.
  std::optional<std::vector<LegendEntry>> legend{};
  /// World-space items (data coordinates, Space::world) drawn below resp. above the series.
  /// Only meaningful with equal_aspect, where the scene's View is the data-to-pixel mapping;
  /// their extent must be in `include` for the axes to contain them.
  std::vector<Item> underlay{};
  std::vector<Item> overlay{};
  /// With equal_aspect: the underlay is cut to the axes box (2-point world polylines clipped
  /// at its edges, world disks outside it dropped), so a zoomed plot shows only what falls in.
  bool clip_underlay{false};
  std::vector<PlotBand> bands{};  ///< shaded bands, drawn over the grid and under everything else
  std::vector<PlotNote> notes{};  ///< labelled points, drawn over the series
  double font_px{12.0};           ///< tick labels and legend; axis labels 1.1×, title 1.3× bold
};

/// Ticks of one axis.
struct AxisTicks {
  double step{1.0};              ///< 1, 2 or 5 × 10^k
  std::vector<double> values{};  ///< multiples of step inside the range, increasing
  std::vector<std::string>
      labels;       ///< values / 10^exponent with as many decimals as the step needs
  int exponent{0};  ///< labels are scaled by 10^−exponent; ≠ 0 for very small or large values
};

/// Ticks at a 1-2-5 step chosen so that at most `max_ticks` intervals span [lo, hi].
/// Tick values are k·step computed without accumulated rounding; labels have no float noise.
AxisTicks nice_ticks(double lo, double hi, int max_ticks);

/// Where a plot's axes box is and which data range it shows.
struct PlotLayout {
  Vec2 box_min{};  ///< pixel position of the axes box's top-left corner
  Vec2 box_max{};  ///< bottom-right corner
  double x_min{0.0}, x_max{1.0}, y_min{0.0}, y_max{1.0};  ///< data at the box edges
  AxisTicks x_ticks, y_ticks;
  /// Pixel position of a data point.
  Vec2 to_pixel(Vec2 data) const;
  /// The equal-aspect View (meaningful when the plot has equal aspect).
  View view() const;
};

/// The box of the finite points of spec's series and `include` (Box::none() when none).
Box data_extent(const PlotSpec& spec);

/// The layout `plot_scene` uses for `spec`.
PlotLayout plot_layout(const PlotSpec& spec, const TextMetrics& metrics);

/// The plot as a scene (its View is the data mapping when spec.equal_aspect).
Scene plot_scene(const PlotSpec& spec, const TextMetrics& metrics, PlotLayout* layout = nullptr);

/// Per-pixel-column decimation of a polyline whose x (pixels) does not decrease: in each
/// column keep the first and last point and the ones with the least and greatest y, in their
/// original order, so the drawn picture is unchanged while at most 4 points per column remain.
void decimate_columns(std::span<const Vec2> pixels, std::vector<Vec2>& out);

/// Drop points closer than `min_px` to the last kept one (the last point is always kept):
/// for polylines that are not functions of x, such as x–y paths.
void decimate_distance(std::span<const Vec2> pixels, double min_px, std::vector<Vec2>& out);

}  // namespace skelarm::render
