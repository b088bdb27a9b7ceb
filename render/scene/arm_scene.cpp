#include "render/scene/arm_scene.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <stdexcept>

#include "engine/base/text.hpp"
#include "render/scene/palette.hpp"

namespace skelarm::render {

namespace {

Vec2 vec(const Eigen::Vector2d& p) {
  return {p.x(), p.y()};
}

// Frame rates within this relative distance of the log rate count as "every log frame".
constexpr double kRateSlack = 1e-9;
// Reference paths and trails are thinned to points this far apart on screen: below the width
// of the drawn line, so the thinning cannot be seen.
constexpr double kThinPx = 0.5;
// Lightness of the ghosted poses of path.png: the first pose is mixed this much towards white,
// the last `kGhostLast`, so later poses read darker.
constexpr double kGhostFirst = 0.78;
constexpr double kGhostLast = 0.5;

double median_step(const std::vector<double>& t) {
  std::vector<double> d;
  d.reserve(t.size());
  for (std::size_t i = 1; i < t.size(); ++i)
    d.push_back(t[i] - t[i - 1]);
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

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

void thin_world(const std::vector<Eigen::Vector2d>& pts, const View& view, std::vector<Vec2>& out) {
  out.clear();
  Trail t(view, kThinPx);
  for (const Eigen::Vector2d& p : pts)
    t.add(vec(p));
  out.assign(t.points().begin(), t.points().end());
}

// The pixel direction in which target `c`'s label goes: along the reference's arrival at the
// target (from `lookback_px` before its closest approach), away from the side the endpoint
// comes from; straight down without a reference.
Vec2 label_direction(const std::vector<Vec2>& reference, const View& view, Vec2 target,
                     double lookback_px) {
  const Vec2 c = view.to_pixel(target);
  std::size_t k = 0;
  double best = 1e300;
  for (std::size_t r = 0; r < reference.size(); ++r) {
    const Vec2 p = view.to_pixel(reference[r]);
    const double dd = (p.x - c.x) * (p.x - c.x) + (p.y - c.y) * (p.y - c.y);
    if (dd < best) best = dd, k = r;
  }
  for (std::size_t r = std::min(k + 1, reference.size()); r-- > 0;) {
    const Vec2 from = view.to_pixel(reference[r]);
    const double len = std::hypot(c.x - from.x, c.y - from.y);
    if (len > lookback_px) return {(c.x - from.x) / len, (c.y - from.y) / len};
  }
  return {0.0, 1.0};
}

double text_height(const TextMetrics& m, double size) {
  return m.ascent(size) + m.descent(size);
}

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

std::vector<double> frame_times(const std::vector<double>& log_time, double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps))
    throw std::invalid_argument("fps must be a positive number, got " + format_number(fps));
  if (log_time.size() <= 1) return log_time;
  const double t0 = log_time.front(), span = log_time.back() - t0;
  if (fps * median_step(log_time) >= 1.0 - kRateSlack) return log_time;
  const long last = static_cast<long>(std::floor(span * fps + 1e-9));
  std::vector<double> t;
  t.reserve(static_cast<std::size_t>(last) + 1);
  for (long j = 0; j <= last; ++j)
    t.push_back(t0 + static_cast<double>(j) / fps);
  return t;
}

TimeCursor locate(const std::vector<double>& times, double t, std::size_t hint) {
  const std::size_t n = times.size();
  if (n <= 1 || t <= times.front()) return {0, 0.0};
  if (t >= times.back()) return {n - 2, 1.0};
  std::size_t k = hint < n - 1 ? hint : 0;
  if (times[k] > t) k = 0;
  // In-order lookups advance a step or two; anything else falls back to a binary search.
  for (int step = 0; step < 4 && times[k + 1] < t; ++step)
    ++k;
  if (!(times[k] <= t && t <= times[k + 1]))
    k = static_cast<std::size_t>(std::upper_bound(times.begin(), times.end(), t) - times.begin()) -
        1;
  const double a = (t - times[k]) / (times[k + 1] - times[k]);
  return {k, a};
}

void interpolate_row(const StateLog& log, int channel, TimeCursor c,
                     Eigen::Ref<Eigen::VectorXd> out) {
  const auto a = log.at(channel, c.k);
  if (log.frames() == 1 || c.a == 0.0) {
    out = a;
    return;
  }
  const auto b = log.at(channel, c.k + 1);
  if (c.a == 1.0) {
    out = b;
    return;
  }
  out = (1.0 - c.a) * a + c.a * b;
}

void Trail::add(Vec2 p) {
  if (points_.size() >= 2) {
    // The newest point replaces the previous newest while that one is closer than min_px
    // to the last point kept before it.
    const Vec2 a = view_.to_pixel(points_[points_.size() - 2]);
    const Vec2 b = view_.to_pixel(points_.back());
    const double dx = b.x - a.x, dy = b.y - a.y;
    if (dx * dx + dy * dy < min_px_ * min_px_) {
      points_.back() = p;
      return;
    }
  }
  points_.push_back(p);
}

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
  return style.caption_inset_px + style.caption_pad_y_px + text_height(metrics, style.font_px) +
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
      box.add(vec(kin.joint_pos.col(j)));
  }
  for (const Eigen::Vector2d& p : input.reference)
    box.add(vec(p));
  for (const TargetMark& t : input.targets)
    box.add(vec(t.pos), t.tolerance);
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

// Target i's label text: its own, else "target" (one target) or "target <i+1>".
void target_label(const FrameSetup& setup, std::size_t i, std::string& out) {
  const TargetMark& t = setup.targets[i];
  if (!t.label.empty())
    out.assign(t.label);
  else if (setup.targets.size() == 1)
    out.assign("target");
  else
    out.assign("target " + std::to_string(i + 1));
}

// Targets: tolerance ring (world radius), centre dot and a label outside the ring along its
// label direction.
void add_targets(ItemWriter& w, const FrameSetup& setup) {
  const ArmStyle& st = setup.style;
  for (std::size_t i = 0; i < setup.targets.size(); ++i) {
    const TargetMark& t = setup.targets[i];
    w.add(Ring{.center = vec(t.pos),
               .radius_world = t.tolerance,
               .width_px = st.target_ring_px,
               .color = t.color});
    w.add(Disk{.center = vec(t.pos), .radius_px = st.target_dot_px, .color = t.color});
    const double r_px = t.tolerance * setup.view.scale + st.target_ring_px + st.target_label_gap_px;
    const Vec2 c = setup.view.to_pixel(vec(t.pos));
    const Vec2 d = i < setup.label_dirs.size() ? setup.label_dirs[i] : Vec2{0.0, 1.0};
    const HAlign h = d.x > kAlignSlope    ? HAlign::left
                     : d.x < -kAlignSlope ? HAlign::right
                                          : HAlign::center;
    const VAlign v = d.y > kAlignSlope    ? VAlign::top
                     : d.y < -kAlignSlope ? VAlign::bottom
                                          : VAlign::middle;
    target_label(setup, i,
                 w.text({.anchor = {c.x + r_px * d.x, c.y + r_px * d.y},
                         .size_px = kLabelScale * st.font_px,
                         .color = t.color,
                         .halign = h,
                         .valign = v}));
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
        .assign({{0.0, 0.0}, vec(kin.joint_pos.col(0))});
}

// Links as capsules in their palette colours, then joints and the endpoint on top, then
// (with show_com) each centre of mass as a black disk with a white centre.
void add_arm(ItemWriter& w, const ArmModel& arm, const FrameSetup& setup, const Kinematics& kin) {
  const ArmStyle& st = setup.style;
  const int n = arm.dof();
  for (int i = 0; i < n; ++i)
    w.polyline({.width_px = st.link_px, .color = palette::cycle(i)})
        .assign({vec(kin.joint_pos.col(i)), vec(kin.joint_pos.col(i + 1))});
  for (int i = 0; i < n; ++i)
    w.add(Disk{
        .center = vec(kin.joint_pos.col(i)), .radius_px = st.joint_px, .color = palette::joint});
  w.add(Disk{.center = vec(kin.joint_pos.col(n)), .radius_px = st.tip_px, .color = colors::black});
  if (!setup.show_com) return;
  for (int i = 0; i < n; ++i) {
    const Vec2 com = vec(kin.com_pos.col(i));
    w.add(Disk{.center = com, .radius_px = st.com_px, .color = colors::black});
    w.add(Disk{.center = com, .radius_px = 0.5 * st.com_px, .color = colors::white});
  }
}

// A small ring where the reference is now.
void add_reference_point(ItemWriter& w, const FrameSetup& setup, const FrameState& state) {
  if (!state.reference_point) return;
  w.add(Ring{.center = vec(*state.reference_point),
             .radius_px = setup.style.reference_dot_px,
             .width_px = setup.style.reference_dot_line_px,
             .color = palette::reference});
}

// The active disturbance force as an arrow from the endpoint, scaled to a readable length,
// labelled with its magnitude.
void add_force(ItemWriter& w, const FrameSetup& setup, const FrameState& state,
               const Kinematics& kin) {
  const double f_norm = state.force.norm();
  if (!(f_norm > 0.0 && setup.force_scale > 0.0)) return;
  const ArmStyle& st = setup.style;
  const Eigen::Vector2d tip = kin.endpoint();
  const Vec2 to = vec(tip + setup.force_scale * state.force);
  w.add(Arrow{.from = vec(tip),
              .to = to,
              .width_px = st.force_line_px,
              .head_px = st.force_head_px,
              .color = palette::force});
  const Vec2 end = setup.view.to_pixel(to);
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f N", f_norm);
  w.text({.anchor = {end.x + st.force_label_gap_px, end.y},
          .size_px = kLabelScale * st.font_px,
          .color = palette::force,
          .valign = VAlign::middle})
      .assign(buf);
}

// The caption in a framed box at the top left, its edges on pixel centres.
void add_caption(ItemWriter& w, const FrameSetup& setup, const FrameState& state,
                 const TextMetrics& metrics) {
  const ArmStyle& st = setup.style;
  char buf[256];
  format_caption(buf, sizeof buf, state.time, setup.controller, state.error);
  const double inset = st.caption_inset_px;
  const double h = text_height(metrics, st.font_px) + 2 * st.caption_pad_y_px;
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
  add_force(w, setup, state, *state.kin);
  add_caption(w, setup, state, metrics);
}

FrameSequence::FrameSequence(const RenderInput& input, const SceneOptions& options,
                             const TextMetrics& metrics)
    : input_(&input), metrics_(&metrics), kin_(input.arm), trail_(View{}, kThinPx) {
  if (input.log == nullptr) throw std::invalid_argument("render input has no log");
  const StateLog& log = *input.log;
  if (log.frames() == 0) throw std::invalid_argument("the log has no frames to render");
  q_channel_ = log.find("q");
  if (q_channel_ < 0) throw std::invalid_argument("the log has no q channel to render");
  const int n = input.arm.dof();
  if (std::max(log.info(q_channel_).width, 1) != n)
    throw std::invalid_argument("the log's q has " +
                                std::to_string(std::max(log.info(q_channel_).width, 1)) +
                                " columns but the arm has " + std::to_string(n) + " joints");
  if (!input.reference.empty() && input.reference.size() != log.frames())
    throw std::invalid_argument("the reference has " + std::to_string(input.reference.size()) +
                                " points but the log has " + std::to_string(log.frames()) +
                                " frames");
  f_channel_ = log.find("f_ext");
  if (f_channel_ >= 0 && log.info(f_channel_).width != 2) f_channel_ = -1;

  setup_.width = options.width;
  setup_.height = options.height;
  setup_.style = ArmStyle::for_size(options.width, options.height);
  setup_.view = frame_view(run_extent(input), options.width, options.height, setup_.style, metrics);
  thin_world(input.reference, setup_.view, setup_.reference);
  setup_.targets = input.targets;
  for (const TargetMark& t : input.targets)
    setup_.label_dirs.push_back(
        label_direction(setup_.reference, setup_.view, vec(t.pos), setup_.style.label_lookback_px));
  setup_.controller = input.controller;
  setup_.show_com = options.show_com;
  setup_.trail = options.trail;
  if (f_channel_ >= 0) {
    double f_max = 0.0;
    for (std::size_t k = 0; k < log.frames(); ++k)
      f_max = std::max(f_max, log.at(f_channel_, k).norm());
    if (f_max > 0.0) setup_.force_scale = setup_.style.force_px / setup_.view.scale / f_max;
  }
  times_ = frame_times(log.time(), options.fps);
  q_.resize(n);
  f_.setZero(2);
  trail_ = Trail(setup_.view, kThinPx);
  state_.kin = &kin_;
}

void FrameSequence::state_at(double t) {
  const StateLog& log = *input_->log;
  cursor_ = locate(log.time(), t, cursor_.k);
  interpolate_row(log, q_channel_, cursor_, q_);
  forward_kinematics(input_->arm, kin_, q_);
  state_.time = t;
  // A force is on or off: hold the last frame's value instead of blending across a switch.
  if (f_channel_ >= 0) {
    const std::size_t k = cursor_.a >= 1.0 ? cursor_.k + 1 : cursor_.k;
    state_.force = log.at(f_channel_, std::min(k, log.frames() - 1));
  }
  const Eigen::Vector2d tip = kin_.endpoint();
  error_.reset();
  state_.reference_point.reset();
  if (!input_->reference.empty()) {
    const std::size_t k1 = std::min(cursor_.k + 1, input_->reference.size() - 1);
    const Eigen::Vector2d pr =
        (1.0 - cursor_.a) * input_->reference[cursor_.k] + cursor_.a * input_->reference[k1];
    state_.reference_point = pr;
    error_ = (tip - pr).norm();
  } else if (!input_->targets.empty()) {
    double best = 1e300;
    for (const TargetMark& m : input_->targets)
      best = std::min(best, (tip - m.pos).norm());
    error_ = best;
  }
  state_.error = error_;
}

void FrameSequence::build(std::size_t j, Scene& scene) {
  if (static_cast<long>(j) != last_ + 1) {
    trail_.clear();
    cursor_ = {};
    for (std::size_t i = 0; i < j; ++i) {
      state_at(times_[i]);
      trail_.add(vec(kin_.endpoint()));
    }
  }
  state_at(times_[j]);
  trail_.add(vec(kin_.endpoint()));
  state_.trail = trail_.points();
  build_frame_scene(input_->arm, setup_, state_, *metrics_, scene);
  last_ = static_cast<long>(j);
}

namespace {

// The target's name in the legend: its label, else "target" (one target) or "target <i+1>".
std::string target_name(const std::vector<TargetMark>& targets, std::size_t i) {
  if (!targets[i].label.empty()) return targets[i].label;
  return targets.size() == 1 ? std::string("target") : "target " + std::to_string(i + 1);
}

// `count` ghosted poses under the plot, evenly spaced in time from the first frame to the
// last, later ones darker; the axes include every ghost joint.
void add_ghosts(const RenderInput& input, int count, double link_px, PlotSpec& spec) {
  const StateLog& log = *input.log;
  const int qi = log.index("q");
  const int n = input.arm.dof();
  Kinematics kin(input.arm);
  Eigen::VectorXd q(n);
  for (int g = 0; g < count; ++g) {
    const double u = count == 1 ? 0.0 : static_cast<double>(g) / (count - 1);
    const double t = log.time().front() + u * (log.time().back() - log.time().front());
    interpolate_row(log, qi, locate(log.time(), t), q);
    forward_kinematics(input.arm, kin, q);
    const double light = kGhostFirst + u * (kGhostLast - kGhostFirst);
    for (int i = 0; i < n; ++i)
      spec.underlay.emplace_back(
          Polyline{.points = {vec(kin.joint_pos.col(i)), vec(kin.joint_pos.col(i + 1))},
                   .width_px = link_px,
                   .color = mix(palette::cycle(i), colors::white, light)});
    for (int i = 0; i <= n; ++i) {
      const Disk joint{.center = vec(kin.joint_pos.col(i)),
                       .radius_px = 0.45 * link_px,
                       .color = mix(palette::joint, colors::white, light)};
      spec.underlay.emplace_back(joint);
      spec.include.push_back(joint.center);
    }
  }
}

// The task reference, dashed, lighter and wider than the endpoint path drawn over it, so that
// it shows even where tracking is exact.
Series reference_series(const RenderInput& input, const ArmStyle& st) {
  Series ref{.label = "reference",
             .color = mix(palette::reference, colors::white, 0.3),
             .width_px = 2.5 * st.line_px,
             .dash_px = st.dash_px,
             .gap_px = st.gap_px};
  ref.points.reserve(input.reference.size());
  for (const Eigen::Vector2d& p : input.reference)
    ref.points.push_back(vec(p));
  return ref;
}

// The endpoint's path: FK of every logged q.
Series endpoint_path(const RenderInput& input, const ArmStyle& st) {
  const StateLog& log = *input.log;
  const int qi = log.index("q");
  Series path{.label = "endpoint path", .color = palette::path, .width_px = st.line_px};
  path.points.reserve(log.frames());
  Kinematics kin(input.arm);
  for (std::size_t k = 0; k < log.frames(); ++k) {
    forward_kinematics(input.arm, kin, log.at(qi, k));
    path.points.push_back(vec(kin.endpoint()));
  }
  return path;
}

// A legend row for a line series (no marker).
LegendEntry line_entry(const Series& s) {
  return {.label = s.label,
          .color = s.color,
          .width_px = s.width_px,
          .dash_px = s.dash_px,
          .gap_px = s.gap_px};
}

// Each target as a tolerance ring with a centre dot over the series, inside the axes, and
// a legend row.
void add_target_marks(const RenderInput& input, PlotSpec& spec, std::vector<LegendEntry>& legend) {
  for (std::size_t i = 0; i < input.targets.size(); ++i) {
    const TargetMark& t = input.targets[i];
    const Ring ring{.center = vec(t.pos),
                    .radius_px = 5.0,
                    .radius_world = t.tolerance,
                    .width_px = 2.0,
                    .color = t.color};
    const Disk dot{.center = vec(t.pos), .radius_px = 2.0, .color = t.color};
    spec.overlay.emplace_back(ring);
    spec.overlay.emplace_back(dot);
    spec.include.push_back({t.pos.x() - t.tolerance, t.pos.y() - t.tolerance});
    spec.include.push_back({t.pos.x() + t.tolerance, t.pos.y() + t.tolerance});
    legend.push_back({.label = target_name(input.targets, i),
                      .color = t.color,
                      .width_px = 0.0,
                      .marker = Marker::ring_dot,
                      .marker_px = 5.0});
  }
}

}  // namespace

PlotSpec path_plot_spec(const RenderInput& input, const SceneOptions& options) {
  if (input.log == nullptr) throw std::invalid_argument("render input has no log");
  const StateLog& log = *input.log;
  const ArmStyle st = ArmStyle::for_size(options.width, options.height);
  PlotSpec spec{.width = options.width,
                .height = options.height,
                .title = input.scenario_name.empty()
                             ? input.controller
                             : input.scenario_name + " — " + input.controller,
                .x_label = "x [m]",
                .y_label = "y [m]",
                .include = {{0.0, 0.0}},
                .equal_aspect = true};
  const int ghosts = log.frames() == 0 ? 0 : std::max(0, options.ghosts);
  const double ghost_px = 0.7 * st.link_px;
  add_ghosts(input, ghosts, ghost_px, spec);

  std::vector<LegendEntry> legend;
  if (!input.reference.empty()) {
    spec.series.push_back(reference_series(input, st));
    legend.push_back(line_entry(spec.series.back()));
  }
  Series path = endpoint_path(input, st);
  legend.push_back(line_entry(path));
  if (!path.points.empty()) {
    Series start{.label = "start",
                 .points = {path.points.front()},
                 .color = palette::start,
                 .width_px = 0.0,
                 .marker = Marker::disk,
                 .marker_px = 5.0};
    spec.series.push_back(std::move(path));
    legend.push_back({.label = start.label,
                      .color = start.color,
                      .width_px = 0.0,
                      .marker = Marker::disk,
                      .marker_px = start.marker_px});
    spec.series.push_back(std::move(start));
  }
  add_target_marks(input, spec, legend);
  if (ghosts > 0)
    legend.push_back(
        {.label = "arm poses",
         .color = mix(palette::cycle(0), colors::white, 0.5 * (kGhostFirst + kGhostLast)),
         .width_px = ghost_px});
  spec.legend = std::move(legend);
  return spec;
}

}  // namespace skelarm::render
