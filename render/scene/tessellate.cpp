// Triangulation of the scene primitives (see tessellate.hpp).

#include "render/scene/tessellate.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <numbers>
#include <type_traits>
#include <utility>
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

// Alpha of a shape's inside, for a stroke of half-width r (or a disk of radius r): full when it
// is at least a pixel across; below that, the band spans the whole shape, and this peak keeps
// its painted area at the shape's area (core · (r + ½) = 2r).
std::uint8_t core_alpha(double r) {
  const double a = r >= kFeatherPx ? 1.0 : 2.0 * r / (r + kFeatherPx);
  return static_cast<std::uint8_t>(std::lround(255.0 * std::clamp(a, 0.0, 1.0)));
}

// Radius factor for the vertices of a polygon standing for a circle, `step` rad per side: its
// sides then cross the circle, vertices as far outside as chord middles inside (±half the
// inscribed polygon's sagitta), so an edge band is not drawn systematically inside the shape.
double chord_fit(double step) {
  return 2.0 / (1.0 + std::cos(0.5 * step));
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
  shaded(a, 255, b, 255, c, 255, color);
}

void Tessellator::shaded(Vec2 a, std::uint8_t alpha_a, Vec2 b, std::uint8_t alpha_b, Vec2 c,
                         std::uint8_t alpha_c, Color color) {
  const std::pair<Vec2, std::uint8_t> corners[] = {{a, alpha_a}, {b, alpha_b}, {c, alpha_c}};
  for (const auto& [p, alpha] : corners) {
    mesh_.vertices.push_back(Vertex{static_cast<float>(p.x), static_cast<float>(p.y), mesh_.solid_u,
                                    mesh_.solid_v, color.r, color.g, color.b, alpha});
  }
}

void Tessellator::quad(Vec2 a, Vec2 b, Vec2 c, Vec2 d, Color color) {
  triangle(a, b, c, color);
  triangle(a, c, d, color);
}

void Tessellator::band(Vec2 a0, Vec2 a1, std::uint8_t alpha_a, Vec2 b0, Vec2 b1,
                       std::uint8_t alpha_b, Color color) {
  shaded(a0, alpha_a, a1, alpha_a, b1, alpha_b, color);
  shaded(a0, alpha_a, b1, alpha_b, b0, alpha_b, color);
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

void Tessellator::round_sector(Vec2 center, double radius, Vec2 from, Vec2 to, double sweep,
                               int segments, Color color) {
  const double step = sweep / segments;
  const double fit = chord_fit(step);
  const double inner = std::max(radius - kFeatherPx, 0.0);
  const double outer = radius + kFeatherPx;
  const std::uint8_t core = core_alpha(radius);
  const double cs = std::cos(step), sn = std::sin(step);
  // A sector's two end radii are exactly the neighbouring pieces' edges (no fit), so the
  // rasteriser paints a pixel on the seam once; the vertices between follow the circle.
  const double end_fit = std::abs(sweep) >= 2 * kPi ? fit : 1.0;
  Vec2 u = from, rim_in = center + from * (inner * end_fit),
       rim_out = center + from * (outer * end_fit);
  for (int j = 0; j < segments; ++j) {
    u = {u.x * cs - u.y * sn, u.x * sn + u.y * cs};
    const bool last = j + 1 == segments;
    const Vec2 next_in = last ? center + to * (inner * end_fit) : center + u * (inner * fit);
    const Vec2 next_out = last ? center + to * (outer * end_fit) : center + u * (outer * fit);
    if (inner > 0.0) {
      triangle(center, rim_in, next_in, color);
      band(rim_in, next_in, core, rim_out, next_out, 0, color);
    } else {
      shaded(center, core, rim_out, 0, next_out, 0, color);
    }
    rim_in = next_in;
    rim_out = next_out;
  }
}

void Tessellator::stroke_segment(Vec2 a, Vec2 b, Vec2 n, double r, Color color) {
  const double inner = std::max(r - kFeatherPx, 0.0);
  const Vec2 ni = n * inner, no = n * (r + kFeatherPx);
  const std::uint8_t core = core_alpha(r);
  if (inner > 0.0) quad(a + ni, b + ni, b - ni, a - ni, color);
  band(a + ni, b + ni, core, a + no, b + no, 0, color);
  band(a - ni, b - ni, core, a - no, b - no, 0, color);
}

void Tessellator::feathered_triangle(Vec2 a, Vec2 b, Vec2 c, Color color) {
  const double la = length(c - b), lb = length(a - c), lc = length(b - a);
  const double perimeter = la + lb + lc;
  const Vec2 ab = b - a, ac = c - a;
  const double area = 0.5 * std::abs(ab.x * ac.y - ab.y * ac.x);
  if (!(area > 0.0) || !(perimeter > 0.0)) return;
  // The lines parallel to the edges at distance d are the triangle scaled about its incentre
  // by (ρ + d)/ρ, ρ the inradius.
  const double rho = 2.0 * area / perimeter;
  const Vec2 in = (a * la + b * lb + c * lc) * (1.0 / perimeter);
  const double inset = std::min(kFeatherPx, rho);
  const double si = (rho - inset) / rho, so = (rho + kFeatherPx) / rho;
  auto scaled = [&](Vec2 p, double s) { return in + (p - in) * s; };
  const Vec2 ai = scaled(a, si), bi = scaled(b, si), ci = scaled(c, si);
  const Vec2 ao = scaled(a, so), bo = scaled(b, so), co = scaled(c, so);
  const std::uint8_t core = core_alpha(rho);
  if (si > 0.0) shaded(ai, core, bi, core, ci, core, color);
  band(ai, bi, core, ao, bo, 0, color);
  band(bi, ci, core, bo, co, 0, color);
  band(ci, ai, core, co, ao, 0, color);
}

void Tessellator::open_stroke(std::span<const Vec2> p, double r, Color color, bool closed) {
  const std::size_t n = p.size();
  if (n == 1) {
    disk(p[0], r, color);
    return;
  }
  if (n == 2) closed = false;  // a closed two-point path retraces its only segment
  const std::size_t segments = closed ? n : n - 1;
  const int full = circle_segments(r + kFeatherPx);
  auto direction = [&](std::size_t i) {
    const Vec2 v = p[(i + 1) % n] - p[i];
    return v * (1.0 / length(v));
  };
  for (std::size_t i = 0; i < segments; ++i)
    stroke_segment(p[i], p[(i + 1) % n], perp(direction(i)), r, color);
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
    const Vec2 end = turn > 0.0 ? perp(d1) * -1.0 : perp(d1);
    const int k = std::max(1, static_cast<int>(std::ceil(std::abs(turn) / (2 * kPi) * full)));
    round_sector(p[i], r, start, end, turn, k, color);
  }
  if (!closed) {
    const int half = (full + 1) / 2;
    const Vec2 n0 = perp(direction(0));
    round_sector(p[0], r, n0, n0 * -1.0, kPi, half, color);
    const Vec2 n1 = perp(direction(n - 2)) * -1.0;
    round_sector(p[n - 1], r, n1, n1 * -1.0, kPi, half, color);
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
  round_sector(center, radius_px, {1.0, 0.0}, {1.0, 0.0}, 2 * kPi,
               circle_segments(radius_px + kFeatherPx), color);
}

void Tessellator::ring(Vec2 center, double radius_px, double width_px, Color color) {
  const double half = 0.5 * width_px;
  const double outer = radius_px + half;
  const double inner = radius_px - half;
  if (!(outer > 0.0) || !(width_px > 0.0)) return;
  if (inner <= 0.0) {
    disk(center, outer, color);
    return;
  }
  // Four circles: the hole's band (alpha 0 → core), the full-coverage annulus, the outer band.
  const double e = std::min(kFeatherPx, half);
  const int n = circle_segments(outer + kFeatherPx);
  const double step = 2 * kPi / n;
  const double fit = chord_fit(step);
  const double radii[] = {std::max(inner - kFeatherPx, 0.0) * fit, (inner + e) * fit,
                          (outer - e) * fit, (outer + kFeatherPx) * fit};
  const std::uint8_t core = core_alpha(half);
  const std::uint8_t alphas[] = {0, core, core, 0};
  const double cs = std::cos(step), sn = std::sin(step);
  Vec2 u{1.0, 0.0};
  for (int j = 0; j < n; ++j) {
    const Vec2 next{u.x * cs - u.y * sn, u.x * sn + u.y * cs};
    for (int k = 0; k < 3; ++k) {
      if (k == 1 && e < kFeatherPx) continue;  // a ring under a pixel wide is all band
      band(center + u * radii[k], center + next * radii[k], alphas[k], center + u * radii[k + 1],
           center + next * radii[k + 1], alphas[k + 1], color);
    }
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
    stroke_segment(from, base, nrm, r, color);
    round_sector(from, r, nrm, nrm * -1.0, kPi, (circle_segments(r + kFeatherPx) + 1) / 2, color);
  }
  if (head > 0.0) {
    // The head is head_px long and as wide, but never narrower than twice the shaft.
    const double half = std::max(0.5 * head, width_px);
    feathered_triangle(to, base + nrm * half, base - nrm * half, color);
  }
}

void Tessellator::rect_frame(Vec2 lo, Vec2 hi, double outer_grow, std::uint8_t outer_alpha,
                             double inner_grow, std::uint8_t inner_alpha, Color color) {
  auto corners = [&](double g) {
    // Never shrink past the centre line: a box under a pixel across collapses onto it.
    const double gx = std::max(g, -0.5 * (hi.x - lo.x)), gy = std::max(g, -0.5 * (hi.y - lo.y));
    return std::array<Vec2, 4>{Vec2{lo.x - gx, lo.y - gy}, Vec2{hi.x + gx, lo.y - gy},
                               Vec2{hi.x + gx, hi.y + gy}, Vec2{lo.x - gx, hi.y + gy}};
  };
  const std::array<Vec2, 4> o = corners(outer_grow), i = corners(inner_grow);
  for (int k = 0; k < 4; ++k)
    band(o[k], o[(k + 1) % 4], outer_alpha, i[k], i[(k + 1) % 4], inner_alpha, color);
}

void Tessellator::rect(Vec2 a, Vec2 b, Color fill, std::optional<Color> outline,
                       double outline_px) {
  const Vec2 lo{std::min(a.x, b.x), std::min(a.y, b.y)};
  const Vec2 hi{std::max(a.x, b.x), std::max(a.y, b.y)};
  filled_rect(lo, hi, fill);
  if (!outline || !(outline_px > 0.0)) return;
  const double t = 0.5 * outline_px;
  const Vec2 olo{lo.x - t, lo.y - t}, ohi{hi.x + t, hi.y + t};
  const Vec2 ilo{lo.x + t, lo.y + t}, ihi{hi.x - t, hi.y - t};
  if (ilo.x >= ihi.x || ilo.y >= ihi.y) {
    filled_rect(olo, ohi, *outline);
    return;
  }
  // Outer band, the full-coverage frame (none when the outline is under a pixel), inner band.
  const double e = std::min(kFeatherPx, t);
  const std::uint8_t core = core_alpha(t);
  rect_frame(olo, ohi, kFeatherPx, 0, -e, core, *outline);
  if (e == kFeatherPx) rect_frame(olo, ohi, -e, core, -(outline_px - e), core, *outline);
  rect_frame(olo, ohi, -(outline_px - e), core, -(outline_px + kFeatherPx), 0, *outline);
}

void Tessellator::filled_rect(Vec2 lo, Vec2 hi, Color color) {
  const double w = hi.x - lo.x, h = hi.y - lo.y;
  const std::uint8_t core = core_alpha(0.5 * std::min(w, h));
  const double inset = std::min({kFeatherPx, 0.5 * w, 0.5 * h});
  if (w > 2 * kFeatherPx && h > 2 * kFeatherPx)
    quad({lo.x + inset, lo.y + inset}, {hi.x - inset, lo.y + inset}, {hi.x - inset, hi.y - inset},
         {lo.x + inset, hi.y - inset}, color);
  rect_frame(lo, hi, kFeatherPx, 0, -kFeatherPx, core, color);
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

namespace {

// Σ over the triangles of area × weight(a, b, c).
template <class Weight>
double weighted_area(const Mesh& mesh, Weight weight) {
  double sum = 0.0;
  for (std::size_t i = 0; i + 2 < mesh.vertices.size(); i += 3) {
    const Vertex& a = mesh.vertices[i];
    const Vertex& b = mesh.vertices[i + 1];
    const Vertex& c = mesh.vertices[i + 2];
    const double cross =
        (double(b.x) - a.x) * (double(c.y) - a.y) - (double(b.y) - a.y) * (double(c.x) - a.x);
    sum += 0.5 * std::abs(cross) * weight(a, b, c);
  }
  return sum;
}

}  // namespace

double mesh_coverage(const Mesh& mesh) {
  return weighted_area(mesh, [](const Vertex& a, const Vertex& b, const Vertex& c) {
    return (a.a + b.a + c.a) / (3.0 * 255.0);
  });
}

double mesh_area(const Mesh& mesh) {
  return weighted_area(mesh, [](const Vertex&, const Vertex&, const Vertex&) { return 1.0; });
}

}  // namespace skelarm::render
