// The frame scene of the animation: base, links, joints, targets, reference, trail, force and
// caption as items, reusing the previous frame's storage.

#include "render/scene/frame_scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <numbers>

#include "render/scene/palette.hpp"

namespace skelarm::render {

namespace {

// Writes a scene's items in order, reusing the storage of items that are already of the right
// type at that position (their vectors and strings keep their capacity).
class ItemWriter {
 public:
  explicit ItemWriter(Scene& scene) : scene_(scene) {}
  ~ItemWriter() { scene_.items.resize(next_); }
  ItemWriter(const ItemWriter&) = delete;
  ItemWriter& operator=(const ItemWriter&) = delete;

  /// The next item as a T. The reference is valid until the following next() call (which may
  /// grow the item vector), so fill each item completely before asking for another.
  template <class T>
  T& next() {
    auto& items = scene_.items;
    if (next_ < items.size()) {
      if (T* p = std::get_if<T>(&items[next_])) {
        ++next_;
        reset(*p);
        return *p;
      }
      items[next_] = T{};
    } else {
      items.emplace_back(T{});
    }
    return std::get<T>(items[next_++]);
  }

  /// The next item, a copy of `item` (for items that own no heap storage).
  template <class T>
  void add(const T& item) {
    next<T>() = item;
  }
  /// The next item styled as `style` (whose points are ignored), keeping the storage of a
  /// reused polyline's points: the caller assigns them to the returned vector.
  std::vector<Vec2>& polyline(const Polyline& style) {
    Polyline& p = next<Polyline>();
    std::vector<Vec2> keep = std::move(p.points);
    p = style;
    p.points = std::move(keep);
    return p.points;
  }
  /// The next item styled as `style` (whose text is ignored), keeping the storage of a reused
  /// label's text: the caller assigns it to the returned string.
  std::string& text(const Text& style) {
    Text& t = next<Text>();
    std::string keep = std::move(t.text);
    t = style;
    t.text = std::move(keep);
    return t.text;
  }

 private:
  static void reset(Polyline& p) {
    std::vector<Vec2> keep = std::move(p.points);
    keep.clear();
    p = Polyline{};
    p.points = std::move(keep);
  }
  static void reset(Text& t) {
    std::string keep = std::move(t.text);
    keep.clear();
    t = Text{};
    t.text = std::move(keep);
  }
  template <class T>
  static void reset(T& item) {
    item = T{};
  }

  Scene& scene_;
  std::size_t next_{0};
};

// The caption text into buf (no allocation): time, controller and the endpoint error in mm
// (in m from 1 m up).
void format_caption(char* buf, std::size_t size, double time, const std::string& controller,
                    std::optional<double> error_m) {
  int n = std::snprintf(buf, size, "t = %.3f s   %s", time, controller.c_str());
  if (!error_m || n < 0 || static_cast<std::size_t>(n) >= size) return;
  if (*error_m < 1.0)
    std::snprintf(buf + n, size - n, "   endpoint error %.3f mm", *error_m * 1e3);
  else
    std::snprintf(buf + n, size - n, "   endpoint error %.3f m", *error_m);
}

}  // namespace

ArmStyle ArmStyle::for_size(int width, int height) {
  ArmStyle s;
  // Sizes scale with the shorter side; 480 px gives the defaults.
  const double k = std::max(0.5, std::min(width, height) / 480.0);
  s.link_px *= k;
  s.joint_px *= k;
  s.tip_px *= k;
  s.com_px *= k;
  s.line_px = std::max(1.0, s.line_px * k);
  s.dash_px *= k;
  s.gap_px *= k;
  s.font_px = std::max(10.0, s.font_px * k);
  s.force_px *= k;
  s.margin_px *= k;
  return s;
}

double caption_band_px(const ArmStyle& style, const TextMetrics& metrics) {
  // the caption box, its padding above and below the text, and a gap below it
  return style.caption_inset_px + style.caption_pad_y_px + metrics.line_height(style.font_px) +
         style.caption_pad_y_px + style.caption_gap_px;
}

Box run_extent(const RenderInput& input) {
  Box box = Box::none();
  box.add({0.0, 0.0});  // the base
  const StateLog& log = *input.log;
  const int qi = log.index("q");
  Kinematics kin(input.arm);
  for (std::size_t k = 0; k < log.frames(); ++k) {
    forward_kinematics(input.arm, kin, log.at(qi, k));
    for (Eigen::Index j = 0; j < kin.joint_pos.cols(); ++j)
      box.add(to_vec2(kin.joint_pos.col(j)));
  }
  for (const Eigen::Vector2d& p : input.reference)
    box.add(to_vec2(p));
  for (const TargetMark& t : input.targets)
    box.add(to_vec2(t.pos), t.tolerance);
  return box;
}

View frame_view(const Box& extent, int width, int height, const ArmStyle& style,
                const TextMetrics& metrics) {
  const double band = caption_band_px(style, metrics);
  View v = fit_view(extent, width, static_cast<int>(std::lround(height - band)), style.margin_px);
  v.offset.y += band;
  return v;
}

std::string frame_caption(double time, const std::string& controller,
                          std::optional<double> error_m) {
  char buf[256];
  format_caption(buf, sizeof buf, time, controller, error_m);
  return buf;
}

void target_label(const std::vector<TargetMark>& targets, std::size_t i, std::string& out) {
  if (!targets[i].label.empty())
    out.assign(targets[i].label);
  else if (targets.size() == 1)
    out.assign("target");
  else
    out.assign("target " + std::to_string(i + 1));
}

namespace {

// Base drawing, in link widths: the block's half width and depth, the hatch strokes' length,
// the width of the base segment from the origin to joint 1.
constexpr double kBaseHalfWidth = 1.4;
constexpr double kBaseDepth = 0.8;
constexpr double kHatchLength = 0.5;
constexpr double kBaseSegment = 0.6;
// Target and force labels are this fraction of the caption's font size.
constexpr double kLabelScale = 0.9;
// A target label whose direction has |x| (|y|) beyond this is aligned on that side, else
// centred (about 22° either side of an axis).
constexpr double kAlignSlope = 0.38;

// Whether a segment (pixels) comes within `clearance` px of box b: sampled every half pixel.
bool segment_near_box(Vec2 a, Vec2 c, const LabelBox& b, double clearance) {
  const double len = std::hypot(c.x - a.x, c.y - a.y);
  const int n = std::max(1, static_cast<int>(std::ceil(2.0 * len)));
  for (int k = 0; k <= n; ++k) {
    const double u = static_cast<double>(k) / n;
    const double x = a.x + u * (c.x - a.x), y = a.y + u * (c.y - a.y);
    if (x >= b.min.x - clearance && x <= b.max.x + clearance && y >= b.min.y - clearance &&
        y <= b.max.y + clearance)
      return true;
  }
  return false;
}

// The whole task reference, dashed grey, under everything else.
void add_reference(ItemWriter& w, const FrameSetup& setup) {
  if (setup.reference.size() < 2) return;
  const ArmStyle& st = setup.style;
  w.polyline({.width_px = st.line_px,
              .color = palette::reference,
              .dash_px = st.dash_px,
              .gap_px = st.gap_px})
      .assign(setup.reference.begin(), setup.reference.end());
}

// Targets: tolerance ring (world radius), centre dot and a label outside the ring along its
// label direction.
void add_targets(ItemWriter& w, const FrameSetup& setup) {
  const ArmStyle& st = setup.style;
  for (std::size_t i = 0; i < setup.targets.size(); ++i) {
    const TargetMark& t = setup.targets[i];
    w.add(Ring{.center = to_vec2(t.pos),
               .radius_world = t.tolerance,
               .width_px = st.target_ring_px,
               .color = t.color});
    w.add(Disk{.center = to_vec2(t.pos), .radius_px = st.target_dot_px, .color = t.color});
    const double r_px = t.tolerance * setup.view.scale + st.target_ring_px + st.target_label_gap_px;
    const Vec2 c = setup.view.to_pixel(to_vec2(t.pos));
    const Vec2 d = i < setup.label_dirs.size() ? setup.label_dirs[i] : Vec2{0.0, 1.0};
    const LabelPlacement at = label_towards({c.x + r_px * d.x, c.y + r_px * d.y}, d);
    target_label(setup.targets, i,
                 w.text({.anchor = at.anchor,
                         .size_px = kLabelScale * st.font_px,
                         .color = t.color,
                         .halign = at.halign,
                         .valign = at.valign}));
  }
}

// The endpoint's trail so far.
void add_trail(ItemWriter& w, const FrameSetup& setup, const FrameState& state) {
  if (!setup.trail || state.trail.size() < 2) return;
  w.polyline({.width_px = setup.style.line_px, .color = palette::path})
      .assign(state.trail.begin(), state.trail.end());
}

// The base: a block under the origin on a hatched ground line, then the base segment to
// joint 1 when the base has a length.
void add_base(ItemWriter& w, const ArmModel& arm, const FrameSetup& setup, const Kinematics& kin) {
  const ArmStyle& st = setup.style;
  const Vec2 o = setup.view.to_pixel({0.0, 0.0});
  const double half = kBaseHalfWidth * st.link_px, depth = kBaseDepth * st.link_px;
  const double ground = o.y + depth;
  w.add(Rect{.min = {o.x - half, o.y},
             .max = {o.x + half, ground},
             .fill = palette::base,
             .space = Space::pixel});
  w.polyline({.width_px = st.ground_px, .color = palette::base, .space = Space::pixel})
      .assign({{o.x - half - st.ground_overhang_px, ground},
               {o.x + half + st.ground_overhang_px, ground}});
  const double hatch = kHatchLength * st.link_px;
  for (int i = 0; i < st.hatches; ++i) {
    const double x = o.x - half + (2.0 * half) * i / (st.hatches - 1);
    w.polyline({.width_px = st.hatch_px, .color = palette::base, .space = Space::pixel})
        .assign({{x, ground}, {x - hatch, ground + hatch}});
  }
  if (arm.base_length() > 0.0)
    w.polyline({.width_px = kBaseSegment * st.link_px, .color = palette::base})
        .assign({{0.0, 0.0}, to_vec2(kin.joint_pos.col(0))});
}

// Links as capsules in their palette colours, then joints and the endpoint on top, then
// (with show_com) each centre of mass as a black disk with a white centre.
void add_arm(ItemWriter& w, const ArmModel& arm, const FrameSetup& setup, const Kinematics& kin) {
  const ArmStyle& st = setup.style;
  const int n = arm.dof();
  for (int i = 0; i < n; ++i)
    w.polyline({.width_px = st.link_px, .color = palette::cycle(i)})
        .assign({to_vec2(kin.joint_pos.col(i)), to_vec2(kin.joint_pos.col(i + 1))});
  for (int i = 0; i < n; ++i)
    w.add(Disk{.center = to_vec2(kin.joint_pos.col(i)),
               .radius_px = st.joint_px,
               .color = palette::joint});
  w.add(Disk{
      .center = to_vec2(kin.joint_pos.col(n)), .radius_px = st.tip_px, .color = colors::black});
  if (!setup.show_com) return;
  for (int i = 0; i < n; ++i) {
    const Vec2 com = to_vec2(kin.com_pos.col(i));
    w.add(Disk{.center = com, .radius_px = st.com_px, .color = colors::black});
    w.add(Disk{.center = com, .radius_px = 0.5 * st.com_px, .color = colors::white});
  }
}

// A small ring where the reference is now.
void add_reference_point(ItemWriter& w, const FrameSetup& setup, const FrameState& state) {
  if (!state.reference_point) return;
  w.add(Ring{.center = to_vec2(*state.reference_point),
             .radius_px = setup.style.reference_dot_px,
             .width_px = setup.style.reference_dot_line_px,
             .color = palette::reference});
}

// The endpoint controller's spring equilibrium: a small cyan disk with a black outline (a
// target is a coloured ring with a dot; the reference point a grey ring).
void add_equilibrium(ItemWriter& w, const FrameSetup& setup, const FrameState& state) {
  if (!state.equilibrium) return;
  const Vec2 c = to_vec2(*state.equilibrium);
  w.add(Disk{.center = c, .radius_px = setup.style.equilibrium_px, .color = palette::equilibrium});
  w.add(Ring{.center = c,
             .radius_px = setup.style.equilibrium_px,
             .width_px = setup.style.equilibrium_line_px,
             .color = colors::black});
}

// The active disturbance force as an arrow from the endpoint, scaled to a readable length,
// labelled with its magnitude.
void add_force(ItemWriter& w, const FrameSetup& setup, const FrameState& state,
               const Kinematics& kin, const TextMetrics& metrics) {
  const double f_norm = state.force.norm();
  if (!(f_norm > 0.0 && setup.force_scale > 0.0)) return;
  const ArmStyle& st = setup.style;
  const Eigen::Vector2d tip = kin.endpoint();
  const Vec2 to = to_vec2(tip + setup.force_scale * state.force);
  w.add(Arrow{.from = to_vec2(tip),
              .to = to,
              .width_px = st.force_line_px,
              .head_px = st.force_head_px,
              .color = palette::force});
  const Vec2 end = setup.view.to_pixel(to);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f N", f_norm);
  // Beyond the arrow's tip, turned away from the links when it would sit on one.
  const double size = kLabelScale * st.font_px;
  const LabelPlacement at =
      force_label_placement(kin, setup.view, setup.view.to_pixel(to_vec2(tip)), end,
                            {metrics.width(buf, size), metrics.line_height(size)},
                            st.force_label_gap_px, st.link_px / 2 + 1.0);
  w.text({.anchor = at.anchor,
          .size_px = size,
          .color = palette::force,
          .halign = at.halign,
          .valign = at.valign})
      .assign(buf);
}

// The caption in a framed box at the top left, its edges on pixel centres.
void add_caption(ItemWriter& w, const FrameSetup& setup, const FrameState& state,
                 const TextMetrics& metrics) {
  const ArmStyle& st = setup.style;
  char buf[256];
  format_caption(buf, sizeof buf, state.time, setup.controller, state.error);
  const double inset = st.caption_inset_px;
  const double h = metrics.line_height(st.font_px) + 2 * st.caption_pad_y_px;
  const double w_px = inset + 2 * st.caption_pad_x_px + metrics.width(buf, st.font_px);
  w.add(Rect{.min = {inset + 0.5, inset + 0.5},
             .max = {std::floor(w_px) + 0.5, std::floor(inset + h) + 0.5},
             .fill = palette::caption_box,
             .outline = palette::legend_edge,
             .space = Space::pixel});
  w.text({.anchor = {inset + st.caption_pad_x_px, inset + h / 2},
          .size_px = st.font_px,
          .color = colors::black,
          .valign = VAlign::middle})
      .assign(buf);
}

}  // namespace

LabelPlacement label_towards(Vec2 anchor, Vec2 d) {
  return {.anchor = anchor,
          .halign = d.x > kAlignSlope    ? HAlign::left
                    : d.x < -kAlignSlope ? HAlign::right
                                         : HAlign::center,
          .valign = d.y > kAlignSlope    ? VAlign::top
                    : d.y < -kAlignSlope ? VAlign::bottom
                                         : VAlign::middle};
}

LabelBox label_box(const LabelPlacement& at, double width, double height) {
  const double x0 = at.halign == HAlign::left    ? at.anchor.x
                    : at.halign == HAlign::right ? at.anchor.x - width
                                                 : at.anchor.x - width / 2;
  const double y0 = at.valign == VAlign::top      ? at.anchor.y
                    : at.valign == VAlign::bottom ? at.anchor.y - height
                                                  : at.anchor.y - height / 2;
  return {.min = {x0, y0}, .max = {x0 + width, y0 + height}};
}

LabelPlacement force_label_placement(const Kinematics& kin, const View& view, Vec2 tip_px,
                                     Vec2 end_px, Vec2 size_px, double gap_px,
                                     double clearance_px) {
  double dx = end_px.x - tip_px.x, dy = end_px.y - tip_px.y;
  const double len = std::hypot(dx, dy);
  if (len > 0) {
    dx /= len;
    dy /= len;
  } else {
    dx = 1.0;
    dy = 0.0;
  }
  // The arrow's own direction first, then turned by ±45°, ±90°, ±135° and 180°; each at the
  // gap, then one clearance further out (beyond a link that passes under the arrow's end).
  constexpr std::array<double, 8> turns{0, 45, -45, 90, -90, 135, -135, 180};
  LabelPlacement first{};
  for (std::size_t i = 0; i < 2 * turns.size(); ++i) {
    const double a = turns[i / 2] * std::numbers::pi / 180.0;
    const double r = gap_px + (i % 2 == 0 ? 0.0 : 2.0 * clearance_px);
    const Vec2 u{dx * std::cos(a) - dy * std::sin(a), dx * std::sin(a) + dy * std::cos(a)};
    const LabelPlacement at = label_towards({end_px.x + r * u.x, end_px.y + r * u.y}, u);
    if (i == 0) first = at;
    const LabelBox box = label_box(at, size_px.x, size_px.y);
    bool clear = true;
    for (Eigen::Index j = 0; clear && j + 1 < kin.joint_pos.cols(); ++j)
      clear =
          !segment_near_box(view.to_pixel(to_vec2(kin.joint_pos.col(j))),
                            view.to_pixel(to_vec2(kin.joint_pos.col(j + 1))), box, clearance_px);
    if (clear) return at;
  }
  return first;
}

void build_frame_scene(const ArmModel& arm, const FrameSetup& setup, const FrameState& state,
                       const TextMetrics& metrics, Scene& scene) {
  scene.width = setup.width;
  scene.height = setup.height;
  scene.background = colors::white;
  scene.view = setup.view;
  ItemWriter w(scene);
  // Bottom to top.
  add_reference(w, setup);
  add_targets(w, setup);
  add_trail(w, setup, state);
  add_base(w, arm, setup, *state.kin);
  add_arm(w, arm, setup, *state.kin);
  add_reference_point(w, setup, state);
  add_equilibrium(w, setup, state);
  add_force(w, setup, state, *state.kin, metrics);
  add_caption(w, setup, state, metrics);
}

}  // namespace skelarm::render
