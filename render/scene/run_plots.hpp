#pragma once
/// @file The plots of a run (plots/*.png) as plot specs: joint error, endpoint error, torque
/// with its bounds, MPC solve time, joint angles, external force, magnified path error. No GL.

#include <filesystem>
#include <vector>

#include "render/scene/plot.hpp"
#include "render/scene/render_input.hpp"

namespace skelarm::render {

/// One plot of a run and the file it goes to (relative to the output folder).
struct RunPlot {
  std::filesystem::path file{};  ///< e.g. "plots/torque.png"
  PlotSpec spec{};               ///< what the plot shows
};

/// The plots a run has, in this order: plots/joint_error.png (channel `error`, else
/// q_ref − q; skipped when the log has neither; with the norm and the bounds of joint_error.*
/// thresholds), plots/endpoint_error.png (p_r − p, only with a reference; endpoint_error.*
/// bounds and the targets' tolerance), plots/torque.png (channel `tau`, with dashed ±tau_max
/// lines when given and ±torque.peak_abs / torque.rms bounds), plots/mpc_solve_time.png (only
/// when the channel exists; mpc.solve_time_* bounds), plots/joint_angle.png (q and q_ref in
/// degrees, limits near the motion shaded beyond, time at a stop shaded), plots/f_ext.png (only
/// with a 2-column f_ext), plots/path_error.png (see path_error_spec). A failing max-type
/// metric (…max_norm, torque.peak_abs, mpc.solve_time_max) is marked where its curve first
/// exceeds the bound. Every time plot shades the disturbance windows. Error plots say
/// "error = reference − actual" in their subtitle. Each width × height pixels.
/// Throws std::invalid_argument when tau_max has neither 1 nor dof values.
std::vector<RunPlot> run_plots(const RenderInput& input, int width, int height);

/// Every plot file name run_plots can produce (so stale ones can be removed).
const std::vector<std::filesystem::path>& run_plot_files();

}  // namespace skelarm::render
