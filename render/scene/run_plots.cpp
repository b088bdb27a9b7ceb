#include "render/scene/run_plots.hpp"

#include <cmath>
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

}  // namespace

const std::vector<std::filesystem::path>& run_plot_files() {
  static const std::vector<std::filesystem::path> files{
      "plots/joint_error.png", "plots/endpoint_error.png", "plots/torque.png",
      "plots/mpc_solve_time.png"};
  return files;
}

std::vector<RunPlot> run_plots(const RenderInput& in, int width, int height) {
  if (in.log == nullptr) throw std::invalid_argument("render input has no log");
  const StateLog& log = *in.log;
  const std::vector<double>& t = log.time();
  const std::size_t frames = log.frames();
  const int n = in.arm.dof();
  const int qi = log.index("q");
  std::vector<RunPlot> plots;

  // Joint tracking error q_ref − q per joint (rad).
  const int ei = log.find("error"), ri = log.find("q_ref");
  const bool have_error = ei >= 0 && std::max(log.info(ei).width, 1) == n;
  const bool have_qref = ri >= 0 && std::max(log.info(ri).width, 1) == n;
  if (have_error || have_qref) {
    RunPlot p{"plots/joint_error.png",
              time_plot(in, width, height, "Joint tracking error", "joint error [rad]")};
    for (int j = 0; j < n; ++j) {
      Series s{joint_name(j), {}, palette::cycle(j), 1.5};
      s.points.reserve(frames);
      for (std::size_t k = 0; k < frames; ++k) {
        const double e = have_error ? log.at(ei, k)[j] : log.at(ri, k)[j] - log.at(qi, k)[j];
        s.points.push_back({t[k], e});
      }
      p.spec.series.push_back(std::move(s));
    }
    plots.push_back(std::move(p));
  }

  // Endpoint tracking error |p − p_r(t)| and its components (m).
  if (!in.reference.empty() && in.reference.size() == frames) {
    RunPlot p{"plots/endpoint_error.png",
              time_plot(in, width, height, "Endpoint tracking error", "endpoint error [m]")};
    Series norm{"|p - p_r|", {}, colors::black, 1.8};
    Series ex{"x component", {}, palette::cycle(0), 1.2};
    Series ey{"y component", {}, palette::cycle(1), 1.2};
    for (Series* s : {&norm, &ex, &ey})
      s->points.reserve(frames);
    Kinematics kin(in.arm);
    for (std::size_t k = 0; k < frames; ++k) {
      forward_kinematics(in.arm, kin, log.at(qi, k));
      const Eigen::Vector2d e = kin.endpoint() - in.reference[k];
      norm.points.push_back({t[k], e.norm()});
      ex.points.push_back({t[k], e.x()});
      ey.points.push_back({t[k], e.y()});
    }
    p.spec.series = {std::move(ex), std::move(ey), std::move(norm)};
    plots.push_back(std::move(p));
  }

  // Joint torques (N·m) with the controller's bounds.
  const int ti = log.find("tau");
  if (ti >= 0 && std::max(log.info(ti).width, 1) == n) {
    if (!in.tau_max.empty() && in.tau_max.size() != 1 &&
        in.tau_max.size() != static_cast<std::size_t>(n))
      throw std::invalid_argument("tau_max has " + std::to_string(in.tau_max.size()) +
                                  " values but the arm has " + std::to_string(n) + " joints");
    RunPlot p{"plots/torque.png", time_plot(in, width, height, "Joint torque", "torque [N·m]")};
    for (int j = 0; j < n; ++j) {
      Series s{joint_name(j), {}, palette::cycle(j), 1.5};
      s.points.reserve(frames);
      for (std::size_t k = 0; k < frames; ++k)
        s.points.push_back({t[k], log.at(ti, k)[j]});
      p.spec.series.push_back(std::move(s));
    }
    if (!in.tau_max.empty() && frames > 0) {
      for (int j = 0; j < n; ++j) {
        const double b = in.tau_max.size() == 1 ? in.tau_max[0] : in.tau_max[j];
        if (!std::isfinite(b)) continue;
        for (const double sign : {1.0, -1.0}) {
          Series s{sign > 0 ? joint_name(j) + " bound" : std::string(),
                   {{t.front(), sign * b}, {t.back(), sign * b}},
                   palette::cycle(j),
                   1.0,
                   6.0,
                   4.0};
          p.spec.series.push_back(std::move(s));
        }
      }
    }
    plots.push_back(std::move(p));
  }

  // MPC solve time per control step (ms).
  const int mi = log.find("mpc_solve_time");
  if (mi >= 0) {
    const double to_ms = log.info(mi).unit == "ms" ? 1.0 : 1e3;
    RunPlot p{"plots/mpc_solve_time.png",
              time_plot(in, width, height, "MPC solve time", "solve time [ms]")};
    Series s{"solve time", {}, palette::cycle(0), 1.2};
    s.points.reserve(frames);
    for (std::size_t k = 0; k < frames; ++k)
      s.points.push_back({t[k], to_ms * log.at(mi, k)[0]});
    p.spec.series.push_back(std::move(s));
    plots.push_back(std::move(p));
  }
  return plots;
}

}  // namespace skelarm::render
