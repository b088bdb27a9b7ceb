// Tests of render/scene/tessellate.cpp: painted areas (triangle area × vertex alpha, the
// antialiasing bands included) against analytic areas, dash lengths, world-to-pixel mapping,
// polyline simplification.

#include "render/scene/tessellate.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstdlib>
#include <numbers>
#include <string>

using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;
using skelarm::render::Color;
using skelarm::render::Dashes;
using skelarm::render::Mesh;
using skelarm::render::Tessellator;
using skelarm::render::Vec2;

namespace {

constexpr double kPi = std::numbers::pi;
constexpr Color kRed{255, 0, 0};
// Vertices are floats: a few float ulps of a coordinate of ~100 px, squared into an area.
constexpr double kFloatAreaAbs = 1e-2;
// An inscribed polygon misses at most (perimeter × kCircleTolerancePx) of a round shape.
double round_deficit(double radius) {
  return 2 * kPi * radius * skelarm::render::kCircleTolerancePx;
}
// The antialiasing band of a round edge: linear coverage from r − ½ to r + ½ paints
// θ/24 px² more than the sector of angle θ it stands for (a convex edge; a concave one as
// much less), so a full disk paints πr² + π/12.
double round_band_excess(double turn_rad) {
  return turn_rad / 24.0;
}
// Painted area tolerance for a shape with round edges of radius ≤ r: the inscribed polygons
// (drawn at r + ½, the band's outer edge) and 8-bit vertex alpha.
double painted_tol(double radius) {
  return round_deficit(radius + skelarm::render::kFeatherPx) + 1e-2;
}
using skelarm::render::mesh_coverage;

double dash_length(const Dashes& d, std::size_t k) {
  const auto pts = d.dash(k);
  double len = 0.0;
  for (std::size_t i = 1; i < pts.size(); ++i)
    len += std::hypot(pts[i].x - pts[i - 1].x, pts[i].y - pts[i - 1].y);
  return len;
}

}  // namespace

TEST_CASE("circle segment count keeps a 100 px disk round", "[render_core][tessellate]") {
  for (const double r : {1.0, 5.0, 20.0, 100.0, 400.0}) {
    INFO("radius " << r);
    const int n = skelarm::render::circle_segments(r);
    CHECK(n >= 8);
    // Sagitta of one chord.
    CHECK(r * (1.0 - std::cos(kPi / n)) <= skelarm::render::kCircleTolerancePx + 1e-12);
    Mesh mesh;
    Tessellator(mesh).disk({200, 200}, r, kRed);
    const double painted = mesh_coverage(mesh);
    const double exact = kPi * r * r + round_band_excess(2 * kPi);
    CHECK(painted <= exact + kFloatAreaAbs);
    CHECK_THAT(painted, WithinAbs(exact, painted_tol(r)));
    // The band reaches half a pixel beyond the radius, its polygon's sides crossing the
    // circle there (vertices outside by as much as the sides' middles inside).
    double reach = 0.0;
    for (const auto& v : mesh.vertices)
      reach = std::max(reach, std::hypot(v.x - 200.0, v.y - 200.0));
    const double outer = r + skelarm::render::kFeatherPx;
    CHECK(reach >= outer - 1e-4);
    CHECK(reach <= outer + 0.5 * skelarm::render::kCircleTolerancePx + 1e-4);
  }
}

TEST_CASE("a capsule's triangles paint its analytic area once", "[render_core][tessellate]") {
  const double r = 10.0, length = 100.0;
  const double capsule = 2 * r * length + kPi * r * r + round_band_excess(2 * kPi);
  Mesh mesh;
  Tessellator t(mesh);
  const std::vector<Vec2> segment{{20, 30}, {20 + length * 0.6, 30 + length * 0.8}};
  t.polyline(segment, 2 * r, kRed);
  CHECK_THAT(mesh_coverage(mesh), WithinAbs(capsule, painted_tol(r)));
  CHECK(mesh_coverage(mesh) <= capsule + kFloatAreaAbs);

  // Collinear interior points (and a repeated point) add no join wedges.
  mesh.clear();
  const std::vector<Vec2> straight{{0, 0}, {25, 0}, {25, 0}, {60, 0}, {100, 0}};
  t.polyline(straight, 2 * r, kRed);
  CHECK_THAT(mesh_coverage(mesh), WithinAbs(capsule, painted_tol(r)));

  // A hairline (0.5 px) paints its area too: its band spans it, at reduced alpha.
  mesh.clear();
  t.polyline(segment, 0.5, kRed);
  const double hairline = 0.5 * length + kPi * 0.25 * 0.25;
  CHECK_THAT(mesh_coverage(mesh), WithinRel(hairline, 0.02));
  for (const auto& v : mesh.vertices)
    CHECK(v.a < 255);
}

TEST_CASE("a right-angle join adds a quarter disk on the outer side", "[render_core][tessellate]") {
  const double r = 4.0;
  Mesh mesh;
  Tessellator t(mesh);
  const std::vector<Vec2> corner{{0, 0}, {50, 0}, {50, 30}};
  t.polyline(corner, 2 * r, kRed);
  // Two rectangles (overlapping in an r×r square, counted twice by the triangle sum), two half
  // disk caps and one quarter-disk join.
  const double expected =
      2 * r * (50 + 30) + kPi * r * r + 0.25 * kPi * r * r + round_band_excess(2 * kPi + 0.5 * kPi);
  CHECK_THAT(mesh_coverage(mesh), WithinAbs(expected, painted_tol(r)));
  // The join wedge sits outside the corner: some vertex lies beyond (50 + r·cos45°, −r·sin45°).
  bool outer = false;
  for (const auto& v : mesh.vertices)
    outer |= v.x > 50 + 0.7 * r && v.y < -0.7 * r;
  CHECK(outer);
}

TEST_CASE("dashes follow the arc length, across corners and around closed paths",
          "[render_core][tessellate]") {
  Dashes d;
  const std::vector<Vec2> line{{0, 0}, {100, 0}};
  skelarm::render::split_dashes(line, false, 10.0, 5.0, d);
  // Dashes start every 15 px: 0, 15, …, 90 (the last one cut to 10 px by the end).
  REQUIRE(d.count() == 7);
  double total = 0.0;
  for (std::size_t k = 0; k < d.count(); ++k)
    total += dash_length(d, k);
  CHECK_THAT(total, WithinAbs(70.0, 1e-9));
  CHECK_THAT(d.dash(1)[0].x, WithinAbs(15.0, 1e-9));

  // 25 px then 35 px: the dash [18, 30] turns the corner at 25 and keeps the corner point.
  const std::vector<Vec2> elbow{{0, 0}, {25, 0}, {25, 35}};
  skelarm::render::split_dashes(elbow, false, 12.0, 6.0, d);
  REQUIRE(d.count() == 4);
  REQUIRE(d.dash(1).size() == 3);
  CHECK_THAT(d.dash(1)[1].x, WithinAbs(25.0, 1e-12));
  CHECK_THAT(d.dash(1)[1].y, WithinAbs(0.0, 1e-12));
  total = 0.0;
  for (std::size_t k = 0; k < d.count(); ++k)
    total += dash_length(d, k);
  CHECK_THAT(total, WithinAbs(12.0 + 12.0 + 12.0 + 6.0, 1e-9));

  // A closed 100 px square with 10/10 dashes: five dashes, the closing side included.
  const std::vector<Vec2> square{{0, 0}, {25, 0}, {25, 25}, {0, 25}};
  skelarm::render::split_dashes(square, true, 10.0, 10.0, d);
  REQUIRE(d.count() == 5);
  total = 0.0;
  for (std::size_t k = 0; k < d.count(); ++k)
    total += dash_length(d, k);
  CHECK_THAT(total, WithinAbs(50.0, 1e-9));
  CHECK_THAT(d.dash(4)[0].x, WithinAbs(0.0, 1e-9));
  CHECK_THAT(d.dash(4)[0].y, WithinAbs(20.0, 1e-9));
}

TEST_CASE("ring, arrow and outlined rectangle areas", "[render_core][tessellate]") {
  Mesh mesh;
  Tessellator t(mesh);
  t.ring({100, 100}, 30.0, 6.0, kRed);
  // The outer band's excess and the hole's band's deficit cancel.
  const double ring = kPi * (33.0 * 33.0 - 27.0 * 27.0);
  CHECK_THAT(mesh_coverage(mesh), WithinAbs(ring, painted_tol(33.0) + painted_tol(27.0)));

  mesh.clear();
  t.arrow({0, 0}, {100, 0}, 4.0, 20.0, kRed);
  // Shaft (80 × 4) with a half-disk tail, and a 20 px long, 20 px wide head. A band on a
  // convex polygon paints its corners' excess: the offsets at distance d are the polygon
  // scaled about its incentre, area S·(1 + d/ρ)², which with coverage linear in d from
  // −½ to ½ integrates to S + S/(12ρ²) = S + P²/(48 S) (π/12 for a circle).
  const double head = 0.5 * 20.0 * 20.0, head_perimeter = 20.0 + 2 * std::hypot(20.0, 10.0);
  const double arrow = 80.0 * 4.0 + 0.5 * kPi * 4.0 + round_band_excess(kPi) + head +
                       head_perimeter * head_perimeter / (48 * head);
  CHECK_THAT(mesh_coverage(mesh), WithinAbs(arrow, painted_tol(2.0)));

  mesh.clear();
  t.rect({10, 10}, {50, 30}, kRed, Color{0, 0, 0}, 2.0);
  // Fill 40×20 plus a 2 px outline centred on the border (the sum counts both). A box's band
  // paints its straight edges exactly and 1/12 px² more at each corner: the frame's outer
  // corners add what its hole's corners take away, the fill adds 4/12.
  const double fill = 40.0 * 20.0, frame = 42.0 * 22.0 - 38.0 * 18.0;
  constexpr double kCorners = 4.0 / 12.0;
  CHECK_THAT(mesh_coverage(mesh), WithinAbs(fill + kCorners + frame, 1e-2));
  mesh.clear();
  t.rect({10, 10}, {50, 30}, kRed, std::nullopt, 0.0);
  CHECK_THAT(mesh_coverage(mesh), WithinAbs(fill + kCorners, 1e-2));
}

TEST_CASE("world items are mapped through the view, pixel items are not",
          "[render_core][tessellate]") {
  const skelarm::render::View view{200.0, {20.0, 140.0}};
  Mesh mesh;
  mesh.solid_u = 0.25F;
  Tessellator t(mesh);
  auto centroid = [&] {
    double x = 0, y = 0;
    for (const auto& v : mesh.vertices) {
      x += v.x;
      y += v.y;
    }
    return Vec2{x / mesh.vertices.size(), y / mesh.vertices.size()};
  };
  REQUIRE(
      t.item(skelarm::render::Disk{{0.5, 0.25}, 5.0, kRed, skelarm::render::Space::world}, view));
  const Vec2 expected = view.to_pixel({0.5, 0.25});
  // A fan's vertices are the centre (once per triangle) and a symmetric rim.
  CHECK_THAT(centroid().x, WithinAbs(expected.x, 1e-3));
  CHECK_THAT(centroid().y, WithinAbs(expected.y, 1e-3));
  CHECK(mesh.vertices.front().u == 0.25F);
  CHECK(mesh.vertices.front().a == 255);

  mesh.clear();
  REQUIRE(t.item(skelarm::render::Disk{{30, 40}, 5.0, kRed, skelarm::render::Space::pixel}, view));
  CHECK_THAT(centroid().x, WithinAbs(30.0, 1e-3));
  CHECK_THAT(centroid().y, WithinAbs(40.0, 1e-3));

  // A world ring radius is metres × scale.
  mesh.clear();
  skelarm::render::Ring ring;
  ring.radius_world = 0.1;
  ring.width_px = 2.0;
  REQUIRE(t.item(ring, view));
  const double r = 0.1 * view.scale;
  CHECK_THAT(mesh_coverage(mesh),
             WithinAbs(kPi * ((r + 1) * (r + 1) - (r - 1) * (r - 1)), 2 * painted_tol(r + 1)));
  CHECK_FALSE(t.item(skelarm::render::Text{}, view));
}

TEST_CASE("polyline simplification stays within its tolerance", "[render_core][tessellate]") {
  auto distance_to_polyline = [](Vec2 p, const std::vector<Vec2>& line) {
    double best = 1e300;
    for (std::size_t i = 0; i + 1 < line.size(); ++i) {
      const Vec2 a = line[i], b = line[i + 1];
      const double abx = b.x - a.x, aby = b.y - a.y;
      const double t =
          std::clamp(((p.x - a.x) * abx + (p.y - a.y) * aby) / (abx * abx + aby * aby), 0.0, 1.0);
      best = std::min(best, std::hypot(p.x - a.x - t * abx, p.y - a.y - t * aby));
    }
    return best;
  };
  // A dense arc (0.3 px steps), a zigzag of large teeth, and a path that doubles back.
  std::vector<Vec2> arc;
  for (int k = 0; k < 1000; ++k) {
    const double a = 1.6 * k / 999.0;
    arc.push_back({300 + 200 * std::cos(a), 300 - 200 * std::sin(a)});
  }
  std::vector<Vec2> zigzag;
  for (int k = 0; k < 50; ++k)
    zigzag.push_back({10.0 * k, k % 2 == 0 ? 0.0 : 5.0});
  const std::vector<Vec2> back{{0, 0}, {50, 0}, {100, 0}, {60, 0}, {20, 0}};
  std::vector<Vec2> out;
  const std::vector<Vec2>* lines[] = {&arc, &zigzag, &back};
  for (const std::vector<Vec2>* line : lines) {
    skelarm::render::simplify_polyline(*line, false, out);
    INFO(line->size() << " points simplified to " << out.size());
    CHECK(out.front() == line->front());
    CHECK(out.back() == line->back());
    for (const Vec2& p : *line)
      CHECK(distance_to_polyline(p, out) <= skelarm::render::kSimplifyPx + 1e-9);
  }
  skelarm::render::simplify_polyline(arc, false, out);
  CHECK(out.size() < arc.size() / 10);
  skelarm::render::simplify_polyline(zigzag, false, out);
  CHECK(out.size() == zigzag.size());
  skelarm::render::simplify_polyline(back, false, out);
  CHECK(out.size() == 3);  // (0,0), (100,0), (20,0): the turn-around point is kept
}
