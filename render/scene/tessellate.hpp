#pragma once
/// @file CPU triangulation of scene primitives into coloured triangles in pixel space (y down).
/// The canvas draws the resulting mesh with one GL call, so items keep their scene order.
/// Shapes are built without self-overlap where that is cheap (a capsule is a rectangle plus two
/// half-disk fans, a join is only the outer wedge), which lets tests compare triangle areas
/// with analytic areas.
///
/// Antialiasing is analytic and CPU-side: every outer edge of a shape gets a band from
/// kFeatherPx inside to kFeatherPx outside it whose vertex alpha falls from the shape's
/// coverage to 0, so the blended pixel is the box-filtered coverage of the edge (exact for a
/// straight edge through the pixel along an axis, within 0.06 at any slope). Edges inside a
/// shape (a capsule's rectangle against its caps) get no band, so nothing is blended twice.

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <vector>

#include "render/scene/scene.hpp"

namespace skelarm::render {

/// One vertex of the canvas mesh: pixel position, glyph-atlas texture coordinate, RGBA colour.
/// Solid geometry samples an opaque texel of the atlas (Mesh::solid_u/v).
struct Vertex {
  float x{0.0F}, y{0.0F};  ///< pixels from the top-left corner
  float u{0.0F}, v{0.0F};  ///< atlas texture coordinate, [0, 1]
  std::uint8_t r{0}, g{0}, b{0}, a{255};
};

/// A triangle list (three vertices per triangle).
struct Mesh {
  std::vector<Vertex> vertices;
  float solid_u{0.0F}, solid_v{0.0F};  ///< texture coordinate of an opaque white texel
  void clear() { vertices.clear(); }
  std::size_t triangles() const { return vertices.size() / 3; }
};

/// Largest distance (px) between a circle and its inscribed polygon: small enough that a
/// 100 px disk shows no facets.
inline constexpr double kCircleTolerancePx = 0.1;

/// Segments of the polygon approximating a full circle of `radius_px`, from kCircleTolerancePx
/// (at least 8, at most 512).
int circle_segments(double radius_px);

/// Half-width (px) of the antialiasing band around every outer edge: coverage ramps from 1 at
/// kFeatherPx inside the edge to 0 at kFeatherPx outside (a one-pixel box filter).
inline constexpr double kFeatherPx = 0.5;

/// Centre-line error (px) allowed when dropping polyline vertices: far below what the
/// one-pixel antialiasing band resolves, and it turns a 1000-point trail with sub-pixel steps into
/// a few dozen segments.
inline constexpr double kSimplifyPx = 0.05;

/// Copy `points` without repeats and without vertices whose removal moves the line by less
/// than kSimplifyPx (closed: also without a last point equal to the first). O(n).
void simplify_polyline(std::span<const Vec2> points, bool closed, std::vector<Vec2>& out);

/// A polyline cut into dashes: dash k is points[starts[k] .. starts[k+1]) (last one to the end).
struct Dashes {
  std::vector<Vec2> points;
  std::vector<std::size_t> starts;
  void clear() {
    points.clear();
    starts.clear();
  }
  std::size_t count() const { return starts.size(); }
  std::span<const Vec2> dash(std::size_t k) const;
};

/// Cut `points` (closed: with the closing segment) into dashes of `dash_px` separated by gaps
/// of `gap_px` along the arc length, starting with a dash at the first point.
void split_dashes(std::span<const Vec2> points, bool closed, double dash_px, double gap_px,
                  Dashes& out);

/// Appends primitives (pixel coordinates) to a mesh. Keeps scratch buffers between calls so
/// a frame allocates nothing once the buffers have grown.
class Tessellator {
 public:
  explicit Tessellator(Mesh& mesh) : mesh_(mesh) {}

  /// A solid triangle (no antialiasing band: a building block).
  void triangle(Vec2 a, Vec2 b, Vec2 c, Color color);
  /// A triangle with an antialiasing band on its three edges.
  void feathered_triangle(Vec2 a, Vec2 b, Vec2 c, Color color);
  /// A thick polyline, round caps and round joins, optionally closed and dashed (px).
  void polyline(std::span<const Vec2> points, double width_px, Color color, bool closed = false,
                double dash_px = 0.0, double gap_px = 0.0);
  /// A filled disk.
  void disk(Vec2 center, double radius_px, Color color);
  /// An annulus between radius_px ∓ width_px/2 (a disk when the inner radius is ≤ 0).
  void ring(Vec2 center, double radius_px, double width_px, Color color);
  /// A shaft of width_px with a round cap at `from` and a triangular head of length head_px
  /// (and width head_px) ending at `to`; the head shrinks to the arrow's length if longer.
  void arrow(Vec2 from, Vec2 to, double width_px, double head_px, Color color);
  /// A filled rectangle with an optional outline of outline_px centred on its border.
  void rect(Vec2 a, Vec2 b, Color fill, std::optional<Color> outline, double outline_px);

  /// Any item except Text (which needs the font: the canvas appends it), world coordinates
  /// mapped through `view`. Returns false for Text.
  bool item(const Item& item, const View& view);

 private:
  void open_stroke(std::span<const Vec2> points, double radius, Color color, bool closed);
  void fan(Vec2 center, double radius, double start_angle, double sweep, int segments, Color color);
  void quad(Vec2 a, Vec2 b, Vec2 c, Vec2 d, Color color);
  // A triangle whose vertices carry their own alpha (coverage).
  void shaded(Vec2 a, std::uint8_t alpha_a, Vec2 b, std::uint8_t alpha_b, Vec2 c,
              std::uint8_t alpha_c, Color color);
  // The quad a0 a1 b1 b0 between the edge a0–a1 (alpha_a) and the edge b0–b1 (alpha_b).
  void band(Vec2 a0, Vec2 a1, std::uint8_t alpha_a, Vec2 b0, Vec2 b1, std::uint8_t alpha_b,
            Color color);
  // A disk sector of `radius` from the unit direction `from` through `sweep` rad to `to`, with
  // the antialiasing band on its arc (not on its two radii).
  void round_sector(Vec2 center, double radius, Vec2 from, Vec2 to, double sweep, int segments,
                    Color color);
  // A stroke segment a–b of half-width r (unit normal n): interior and a band on both sides,
  // none at the ends (the caps and joins continue it).
  void stroke_segment(Vec2 a, Vec2 b, Vec2 n, double r, Color color);
  // Bands between the box lo–hi grown by outer_grow and by inner_grow (px, negative shrinks).
  void rect_frame(Vec2 lo, Vec2 hi, double outer_grow, std::uint8_t outer_alpha, double inner_grow,
                  std::uint8_t inner_alpha, Color color);
  // An axis-aligned box with the antialiasing band on its four sides.
  void filled_rect(Vec2 lo, Vec2 hi, Color color);

  Mesh& mesh_;
  std::vector<Vec2> mapped_;  // world points of the current item mapped to pixels
  std::vector<Vec2> points_;  // the current stroke's points, duplicates removed
  Dashes dashes_;
};

/// Sum of the triangles' areas (px²), for tests.
double mesh_area(const Mesh& mesh);
/// Sum of the triangles' areas weighted by their mean vertex alpha (px² of full coverage):
/// what the mesh paints, antialiasing bands included, for tests.
double mesh_coverage(const Mesh& mesh);

}  // namespace skelarm::render
