#include "render/scene/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <optional>
#include <utility>

#include "render/scene/palette.hpp"

namespace skelarm::render {

namespace {

// Fraction of the data span added on each side of an automatic axis range (Matplotlib's
// default axes margin), so that extreme points do not sit on the box edges.
constexpr double kRangePad = 0.05;
// Relative slack when deciding whether a multiple of the step lies in the range or which 1-2-5
// factor covers the raw step: absorbs the rounding of lo/step without admitting a real extra tick.
constexpr double kTickSlack = 1e-9;
// Labels switch to a ×10^k multiplier outside [1e-3, 1e5), where plain decimals get long.
constexpr double kPlainLabelMin = 1e-3;
constexpr double kPlainLabelMax = 1e5;

constexpr double kOuterPad = 8.0;         // px around the whole plot
constexpr double kTickLen = 4.0;          // px, tick marks outside the box
constexpr double kTickGap = 3.0;          // px between a tick mark and its label
constexpr double kLegendInset = 8.0;      // px between the legend and the axes box
constexpr double kLegendSample = 28.0;    // px, length of a legend line sample
constexpr double kLegendPadX = 8.0;       // px between the legend frame and its rows, left/right
constexpr double kLegendPadTop = 6.0;     // px above the first legend row
constexpr double kLegendPadBottom = 4.0;  // px below the last legend row
constexpr double kLegendLabelGap = 6.0;   // px between a line sample and its label
constexpr double kSubtitleGap = 4.0;      // px below the subtitle line
constexpr double kNoteDot = 3.5;          // px, radius of a note's marker
constexpr double kNoteGap = 5.0;          // px between a note's marker and its text

// Least pixels per tick interval (y labels are short and stacked; x labels sit side by side).
constexpr double kYTickPx = 45.0;
constexpr double kXTickPx = 80.0;

double pow10(int e) {
  return std::pow(10.0, e);
}

// m·10^e as the nearest double: dividing by an exact power of ten avoids 3·0.1 =
// 0.30000000000000004.
double scaled(double m, int e) {
  return e < 0 ? m / pow10(-e) : m * pow10(e);
}

}  // namespace

AxisTicks nice_ticks(double lo, double hi, int max_ticks) {
  AxisTicks t;
  if (!(hi > lo)) hi = lo + 1.0;
  const double raw = (hi - lo) / std::max(1, max_ticks);
  int e = static_cast<int>(std::floor(std::log10(raw)));
  const double f = raw / pow10(e);
  int m = 10;
  for (const int c : {1, 2, 5})
    if (c >= f * (1.0 - kTickSlack)) {
      m = c;
      break;
    }
  if (m == 10) {
    m = 1;
    ++e;
  }
  t.step = scaled(m, e);

  const double amax = std::max(std::abs(lo), std::abs(hi));
  if (amax > 0.0 && (amax < kPlainLabelMin || amax >= kPlainLabelMax))
    t.exponent = static_cast<int>(std::floor(std::log10(amax)));
  // Labels show k·m·10^(e − exponent) with just the decimals that power needs.
  const int label_e = e - t.exponent;
  const int decimals = std::max(0, -label_e);

  const long k0 = static_cast<long>(std::ceil(lo / t.step - kTickSlack));
  const long k1 = static_cast<long>(std::floor(hi / t.step + kTickSlack));
  for (long k = k0; k <= k1; ++k) {
    const double km = static_cast<double>(k) * m;
    t.values.push_back(scaled(km, e));
    char buf[48];
    const double label_value = k == 0 ? 0.0 : scaled(km, label_e);  // never "-0"
    std::snprintf(buf, sizeof buf, "%.*f", decimals, label_value);
    t.labels.emplace_back(buf);
  }
  return t;
}

Vec2 PlotLayout::to_pixel(Vec2 d) const {
  return {box_min.x + (d.x - x_min) / (x_max - x_min) * (box_max.x - box_min.x),
          box_max.y - (d.y - y_min) / (y_max - y_min) * (box_max.y - box_min.y)};
}

View PlotLayout::view() const {
  View v;
  v.scale = (box_max.x - box_min.x) / (x_max - x_min);
  v.offset = {box_min.x - v.scale * x_min, box_max.y + v.scale * y_min};
  return v;
}

namespace {

std::string exponent_text(int exponent) {
  return "1e" + std::to_string(exponent);
}

double max_label_width(const AxisTicks& t, const TextMetrics& m, double size) {
  double w = 0.0;
  for (const std::string& s : t.labels)
    w = std::max(w, m.width(s, size));
  return w;
}

int clamp_ticks(double pixels, double per_tick) {
  return std::clamp(static_cast<int>(pixels / per_tick), 3, 10);
}

void pad_range(double& lo, double& hi) {
  const double span = hi - lo;
  if (span > 0.0) {
    lo -= kRangePad * span;
    hi += kRangePad * span;
  } else {
    // A constant series: a symmetric range around it (±1 around zero).
    const double half = lo == 0.0 ? 1.0 : std::abs(lo) * kRangePad;
    lo -= half;
    hi += half;
  }
}

}  // namespace

Box data_extent(const PlotSpec& spec) {
  Box box = Box::none();
  const auto take = [&](Vec2 p) {
    if (std::isfinite(p.x) && std::isfinite(p.y)) box.add(p);
  };
  for (const Series& s : spec.series)
    for (const Vec2& p : s.points)
      take(p);
  for (const Vec2& p : spec.include)
    take(p);
  return box;
}

PlotLayout plot_layout(const PlotSpec& spec, const TextMetrics& metrics) {
  const Box extent = data_extent(spec);
  double x0 = extent.min.x, x1 = extent.max.x, y0 = extent.min.y, y1 = extent.max.y;
  if (extent.empty()) x0 = x1 = y0 = y1 = 0.0;
  pad_range(x0, x1);
  pad_range(y0, y1);

  const double f = spec.font_px, fl = 1.1 * f, ft = 1.3 * f;
  const double W = spec.width, H = spec.height;
  PlotLayout L;
  L.x_min = x0;
  L.x_max = x1;
  L.y_min = y0;
  L.y_max = y1;
  // The margins depend on the tick labels, which depend on the box size (and, with equal
  // aspect, on the ranges the box implies): a few passes settle it.
  double box_w = W * 0.8, box_h = H * 0.8;
  // Equal aspect: the data ranges grow to the box's shape, one scale on both axes.
  const auto fit_ranges_and_ticks = [&] {
    if (spec.equal_aspect) {
      const double scale = std::min(box_w / (x1 - x0), box_h / (y1 - y0));
      const double cx = (x0 + x1) / 2, cy = (y0 + y1) / 2;
      L.x_min = cx - box_w / scale / 2;
      L.x_max = cx + box_w / scale / 2;
      L.y_min = cy - box_h / scale / 2;
      L.y_max = cy + box_h / scale / 2;
    }
    L.y_ticks = nice_ticks(L.y_min, L.y_max, clamp_ticks(box_h, kYTickPx));
    L.x_ticks = nice_ticks(L.x_min, L.x_max, clamp_ticks(box_w, kXTickPx));
  };
  for (int pass = 0; pass < 3; ++pass) {
    fit_ranges_and_ticks();
    double top = kOuterPad + 4.0;
    if (!spec.title.empty()) top += metrics.line_height(ft) + 6.0;
    if (!spec.subtitle.empty()) top += metrics.line_height(f) + kSubtitleGap;
    if (L.y_ticks.exponent != 0) top += metrics.line_height(f) + 2.0;
    double bottom = kOuterPad + metrics.line_height(f) + kTickLen + kTickGap;
    if (!spec.x_label.empty()) bottom += metrics.line_height(fl) + 4.0;
    double left = kOuterPad + max_label_width(L.y_ticks, metrics, f) + kTickLen + kTickGap;
    if (!spec.y_label.empty()) left += metrics.line_height(fl) + 6.0;
    const double last_x =
        L.x_ticks.labels.empty() ? 0.0 : metrics.width(L.x_ticks.labels.back(), f);
    const double right = std::max(kOuterPad + 4.0, last_x / 2 + 4.0);
    L.box_min = {std::floor(left) + 0.5, std::floor(top) + 0.5};
    L.box_max = {std::floor(W - right) + 0.5, std::floor(H - bottom) + 0.5};
    box_w = std::max(1.0, L.box_max.x - L.box_min.x);
    box_h = std::max(1.0, L.box_max.y - L.box_min.y);
  }
  // Final ranges for the final box. Tick labels of the final ranges are at most a digit wider
  // than those the margins were measured with; the outer padding absorbs that.
  if (spec.equal_aspect) fit_ranges_and_ticks();
  return L;
}

void decimate_columns(std::span<const Vec2> pixels, std::vector<Vec2>& out) {
  out.clear();
  std::size_t i = 0;
  const std::size_t n = pixels.size();
  while (i < n) {
    const double column = std::floor(pixels[i].x);
    std::size_t j = i, lo = i, hi = i;
    while (j < n && std::floor(pixels[j].x) == column) {
      if (pixels[j].y < pixels[lo].y) lo = j;
      if (pixels[j].y > pixels[hi].y) hi = j;
      ++j;
    }
    // first, extremes and last of the column in their original order, without repeats
    std::array<std::size_t, 4> keep{i, lo, hi, j - 1};
    std::sort(keep.begin(), keep.end());
    for (std::size_t k = 0; k < keep.size(); ++k)
      if (k == 0 || keep[k] != keep[k - 1]) out.push_back(pixels[keep[k]]);
    i = j;
  }
}

void decimate_distance(std::span<const Vec2> pixels, double min_px, std::vector<Vec2>& out) {
  out.clear();
  const double min2 = min_px * min_px;
  for (std::size_t i = 0; i < pixels.size(); ++i) {
    const Vec2 p = pixels[i];
    if (!out.empty() && i + 1 < pixels.size()) {
      const double dx = p.x - out.back().x, dy = p.y - out.back().y;
      if (dx * dx + dy * dy < min2) continue;
    }
    out.push_back(p);
  }
  // Keep the last point exactly, replacing a kept neighbour that lies within min_px of it.
  if (out.size() >= 3) {
    const Vec2 last = out.back(), prev = out[out.size() - 2];
    const double dx = last.x - prev.x, dy = last.y - prev.y;
    if (dx * dx + dy * dy < min2) out.erase(out.end() - 2);
  }
}

namespace {

// Items of one marker of `radius` px at pixel position p.
void add_marker(Scene& scene, Marker marker, Vec2 p, double radius, Color color) {
  const Ring ring{
      .center = p, .radius_px = radius, .width_px = 1.5, .color = color, .space = Space::pixel};
  switch (marker) {
    case Marker::none:
      break;
    case Marker::disk:
      scene.add(Disk{.center = p, .radius_px = radius, .color = color, .space = Space::pixel});
      break;
    case Marker::ring:
      scene.add(ring);
      break;
    case Marker::ring_dot:
      scene.add(ring);
      scene.add(Disk{.center = p,
                     .radius_px = std::max(1.5, radius * 0.3),
                     .color = color,
                     .space = Space::pixel});
      break;
  }
}

// Points every `step` px along a polyline, for scoring legend positions against what is drawn.
void sample_polyline(const std::vector<Vec2>& pts, double step, std::vector<Vec2>& out) {
  for (std::size_t i = 0; i + 1 < pts.size(); ++i) {
    const Vec2 a = pts[i], b = pts[i + 1];
    const double len = std::hypot(b.x - a.x, b.y - a.y);
    const int n = std::max(1, static_cast<int>(len / step));
    for (int k = 0; k < n; ++k) {
      const double u = static_cast<double>(k) / n;
      out.push_back({a.x + u * (b.x - a.x), a.y + u * (b.y - a.y)});
    }
  }
  if (!pts.empty()) out.push_back(pts.back());
}

// Pixel points covered by an underlay/overlay item (for the legend position).
void sample_item(const Item& item, const View& view, std::vector<Vec2>& out) {
  const auto px = [&](Vec2 p, Space s) { return s == Space::world ? view.to_pixel(p) : p; };
  if (const Polyline* l = std::get_if<Polyline>(&item)) {
    std::vector<Vec2> mapped;
    for (const Vec2& p : l->points)
      mapped.push_back(px(p, l->space));
    sample_polyline(mapped, 3.0, out);
  } else if (const Disk* d = std::get_if<Disk>(&item)) {
    out.push_back(px(d->center, d->space));
  } else if (const Ring* r = std::get_if<Ring>(&item)) {
    const Vec2 c = px(r->center, r->space);
    const double rad = r->radius_world > 0 ? r->radius_world * view.scale : r->radius_px;
    for (const Vec2 d : {Vec2{0, 0}, Vec2{1, 0}, Vec2{-1, 0}, Vec2{0, 1}, Vec2{0, -1}})
      out.push_back({c.x + rad * d.x, c.y + rad * d.y});
  }
}

bool x_nondecreasing(const std::vector<Vec2>& pts) {
  for (std::size_t i = 1; i < pts.size(); ++i)
    if (pts[i].x < pts[i - 1].x) return false;
  return true;
}

// Grid and tick positions snap to pixel centres so one-pixel lines stay crisp.
double snap(double v) {
  return std::floor(v) + 0.5;
}

// A one-pixel line in pixel coordinates (grid lines, tick marks).
Polyline pixel_line(std::vector<Vec2> points, Color color) {
  return {.points = std::move(points), .width_px = 1.0, .color = color, .space = Space::pixel};
}

// A label in the axes colour (tick labels, exponents, axis labels).
Text axis_text(Vec2 anchor, std::string text, double size_px, HAlign halign, VAlign valign) {
  return {.anchor = anchor,
          .text = std::move(text),
          .size_px = size_px,
          .color = palette::axis,
          .halign = halign,
          .valign = valign};
}

// Vertical grid lines at the x ticks, horizontal ones at the y ticks, across the axes box.
void add_grid(Scene& scene, const PlotLayout& L) {
  for (const double x : L.x_ticks.values) {
    const double px = snap(L.to_pixel({x, L.y_min}).x);
    scene.add(pixel_line({{px, L.box_min.y}, {px, L.box_max.y}}, palette::grid));
  }
  for (const double y : L.y_ticks.values) {
    const double py = snap(L.to_pixel({L.x_min, y}).y);
    scene.add(pixel_line({{L.box_min.x, py}, {L.box_max.x, py}}, palette::grid));
  }
}

// The part of segment a–b inside the data box of L (Liang–Barsky), nullopt when none is.
std::optional<std::pair<Vec2, Vec2>> clip_segment(Vec2 a, Vec2 b, const PlotLayout& L) {
  double u0 = 0.0, u1 = 1.0;
  const double dx = b.x - a.x, dy = b.y - a.y;
  const std::array<std::pair<double, double>, 4> edges{
      {{-dx, a.x - L.x_min}, {dx, L.x_max - a.x}, {-dy, a.y - L.y_min}, {dy, L.y_max - a.y}}};
  for (const auto& [p, q] : edges) {
    if (p == 0.0) {
      if (q < 0.0) return std::nullopt;
      continue;
    }
    const double u = q / p;
    if (p < 0.0)
      u0 = std::max(u0, u);
    else
      u1 = std::min(u1, u);
    if (u0 > u1) return std::nullopt;
  }
  return std::pair{Vec2{a.x + u0 * dx, a.y + u0 * dy}, Vec2{a.x + u1 * dx, a.y + u1 * dy}};
}

// `items` cut to the data box of L: world segments clipped, world disks outside dropped; other
// items as they are.
std::vector<Item> clip_to_box(const std::vector<Item>& items, const PlotLayout& L) {
  std::vector<Item> out;
  for (const Item& item : items) {
    if (const Polyline* l = std::get_if<Polyline>(&item);
        l && l->space == Space::world && l->points.size() == 2) {
      const auto part = clip_segment(l->points[0], l->points[1], L);
      if (!part) continue;
      Polyline cut = *l;
      cut.points = {part->first, part->second};
      out.emplace_back(std::move(cut));
    } else if (const Disk* d = std::get_if<Disk>(&item); d && d->space == Space::world) {
      const Vec2 c = d->center;
      if (c.x >= L.x_min && c.x <= L.x_max && c.y >= L.y_min && c.y <= L.y_max) out.push_back(item);
    } else {
      out.push_back(item);
    }
  }
  return out;
}

// Underlay or overlay items as given; what they cover goes into `occupied`.
void add_items(Scene& scene, const std::vector<Item>& items, std::vector<Vec2>& occupied) {
  for (const Item& item : items) {
    scene.add(item);
    sample_item(item, scene.view, occupied);
  }
}

// The series, mapped to pixels and thinned without changing the picture (per pixel column
// when x never decreases, by distance otherwise); the drawn points go into `occupied`.
void add_series(Scene& scene, const std::vector<Series>& series, const PlotLayout& L,
                std::vector<Vec2>& occupied) {
  std::vector<Vec2> mapped, thinned;
  for (const Series& s : series) {
    mapped.clear();
    for (const Vec2& p : s.points)
      mapped.push_back(L.to_pixel(p));
    if (s.width_px > 0.0 && mapped.size() >= 2) {
      if (x_nondecreasing(mapped))
        decimate_columns(mapped, thinned);
      else
        decimate_distance(mapped, 0.25, thinned);
      sample_polyline(thinned, 3.0, occupied);
      scene.add(Polyline{.points = thinned,
                         .width_px = s.width_px,
                         .color = s.color,
                         .dash_px = s.dash_px,
                         .gap_px = s.gap_px,
                         .space = Space::pixel});
    }
    if (s.marker != Marker::none)
      for (const Vec2& p : mapped) {
        add_marker(scene, s.marker, p, s.marker_px, s.color);
        occupied.push_back(p);
      }
  }
}

// The axes box, the tick marks outside it with their labels, and the "1eK" factor of axes
// whose labels are scaled.
void add_axes(Scene& scene, const PlotSpec& spec, const PlotLayout& L) {
  const double f = spec.font_px;
  scene.add(Polyline{
      .points = {L.box_min, {L.box_max.x, L.box_min.y}, L.box_max, {L.box_min.x, L.box_max.y}},
      .width_px = 1.0,
      .color = palette::axis,
      .closed = true,
      .space = Space::pixel});
  for (std::size_t i = 0; i < L.x_ticks.values.size(); ++i) {
    const double px = snap(L.to_pixel({L.x_ticks.values[i], L.y_min}).x);
    scene.add(pixel_line({{px, L.box_max.y}, {px, L.box_max.y + kTickLen}}, palette::axis));
    scene.add(axis_text({px, L.box_max.y + kTickLen + kTickGap}, L.x_ticks.labels[i], f,
                        HAlign::center, VAlign::top));
  }
  for (std::size_t i = 0; i < L.y_ticks.values.size(); ++i) {
    const double py = snap(L.to_pixel({L.x_min, L.y_ticks.values[i]}).y);
    scene.add(pixel_line({{L.box_min.x - kTickLen, py}, {L.box_min.x, py}}, palette::axis));
    scene.add(axis_text({L.box_min.x - kTickLen - kTickGap, py}, L.y_ticks.labels[i], f,
                        HAlign::right, VAlign::middle));
  }
  if (L.y_ticks.exponent != 0)
    scene.add(axis_text({L.box_min.x, L.box_min.y - 3.0}, exponent_text(L.y_ticks.exponent), f,
                        HAlign::left, VAlign::bottom));
  if (L.x_ticks.exponent != 0)
    scene.add(axis_text({L.box_max.x, spec.height - kOuterPad}, exponent_text(L.x_ticks.exponent),
                        f, HAlign::right, VAlign::bottom));
}

// The x label centred under the box, the y label turned upright at the left edge, the bold
// title centred at the top.
void add_labels(Scene& scene, const PlotSpec& spec, const PlotLayout& L,
                const TextMetrics& metrics) {
  const double fl = 1.1 * spec.font_px, ft = 1.3 * spec.font_px;
  const double cx = (L.box_min.x + L.box_max.x) / 2, cy = (L.box_min.y + L.box_max.y) / 2;
  if (!spec.x_label.empty())
    scene.add(
        axis_text({cx, spec.height - kOuterPad}, spec.x_label, fl, HAlign::center, VAlign::bottom));
  if (!spec.y_label.empty()) {
    Text y = axis_text({kOuterPad, cy}, spec.y_label, fl, HAlign::center, VAlign::top);
    y.rotate_90 = true;
    scene.add(std::move(y));
  }
  if (!spec.title.empty())
    scene.add(Text{.anchor = {spec.width / 2.0, kOuterPad},
                   .text = spec.title,
                   .size_px = ft,
                   .color = colors::black,
                   .halign = HAlign::center,
                   .valign = VAlign::top,
                   .bold = true});
  if (!spec.subtitle.empty()) {
    const double y = kOuterPad + (spec.title.empty() ? 0.0 : metrics.line_height(ft) + 6.0);
    scene.add(
        axis_text({spec.width / 2.0, y}, spec.subtitle, spec.font_px, HAlign::center, VAlign::top));
  }
}

// The shaded bands as pixel rectangles clipped to the axes box.
void add_bands(Scene& scene, const std::vector<PlotBand>& bands, const PlotLayout& L) {
  for (const PlotBand& b : bands) {
    Vec2 lo = L.box_min, hi = L.box_max;
    if (b.along_x) {
      lo.x = std::max(L.box_min.x, L.to_pixel({b.lo, L.y_min}).x);
      hi.x = std::min(L.box_max.x, L.to_pixel({b.hi, L.y_min}).x);
    } else {
      lo.y = std::max(L.box_min.y, L.to_pixel({L.x_min, b.hi}).y);
      hi.y = std::min(L.box_max.y, L.to_pixel({L.x_min, b.lo}).y);
    }
    if (!(hi.x > lo.x && hi.y > lo.y)) continue;
    scene.add(Rect{.min = lo, .max = hi, .fill = b.color, .space = Space::pixel});
  }
}

// Each note: a disk at its point and its text beside it, towards the box's centre; what they
// cover goes into `occupied`.
void add_notes(Scene& scene, const PlotSpec& spec, const PlotLayout& L,
               std::vector<Vec2>& occupied) {
  const double cx = (L.box_min.x + L.box_max.x) / 2, cy = (L.box_min.y + L.box_max.y) / 2;
  for (const PlotNote& n : spec.notes) {
    const Vec2 p = L.to_pixel(n.at);
    scene.add(Disk{.center = p, .radius_px = kNoteDot, .color = n.color, .space = Space::pixel});
    const bool right = p.x <= cx, below = p.y <= cy;
    const double dx = right ? kNoteGap : -kNoteGap, dy = below ? kNoteGap : -kNoteGap;
    scene.add(Text{.anchor = {p.x + dx, p.y + dy},
                   .text = n.text,
                   .size_px = spec.font_px,
                   .color = n.color,
                   .halign = right ? HAlign::left : HAlign::right,
                   .valign = below ? VAlign::top : VAlign::bottom});
    occupied.push_back(p);
    occupied.push_back({p.x + dx * 8, p.y + dy * 2});
  }
}

// The legend's rows: spec.legend when given, else one per labelled series.
std::vector<LegendEntry> legend_entries(const PlotSpec& spec) {
  if (spec.legend) return *spec.legend;
  std::vector<LegendEntry> entries;
  for (const Series& s : spec.series)
    if (!s.label.empty())
      entries.push_back({.label = s.label,
                         .color = s.color,
                         .width_px = s.width_px,
                         .dash_px = s.dash_px,
                         .gap_px = s.gap_px,
                         .marker = s.marker,
                         .marker_px = s.marker_px});
  return entries;
}

// Top-left corner of a w × h legend: of the four inset corners of the axes box, the one whose
// legend covers the fewest drawn points (ties: upper right, upper left, lower left, lower right).
Vec2 legend_corner(const PlotLayout& L, double w, double h, const std::vector<Vec2>& occupied) {
  const std::array<Vec2, 4> corners{{
      {L.box_max.x - kLegendInset - w, L.box_min.y + kLegendInset},      // upper right
      {L.box_min.x + kLegendInset, L.box_min.y + kLegendInset},          // upper left
      {L.box_min.x + kLegendInset, L.box_max.y - kLegendInset - h},      // lower left
      {L.box_max.x - kLegendInset - w, L.box_max.y - kLegendInset - h},  // lower right
  }};
  Vec2 best = corners[0];
  long best_count = std::numeric_limits<long>::max();
  for (const Vec2& c : corners) {
    long count = 0;
    for (const Vec2& p : occupied)
      if (p.x >= c.x && p.x <= c.x + w && p.y >= c.y && p.y <= c.y + h) ++count;
    if (count < best_count) {
      best_count = count;
      best = c;
    }
  }
  return best;
}

// The legend: a white framed box of one row per entry (line sample and/or marker, then the
// label) in the corner that hides the least of the plot.
void add_legend(Scene& scene, const std::vector<LegendEntry>& entries, double f,
                const PlotLayout& L, const TextMetrics& metrics,
                const std::vector<Vec2>& occupied) {
  const double row = 1.5 * f;
  double label_w = 0.0;
  for (const LegendEntry& e : entries)
    label_w = std::max(label_w, metrics.width(e.label, f));
  const double w = kLegendPadX + kLegendSample + kLegendLabelGap + label_w + kLegendPadX;
  const double h = kLegendPadTop + row * static_cast<double>(entries.size()) + kLegendPadBottom;
  const Vec2 corner = legend_corner(L, w, h, occupied);
  const Vec2 o{snap(corner.x), snap(corner.y)};
  scene.add(Rect{.min = o,
                 .max = {o.x + std::floor(w), o.y + std::floor(h)},
                 .fill = colors::white,
                 .outline = palette::legend_edge,
                 .outline_px = 1.0,
                 .space = Space::pixel});
  for (std::size_t i = 0; i < entries.size(); ++i) {
    const LegendEntry& e = entries[i];
    const double y = o.y + kLegendPadTop + row * (static_cast<double>(i) + 0.5);
    const double x = o.x + kLegendPadX;
    if (e.width_px > 0.0)
      scene.add(Polyline{.points = {{x, y}, {x + kLegendSample, y}},
                         .width_px = e.width_px,
                         .color = e.color,
                         .dash_px = e.dash_px,
                         .gap_px = e.gap_px,
                         .space = Space::pixel});
    add_marker(scene, e.marker, {x + kLegendSample / 2, y}, e.marker_px, e.color);
    scene.add(axis_text({x + kLegendSample + kLegendLabelGap, y}, e.label, f, HAlign::left,
                        VAlign::middle));
  }
}

}  // namespace

Scene plot_scene(const PlotSpec& spec, const TextMetrics& metrics, PlotLayout* layout_out) {
  const PlotLayout L = plot_layout(spec, metrics);
  if (layout_out) *layout_out = L;
  Scene scene;
  scene.width = spec.width;
  scene.height = spec.height;
  scene.background = colors::white;
  if (spec.equal_aspect) scene.view = L.view();

  // Bottom to top: grid, bands, underlay, series, overlay, notes, axes, labels, legend. What the
  // underlay, series and overlay cover decides the legend's corner.
  if (spec.grid) add_grid(scene, L);
  add_bands(scene, spec.bands, L);
  std::vector<Vec2> occupied;
  add_items(scene, spec.clip_underlay ? clip_to_box(spec.underlay, L) : spec.underlay, occupied);
  add_series(scene, spec.series, L, occupied);
  add_items(scene, spec.overlay, occupied);
  add_notes(scene, spec, L, occupied);
  add_axes(scene, spec, L);
  add_labels(scene, spec, L, metrics);
  const std::vector<LegendEntry> entries = legend_entries(spec);
  if (!entries.empty()) add_legend(scene, entries, spec.font_px, L, metrics, occupied);
  return scene;
}

}  // namespace skelarm::render
