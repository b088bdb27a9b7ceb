// Triangulation of the scene primitives (see tessellate.hpp).

#include "render/scene/tessellate.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <type_traits>
#include <variant>

namespace skelarm::render {
namespace {

constexpr double kPi = std::numbers::pi;
// Points closer than this (px) are the same point: a segment needs a direction.
constexpr double kSamePointPx = 1e-9;
// Turns smaller than this (rad) need no join wedge.
constexpr double kStraightRad = 1e-6;
// Dash bookkeeping: a remainder this small (px) counts as used up.
constexpr double kDashEpsPx = 1e-9;

Vec2 operator+(Vec2 a, Vec2 b) {
  return {a.x + b.x, a.y + b.y};
}
Vec2 operator-(Vec2 a, Vec2 b) {
  return {a.x - b.x, a.y - b.y};
}
Vec2 operator*(Vec2 a, double s) {
  return {a.x * s, a.y * s};
}
double length(Vec2 a) {
  return std::hypot(a.x, a.y);
}
Vec2 perp(Vec2 d) {
  return {-d.y, d.x};
}

Vec2 to_px(Vec2 p, Space space, const View& view) {
  return space == Space::world ? view.to_pixel(p) : p;
}

}  // namespace

// Sleeve fitting (Zhao & Saalfeld): from each kept point, the directions that pass within the
// tolerance of every point so far form a wedge; a run ends when the wedge would be empty, the
// next point falls outside it, or the path doubles back. O(n).
void simplify_polyline(std::span<const Vec2> in, bool closed, std::vector<Vec2>& out) {
  out.clear();
  if (in.empty()) return;
  out.push_back(in[0]);
  Vec2 a = in[0];      // the run's start (out.back())
  Vec2 u{1.0, 0.0};    // reference direction of the run
  bool aimed = false;  // u is set (some point lies beyond the tolerance)
  double lo = 0.0, hi = 0.0, reach = 0.0;
  std::size_t last = 0;  // the farthest point the run may end at
  // Point i joins a run whose earlier points are all within the tolerance of `a`.
  auto start_run = [&](std::size_t i) {
    const Vec2 v = in[i] - a;
    const double d = length(v);
    if (d > kSimplifyPx) {
      aimed = true;
      u = v * (1.0 / d);
      lo = -std::asin(kSimplifyPx / d);
      hi = -lo;
    }
    reach = std::max(reach, d);
    last = i;
  };
  for (std::size_t i = 1; i < in.size(); ++i) {
    const Vec2 v = in[i] - a;
    const double d = length(v);
    if (d <= kSamePointPx) continue;
    if (!aimed) {
      // Every point so far is within the tolerance of `a`: any direction suits them.
      start_run(i);
      continue;
    }
    const double ang = std::atan2(u.x * v.y - u.y * v.x, u.x * v.x + u.y * v.y);
    if (ang >= lo && ang <= hi && d >= reach - kSimplifyPx) {
      if (d > kSimplifyPx) {
        const double half = std::asin(kSimplifyPx / d);
        lo = std::max(lo, ang - half);
        hi = std::min(hi, ang + half);
      }
      reach = std::max(reach, d);
      last = i;
      continue;
    }
    out.push_back(in[last]);
    a = in[last];
    aimed = false;
    reach = 0.0;
    start_run(i);
  }
  if (last > 0) out.push_back(in[last]);
  if (closed && out.size() > 1 && length(out.back() - out.front()) <= kSamePointPx) out.pop_back();
}

int circle_segments(double radius_px) {
  constexpr int kMin = 8;
  constexpr int kMax = 512;
  if (!(radius_px > kCircleTolerancePx)) return kMin;
  // Sagitta r·(1 − cos(π/n)) ≤ tolerance.
  const double n = std::ceil(kPi / std::acos(1.0 - kCircleTolerancePx / radius_px));
  return std::clamp(static_cast<int>(n), kMin, kMax);
}

std::span<const Vec2> Dashes::dash(std::size_t k) const {
  const std::size_t end = k + 1 < starts.size() ? starts[k + 1] : points.size();
  return std::span<const Vec2>(points).subspan(starts[k], end - starts[k]);
}

void split_dashes(std::span<const Vec2> points, bool closed, double dash_px, double gap_px,
                  Dashes& out) {
  out.clear();
  if (points.size() < 2 || !(dash_px > 0.0)) return;
  const std::size_t segments = closed ? points.size() : points.size() - 1;
  bool on = true;
  bool in_dash = false;
  double remaining = dash_px;
  for (std::size_t i = 0; i < segments; ++i) {
    const Vec2 a = points[i];
    const Vec2 b = points[(i + 1) % points.size()];
    const double len = length(b - a);
    if (len <= kSamePointPx) continue;
    const Vec2 d = (b - a) * (1.0 / len);
    double t = 0.0;
    while (t < len) {
      const double step = std::min(remaining, len - t);
      if (on && !in_dash) {
        out.starts.push_back(out.points.size());
        out.points.push_back(a + d * t);
        in_dash = true;
      }
      t += step;
      remaining -= step;
      if (on) out.points.push_back(t >= len ? b : a + d * t);
      if (remaining <= kDashEpsPx) {
        on = !on || !(gap_px > 0.0);
        if (!on) in_dash = false;
        remaining = on ? dash_px : gap_px;
      }
    }
  }
}

void Tessellator::triangle(Vec2 a, Vec2 b, Vec2 c, Color color) {
  for (const Vec2& p : {a, b, c}) {
    mesh_.vertices.push_back(Vertex{static_cast<float>(p.x), static_cast<float>(p.y), mesh_.solid_u,
                                    mesh_.solid_v, color.r, color.g, color.b, 255});
  }
}

void Tessellator::quad(Vec2 a, Vec2 b, Vec2 c, Vec2 d, Color color) {
  triangle(a, b, c, color);
  triangle(a, c, d, color);
}

void Tessellator::fan(Vec2 center, double radius, double start_angle, double sweep, int segments,
                      Color color) {
  // Rotate the rim vector step by step instead of evaluating sin/cos per vertex.
  const double step = sweep / segments;
  const double cs = std::cos(step), sn = std::sin(step);
  Vec2 rim{radius * std::cos(start_angle), radius * std::sin(start_angle)};
  for (int j = 0; j < segments; ++j) {
    const Vec2 next{rim.x * cs - rim.y * sn, rim.x * sn + rim.y * cs};
    triangle(center, center + rim, center + next, color);
    rim = next;
  }
}

void Tessellator::open_stroke(std::span<const Vec2> p, double r, Color color, bool closed) {
  const std::size_t n = p.size();
  if (n == 1) {
    disk(p[0], r, color);
    return;
  }
  if (n == 2) closed = false;  // a closed two-point path retraces its only segment
  const std::size_t segments = closed ? n : n - 1;
  const int full = circle_segments(r);
  auto direction = [&](std::size_t i) {
    const Vec2 v = p[(i + 1) % n] - p[i];
    return v * (1.0 / length(v));
  };
  for (std::size_t i = 0; i < segments; ++i) {
    const Vec2 nr = perp(direction(i)) * r;
    const Vec2 a = p[i], b = p[(i + 1) % n];
    quad(a + nr, b + nr, b - nr, a - nr, color);
  }
  // Round joins: only the wedge on the outer side of the turn; the inner side is covered by
  // the overlapping rectangles.
  const std::size_t first_join = closed ? 0 : 1;
  const std::size_t last_join = closed ? n : n - 1;
  for (std::size_t i = first_join; i < last_join; ++i) {
    const Vec2 d0 = direction((i + n - 1) % n);
    const Vec2 d1 = direction(i);
    const double turn = std::atan2(d0.x * d1.y - d0.y * d1.x, d0.x * d1.x + d0.y * d1.y);
    if (std::abs(turn) < kStraightRad) continue;
    const Vec2 start = turn > 0.0 ? perp(d0) * -1.0 : perp(d0);
    const int k = std::max(1, static_cast<int>(std::ceil(std::abs(turn) / (2 * kPi) * full)));
    fan(p[i], r, std::atan2(start.y, start.x), turn, k, color);
  }
  if (!closed) {
    const int half = (full + 1) / 2;
    const Vec2 n0 = perp(direction(0));
    fan(p[0], r, std::atan2(n0.y, n0.x), kPi, half, color);
    const Vec2 n1 = perp(direction(n - 2)) * -1.0;
    fan(p[n - 1], r, std::atan2(n1.y, n1.x), kPi, half, color);
  }
}

void Tessellator::polyline(std::span<const Vec2> points, double width_px, Color color, bool closed,
                           double dash_px, double gap_px) {
  const double r = 0.5 * width_px;
  if (!(r > 0.0) || points.empty()) return;
  simplify_polyline(points, closed, points_);
  if (dash_px > 0.0 && gap_px > 0.0 && points_.size() > 1) {
    split_dashes(points_, closed, dash_px, gap_px, dashes_);
    for (std::size_t k = 0; k < dashes_.count(); ++k) {
      simplify_polyline(dashes_.dash(k), false, points_);
      open_stroke(points_, r, color, false);
    }
    return;
  }
  open_stroke(points_, r, color, closed);
}

void Tessellator::disk(Vec2 center, double radius_px, Color color) {
  if (!(radius_px > 0.0)) return;
  fan(center, radius_px, 0.0, 2 * kPi, circle_segments(radius_px), color);
}

void Tessellator::ring(Vec2 center, double radius_px, double width_px, Color color) {
  const double outer = radius_px + 0.5 * width_px;
  const double inner = radius_px - 0.5 * width_px;
  if (!(outer > 0.0) || !(width_px > 0.0)) return;
  if (inner <= 0.0) {
    disk(center, outer, color);
    return;
  }
  const int n = circle_segments(outer);
  const double step = 2 * kPi / n;
  const double cs = std::cos(step), sn = std::sin(step);
  Vec2 u{1.0, 0.0};
  for (int j = 0; j < n; ++j) {
    const Vec2 next{u.x * cs - u.y * sn, u.x * sn + u.y * cs};
    quad(center + u * inner, center + u * outer, center + next * outer, center + next * inner,
         color);
    u = next;
  }
}

void Tessellator::arrow(Vec2 from, Vec2 to, double width_px, double head_px, Color color) {
  const Vec2 v = to - from;
  const double len = length(v);
  const double r = 0.5 * width_px;
  if (len <= kSamePointPx) {
    disk(from, r, color);
    return;
  }
  const Vec2 d = v * (1.0 / len);
  const Vec2 nrm = perp(d);
  const double head = std::clamp(head_px, 0.0, len);
  const Vec2 base = to - d * head;
  if (len - head > kSamePointPx && r > 0.0) {
    // Shaft with a round cap at the tail and a butt end under the head.
    quad(from + nrm * r, base + nrm * r, base - nrm * r, from - nrm * r, color);
    fan(from, r, std::atan2(nrm.y, nrm.x), kPi, (circle_segments(r) + 1) / 2, color);
  }
  if (head > 0.0) {
    // The head is head_px long and as wide, but never narrower than twice the shaft.
    const double half = std::max(0.5 * head, width_px);
    triangle(to, base + nrm * half, base - nrm * half, color);
  }
}

void Tessellator::rect(Vec2 a, Vec2 b, Color fill, std::optional<Color> outline,
                       double outline_px) {
  const Vec2 lo{std::min(a.x, b.x), std::min(a.y, b.y)};
  const Vec2 hi{std::max(a.x, b.x), std::max(a.y, b.y)};
  quad(lo, {hi.x, lo.y}, hi, {lo.x, hi.y}, fill);
  if (!outline || !(outline_px > 0.0)) return;
  const double t = 0.5 * outline_px;
  const Vec2 olo{lo.x - t, lo.y - t}, ohi{hi.x + t, hi.y + t};
  const Vec2 ilo{lo.x + t, lo.y + t}, ihi{hi.x - t, hi.y - t};
  const Color c = *outline;
  if (ilo.x >= ihi.x || ilo.y >= ihi.y) {
    quad(olo, {ohi.x, olo.y}, ohi, {olo.x, ohi.y}, c);
    return;
  }
  quad(olo, {ohi.x, olo.y}, {ohi.x, ilo.y}, {olo.x, ilo.y}, c);  // top band
  quad({olo.x, ihi.y}, {ohi.x, ihi.y}, ohi, {olo.x, ohi.y}, c);  // bottom band
  quad({olo.x, ilo.y}, ilo, {ilo.x, ihi.y}, {olo.x, ihi.y}, c);  // left
  quad({ihi.x, ilo.y}, {ohi.x, ilo.y}, {ohi.x, ihi.y}, ihi, c);  // right
}

bool Tessellator::item(const Item& item, const View& view) {
  return std::visit(
      [&](const auto& it) -> bool {
        using T = std::decay_t<decltype(it)>;
        if constexpr (std::is_same_v<T, Polyline>) {
          if (it.space == Space::world) {
            mapped_.clear();
            for (const Vec2& p : it.points)
              mapped_.push_back(view.to_pixel(p));
            polyline(mapped_, it.width_px, it.color, it.closed, it.dash_px, it.gap_px);
          } else {
            polyline(it.points, it.width_px, it.color, it.closed, it.dash_px, it.gap_px);
          }
        } else if constexpr (std::is_same_v<T, Disk>) {
          disk(to_px(it.center, it.space, view), it.radius_px, it.color);
        } else if constexpr (std::is_same_v<T, Ring>) {
          const double r = it.radius_world > 0.0 ? it.radius_world * view.scale : it.radius_px;
          ring(to_px(it.center, it.space, view), r, it.width_px, it.color);
        } else if constexpr (std::is_same_v<T, Arrow>) {
          arrow(to_px(it.from, it.space, view), to_px(it.to, it.space, view), it.width_px,
                it.head_px, it.color);
        } else if constexpr (std::is_same_v<T, Rect>) {
          rect(to_px(it.min, it.space, view), to_px(it.max, it.space, view), it.fill, it.outline,
               it.outline_px);
        } else {
          return false;
        }
        return true;
      },
      item);
}

double mesh_area(const Mesh& mesh) {
  double sum = 0.0;
  for (std::size_t i = 0; i + 2 < mesh.vertices.size(); i += 3) {
    const Vertex& a = mesh.vertices[i];
    const Vertex& b = mesh.vertices[i + 1];
    const Vertex& c = mesh.vertices[i + 2];
    const double cross =
        (double(b.x) - a.x) * (double(c.y) - a.y) - (double(b.y) - a.y) * (double(c.x) - a.x);
    sum += 0.5 * std::abs(cross);
  }
  return sum;
}

}  // namespace skelarm::render
