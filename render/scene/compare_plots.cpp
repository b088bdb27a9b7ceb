#include "render/scene/compare_plots.hpp"

#include <array>
#include <stdexcept>

#include "engine/model/kinematics.hpp"
#include "render/scene/palette.hpp"

namespace skelarm::render {

namespace {

/// The dash pattern of joint j's line (drawn, skipped; px): solid, dashed, dotted, dash-dot-ish.
struct Dash {
  double dash_px{0.0};
  double gap_px{0.0};
};
constexpr std::array<Dash, 4> kJointDash{{{0.0, 0.0}, {7.0, 4.0}, {2.0, 3.0}, {12.0, 3.0}}};

Dash joint_dash(int j) {
  return kJointDash[static_cast<std::size_t>(j) % kJointDash.size()];
}

PlotSpec overlay_spec(int width, int height, std::string title, std::string y_label) {
  return PlotSpec{.width = width,
                  .height = height,
                  .title = std::move(title),
                  .x_label = "time [s]",
                  .y_label = std::move(y_label)};
}

/// Legend: one row per run in its colour; one grey row per joint when there are several.
std::vector<LegendEntry> overlay_legend(const std::vector<CompareCurve>& curves, int dof) {
  std::vector<LegendEntry> rows;
  for (std::size_t i = 0; i < curves.size(); ++i)
    rows.push_back(
        {.label = curves[i].label, .color = palette::cycle(static_cast<int>(i)), .width_px = 2.0});
  if (dof > 1)
    for (int j = 0; j < dof; ++j)
      rows.push_back({.label = "joint " + std::to_string(j + 1),
                      .color = palette::reference,
                      .width_px = 1.5,
                      .dash_px = joint_dash(j).dash_px,
                      .gap_px = joint_dash(j).gap_px});
  return rows;
}

/// One series per joint of `value(k, j)` over the log's samples, in run i's colour.
template <class Value>
void add_joint_series(const CompareCurve& c, int i, int dof, PlotSpec& spec, Value value) {
  const std::vector<double>& t = c.log->time();
  for (int j = 0; j < dof; ++j) {
    Series s{.color = palette::cycle(i),
             .width_px = 1.5,
             .dash_px = joint_dash(j).dash_px,
             .gap_px = joint_dash(j).gap_px};
    s.points.reserve(t.size());
    for (std::size_t k = 0; k < t.size(); ++k)
      s.points.push_back({t[k], value(k, j)});
    spec.series.push_back(std::move(s));
  }
}

bool has_joint_channel(const StateLog& log, const char* name, int dof) {
  const int index = log.find(name);
  return index >= 0 && std::max(log.info(index).width, 1) == dof;
}

RunPlot endpoint_paths(const std::vector<CompareCurve>& curves, int width, int height) {
  RunPlot p{.file = "plots/endpoint_path_compare.png",
            .spec = PlotSpec{.width = width,
                             .height = height,
                             .title = "Endpoint paths",
                             .x_label = "x [m]",
                             .y_label = "y [m]",
                             .equal_aspect = true}};
  std::vector<LegendEntry> legend;
  if (!curves.front().reference.empty()) {
    Series ref{.label = "reference",
               .color = mix(palette::reference, colors::white, 0.3),
               .width_px = 3.0,
               .dash_px = 6.0,
               .gap_px = 4.0};
    for (const Eigen::Vector2d& r : curves.front().reference)
      ref.points.push_back(to_vec2(r));
    legend.push_back(
        {.label = ref.label, .color = ref.color, .width_px = 2.0, .dash_px = 6.0, .gap_px = 4.0});
    p.spec.series.push_back(std::move(ref));
  }
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const StateLog& log = *curves[i].log;
    const int qi = log.index("q");
    Series path{
        .label = curves[i].label, .color = palette::cycle(static_cast<int>(i)), .width_px = 1.5};
    path.points.reserve(log.frames());
    Kinematics kin(curves[i].arm);
    for (std::size_t k = 0; k < log.frames(); ++k) {
      forward_kinematics(curves[i].arm, kin, log.at(qi, k));
      path.points.push_back(to_vec2(kin.endpoint()));
    }
    legend.push_back({.label = path.label, .color = path.color, .width_px = 2.0});
    p.spec.series.push_back(std::move(path));
  }
  p.spec.legend = std::move(legend);
  return p;
}

std::optional<RunPlot> joint_errors(const std::vector<CompareCurve>& curves, int width,
                                    int height) {
  const int dof = curves.front().arm.dof();
  RunPlot p{
      .file = "plots/joint_error_compare.png",
      .spec = overlay_spec(width, height, "Joint tracking error q_ref − q", "joint error [rad]")};
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const StateLog& log = *curves[i].log;
    const int qi = log.index("q"), ei = log.find("error"), ri = log.find("q_ref");
    if (has_joint_channel(log, "error", dof))
      add_joint_series(curves[i], static_cast<int>(i), dof, p.spec,
                       [&](std::size_t k, int j) { return log.at(ei, k)[j]; });
    else if (has_joint_channel(log, "q_ref", dof))
      add_joint_series(curves[i], static_cast<int>(i), dof, p.spec,
                       [&](std::size_t k, int j) { return log.at(ri, k)[j] - log.at(qi, k)[j]; });
  }
  if (p.spec.series.empty()) return std::nullopt;
  p.spec.legend = overlay_legend(curves, dof);
  return p;
}

std::optional<RunPlot> torques(const std::vector<CompareCurve>& curves, int width, int height) {
  const int dof = curves.front().arm.dof();
  RunPlot p{.file = "plots/torque_compare.png",
            .spec = overlay_spec(width, height, "Joint torque", "torque [N·m]")};
  for (std::size_t i = 0; i < curves.size(); ++i) {
    const StateLog& log = *curves[i].log;
    const int ti = log.find("tau");
    if (has_joint_channel(log, "tau", dof))
      add_joint_series(curves[i], static_cast<int>(i), dof, p.spec,
                       [&](std::size_t k, int j) { return log.at(ti, k)[j]; });
  }
  if (p.spec.series.empty()) return std::nullopt;
  p.spec.legend = overlay_legend(curves, dof);
  return p;
}

}  // namespace

const std::vector<std::filesystem::path>& compare_plot_files() {
  static const std::vector<std::filesystem::path> files{"plots/endpoint_path_compare.png",
                                                        "plots/joint_error_compare.png",
                                                        "plots/torque_compare.png"};
  return files;
}

std::vector<RunPlot> compare_plots(const std::vector<CompareCurve>& curves, int width, int height) {
  if (curves.size() < 2)
    throw std::invalid_argument("compare plots need two or more runs, got " +
                                std::to_string(curves.size()));
  for (const CompareCurve& c : curves)
    if (c.log == nullptr) throw std::invalid_argument("compare curve " + c.label + " has no log");
  std::vector<RunPlot> plots{endpoint_paths(curves, width, height)};
  if (auto p = joint_errors(curves, width, height)) plots.push_back(std::move(*p));
  if (auto p = torques(curves, width, height)) plots.push_back(std::move(*p));
  return plots;
}

}  // namespace skelarm::render
