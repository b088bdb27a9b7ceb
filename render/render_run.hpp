#pragma once
/// @file Rendering one run: animation frames, path.png and plots/*.png from a StateLog plus
/// the plain facts of its scenario (no file formats, no scenario parsing here).

#include <Eigen/Core>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/sim/state_log.hpp"
#include "render/canvas.hpp"
#include "render/png.hpp"

namespace skelarm::render {

/// A reaching target as the pictures show it.
struct TargetMark {
  Eigen::Vector2d pos{Eigen::Vector2d::Zero()};
  double tolerance{0.02};  ///< m, radius of the tolerance ring
  std::string label;       ///< may be empty
  Color color{colors::purple};
};

/// What a run's pictures need besides the log. Everything is SI / radians.
struct RenderInput {
  const StateLog* log{nullptr};  ///< channels used: time, q (required); tip, q_ref, error, tau,
                                 ///< f_ext, mpc_solve_time (optional; tip is FK of q when absent)
  ArmModel arm{default_two_link_arm()};  ///< the plant (for FK and link geometry)
  /// Task-space reference p_r(t) at each log frame's time (same length as the log), or empty
  /// when the task has none.
  std::vector<Eigen::Vector2d> reference;
  std::vector<TargetMark> targets;  ///< reaching targets (several for multi-target tasks)
  std::string scenario_name;
  std::string controller;           ///< e.g. "computed_torque"
  std::vector<double> tau_max;      ///< per joint; empty = unbounded
};

/// How to render (the scenario's [render] table with command-line overrides applied).
struct RenderOptions {
  int width{640};
  int height{480};
  double fps{30.0};
  bool frames{true};     ///< write frames/frame_NNNNN.png
  bool show_com{false};
  bool trail{true};
  int ghosts{5};         ///< arm poses ghosted in path.png
  Backend backend{Backend::automatic};
  int threads{0};        ///< PNG encoder threads; 0 = all hardware threads
  PngOptions png{};
  std::optional<std::filesystem::path> video;  ///< also pipe frames to ffmpeg into this .mp4
  /// Called after each frame (frame index, total); may throw to abort.
  std::function<void(long, long)> progress;
};

/// What was written and what it cost.
struct RenderResult {
  long frames{0};
  std::vector<std::filesystem::path> files;  ///< relative to the output folder, in write order
  std::string renderer;                      ///< Canvas::renderer()
  double scene_seconds{0.0};                 ///< building scenes (CPU)
  CanvasTimings canvas;                      ///< draw / read-back
  double encode_seconds{0.0};                ///< PNG encode + write (summed over threads)
  double wall_seconds{0.0};
};

/// Frame times at `fps` frames per simulated second over the log's span: t_j = t_0 + j / fps
/// for j = 0 … floor((t_end − t_0)·fps + 1e-9); every log frame's time instead when
/// fps ≥ 1 / (median log step).
std::vector<double> frame_times(const std::vector<double>& log_time, double fps);

/// Render everything into `out` (frames/, path.png, plots/). Throws GlUnavailable when no GL
/// context can be created, std::runtime_error when a file cannot be written or ffmpeg fails.
RenderResult render_run(const RenderInput& input, const RenderOptions& options,
                        const std::filesystem::path& out);

}  // namespace skelarm::render
