#include "render/scene/scene.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include "engine/base/color_text.hpp"

namespace skelarm::render {

Color mix(Color c, Color towards, double amount) {
  const double a = std::clamp(amount, 0.0, 1.0);
  const auto channel = [a](std::uint8_t from, std::uint8_t to) {
    return static_cast<std::uint8_t>(std::lround(from + (to - from) * a));
  };
  return {channel(c.r, towards.r), channel(c.g, towards.g), channel(c.b, towards.b)};
}

std::optional<Color> parse_color(std::string_view text) {
  const std::optional<Rgb> rgb = parse_color_text(text);
  if (!rgb) return std::nullopt;
  return Color{rgb->r, rgb->g, rgb->b};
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
