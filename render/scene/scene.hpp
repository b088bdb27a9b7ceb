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
  std::uint8_t r{0}, g{0}, b{0};  ///< channels, 0..255
  /// Memberwise equality.
  bool operator==(const Color&) const = default;
};

/// `c` mixed with `towards` by `amount` ∈ [0, 1] (0 = c, 1 = towards), rounded.
Color mix(Color c, Color towards, double amount);
/// A CSS colour name (CSS2's 17, orange, brown, pink, grey, … case-insensitive), a Matplotlib
/// tab10 name ("tab:blue" … "tab:cyan"), "#rrggbb" or "#rgb"; nullopt when unknown.
std::optional<Color> parse_color(std::string_view text);
/// "#rrggbb".
std::string to_string(Color c);

/// Named colours used by several pictures.
namespace colors {
inline constexpr Color white{255, 255, 255};  ///< background
inline constexpr Color black{0, 0, 0};        ///< text, endpoint
inline constexpr Color purple{128, 0, 128};   ///< default target colour
}  // namespace colors

/// A 2-D point or vector (world metres or pixels, depending on the primitive's Space).
struct Vec2 {
  double x{0.0}, y{0.0};  ///< coordinates
  /// Memberwise equality.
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
  /// Pixel position of a world point.
  Vec2 to_pixel(Vec2 world) const {
    return {offset.x + scale * world.x, offset.y - scale * world.y};
  }
  /// World point at a pixel position.
  Vec2 to_world(Vec2 pixel) const {
    return {(pixel.x - offset.x) / scale, (offset.y - pixel.y) / scale};
  }
  /// Memberwise equality.
  bool operator==(const View&) const = default;
};

/// Axis-aligned box in world coordinates.
struct Box {
  Vec2 min{}, max{};  ///< lower-left and upper-right corners (m)
  /// Grow to contain p.
  void add(Vec2 p);
  /// Grow to contain a disk of `radius` around p.
  void add(Vec2 p, double radius);
  /// Whether the box contains no point (Box::none() before any add).
  bool empty() const { return min.x > max.x || min.y > max.y; }
  /// The empty box that any add() replaces.
  static Box none() { return {{1e300, 1e300}, {-1e300, -1e300}}; }
};

/// The view that fits `world` into a width × height image with `margin_px` on every side,
/// centred, equal aspect. A degenerate box (a point) gets a 1 m span.
View fit_view(const Box& world, int width, int height, double margin_px);

/// A thick polyline with round caps and round joins. Two points make a segment (a capsule when
/// wide). dash_px > 0 makes it dashed: dash_px drawn, gap_px skipped, along the arc length.
struct Polyline {
  std::vector<Vec2> points{};  ///< vertices, in `space` coordinates
  double width_px{2.0};        ///< line width (px)
  Color color{};               ///< stroke colour
  bool closed{false};          ///< join the last point back to the first
  double dash_px{0.0};         ///< > 0: dash length along the line (px)
  double gap_px{0.0};          ///< gap between dashes (px)
  Space space{Space::world};   ///< coordinates of `points`
  /// Memberwise equality.
  bool operator==(const Polyline&) const = default;
};

/// A filled disk.
struct Disk {
  Vec2 center{};              ///< in `space` coordinates
  double radius_px{3.0};      ///< radius (px)
  Color color{};              ///< fill colour
  Space space{Space::world};  ///< coordinates of `center`
  /// Memberwise equality.
  bool operator==(const Disk&) const = default;
};

/// A circle outline of radius `radius_px` (centre line) and stroke `width_px`.
/// When `radius_world` > 0 the radius is that many metres instead (a tolerance ring).
struct Ring {
  Vec2 center{};              ///< in `space` coordinates
  double radius_px{5.0};      ///< radius of the centre line (px)
  double radius_world{0.0};   ///< > 0: the radius in metres instead
  double width_px{2.0};       ///< stroke width (px)
  Color color{};              ///< stroke colour
  Space space{Space::world};  ///< coordinates of `center`
  /// Memberwise equality.
  bool operator==(const Ring&) const = default;
};

/// An arrow from `from` to `to`: a shaft of width_px and a filled triangular head whose
/// length is head_px at the `to` end.
struct Arrow {
  Vec2 from{}, to{};          ///< tail and tip, in `space` coordinates
  double width_px{2.0};       ///< shaft width (px)
  double head_px{10.0};       ///< head length and width (px)
  Color color{};              ///< colour of shaft and head
  Space space{Space::world};  ///< coordinates of `from` and `to`
  /// Memberwise equality.
  bool operator==(const Arrow&) const = default;
};

/// A filled axis-aligned rectangle between two corners, with an optional outline.
struct Rect {
  Vec2 min{}, max{};               ///< opposite corners, in `space` coordinates
  Color fill{};                    ///< fill colour
  std::optional<Color> outline{};  ///< outline colour; none = no outline
  double outline_px{1.0};          ///< outline width, centred on the border (px)
  Space space{Space::pixel};       ///< coordinates of the corners
  /// Memberwise equality.
  bool operator==(const Rect&) const = default;
};

/// Horizontal alignment of a text at its anchor.
enum class HAlign { left, center, right };
/// Vertical alignment of a text at its anchor.
enum class VAlign { top, middle, baseline, bottom };

/// A line of UTF-8 text drawn with the scene font; `anchor` is placed according to the
/// alignment (top = the font's ascent line, bottom = its descent line). rotate_90 turns it
/// counter-clockwise (y-axis labels); alignment then applies in the rotated frame.
struct Text {
  Vec2 anchor{};                    ///< aligned point, in `space` coordinates
  std::string text{};               ///< UTF-8, one line
  double size_px{14.0};             ///< font size (px per em)
  Color color{};                    ///< glyph colour
  HAlign halign{HAlign::left};      ///< which side of the text the anchor is on
  VAlign valign{VAlign::baseline};  ///< which line of the text the anchor is on
  bool rotate_90{false};            ///< turned counter-clockwise
  bool bold{false};                 ///< bold face
  Space space{Space::pixel};        ///< coordinates of `anchor`
  /// Memberwise equality.
  bool operator==(const Text&) const = default;
};

/// Any primitive of a scene.
using Item = std::variant<Polyline, Disk, Ring, Arrow, Rect, Text>;

/// Everything one image shows, drawn in order (later items on top).
struct Scene {
  int width{640};                   ///< image width (px)
  int height{480};                  ///< image height (px)
  Color background{colors::white};  ///< colour of every pixel no item covers
  View view{};                      ///< world-to-pixel mapping of Space::world items
  std::vector<Item> items{};        ///< drawn in order, later on top

  /// Append an item (drawn above the ones before it).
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
