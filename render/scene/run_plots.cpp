#include "render/scene/run_plots.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "engine/model/kinematics.hpp"
#include "render/scene/palette.hpp"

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
  for (int j = 0; j < n; ++j) {
    Series s{.label = joint_name(j), .color = palette::cycle(j), .width_px = 1.5};
    sample_frames(log.time(), s, [&](std::size_t k) {
      return have_error ? log.at(ei, k)[j] : log.at(ri, k)[j] - log.at(qi, k)[j];
    });
    p.spec.series.push_back(std::move(s));
  }
  return p;
}

// Endpoint tracking error p − p_r(t) (m): its x and y components and its norm; none without a
// reference of one point per frame.
std::optional<RunPlot> endpoint_error_plot(const RenderInput& in, int width, int height) {
  const StateLog& log = *in.log;
  if (in.reference.empty() || in.reference.size() != log.frames()) return std::nullopt;
  RunPlot p{.file = "plots/endpoint_error.png",
            .spec = time_plot(in, width, height, "Endpoint tracking error", "endpoint error [m]")};
  Series norm{.label = "|p - p_r|", .color = colors::black, .width_px = 1.8};
  Series ex{.label = "x component", .color = palette::cycle(0), .width_px = 1.2};
  Series ey{.label = "y component", .color = palette::cycle(1), .width_px = 1.2};
  for (Series* s : {&norm, &ex, &ey})
    s->points.reserve(log.frames());
  const std::vector<double>& t = log.time();
  const int qi = log.index("q");
  Kinematics kin(in.arm);
  for (std::size_t k = 0; k < log.frames(); ++k) {
    forward_kinematics(in.arm, kin, log.at(qi, k));
    const Eigen::Vector2d e = kin.endpoint() - in.reference[k];
    norm.points.push_back({t[k], e.norm()});
    ex.points.push_back({t[k], e.x()});
    ey.points.push_back({t[k], e.y()});
  }
  p.spec.series = {std::move(ex), std::move(ey), std::move(norm)};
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
  return p;
}

}  // namespace

const std::vector<std::filesystem::path>& run_plot_files() {
  static const std::vector<std::filesystem::path> files{
      "plots/joint_error.png", "plots/endpoint_error.png", "plots/torque.png",
      "plots/mpc_solve_time.png"};
  return files;
}

std::vector<RunPlot> run_plots(const RenderInput& in, int width, int height) {
  if (in.log == nullptr) throw std::invalid_argument("render input has no log");
  std::vector<RunPlot> plots;
  for (const auto plot : {joint_error_plot, endpoint_error_plot, torque_plot, mpc_solve_time_plot})
    if (std::optional<RunPlot> p = plot(in, width, height)) plots.push_back(std::move(*p));
  return plots;
}

}  // namespace skelarm::render
