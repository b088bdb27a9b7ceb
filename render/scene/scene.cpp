#include "render/scene/scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

namespace skelarm::render {

Color mix(Color c, Color towards, double amount) {
  const double a = std::clamp(amount, 0.0, 1.0);
  const auto channel = [a](std::uint8_t from, std::uint8_t to) {
    return static_cast<std::uint8_t>(std::lround(from + (to - from) * a));
  };
  return {channel(c.r, towards.r), channel(c.g, towards.g), channel(c.b, towards.b)};
}

namespace {

struct NamedColor {
  std::string_view name;
  Color color;
};

// CSS2's 17 basic colours, a few common CSS3 names, and Matplotlib's tab10 names, so that a
// scenario's target colour can be written the way the reference implementation's files do.
constexpr std::array<NamedColor, 42> kNamedColors{{
    {"black", {0, 0, 0}},
    {"silver", {192, 192, 192}},
    {"gray", {128, 128, 128}},
    {"grey", {128, 128, 128}},
    {"white", {255, 255, 255}},
    {"maroon", {128, 0, 0}},
    {"red", {255, 0, 0}},
    {"purple", {128, 0, 128}},
    {"fuchsia", {255, 0, 255}},
    {"magenta", {255, 0, 255}},
    {"green", {0, 128, 0}},
    {"lime", {0, 255, 0}},
    {"olive", {128, 128, 0}},
    {"yellow", {255, 255, 0}},
    {"navy", {0, 0, 128}},
    {"blue", {0, 0, 255}},
    {"teal", {0, 128, 128}},
    {"aqua", {0, 255, 255}},
    {"cyan", {0, 255, 255}},
    {"orange", {255, 165, 0}},
    {"brown", {165, 42, 42}},
    {"pink", {255, 192, 203}},
    {"gold", {255, 215, 0}},
    {"darkgreen", {0, 100, 0}},
    {"darkred", {139, 0, 0}},
    {"darkblue", {0, 0, 139}},
    {"darkorange", {255, 140, 0}},
    {"lightgray", {211, 211, 211}},
    {"lightgrey", {211, 211, 211}},
    {"darkgray", {169, 169, 169}},
    {"darkgrey", {169, 169, 169}},
    {"violet", {238, 130, 238}},
    {"tab:blue", {31, 119, 180}},
    {"tab:orange", {255, 127, 14}},
    {"tab:green", {44, 160, 44}},
    {"tab:red", {214, 39, 40}},
    {"tab:purple", {148, 103, 189}},
    {"tab:brown", {140, 86, 75}},
    {"tab:pink", {227, 119, 194}},
    {"tab:gray", {127, 127, 127}},
    {"tab:olive", {188, 189, 34}},
    {"tab:cyan", {23, 190, 207}},
}};

int hex_digit(char c) {
  if (c >= '0' && c <= '9') return c - '0';
  if (c >= 'a' && c <= 'f') return c - 'a' + 10;
  if (c >= 'A' && c <= 'F') return c - 'A' + 10;
  return -1;
}

char lower(char c) {
  return (c >= 'A' && c <= 'Z') ? static_cast<char>(c - 'A' + 'a') : c;
}

}  // namespace

std::optional<Color> parse_color(std::string_view text) {
  if (!text.empty() && text.front() == '#') {
    const std::string_view hex = text.substr(1);
    if (hex.size() != 6 && hex.size() != 3) return std::nullopt;
    std::array<int, 6> d{};
    for (std::size_t i = 0; i < hex.size(); ++i)
      if ((d[i] = hex_digit(hex[i])) < 0) return std::nullopt;
    // "#rgb" is CSS shorthand for "#rrggbb".
    if (hex.size() == 3)
      return Color{static_cast<std::uint8_t>(d[0] * 17), static_cast<std::uint8_t>(d[1] * 17),
                   static_cast<std::uint8_t>(d[2] * 17)};
    return Color{static_cast<std::uint8_t>(d[0] * 16 + d[1]),
                 static_cast<std::uint8_t>(d[2] * 16 + d[3]),
                 static_cast<std::uint8_t>(d[4] * 16 + d[5])};
  }
  // CSS colour names are case-insensitive; "tab:grey" is Matplotlib's alias of "tab:gray".
  std::string name(text.size(), '\0');
  std::transform(text.begin(), text.end(), name.begin(), lower);
  if (name == "tab:grey") name = "tab:gray";
  for (const NamedColor& c : kNamedColors)
    if (c.name == name) return c.color;
  return std::nullopt;
}

std::string to_string(Color c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "#%02x%02x%02x", c.r, c.g, c.b);
  return buf;
}

void Box::add(Vec2 p) {
  min.x = std::min(min.x, p.x);
  min.y = std::min(min.y, p.y);
  max.x = std::max(max.x, p.x);
  max.y = std::max(max.y, p.y);
}

void Box::add(Vec2 p, double radius) {
  add({p.x - radius, p.y - radius});
  add({p.x + radius, p.y + radius});
}

View fit_view(const Box& world, int width, int height, double margin_px) {
  Vec2 center{0.0, 0.0};
  double span_x = 0.0, span_y = 0.0;
  if (!world.empty()) {
    center = {(world.min.x + world.max.x) / 2, (world.min.y + world.max.y) / 2};
    span_x = world.max.x - world.min.x;
    span_y = world.max.y - world.min.y;
  }
  // A point (or nothing) has no extent to fit: show 1 m around it.
  if (span_x <= 0.0 && span_y <= 0.0) span_x = span_y = 1.0;
  // At least one pixel of drawing area, so a margin larger than the image still gives a view.
  const double avail_x = std::max(1.0, width - 2.0 * margin_px);
  const double avail_y = std::max(1.0, height - 2.0 * margin_px);
  double scale = 1e300;
  if (span_x > 0.0) scale = std::min(scale, avail_x / span_x);
  if (span_y > 0.0) scale = std::min(scale, avail_y / span_y);
  View v;
  v.scale = scale;
  v.offset = {width / 2.0 - scale * center.x, height / 2.0 + scale * center.y};
  return v;
}

double ApproxTextMetrics::width(std::string_view text, double size_px, bool /*bold*/) const {
  // Count UTF-8 code points: every byte that is not a continuation byte (10xxxxxx) starts one.
  long code_points = 0;
  for (const char c : text)
    if ((static_cast<unsigned char>(c) & 0xC0) != 0x80) ++code_points;
  return 0.6 * size_px * static_cast<double>(code_points);
}

}  // namespace skelarm::render
