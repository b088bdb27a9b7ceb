#pragma once
/// @file The renderer-independent scene: what to draw, where and in which colour, as plain data.
/// Scene builders (arm frames, path plot, time-series plots) produce a Scene; the GL canvas
/// turns it into pixels. Tests check scenes without any GL context (STYLE.md rule 11).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

namespace skelarm::render {

/// An opaque 8-bit sRGB colour. Every primitive is opaque: overlapping shapes of one colour
/// (a polyline's round joins, a capsule over its joint disk) therefore look the same in any
/// order, and "ghosted" poses use pre-blended light tints instead of alpha.
struct Color {
  std::uint8_t r{0}, g{0}, b{0};
  bool operator==(const Color&) const = default;
};

/// `c` mixed with `towards` by `amount` ∈ [0, 1] (0 = c, 1 = towards), rounded.
Color mix(Color c, Color towards, double amount);
/// A CSS colour name (CSS2's 17, orange, brown, pink, grey, … case-insensitive), a Matplotlib
/// tab10 name ("tab:blue" … "tab:cyan"), "#rrggbb" or "#rgb"; nullopt when unknown.
std::optional<Color> parse_color(std::string_view text);
/// "#rrggbb".
std::string to_string(Color c);

namespace colors {
inline constexpr Color white{255, 255, 255};
inline constexpr Color black{0, 0, 0};
inline constexpr Color purple{128, 0, 128};
}  // namespace colors

/// A 2-D point or vector (world metres or pixels, depending on the primitive's Space).
struct Vec2 {
  double x{0.0}, y{0.0};
  bool operator==(const Vec2&) const = default;
};

/// Which coordinates a primitive's positions are in. Sizes (widths, radii, text size, dash
/// lengths) are always pixels.
enum class Space {
  world,  ///< metres, mapped through Scene::view (y up)
  pixel,  ///< pixels from the image's top-left corner (y down)
};

/// The world-to-pixel mapping of a scene: equal scale on both axes, y flipped.
/// pixel = (offset.x + scale·x, offset.y − scale·y).
struct View {
  double scale{1.0};  ///< pixels per metre
  Vec2 offset{};      ///< pixel position of the world origin
  Vec2 to_pixel(Vec2 world) const {
    return {offset.x + scale * world.x, offset.y - scale * world.y};
  }
  Vec2 to_world(Vec2 pixel) const {
    return {(pixel.x - offset.x) / scale, (offset.y - pixel.y) / scale};
  }
  bool operator==(const View&) const = default;
};

/// Axis-aligned box in world coordinates.
struct Box {
  Vec2 min{}, max{};
  /// Grow to contain p.
  void add(Vec2 p);
  /// Grow to contain a disk of `radius` around p.
  void add(Vec2 p, double radius);
  bool empty() const { return min.x > max.x || min.y > max.y; }
  static Box none() { return {{1e300, 1e300}, {-1e300, -1e300}}; }
};

/// The view that fits `world` into a width × height image with `margin_px` on every side,
/// centred, equal aspect. A degenerate box (a point) gets a 1 m span.
View fit_view(const Box& world, int width, int height, double margin_px);

/// A thick polyline with round caps and round joins. Two points make a segment (a capsule when
/// wide). dash_px > 0 makes it dashed: dash_px drawn, gap_px skipped, along the arc length.
struct Polyline {
  std::vector<Vec2> points{};
  double width_px{2.0};
  Color color{};
  bool closed{false};
  double dash_px{0.0};
  double gap_px{0.0};
  Space space{Space::world};
  bool operator==(const Polyline&) const = default;
};

/// A filled disk.
struct Disk {
  Vec2 center{};
  double radius_px{3.0};
  Color color{};
  Space space{Space::world};
  bool operator==(const Disk&) const = default;
};

/// A circle outline of radius `radius_px` (centre line) and stroke `width_px`.
/// When `radius_world` > 0 the radius is that many metres instead (a tolerance ring).
struct Ring {
  Vec2 center{};
  double radius_px{5.0};
  double radius_world{0.0};
  double width_px{2.0};
  Color color{};
  Space space{Space::world};
  bool operator==(const Ring&) const = default;
};

/// An arrow from `from` to `to`: a shaft of width_px and a filled triangular head whose
/// length is head_px at the `to` end.
struct Arrow {
  Vec2 from{}, to{};
  double width_px{2.0};
  double head_px{10.0};
  Color color{};
  Space space{Space::world};
  bool operator==(const Arrow&) const = default;
};

/// A filled axis-aligned rectangle between two corners, with an optional outline.
struct Rect {
  Vec2 min{}, max{};
  Color fill{};
  std::optional<Color> outline{};
  double outline_px{1.0};
  Space space{Space::pixel};
  bool operator==(const Rect&) const = default;
};

enum class HAlign { left, center, right };
enum class VAlign { top, middle, baseline, bottom };

/// A line of UTF-8 text drawn with the scene font; `anchor` is placed according to the
/// alignment (top = the font's ascent line, bottom = its descent line). rotate_90 turns it
/// counter-clockwise (y-axis labels); alignment then applies in the rotated frame.
struct Text {
  Vec2 anchor{};
  std::string text{};
  double size_px{14.0};
  Color color{};
  HAlign halign{HAlign::left};
  VAlign valign{VAlign::baseline};
  bool rotate_90{false};
  bool bold{false};
  Space space{Space::pixel};
  bool operator==(const Text&) const = default;
};

using Item = std::variant<Polyline, Disk, Ring, Arrow, Rect, Text>;

/// Everything one image shows, drawn in order (later items on top).
struct Scene {
  int width{640};
  int height{480};
  Color background{colors::white};
  View view{};
  std::vector<Item> items{};

  void add(Item item) { items.push_back(std::move(item)); }
};

/// Text measurement for layout (legend boxes, centred labels). The FreeType font implements it;
/// tests may use ApproxTextMetrics.
class TextMetrics {
 public:
  virtual ~TextMetrics() = default;
  /// Advance width of `text` at `size_px`, in pixels.
  virtual double width(std::string_view text, double size_px, bool bold = false) const = 0;
  /// Ascent above the baseline (positive), in pixels, at `size_px`.
  virtual double ascent(double size_px) const = 0;
  /// Descent below the baseline (positive), in pixels, at `size_px`.
  virtual double descent(double size_px) const = 0;
  /// Ascent plus descent: the height of a line of text at `size_px`, in pixels.
  double line_height(double size_px) const { return ascent(size_px) + descent(size_px); }
};

/// Fixed-pitch estimate (0.6 em per code point, ascent 0.76 em, descent 0.24 em): scene tests
/// without a font file.
class ApproxTextMetrics final : public TextMetrics {
 public:
  double width(std::string_view text, double size_px, bool bold = false) const override;
  double ascent(double size_px) const override { return 0.76 * size_px; }
  double descent(double size_px) const override { return 0.24 * size_px; }
};

}  // namespace skelarm::render
