#pragma once
/// @file What the pictures of a run are made from: the log plus the plain facts of its scenario
/// (RenderInput) and the settings the scene builders read (SceneOptions). Everything is SI /
/// radians; no file formats and no GL here.

#include <Eigen/Core>
#include <string>
#include <vector>

#include "engine/model/arm_model.hpp"
#include "engine/sim/state_log.hpp"
#include "render/scene/scene.hpp"

namespace skelarm::render {

/// A reaching target as the pictures show it.
struct TargetMark {
  Eigen::Vector2d pos{Eigen::Vector2d::Zero()};  ///< centre (m)
  double tolerance{0.02};                        ///< m, radius of the tolerance ring
  std::string label{};                           ///< may be empty
  Color color{colors::purple};                   ///< ring, dot and label colour
};

/// A time window in which a disturbance force acts (s).
struct TimeWindow {
  double start{0.0};  ///< s
  double stop{0.0};   ///< s, ≥ start
};

/// A CI bound on a metric that the plots draw: `metric <= bound` (the run's thresholds, the
/// scenario's with the command line's overrides).
struct PlotThreshold {
  std::string metric{};  ///< dotted metrics.json path, e.g. "endpoint_error.max_norm"
  double bound{0.0};     ///< the largest value that passes (the metric's unit)
};

/// What a run's pictures need besides the log. Everything is SI / radians.
struct RenderInput {
  const StateLog* log{nullptr};  ///< channels used: time, q (required); tip, q_ref, error, tau,
                                 ///< f_ext, mpc_solve_time (optional; tip is FK of q when absent)
  ArmModel arm{default_two_link_arm()};  ///< the plant (for FK and link geometry)
  /// Task-space reference p_r(t) at each log frame's time (same length as the log), or empty
  /// when the task has none.
  std::vector<Eigen::Vector2d> reference{};
  std::vector<TargetMark> targets{};  ///< reaching targets (several for multi-target tasks)
  std::string scenario_name{};        ///< shown in titles; may be empty
  std::string controller{};           ///< e.g. "computed_torque"
  std::vector<double> tau_max{};      ///< per joint; empty = unbounded
  /// The scenario's disturbance windows; empty = taken from where the log's f_ext is non-zero.
  std::vector<TimeWindow> disturbances{};
  std::vector<PlotThreshold> thresholds{};  ///< numeric bounds drawn on their metric's plot
};

/// A world point of the scene from an Eigen 2-vector (m).
inline Vec2 to_vec2(const Eigen::Vector2d& p) {
  return {p.x(), p.y()};
}

/// The render settings the scenes depend on (image size, frame rate, what a frame shows).
struct SceneOptions {
  int width{640};        ///< image width (px)
  int height{480};       ///< image height (px)
  double fps{30.0};      ///< animation frames per simulated second
  bool show_com{false};  ///< mark each link's centre of mass in the frames
  bool trail{true};      ///< draw the endpoint's trail in the frames
  int ghosts{5};         ///< arm poses ghosted in path.png
};

}  // namespace skelarm::render
