#pragma once
/// @file A run's animation: the frame times, interpolation of the log between its frames, the
/// endpoint trail, and the sequence that builds each frame's scene. Plain data out, no GL.

#include <Eigen/Core>
#include <cstddef>
#include <optional>
#include <span>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "engine/sim/state_log.hpp"
#include "render/scene/frame_scene.hpp"
#include "render/scene/render_input.hpp"
#include "render/scene/scene.hpp"

namespace skelarm::render {

/// Frame times at `fps` frames per simulated second over the log's span: t_j = t_0 + j / fps
/// for j = 0 … floor((t_end − t_0)·fps + 1e-9); every log frame's time instead when
/// fps ≥ 1 / (median log step).
std::vector<double> frame_times(const std::vector<double>& log_time, double fps);

/// How many frames frame_times(log_time, fps) plans, without making the list: what a work
/// limit compares before rendering (a log with a huge last time plans billions). A double, so
/// that an absurd span stays representable. Throws as frame_times on a bad fps.
double planned_frame_count(const std::vector<double>& log_time, double fps);

/// Where time t falls in a log: between frames k and k + 1 with weight a ∈ [0, 1] on frame
/// k + 1. Before the first frame a = 0 at k = 0; after the last, frame k + 1 is the last with a
/// = 1.
struct TimeCursor {
  std::size_t k{0};  ///< frame before t
  double a{0.0};     ///< weight of frame k + 1
};

/// Locate t in increasing `times` (≥ 1 entry). `hint` (a previous cursor's k) makes in-order
/// lookups O(1).
TimeCursor locate(const std::vector<double>& times, double t, std::size_t hint = 0);

/// Linear interpolation of channel `channel` of `log` at cursor c, into out (size max(width, 1)).
void interpolate_row(const StateLog& log, int channel, TimeCursor c,
                     Eigen::Ref<Eigen::VectorXd> out);

/// The endpoint trail of an animation: positions appended sample by sample, thinned so that
/// consecutive kept points are at least `min_px` apart on screen (the newest point is always
/// the last), which keeps long runs at every log frame from redrawing thousands of points.
class Trail {
 public:
  /// A trail thinned to `min_px` under `view`.
  Trail(View view, double min_px) : view_(view), min_px_(min_px) {}
  /// Forget every point.
  void clear() {
    points_.clear();
    has_tip_ = false;
  }
  /// Append the newest endpoint position (world).
  void add(Vec2 world);
  /// Show `world` after the kept points until the next add() or set_tip() (the current
  /// endpoint between two log samples: drawn, never kept, so the trail does not depend on
  /// which frames were built).
  void set_tip(Vec2 world);
  /// The kept points, oldest first.
  std::span<const Vec2> points() const { return points_; }

 private:
  View view_;
  double min_px_;
  std::vector<Vec2> points_;
  bool has_tip_{false};  ///< points_.back() is the tip of set_tip
};

/// A run's animation: frame times, interpolation of the log and the fixed setup.
class FrameSequence {
 public:
  /// Throws std::invalid_argument when the log is missing, has no frames, or its q does not
  /// match the arm.
  /// `input` and `metrics` are referenced, not copied: they must outlive the sequence.
  FrameSequence(const RenderInput& input, const SceneOptions& options, const TextMetrics& metrics);
  FrameSequence(const RenderInput&&, const SceneOptions&, const TextMetrics&) = delete;
  FrameSequence(const RenderInput&, const SceneOptions&, const TextMetrics&&) = delete;
  /// Time of each frame (s), from frame_times.
  const std::vector<double>& times() const { return times_; }
  /// What every frame shares.
  const FrameSetup& setup() const { return setup_; }
  /// Build frame j. The trail runs through every log sample up to the frame's time, then the
  /// frame's own interpolated endpoint. In-order calls extend it; any other j rebuilds it.
  void build(std::size_t j, Scene& scene);
  /// The interpolated joint angles of the last built frame.
  const Eigen::VectorXd& q() const { return q_; }
  /// Endpoint error of the last built frame (nullopt without reference and targets).
  std::optional<double> error() const { return error_; }

 private:
  void state_at(double t);
  void extend_trail(double t);

  const RenderInput* input_;
  const TextMetrics* metrics_;
  FrameSetup setup_;
  std::vector<double> times_;
  int q_channel_{-1}, f_channel_{-1};
  int equilibrium_channel_{-1};  ///< an endpoint controller's `equilibrium`, or -1
  TimeCursor cursor_{};
  Eigen::VectorXd q_, f_, equilibrium_;
  Kinematics kin_;
  Trail trail_;
  std::size_t trail_next_{0};  ///< the next log sample the trail takes
  long last_{-1};
  FrameState state_{};
  std::optional<double> error_;
};

}  // namespace skelarm::render
