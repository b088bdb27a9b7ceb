#pragma once
/// @file The overlay plots of `skelarm compare` as plot specs: endpoint paths, joint errors and
/// torques of several runs of one task, one colour per run, legend by label. No GL here.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "render/scene/run_plots.hpp"

namespace skelarm::render {

/// One run as the overlays draw it.
struct CompareCurve {
  std::string label{};                   ///< legend text
  const StateLog* log{nullptr};          ///< channels used: time, q; error or q_ref; tau (optional)
  ArmModel arm{default_two_link_arm()};  ///< the plant, for the endpoint (FK of q)
  /// p_r at each log sample (m), or empty; the first run's is drawn as the reference path.
  std::vector<Eigen::Vector2d> reference{};
};

/// The overlays, in this order: plots/endpoint_path_compare.png (equal aspect, the reference
/// dashed grey under each run's endpoint path), plots/joint_error_compare.png (q_ref − q per
/// joint; skipped when no run has `error` or `q_ref`), plots/torque_compare.png (skipped when no
/// run has `tau`). Run i is drawn in palette::cycle(i); joints are told apart by the line's dash
/// pattern (joint 1 solid), with a grey legend row per joint when there are several.
/// Throws std::invalid_argument when a curve has no log or fewer than two curves are given.
std::vector<RunPlot> compare_plots(const std::vector<CompareCurve>& curves, int width, int height);

/// Every file name compare_plots can produce.
const std::vector<std::filesystem::path>& compare_plot_files();

}  // namespace skelarm::render
