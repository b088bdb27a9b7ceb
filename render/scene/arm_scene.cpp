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
// target (from 20 px before its closest approach), away from the side the endpoint comes from;
// straight down without a reference.
Vec2 label_direction(const std::vector<Vec2>& reference, const View& view, Vec2 target) {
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
    if (len > 20.0) return {(c.x - from.x) / len, (c.y - from.y) / len};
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
  // box at 8 px from the top, 6 px padding above and below the text, 6 px below the box
  return 8.0 + 6.0 + text_height(metrics, style.font_px) + 6.0 + 6.0;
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

void build_frame_scene(const ArmModel& arm, const FrameSetup& setup, const FrameState& state,
                       const TextMetrics& metrics, Scene& scene) {
  const ArmStyle& st = setup.style;
  const View& view = setup.view;
  const Kinematics& kin = *state.kin;
  scene.width = setup.width;
  scene.height = setup.height;
  scene.background = colors::white;
  scene.view = view;
  ItemWriter w(scene);

  // The whole task reference, dashed grey, under everything else.
  if (setup.reference.size() >= 2) {
    Polyline& r = w.next<Polyline>();
    r.points.assign(setup.reference.begin(), setup.reference.end());
    r.width_px = st.line_px;
    r.color = palette::reference;
    r.dash_px = st.dash_px;
    r.gap_px = st.gap_px;
  }
  // Targets: tolerance ring (world radius), centre dot and label.
  for (std::size_t i = 0; i < setup.targets.size(); ++i) {
    const TargetMark& t = setup.targets[i];
    Ring& ring = w.next<Ring>();
    ring.center = vec(t.pos);
    ring.radius_world = t.tolerance;
    ring.width_px = 2.0;
    ring.color = t.color;
    Disk& dot = w.next<Disk>();
    dot.center = vec(t.pos);
    dot.radius_px = 2.0;
    dot.color = t.color;
    const double r_px = t.tolerance * view.scale + 2.0 + 4.0;
    const Vec2 c = view.to_pixel(vec(t.pos));
    const Vec2 d = i < setup.label_dirs.size() ? setup.label_dirs[i] : Vec2{0.0, 1.0};
    Text& label = w.next<Text>();
    label.anchor = {c.x + r_px * d.x, c.y + r_px * d.y};
    label.halign = d.x > 0.38 ? HAlign::left : d.x < -0.38 ? HAlign::right : HAlign::center;
    label.valign = d.y > 0.38 ? VAlign::top : d.y < -0.38 ? VAlign::bottom : VAlign::middle;
    if (!t.label.empty())
      label.text.assign(t.label);
    else if (setup.targets.size() == 1)
      label.text.assign("target");
    else
      label.text.assign("target " + std::to_string(i + 1));
    label.size_px = 0.9 * st.font_px;
    label.color = t.color;
  }
  // Trail of the endpoint so far.
  if (setup.trail && state.trail.size() >= 2) {
    Polyline& tr = w.next<Polyline>();
    tr.points.assign(state.trail.begin(), state.trail.end());
    tr.width_px = st.line_px;
    tr.color = palette::path;
  }
  // Base: a block under the origin on a hatched ground line, then the base segment.
  {
    const Vec2 o = view.to_pixel({0.0, 0.0});
    const double half = 1.4 * st.link_px, depth = 0.8 * st.link_px;
    Rect& block = w.next<Rect>();
    block.min = {o.x - half, o.y};
    block.max = {o.x + half, o.y + depth};
    block.fill = palette::base;
    block.space = Space::pixel;
    Polyline& ground = w.next<Polyline>();
    ground.points.assign({{o.x - half - 4.0, o.y + depth}, {o.x + half + 4.0, o.y + depth}});
    ground.width_px = 1.5;
    ground.color = palette::base;
    ground.space = Space::pixel;
    const double hatch = 0.5 * st.link_px;
    for (int i = 0; i < 5; ++i) {
      const double x = o.x - half + (2.0 * half) * i / 4.0;
      Polyline& h = w.next<Polyline>();
      h.points.assign({{x, o.y + depth}, {x - hatch, o.y + depth + hatch}});
      h.width_px = 1.0;
      h.color = palette::base;
      h.space = Space::pixel;
    }
    if (arm.base_length() > 0.0) {
      Polyline& b = w.next<Polyline>();
      b.points.assign({{0.0, 0.0}, vec(kin.joint_pos.col(0))});
      b.width_px = 0.6 * st.link_px;
      b.color = palette::base;
    }
  }
  // Links as capsules in their palette colours, then joints and the endpoint on top.
  const int n = arm.dof();
  for (int i = 0; i < n; ++i) {
    Polyline& link = w.next<Polyline>();
    link.points.assign({vec(kin.joint_pos.col(i)), vec(kin.joint_pos.col(i + 1))});
    link.width_px = st.link_px;
    link.color = palette::cycle(i);
  }
  for (int i = 0; i < n; ++i) {
    Disk& j = w.next<Disk>();
    j.center = vec(kin.joint_pos.col(i));
    j.radius_px = st.joint_px;
    j.color = palette::joint;
  }
  {
    Disk& tip = w.next<Disk>();
    tip.center = vec(kin.joint_pos.col(n));
    tip.radius_px = st.tip_px;
    tip.color = colors::black;
  }
  // Centres of mass: a black disk with a white centre.
  if (setup.show_com)
    for (int i = 0; i < n; ++i) {
      const Vec2 com = vec(kin.com_pos.col(i));
      Disk& outer = w.next<Disk>();
      outer.center = com;
      outer.radius_px = st.com_px;
      outer.color = colors::black;
      Disk& inner = w.next<Disk>();
      inner.center = com;
      inner.radius_px = 0.5 * st.com_px;
      inner.color = colors::white;
    }
  // Where the reference is now.
  if (state.reference_point) {
    Ring& r = w.next<Ring>();
    r.center = vec(*state.reference_point);
    r.radius_px = 3.0;
    r.width_px = 1.5;
    r.color = palette::reference;
  }
  // Active disturbance force at the endpoint, scaled to a readable length.
  const double f_norm = state.force.norm();
  if (f_norm > 0.0 && setup.force_scale > 0.0) {
    const Eigen::Vector2d tip = kin.joint_pos.col(n);
    const Vec2 to = vec(tip + setup.force_scale * state.force);
    Arrow& a = w.next<Arrow>();
    a.from = vec(tip);
    a.to = to;
    a.width_px = 3.0;
    a.head_px = 12.0;
    a.color = palette::force;
    Text& label = w.next<Text>();
    const Vec2 end = view.to_pixel(to);
    label.anchor = {end.x + 6.0, end.y};
    char buf[48];
    std::snprintf(buf, sizeof buf, "%.2f N", f_norm);
    label.text.assign(buf);
    label.size_px = 0.9 * st.font_px;
    label.color = palette::force;
    label.valign = VAlign::middle;
  }
  // Caption box at the top left.
  {
    char buf[256];
    format_caption(buf, sizeof buf, state.time, setup.controller, state.error);
    const double h = text_height(metrics, st.font_px) + 12.0;
    Rect& box = w.next<Rect>();
    box.min = {8.5, 8.5};
    box.max = {std::floor(8.0 + 16.0 + metrics.width(buf, st.font_px)) + 0.5,
               std::floor(8.0 + h) + 0.5};
    box.fill = palette::caption_box;
    box.outline = palette::legend_edge;
    box.space = Space::pixel;
    Text& text = w.next<Text>();
    text.text.assign(buf);
    text.size_px = st.font_px;
    text.color = colors::black;
    text.valign = VAlign::middle;
    text.anchor = {8.0 + 8.0, 8.0 + h / 2};
  }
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
    setup_.label_dirs.push_back(label_direction(setup_.reference, setup_.view, vec(t.pos)));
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

PlotSpec path_plot_spec(const RenderInput& input, const SceneOptions& options) {
  if (input.log == nullptr) throw std::invalid_argument("render input has no log");
  const StateLog& log = *input.log;
  const int qi = log.index("q");
  const ArmStyle st = ArmStyle::for_size(options.width, options.height);
  PlotSpec spec;
  spec.width = options.width;
  spec.height = options.height;
  spec.equal_aspect = true;
  spec.x_label = "x [m]";
  spec.y_label = "y [m]";
  spec.title = input.scenario_name.empty() ? input.controller
                                           : input.scenario_name + " — " + input.controller;
  spec.include.push_back({0.0, 0.0});

  // Ghosted poses, evenly spaced in time from the first frame to the last, later ones darker.
  Kinematics kin(input.arm);
  const int n = input.arm.dof();
  const int ghosts = log.frames() == 0 ? 0 : std::max(0, options.ghosts);
  Eigen::VectorXd q(n);
  const double ghost_px = 0.7 * st.link_px;
  for (int g = 0; g < ghosts; ++g) {
    const double u = ghosts == 1 ? 0.0 : static_cast<double>(g) / (ghosts - 1);
    const double t = log.time().front() + u * (log.time().back() - log.time().front());
    interpolate_row(log, qi, locate(log.time(), t), q);
    forward_kinematics(input.arm, kin, q);
    const double light = kGhostFirst + u * (kGhostLast - kGhostFirst);
    for (int i = 0; i < n; ++i) {
      Polyline link;
      link.points = {vec(kin.joint_pos.col(i)), vec(kin.joint_pos.col(i + 1))};
      link.width_px = ghost_px;
      link.color = mix(palette::cycle(i), colors::white, light);
      spec.underlay.emplace_back(std::move(link));
    }
    for (int i = 0; i <= n; ++i) {
      Disk joint;
      joint.center = vec(kin.joint_pos.col(i));
      joint.radius_px = 0.45 * ghost_px;
      joint.color = mix(palette::joint, colors::white, light);
      spec.underlay.emplace_back(joint);
      spec.include.push_back(joint.center);
    }
  }

  std::vector<LegendEntry> legend;
  if (!input.reference.empty()) {
    // Wider than the endpoint path drawn over it, so that it shows even where tracking is exact.
    Series ref{"reference",      {},         mix(palette::reference, colors::white, 0.3),
               2.5 * st.line_px, st.dash_px, st.gap_px};
    ref.points.reserve(input.reference.size());
    for (const Eigen::Vector2d& p : input.reference)
      ref.points.push_back(vec(p));
    legend.push_back({ref.label, ref.color, ref.width_px, ref.dash_px, ref.gap_px});
    spec.series.push_back(std::move(ref));
  }
  Series path{"endpoint path", {}, palette::path, st.line_px};
  path.points.reserve(log.frames());
  for (std::size_t k = 0; k < log.frames(); ++k) {
    forward_kinematics(input.arm, kin, log.at(qi, k));
    path.points.push_back(vec(kin.endpoint()));
  }
  legend.push_back({path.label, path.color, path.width_px});
  if (!path.points.empty()) {
    Series start{"start", {path.points.front()}, palette::start, 0.0};
    start.marker = Marker::disk;
    start.marker_px = 5.0;
    spec.series.push_back(std::move(path));
    legend.push_back({start.label, start.color, 0.0, 0.0, 0.0, Marker::disk, start.marker_px});
    spec.series.push_back(std::move(start));
  }
  for (std::size_t i = 0; i < input.targets.size(); ++i) {
    const TargetMark& t = input.targets[i];
    spec.overlay.push_back(Ring{vec(t.pos), 5.0, t.tolerance, 2.0, t.color});
    spec.overlay.push_back(Disk{vec(t.pos), 2.0, t.color});
    spec.include.push_back({t.pos.x() - t.tolerance, t.pos.y() - t.tolerance});
    spec.include.push_back({t.pos.x() + t.tolerance, t.pos.y() + t.tolerance});
    std::string label = !t.label.empty()            ? t.label
                        : input.targets.size() == 1 ? std::string("target")
                                                    : "target " + std::to_string(i + 1);
    legend.push_back({label, t.color, 0.0, 0.0, 0.0, Marker::ring_dot, 5.0});
  }
  if (ghosts > 0)
    legend.push_back({"arm poses",
                      mix(palette::cycle(0), colors::white, 0.5 * (kGhostFirst + kGhostLast)),
                      ghost_px});
  spec.legend = std::move(legend);
  return spec;
}

}  // namespace skelarm::render
