#include "render/scene/plot.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>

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

constexpr double kOuterPad = 8.0;       // px around the whole plot
constexpr double kTickLen = 4.0;        // px, tick marks outside the box
constexpr double kTickGap = 3.0;        // px between a tick mark and its label
constexpr double kLegendInset = 8.0;    // px between the legend and the axes box
constexpr double kLegendSample = 28.0;  // px, length of a legend line sample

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

double text_height(const TextMetrics& m, double size) {
  return m.ascent(size) + m.descent(size);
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

PlotLayout plot_layout(const PlotSpec& spec, const TextMetrics& metrics) {
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  const auto take = [&](Vec2 p) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
    x0 = std::min(x0, p.x);
    x1 = std::max(x1, p.x);
    y0 = std::min(y0, p.y);
    y1 = std::max(y1, p.y);
  };
  for (const Series& s : spec.series)
    for (const Vec2& p : s.points)
      take(p);
  for (const Vec2& p : spec.include)
    take(p);
  if (!(x1 >= x0)) x0 = x1 = y0 = y1 = 0.0;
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
    if (!spec.title.empty()) top += text_height(metrics, ft) + 6.0;
    if (L.y_ticks.exponent != 0) top += text_height(metrics, f) + 2.0;
    double bottom = kOuterPad + text_height(metrics, f) + kTickLen + kTickGap;
    if (!spec.x_label.empty()) bottom += text_height(metrics, fl) + 4.0;
    double left = kOuterPad + max_label_width(L.y_ticks, metrics, f) + kTickLen + kTickGap;
    if (!spec.y_label.empty()) left += text_height(metrics, fl) + 6.0;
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
  switch (marker) {
    case Marker::none:
      break;
    case Marker::disk:
      scene.add(Disk{p, radius, color, Space::pixel});
      break;
    case Marker::ring:
      scene.add(Ring{p, radius, 0.0, 1.5, color, Space::pixel});
      break;
    case Marker::ring_dot:
      scene.add(Ring{p, radius, 0.0, 1.5, color, Space::pixel});
      scene.add(Disk{p, std::max(1.5, radius * 0.3), color, Space::pixel});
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

}  // namespace

Scene plot_scene(const PlotSpec& spec, const TextMetrics& metrics, PlotLayout* layout_out) {
  const PlotLayout L = plot_layout(spec, metrics);
  if (layout_out) *layout_out = L;
  const double f = spec.font_px, fl = 1.1 * f, ft = 1.3 * f;
  Scene scene;
  scene.width = spec.width;
  scene.height = spec.height;
  scene.background = colors::white;
  if (spec.equal_aspect) scene.view = L.view();

  // Grid and tick positions snap to pixel centres so one-pixel lines stay crisp.
  const auto snap = [](double v) { return std::floor(v) + 0.5; };
  if (spec.grid) {
    for (const double x : L.x_ticks.values) {
      const double px = snap(L.to_pixel({x, L.y_min}).x);
      scene.add(Polyline{
          {{px, L.box_min.y}, {px, L.box_max.y}}, 1.0, palette::grid, false, 0, 0, Space::pixel});
    }
    for (const double y : L.y_ticks.values) {
      const double py = snap(L.to_pixel({L.x_min, y}).y);
      scene.add(Polyline{
          {{L.box_min.x, py}, {L.box_max.x, py}}, 1.0, palette::grid, false, 0, 0, Space::pixel});
    }
  }
  std::vector<Vec2> mapped, thinned, occupied;
  for (const Item& item : spec.underlay) {
    scene.add(item);
    sample_item(item, scene.view, occupied);
  }

  // Series, mapped to pixels and thinned without changing the picture; the thinned points
  // also score the legend positions.
  for (const Series& s : spec.series) {
    mapped.clear();
    for (const Vec2& p : s.points)
      mapped.push_back(L.to_pixel(p));
    if (s.width_px > 0.0 && mapped.size() >= 2) {
      if (x_nondecreasing(mapped))
        decimate_columns(mapped, thinned);
      else
        decimate_distance(mapped, 0.25, thinned);
      sample_polyline(thinned, 3.0, occupied);
      scene.add(Polyline{thinned, s.width_px, s.color, false, s.dash_px, s.gap_px, Space::pixel});
    }
    if (s.marker != Marker::none)
      for (const Vec2& p : mapped) {
        add_marker(scene, s.marker, p, s.marker_px, s.color);
        occupied.push_back(p);
      }
  }
  for (const Item& item : spec.overlay) {
    scene.add(item);
    sample_item(item, scene.view, occupied);
  }

  // Axes box, ticks and labels.
  scene.add(Polyline{{L.box_min, {L.box_max.x, L.box_min.y}, L.box_max, {L.box_min.x, L.box_max.y}},
                     1.0,
                     palette::axis,
                     true,
                     0,
                     0,
                     Space::pixel});
  for (std::size_t i = 0; i < L.x_ticks.values.size(); ++i) {
    const double px = snap(L.to_pixel({L.x_ticks.values[i], L.y_min}).x);
    scene.add(Polyline{{{px, L.box_max.y}, {px, L.box_max.y + kTickLen}},
                       1.0,
                       palette::axis,
                       false,
                       0,
                       0,
                       Space::pixel});
    scene.add(Text{{px, L.box_max.y + kTickLen + kTickGap},
                   L.x_ticks.labels[i],
                   f,
                   palette::axis,
                   HAlign::center,
                   VAlign::top,
                   false,
                   false,
                   Space::pixel});
  }
  for (std::size_t i = 0; i < L.y_ticks.values.size(); ++i) {
    const double py = snap(L.to_pixel({L.x_min, L.y_ticks.values[i]}).y);
    scene.add(Polyline{{{L.box_min.x - kTickLen, py}, {L.box_min.x, py}},
                       1.0,
                       palette::axis,
                       false,
                       0,
                       0,
                       Space::pixel});
    scene.add(Text{{L.box_min.x - kTickLen - kTickGap, py},
                   L.y_ticks.labels[i],
                   f,
                   palette::axis,
                   HAlign::right,
                   VAlign::middle,
                   false,
                   false,
                   Space::pixel});
  }
  if (L.y_ticks.exponent != 0)
    scene.add(Text{{L.box_min.x, L.box_min.y - 3.0},
                   exponent_text(L.y_ticks.exponent),
                   f,
                   palette::axis,
                   HAlign::left,
                   VAlign::bottom,
                   false,
                   false,
                   Space::pixel});
  if (L.x_ticks.exponent != 0)
    scene.add(Text{{L.box_max.x, spec.height - kOuterPad},
                   exponent_text(L.x_ticks.exponent),
                   f,
                   palette::axis,
                   HAlign::right,
                   VAlign::bottom,
                   false,
                   false,
                   Space::pixel});
  const double cx = (L.box_min.x + L.box_max.x) / 2, cy = (L.box_min.y + L.box_max.y) / 2;
  if (!spec.x_label.empty())
    scene.add(Text{{cx, spec.height - kOuterPad},
                   spec.x_label,
                   fl,
                   palette::axis,
                   HAlign::center,
                   VAlign::bottom,
                   false,
                   false,
                   Space::pixel});
  if (!spec.y_label.empty())
    scene.add(Text{{kOuterPad, cy},
                   spec.y_label,
                   fl,
                   palette::axis,
                   HAlign::center,
                   VAlign::top,
                   true,
                   false,
                   Space::pixel});
  if (!spec.title.empty())
    scene.add(Text{{spec.width / 2.0, kOuterPad},
                   spec.title,
                   ft,
                   colors::black,
                   HAlign::center,
                   VAlign::top,
                   false,
                   true,
                   Space::pixel});

  // Legend: the corner of the axes box that covers the fewest drawn points.
  std::vector<LegendEntry> entries;
  if (spec.legend) {
    entries = *spec.legend;
  } else {
    for (const Series& s : spec.series)
      if (!s.label.empty())
        entries.push_back(
            {s.label, s.color, s.width_px, s.dash_px, s.gap_px, s.marker, s.marker_px});
  }
  if (!entries.empty()) {
    const double row = 1.5 * f;
    double label_w = 0.0;
    for (const LegendEntry& e : entries)
      label_w = std::max(label_w, metrics.width(e.label, f));
    const double w = 8.0 + kLegendSample + 6.0 + label_w + 8.0;
    const double h = 6.0 + row * static_cast<double>(entries.size()) + 4.0;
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
    const Vec2 o{std::floor(best.x) + 0.5, std::floor(best.y) + 0.5};
    scene.add(Rect{o,
                   {o.x + std::floor(w), o.y + std::floor(h)},
                   colors::white,
                   palette::legend_edge,
                   1.0,
                   Space::pixel});
    for (std::size_t i = 0; i < entries.size(); ++i) {
      const LegendEntry& e = entries[i];
      const double y = o.y + 6.0 + row * (static_cast<double>(i) + 0.5);
      const double x = o.x + 8.0;
      if (e.width_px > 0.0)
        scene.add(Polyline{{{x, y}, {x + kLegendSample, y}},
                           e.width_px,
                           e.color,
                           false,
                           e.dash_px,
                           e.gap_px,
                           Space::pixel});
      add_marker(scene, e.marker, {x + kLegendSample / 2, y}, e.marker_px, e.color);
      scene.add(Text{{x + kLegendSample + 6.0, y},
                     e.label,
                     f,
                     palette::axis,
                     HAlign::left,
                     VAlign::middle,
                     false,
                     false,
                     Space::pixel});
    }
  }
  return scene;
}

}  // namespace skelarm::render
