#pragma once
/// @file The time-series plots of a run (plots/*.png) as plot specs: joint error, endpoint
/// error, torque with its bounds, MPC solve time. No GL here.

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
/// q_ref − q; skipped when the log has neither), plots/endpoint_error.png (only with a
/// reference), plots/torque.png (channel `tau`, with dashed ±tau_max lines when given),
/// plots/mpc_solve_time.png (only when the channel exists). Each width × height pixels.
/// Throws std::invalid_argument when tau_max has neither 1 nor dof values.
std::vector<RunPlot> run_plots(const RenderInput& input, int width, int height);

/// Every plot file name run_plots can produce (so stale ones can be removed).
const std::vector<std::filesystem::path>& run_plot_files();

}  // namespace skelarm::render
