#pragma once
/// @file One animation frame of a run's arm as a scene: base, links, joints, centres of mass,
/// targets, reference path, trail, disturbance arrow and caption. Plain data out, no GL.

#include <Eigen/Core>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "engine/model/kinematics.hpp"
#include "render/scene/render_input.hpp"
#include "render/scene/scene.hpp"

namespace skelarm::render {

/// Pixel sizes of the arm drawing: the first group scaled with the image by for_size, the rest
/// fixed.
struct ArmStyle {
  double link_px{10.0};    ///< capsule width of a link
  double joint_px{5.0};    ///< joint disk radius
  double tip_px{3.5};      ///< endpoint disk radius
  double com_px{4.0};      ///< centre-of-mass marker radius
  double line_px{1.5};     ///< reference path and trail width
  double dash_px{8.0};     ///< reference path dash
  double gap_px{6.0};      ///< reference path gap
  double font_px{13.0};    ///< caption and target labels
  double force_px{60.0};   ///< drawn length of the run's largest disturbance force
  double margin_px{28.0};  ///< around the fitted geometry
  // Fixed sizes: for_size leaves these as they are.
  double target_ring_px{2.0};         ///< stroke of a target's tolerance ring
  double target_dot_px{2.0};          ///< radius of a target's centre dot
  double target_label_gap_px{4.0};    ///< label beyond the tolerance ring's radius + stroke
  double label_lookback_px{20.0};     ///< a target label points along the last this-many px
                                      ///< of the reference before the target
  double ground_px{1.5};              ///< width of the ground line under the base
  double ground_overhang_px{4.0};     ///< ground line beyond each side of the base block
  int hatches{5};                     ///< hatch strokes under the ground line (≥ 2)
  double hatch_px{1.0};               ///< width of a hatch stroke
  double reference_dot_px{3.0};       ///< radius of the ring at the current reference p_r(t)
  double reference_dot_line_px{1.5};  ///< stroke of that ring
  double equilibrium_px{3.0};         ///< radius of the spring equilibrium's disk
  double equilibrium_line_px{1.0};    ///< stroke of its black outline
  double force_line_px{3.0};          ///< shaft width of the disturbance arrow
  double force_head_px{12.0};         ///< head length of the disturbance arrow
  double force_label_gap_px{6.0};     ///< from the arrow's tip to its magnitude label
  double caption_inset_px{8.0};       ///< caption box from the image's top and left edges
  double caption_pad_x_px{8.0};       ///< caption text from the box's left (and right) edge
  double caption_pad_y_px{6.0};       ///< caption text from the box's top and bottom edges
  double caption_gap_px{6.0};         ///< free band below the caption box, above the arm view
  /// The style for a width × height image (the defaults at 640 × 480).
  static ArmStyle for_size(int width, int height);
};

/// What every frame of a run shares: one fixed view, the whole reference path, the targets.
struct FrameSetup {
  int width{640};                   ///< image width (px)
  int height{480};                  ///< image height (px)
  View view{};                      ///< one world-to-pixel mapping for every frame
  ArmStyle style{};                 ///< pixel sizes for this image size
  std::vector<Vec2> reference;      ///< the whole task reference path (world), thinned
  std::vector<TargetMark> targets;  ///< reaching targets with their rings
  /// Per target: unit pixel direction from its centre to its label (missing = straight down).
  std::vector<Vec2> label_dirs;
  std::string controller;   ///< named in the caption
  bool show_com{false};     ///< mark each link's centre of mass
  bool trail{true};         ///< draw the endpoint's trail
  double force_scale{0.0};  ///< world metres drawn per newton of disturbance force
};

/// The state one frame shows.
struct FrameState {
  double time{0.0};                ///< s
  const Kinematics* kin{nullptr};  ///< forward kinematics at the frame's q
  std::span<const Vec2> trail;     ///< endpoint positions so far (world), newest last
  Eigen::Vector2d force{Eigen::Vector2d::Zero()};  ///< active disturbance force (N)
  std::optional<Eigen::Vector2d> reference_point;  ///< p_r(t) when the task has a reference
  /// The spring equilibrium of an endpoint controller (the log's `equilibrium` channel).
  std::optional<Eigen::Vector2d> equilibrium;
  std::optional<double> error;  ///< endpoint error for the caption (m); nullopt = not shown
};

/// Height (px) of the caption band the frame view leaves free at the top.
double caption_band_px(const ArmStyle& style, const TextMetrics& metrics);

/// Everything a run's frames must show (world box): the joints and endpoint of every logged
/// pose, the base at the origin, the reference path and each target with its tolerance ring.
Box run_extent(const RenderInput& input);

/// The frame view: `extent` fitted below the caption band with the style's margin.
View frame_view(const Box& extent, int width, int height, const ArmStyle& style,
                const TextMetrics& metrics);

/// The caption: "t = 1.234 s   computed_torque   endpoint error 1.230 mm" (error omitted when
/// nullopt; shown in m from 1 m up).
std::string frame_caption(double time, const std::string& controller,
                          std::optional<double> error_m);

/// Target i's label in `out` (storage reused): its own label, else "target" (one target) or
/// "target <i+1>".
void target_label(const std::vector<TargetMark>& targets, std::size_t i, std::string& out);

/// Where a label goes: its anchor and which of its sides the anchor is on.
struct LabelPlacement {
  Vec2 anchor{};                  ///< pixels
  HAlign halign{HAlign::left};    ///< side of the text at the anchor
  VAlign valign{VAlign::middle};  ///< line of the text at the anchor
};

/// A label's pixel box (y down: min is the top-left corner).
struct LabelBox {
  Vec2 min{}, max{};  ///< pixels
};

/// A label at `anchor` that extends away from it along pixel direction d (aligned on the
/// side d points to; centred across an axis within about 22°).
LabelPlacement label_towards(Vec2 anchor, Vec2 d);

/// The box of a width × height px label placed `at` (middle = half the height either side).
LabelBox label_box(const LabelPlacement& at, double width, double height);

/// The disturbance arrow's label of size_px (w, h): `gap_px` beyond the arrow's end along the
/// arrow (tip_px → end_px), else the first of that direction turned by ±45°, ±90°, ±135°, 180°
/// (each at the gap, then 2·clearance further out) whose box stays `clearance_px` clear of
/// every link segment of `kin` under `view`; the arrow's own direction when none is clear.
LabelPlacement force_label_placement(const Kinematics& kin, const View& view, Vec2 tip_px,
                                     Vec2 end_px, Vec2 size_px, double gap_px, double clearance_px);

/// Build one frame into `scene`, reusing its items' storage when the previous content came from
/// this function (steady-state frames then allocate nothing).
void build_frame_scene(const ArmModel& arm, const FrameSetup& setup, const FrameState& state,
                       const TextMetrics& metrics, Scene& scene);

}  // namespace skelarm::render
