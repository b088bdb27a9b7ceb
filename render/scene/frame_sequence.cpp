// The animation of a run: frame times, interpolation of the log, the fixed frame setup and the
// endpoint trail.

#include "render/scene/frame_sequence.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <stdexcept>

#include "engine/base/text.hpp"

namespace skelarm::render {

namespace {

// Frame rates within this relative distance of the log rate count as "every log frame".
constexpr double kRateSlack = 1e-9;
// Reference paths and trails are thinned to points this far apart on screen: below the width
// of the drawn line, so the thinning cannot be seen.
constexpr double kThinPx = 0.5;

double median_step(const std::vector<double>& t) {
  std::vector<double> d;
  d.reserve(t.size());
  for (std::size_t i = 1; i < t.size(); ++i)
    d.push_back(t[i] - t[i - 1]);
  const auto mid = d.begin() + static_cast<std::ptrdiff_t>(d.size() / 2);
  std::nth_element(d.begin(), mid, d.end());
  return *mid;
}

void thin_world(const std::vector<Eigen::Vector2d>& pts, const View& view, std::vector<Vec2>& out) {
  out.clear();
  Trail t(view, kThinPx);
  for (const Eigen::Vector2d& p : pts)
    t.add(to_vec2(p));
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

/// The index of frame_times' last frame when it samples at `fps`, nullopt when it takes every
/// log frame instead.
std::optional<double> last_sampled_frame(const std::vector<double>& log_time, double fps) {
  if (!(fps > 0.0) || !std::isfinite(fps))
    throw std::invalid_argument("fps must be a positive number, got " + format_number(fps));
  if (log_time.size() <= 1) return std::nullopt;
  if (fps * median_step(log_time) >= 1.0 - kRateSlack) return std::nullopt;
  return std::floor((log_time.back() - log_time.front()) * fps + 1e-9);
}

}  // namespace

double planned_frame_count(const std::vector<double>& log_time, double fps) {
  const std::optional<double> last = last_sampled_frame(log_time, fps);
  return last ? *last + 1.0 : static_cast<double>(log_time.size());
}

std::vector<double> frame_times(const std::vector<double>& log_time, double fps) {
  const std::optional<double> last_frame = last_sampled_frame(log_time, fps);
  if (!last_frame) return log_time;
  const long last = static_cast<long>(*last_frame);
  std::vector<double> t;
  t.reserve(static_cast<std::size_t>(last) + 1);
  for (long j = 0; j <= last; ++j)
    t.push_back(log_time.front() + static_cast<double>(j) / fps);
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

void Trail::set_tip(Vec2 p) {
  if (has_tip_)
    points_.back() = p;
  else
    points_.push_back(p);
  has_tip_ = true;
}

void Trail::add(Vec2 p) {
  if (has_tip_) {
    points_.pop_back();
    has_tip_ = false;
  }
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
    setup_.label_dirs.push_back(label_direction(setup_.reference, setup_.view, to_vec2(t.pos),
                                                setup_.style.label_lookback_px));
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
  if (const int e = log.find("equilibrium"); e >= 0 && log.info(e).width == 2) {
    equilibrium_channel_ = e;
    equilibrium_.setZero(2);
  }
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
  state_.equilibrium.reset();
  if (equilibrium_channel_ >= 0) {
    interpolate_row(log, equilibrium_channel_, cursor_, equilibrium_);
    state_.equilibrium = Eigen::Vector2d(equilibrium_[0], equilibrium_[1]);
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

// The endpoint at every log sample from trail_next_ up to time t into the trail (FK of the
// logged q, so the trail is as smooth as the log whatever the frame rate).
void FrameSequence::extend_trail(double t) {
  const StateLog& log = *input_->log;
  const std::vector<double>& time = log.time();
  for (; trail_next_ < log.frames() && time[trail_next_] <= t; ++trail_next_) {
    forward_kinematics(input_->arm, kin_, log.at(q_channel_, trail_next_));
    trail_.add(to_vec2(kin_.endpoint()));
  }
}

void FrameSequence::build(std::size_t j, Scene& scene) {
  if (static_cast<long>(j) != last_ + 1) {
    trail_.clear();
    trail_next_ = 0;
    cursor_ = {};
  }
  extend_trail(times_[j]);
  state_at(times_[j]);
  // The frame's own endpoint, unless a log sample at exactly its time is already the newest.
  if (trail_next_ == 0 || input_->log->time()[trail_next_ - 1] < times_[j])
    trail_.set_tip(to_vec2(kin_.endpoint()));
  state_.trail = trail_.points();
  build_frame_scene(input_->arm, setup_, state_, *metrics_, scene);
  last_ = static_cast<long>(j);
}

}  // namespace skelarm::render
