#include "render/scene/svg.hpp"

#include "render/scene/simplify.hpp"
#include "render/scene/text_baseline.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string_view>
#include <type_traits>
#include <variant>
#include <vector>

namespace skelarm::render {

namespace {

// Below this length (px) an arrow is drawn as a dot, as the canvas does.
constexpr double kSamePointPx = 1e-9;

// A coordinate or size: two decimals (1/100 px, far below what a screen resolves), trailing
// zeros dropped, "-0" written as "0".
std::string num(double v) {
  if (!std::isfinite(v)) return "0";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.2f", v);
  std::string s(buf);
  while (s.back() == '0')
    s.pop_back();
  if (s.back() == '.') s.pop_back();
  return s == "-0" ? "0" : s;
}

// Text content or an attribute value: the XML specials escaped, control characters XML cannot
// hold dropped.
std::string xml_text(std::string_view s) {
  std::string out;
  out.reserve(s.size());
  for (const char c : s) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      case '"':
        out += "&quot;";
        break;
      default:
        if (static_cast<unsigned char>(c) >= 0x20 || c == '\t') out += c;
    }
  }
  return out;
}

// Writes the items of one scene; world positions are mapped through its view.
class SvgWriter {
 public:
  SvgWriter(const View& view, std::string& out) : view_(view), out_(out) {}

  void operator()(const Polyline& p) {
    if (p.points.empty()) return;
    out_ += p.closed ? "<polygon fill=\"none\"" : "<polyline fill=\"none\"";
    stroke(p.color, p.width_px);
    if (p.dash_px > 0.0)
      out_ += " stroke-dasharray=\"" + num(p.dash_px) + " " + num(std::max(0.0, p.gap_px)) + "\"";
    out_ += " points=\"";
    std::vector<Vec2> pixels;
    pixels.reserve(p.points.size());
    for (const Vec2& q : p.points)
      pixels.push_back(px(q, p.space));
    const std::vector<std::size_t> kept = simplified_indices(pixels, kSvgSimplifyPx);
    for (std::size_t i = 0; i < kept.size(); ++i) {
      if (i) out_ += ' ';
      point(pixels[kept[i]]);
    }
    // A single point is a dot of the line's width, as the canvas draws it.
    if (p.points.size() == 1) {
      out_ += ' ';
      point(px(p.points[0], p.space));
    }
    out_ += "\"/>\n";
  }

  void operator()(const Disk& d) {
    const Vec2 c = px(d.center, d.space);
    out_ += "<circle cx=\"" + num(c.x) + "\" cy=\"" + num(c.y) + "\" r=\"" + num(d.radius_px) +
            "\" fill=\"" + to_string(d.color) + "\"/>\n";
  }

  void operator()(const Ring& r) {
    const Vec2 c = px(r.center, r.space);
    const double radius = r.radius_world > 0.0 ? r.radius_world * view_.scale : r.radius_px;
    out_ += "<circle cx=\"" + num(c.x) + "\" cy=\"" + num(c.y) + "\" r=\"" + num(radius) +
            "\" fill=\"none\"";
    stroke(r.color, r.width_px);
    out_ += "/>\n";
  }

  void operator()(const Arrow& a) {
    const Vec2 from = px(a.from, a.space), to = px(a.to, a.space);
    const double dx = to.x - from.x, dy = to.y - from.y, len = std::hypot(dx, dy);
    if (len <= kSamePointPx) {
      (*this)(Disk{
          .center = from, .radius_px = 0.5 * a.width_px, .color = a.color, .space = Space::pixel});
      return;
    }
    // The canvas's shape: a shaft with a round tail ending under a head head_px long and as
    // wide, never narrower than twice the shaft.
    const Vec2 d{dx / len, dy / len}, n{-d.y, d.x};
    const double head = std::clamp(a.head_px, 0.0, len);
    const Vec2 base{to.x - d.x * head, to.y - d.y * head};
    out_ += "<g class=\"arrow\" fill=\"" + to_string(a.color) + "\">";
    if (len - head > kSamePointPx && a.width_px > 0.0) {
      out_ += "<line x1=\"" + num(from.x) + "\" y1=\"" + num(from.y) + "\" x2=\"" + num(base.x) +
              "\" y2=\"" + num(base.y) + "\"";
      stroke(a.color, a.width_px);  // round at the tail; the head covers the other end
      out_ += "/>";
    }
    if (head > 0.0) {
      const double half = std::max(0.5 * head, a.width_px);
      out_ += "<polygon points=\"";
      point(to);
      out_ += ' ';
      point({base.x + n.x * half, base.y + n.y * half});
      out_ += ' ';
      point({base.x - n.x * half, base.y - n.y * half});
      out_ += "\"/>";
    }
    out_ += "</g>\n";
  }

  void operator()(const Rect& r) {
    const Vec2 a = px(r.min, r.space), b = px(r.max, r.space);
    const double x = std::min(a.x, b.x), y = std::min(a.y, b.y);
    out_ += "<rect x=\"" + num(x) + "\" y=\"" + num(y) + "\" width=\"" + num(std::abs(b.x - a.x)) +
            "\" height=\"" + num(std::abs(b.y - a.y)) + "\" fill=\"" + to_string(r.fill) + "\"";
    if (r.outline && r.outline_px > 0.0) {
      out_ +=
          " stroke=\"" + to_string(*r.outline) + "\" stroke-width=\"" + num(r.outline_px) + "\"";
    }
    out_ += "/>\n";
  }

  void operator()(const Text& t) {
    if (t.text.empty()) return;
    const Vec2 at = px(t.anchor, t.space);
    const double asc = kSvgFontAscentEm * t.size_px, desc = kSvgFontDescentEm * t.size_px;
    // The baseline where the canvas puts it, along the text's own "down" direction.
    const double baseline = baseline_offset(t.valign, asc, desc);
    const char* anchor = t.halign == HAlign::left     ? "start"
                         : t.halign == HAlign::center ? "middle"
                                                      : "end";
    out_ += "<text x=\"" + num(at.x) + "\" y=\"" + num(at.y + baseline) +
            "\" font-family=\"DejaVu Sans\" font-size=\"" + num(t.size_px) + "\" fill=\"" +
            to_string(t.color) + "\" text-anchor=\"" + anchor + "\"";
    if (t.bold) out_ += " font-weight=\"bold\"";
    // Counter-clockwise on screen about the anchor (the canvas's rotate_90).
    if (t.rotate_90) out_ += " transform=\"rotate(-90 " + num(at.x) + " " + num(at.y) + ")\"";
    out_ += ">" + xml_text(t.text) + "</text>\n";
  }

 private:
  Vec2 px(Vec2 p, Space space) const { return space == Space::world ? view_.to_pixel(p) : p; }

  void point(Vec2 p) {
    out_ += num(p.x);
    out_ += ',';
    out_ += num(p.y);
  }

  void stroke(Color c, double width_px) {
    out_ += " stroke=\"" + to_string(c) + "\" stroke-width=\"" + num(width_px) +
            "\" stroke-linecap=\"round\" stroke-linejoin=\"round\"";
  }

  const View& view_;
  std::string& out_;
};

}  // namespace

std::string scene_svg(const Scene& scene, int width, int height) {
  std::string out = "<svg xmlns=\"http://www.w3.org/2000/svg\" version=\"1.1\" width=\"" +
                    std::to_string(width) + "\" height=\"" + std::to_string(height) +
                    "\" viewBox=\"0 0 " + std::to_string(scene.width) + " " +
                    std::to_string(scene.height) + "\">\n";
  out += "<rect x=\"0\" y=\"0\" width=\"" + std::to_string(scene.width) + "\" height=\"" +
         std::to_string(scene.height) + "\" fill=\"" + to_string(scene.background) + "\"/>\n";
  SvgWriter writer(scene.view, out);
  for (const Item& item : scene.items)
    std::visit(writer, item);
  return out + "</svg>\n";
}

}  // namespace skelarm::render
