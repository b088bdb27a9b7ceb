// path.png: the endpoint path against the reference, ghosted poses, start and targets.

#include "render/scene/path_plot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

#include "engine/model/kinematics.hpp"
#include "render/scene/frame_scene.hpp"
#include "render/scene/frame_sequence.hpp"
#include "render/scene/palette.hpp"

namespace skelarm::render {

namespace {

// Lightness of the ghosted poses of path.png: the first pose is mixed this much towards white,
// the last `kGhostLast`, so later poses read darker.
constexpr double kGhostFirst = 0.78;
constexpr double kGhostLast = 0.5;

// Margin around the motion's box in path.png, as a fraction of the box's larger side, and
// at least kZoomMarginMin metres (a motion of a few millimetres still gets a readable frame).
constexpr double kZoomMargin = 0.1;
constexpr double kZoomMarginMin = 0.01;
// path_error.png's magnified deviation should span about this many pixels.
constexpr double kMagnifiedPx = 50.0;

// `count` ghosted poses under the plot, evenly spaced in time from the first frame to the
// last, later ones darker; they are clipped to the zoomed axes (the axes do not grow for them).
void add_ghosts(const RenderInput& input, int count, double link_px, PlotSpec& spec) {
  const StateLog& log = *input.log;
  const int qi = log.index("q");
  const int n = input.arm.dof();
  Kinematics kin(input.arm);
  Eigen::VectorXd q(n);
  for (int g = 0; g < count; ++g) {
    const double u = count == 1 ? 0.0 : static_cast<double>(g) / (count - 1);
    const double t = log.time().front() + u * (log.time().back() - log.time().front());
    interpolate_row(log, qi, locate(log.time(), t), q);
    forward_kinematics(input.arm, kin, q);
    const double light = kGhostFirst + u * (kGhostLast - kGhostFirst);
    for (int i = 0; i < n; ++i)
      spec.underlay.emplace_back(
          Polyline{.points = {to_vec2(kin.joint_pos.col(i)), to_vec2(kin.joint_pos.col(i + 1))},
                   .width_px = link_px,
                   .color = mix(palette::cycle(i), colors::white, light)});
    for (int i = 0; i <= n; ++i) {
      const Disk joint{.center = to_vec2(kin.joint_pos.col(i)),
                       .radius_px = 0.45 * link_px,
                       .color = mix(palette::joint, colors::white, light)};
      spec.underlay.emplace_back(joint);
    }
  }
}

// The task reference, dashed, lighter and wider than the endpoint path drawn over it, so that
// it shows even where tracking is exact.
Series reference_series(const RenderInput& input, const ArmStyle& st) {
  Series ref{.label = "reference",
             .color = mix(palette::reference, colors::white, 0.3),
             .width_px = 2.5 * st.line_px,
             .dash_px = st.dash_px,
             .gap_px = st.gap_px};
  ref.points.reserve(input.reference.size());
  for (const Eigen::Vector2d& p : input.reference)
    ref.points.push_back(to_vec2(p));
  return ref;
}

// The endpoint's path: FK of every logged q.
Series endpoint_path(const RenderInput& input, const ArmStyle& st) {
  const StateLog& log = *input.log;
  const int qi = log.index("q");
  Series path{.label = "endpoint path", .color = palette::path, .width_px = st.line_px};
  path.points.reserve(log.frames());
  Kinematics kin(input.arm);
  for (std::size_t k = 0; k < log.frames(); ++k) {
    forward_kinematics(input.arm, kin, log.at(qi, k));
    path.points.push_back(to_vec2(kin.endpoint()));
  }
  return path;
}

// A legend row for a line series (no marker).
LegendEntry line_entry(const Series& s) {
  return {.label = s.label,
          .color = s.color,
          .width_px = s.width_px,
          .dash_px = s.dash_px,
          .gap_px = s.gap_px};
}

// Each target as a tolerance ring with a centre dot over the series, inside the axes, and
// a legend row.
void add_target_marks(const RenderInput& input, PlotSpec& spec, std::vector<LegendEntry>& legend) {
  for (std::size_t i = 0; i < input.targets.size(); ++i) {
    const TargetMark& t = input.targets[i];
    const Ring ring{.center = to_vec2(t.pos),
                    .radius_px = 5.0,
                    .radius_world = t.tolerance,
                    .width_px = 2.0,
                    .color = t.color};
    const Disk dot{.center = to_vec2(t.pos), .radius_px = 2.0, .color = t.color};
    spec.overlay.emplace_back(ring);
    spec.overlay.emplace_back(dot);
    spec.include.push_back({t.pos.x() - t.tolerance, t.pos.y() - t.tolerance});
    spec.include.push_back({t.pos.x() + t.tolerance, t.pos.y() + t.tolerance});
    std::string name;
    target_label(input.targets, i, name);
    legend.push_back({.label = std::move(name),
                      .color = t.color,
                      .width_px = 0.0,
                      .marker = Marker::ring_dot,
                      .marker_px = 5.0});
  }
}

// The box of the series and `include` points (start, targets, reference, path) grown by the
// zoom margin on each side, as two more include points.
void add_zoom_margin(PlotSpec& spec) {
  const Box b = data_extent(spec);
  if (b.empty()) return;
  const double m =
      std::max(kZoomMarginMin, kZoomMargin * std::max(b.max.x - b.min.x, b.max.y - b.min.y));
  spec.include.push_back({b.min.x - m, b.min.y - m});
  spec.include.push_back({b.max.x + m, b.max.y + m});
}

// The largest distance between the endpoint path and the reference at the same sample (m).
double max_deviation(const Series& path, const std::vector<Eigen::Vector2d>& reference) {
  double worst = 0.0;
  for (std::size_t k = 0; k < path.points.size() && k < reference.size(); ++k)
    worst = std::max(worst, std::hypot(path.points[k].x - reference[k].x(),
                                       path.points[k].y - reference[k].y()));
  return worst;
}

}  // namespace

std::optional<PlotSpec> path_error_spec(const RenderInput& input, const SceneOptions& options) {
  if (input.log == nullptr || input.reference.size() != input.log->frames() ||
      input.reference.empty())
    return std::nullopt;
  const ArmStyle st = ArmStyle::for_size(options.width, options.height);
  const Series path = endpoint_path(input, st);
  const double worst = max_deviation(path, input.reference);
  // path.png's scale, measured with approximate text metrics (within a few pixels of margin).
  const PlotLayout zoom = plot_layout(path_plot_spec(input, options), ApproxTextMetrics{});
  const double scale = zoom.view().scale;  // px per metre in path.png
  if (!(worst > 0.0) || worst * scale >= 1.0) return std::nullopt;
  const int exponent = static_cast<int>(std::lround(std::log10(kMagnifiedPx / (worst * scale))));
  const double gain = std::pow(10.0, exponent);
  const std::string times = "×1e" + std::to_string(exponent);
  PlotSpec spec{.width = options.width,
                .height = options.height,
                .title = "Path error magnified " + times + " — " + input.scenario_name,
                .subtitle = "error = reference − actual, drawn " + times + " about the reference",
                .x_label = "x [m]",
                .y_label = "y [m]",
                .equal_aspect = true};
  spec.series.push_back(reference_series(input, st));
  Series magnified{.label = "endpoint path, deviation " + times,
                   .color = palette::cycle(0),
                   .width_px = st.line_px};
  for (std::size_t k = 0; k < path.points.size(); ++k) {
    const Eigen::Vector2d r = input.reference[k];
    const Vec2 p = path.points[k];
    magnified.points.push_back({r.x() + gain * (p.x - r.x()), r.y() + gain * (p.y - r.y())});
  }
  spec.series.push_back(std::move(magnified));
  add_zoom_margin(spec);
  return spec;
}

PlotSpec path_plot_spec(const RenderInput& input, const SceneOptions& options) {
  if (input.log == nullptr) throw std::invalid_argument("render input has no log");
  const StateLog& log = *input.log;
  const ArmStyle st = ArmStyle::for_size(options.width, options.height);
  PlotSpec spec{.width = options.width,
                .height = options.height,
                .title = input.scenario_name.empty()
                             ? input.controller
                             : input.scenario_name + " — " + input.controller,
                .x_label = "x [m]",
                .y_label = "y [m]",
                .equal_aspect = true,
                .clip_underlay = true};
  const int ghosts = log.frames() == 0 ? 0 : std::max(0, options.ghosts);
  const double ghost_px = 0.7 * st.link_px;
  add_ghosts(input, ghosts, ghost_px, spec);

  std::vector<LegendEntry> legend;
  if (!input.reference.empty()) {
    spec.series.push_back(reference_series(input, st));
    legend.push_back(line_entry(spec.series.back()));
  }
  Series path = endpoint_path(input, st);
  legend.push_back(line_entry(path));
  if (!path.points.empty()) {
    Series start{.label = "start",
                 .points = {path.points.front()},
                 .color = palette::start,
                 .width_px = 0.0,
                 .marker = Marker::disk,
                 .marker_px = 5.0};
    spec.series.push_back(std::move(path));
    legend.push_back({.label = start.label,
                      .color = start.color,
                      .width_px = 0.0,
                      .marker = Marker::disk,
                      .marker_px = start.marker_px});
    spec.series.push_back(std::move(start));
  }
  add_target_marks(input, spec, legend);
  add_zoom_margin(spec);
  if (ghosts > 0)
    legend.push_back(
        {.label = "arm poses",
         .color = mix(palette::cycle(0), colors::white, 0.5 * (kGhostFirst + kGhostLast)),
         .width_px = ghost_px});
  spec.legend = std::move(legend);
  return spec;
}

}  // namespace skelarm::render
