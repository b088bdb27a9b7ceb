// render/scene/svg.cpp: every item kind as SVG, checked through an independent XML parser
// (python3's xml.etree): well-formed, one element per item in drawing order, the scene's own
// pixel coordinates, colours, widths, dashes and text placement; and a real plot scene keeps
// its series and tick labels.

#include "render/scene/svg.hpp"

#include <algorithm>
#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "render/scene/plot.hpp"
#include "render/scene/simplify.hpp"
#include "scene_support.hpp"
#include "support/skip.hpp"
#include "svg_support.hpp"

using namespace skelarm::render;
using Catch::Matchers::WithinAbs;
using skelarm::render::test::items_of;
using skelarm::render::test::kMetrics;
using skelarm::render::test::parse_svg_with_python;
using skelarm::render::test::svg_points;
using skelarm::render::test::SvgElement;

namespace {

// Coordinates are written with two decimals: at most half a hundredth of a pixel off.
constexpr double kSvgTol = 0.005 + 1e-9;

bool have_python() {
  if (!skelarm::render::test::python3().empty()) return true;
  SKELARM_SKIP("/usr/bin/python3 not found: the SVG is not parsed");
  return false;
}

double attr_num(const SvgElement& e, const std::string& name) {
  INFO(e.tag << " attribute " << name);
  REQUIRE(e.attrs.count(name) == 1);
  return std::stod(e.attrs.at(name));
}

// A scene with one item of each kind, world and pixel coordinates, special characters.
Scene every_item_scene() {
  Scene s{.width = 320,
          .height = 200,
          .background = Color{250, 250, 240},
          .view = View{.scale = 100.0, .offset = {20.0, 180.0}}};
  s.add(Polyline{.points = {{0.0, 0.0}, {1.0, 0.5}, {2.0, 0.25}},
                 .width_px = 3.0,
                 .color = Color{31, 119, 180}});
  s.add(Polyline{.points = {{10.0, 10.0}, {60.0, 10.0}, {60.0, 40.0}},
                 .width_px = 1.5,
                 .color = Color{255, 0, 0},
                 .closed = true,
                 .space = Space::pixel});
  s.add(Polyline{.points = {{0.0, 1.0}, {2.5, 1.0}},
                 .color = Color{0, 128, 0},
                 .dash_px = 6.0,
                 .gap_px = 4.0});
  s.add(Disk{.center = {1.0, 0.5}, .radius_px = 4.0, .color = colors::black});
  s.add(Ring{.center = {2.0, 1.0}, .radius_world = 0.2, .width_px = 2.0, .color = colors::purple});
  s.add(Ring{
      .center = {100.0, 50.0}, .radius_px = 7.0, .color = colors::purple, .space = Space::pixel});
  s.add(Arrow{.from = {1.0, 1.0},
              .to = {1.5, 1.0},
              .width_px = 2.0,
              .head_px = 10.0,
              .color = Color{200, 0, 0}});
  s.add(Rect{.min = {200.0, 20.0},
             .max = {300.0, 60.0},
             .fill = colors::white,
             .outline = Color{38, 38, 38},
             .outline_px = 1.0});
  s.add(Text{.anchor = {160.0, 10.0},
             .text = "a < b & \"c\"",
             .size_px = 15.6,
             .halign = HAlign::center,
             .valign = VAlign::top,
             .bold = true});
  s.add(Text{.anchor = {12.0, 100.0},
             .text = "q [rad]",
             .size_px = 13.2,
             .halign = HAlign::center,
             .valign = VAlign::bottom,
             .rotate_90 = true});
  s.add(Text{.anchor = {1.0, 0.0},
             .text = "0.5",
             .size_px = 12.0,
             .halign = HAlign::right,
             .valign = VAlign::middle,
             .space = Space::world});
  return s;
}

}  // namespace

TEST_CASE("scene_svg writes every item kind as well-formed SVG at the scene's pixels",
          "[svg][scene]") {
  if (!have_python()) return;
  const Scene s = every_item_scene();
  const auto parsed = parse_svg_with_python(scene_svg(s, 640, 400));
  INFO(parsed.error);
  REQUIRE(parsed.ok);
  const std::vector<SvgElement>& el = parsed.elements;
  std::vector<std::string> tags;
  for (const SvgElement& e : el)
    tags.push_back(e.tag);
  // The root, the background, then one element per item in drawing order (an arrow is a group
  // of its shaft and head).
  CHECK(tags == std::vector<std::string>{"svg", "rect", "polyline", "polygon", "polyline", "circle",
                                         "circle", "circle", "g", "line", "polygon", "rect", "text",
                                         "text", "text"});
  REQUIRE(tags.size() == 15);
  const View& v = s.view;

  SECTION("the root: display size, the scene's pixel grid as viewBox, the background") {
    CHECK(el[0].attrs.at("width") == "640");
    CHECK(el[0].attrs.at("height") == "400");
    CHECK(el[0].attrs.at("viewBox") == "0 0 320 200");
    CHECK(el[1].attrs.at("fill") == "#fafaf0");
    CHECK(attr_num(el[1], "width") == 320);
  }
  SECTION("polylines: world points mapped through the view, pixel points as they are") {
    const auto world = svg_points(el[2].attrs.at("points"));
    const auto& line = std::get<Polyline>(s.items[0]);
    REQUIRE(world.size() == line.points.size());
    for (std::size_t i = 0; i < world.size(); ++i) {
      const Vec2 p = v.to_pixel(line.points[i]);
      CHECK_THAT(world[i].first, WithinAbs(p.x, kSvgTol));
      CHECK_THAT(world[i].second, WithinAbs(p.y, kSvgTol));
    }
    CHECK(el[2].attrs.at("stroke") == "#1f77b4");
    CHECK(el[2].attrs.at("stroke-width") == "3");
    CHECK(el[2].attrs.at("fill") == "none");
    CHECK(el[2].attrs.at("stroke-linejoin") == "round");
    CHECK(el[3].attrs.at("points") == "10,10 60,10 60,40");  // closed: a polygon outline
    CHECK(el[3].attrs.at("fill") == "none");
    CHECK(el[3].attrs.at("stroke-width") == "1.5");
    CHECK(el[4].attrs.at("stroke-dasharray") == "6 4");
    CHECK(el[2].attrs.count("stroke-dasharray") == 0);
  }
  SECTION("disks and rings are circles; a ring's world radius is scaled") {
    CHECK_THAT(attr_num(el[5], "cx"), WithinAbs(120.0, kSvgTol));
    CHECK_THAT(attr_num(el[5], "cy"), WithinAbs(130.0, kSvgTol));
    CHECK(el[5].attrs.at("r") == "4");
    CHECK(el[5].attrs.at("fill") == "#000000");
    CHECK(el[6].attrs.at("fill") == "none");
    CHECK(el[6].attrs.at("stroke") == "#800080");
    CHECK_THAT(attr_num(el[6], "r"), WithinAbs(20.0, kSvgTol));
    CHECK_THAT(attr_num(el[7], "r"), WithinAbs(7.0, kSvgTol));
    CHECK_THAT(attr_num(el[7], "cx"), WithinAbs(100.0, kSvgTol));
  }
  SECTION("an arrow: shaft to the head's base, head 10 px long and as wide") {
    CHECK(el[8].attrs.at("fill") == "#c80000");
    CHECK_THAT(attr_num(el[9], "x1"), WithinAbs(120.0, kSvgTol));
    CHECK_THAT(attr_num(el[9], "x2"), WithinAbs(160.0, kSvgTol));  // 170 − 10
    CHECK_THAT(attr_num(el[9], "y2"), WithinAbs(80.0, kSvgTol));
    const auto head = svg_points(el[10].attrs.at("points"));
    REQUIRE(head.size() == 3);
    CHECK_THAT(head[0].first, WithinAbs(170.0, kSvgTol));
    CHECK_THAT(std::abs(head[1].second - head[2].second), WithinAbs(10.0, kSvgTol));
  }
  SECTION("a rect with its outline") {
    CHECK(el[11].attrs.at("x") == "200");
    CHECK(el[11].attrs.at("height") == "40");
    CHECK(el[11].attrs.at("fill") == "#ffffff");
    CHECK(el[11].attrs.at("stroke") == "#262626");
  }
}

TEST_CASE("scene_svg writes text in DejaVu Sans at the canvas's size, anchor and baseline",
          "[svg][scene]") {
  if (!have_python()) return;
  const auto parsed = parse_svg_with_python(scene_svg(every_item_scene(), 640, 400));
  INFO(parsed.error);
  REQUIRE(parsed.ok);
  const std::vector<SvgElement>& el = parsed.elements;
  REQUIRE(el.size() == 15);
  const SvgElement& title = el[12];
  CHECK(title.text == "a < b & \"c\"");
  CHECK(title.attrs.at("font-family") == "DejaVu Sans");
  CHECK(title.attrs.at("font-size") == "15.6");
  CHECK(title.attrs.at("font-weight") == "bold");
  CHECK(title.attrs.at("text-anchor") == "middle");
  CHECK_THAT(attr_num(title, "y"), WithinAbs(10.0 + kSvgFontAscentEm * 15.6, kSvgTol));
  CHECK(title.attrs.count("transform") == 0);
  const SvgElement& label = el[13];
  CHECK_THAT(attr_num(label, "y"), WithinAbs(100.0 - kSvgFontDescentEm * 13.2, kSvgTol));
  CHECK(label.attrs.at("transform") == "rotate(-90 12 100)");
  const SvgElement& tick = el[14];
  CHECK(tick.attrs.at("text-anchor") == "end");
  CHECK_THAT(attr_num(tick, "x"), WithinAbs(120.0, kSvgTol));  // a world anchor, mapped
  CHECK_THAT(attr_num(tick, "y"),
             WithinAbs(180.0 + 0.5 * (kSvgFontAscentEm - kSvgFontDescentEm) * 12.0, kSvgTol));
}

TEST_CASE("scene_svg of a plot keeps its series, coordinates and tick labels", "[svg][scene]") {
  if (!have_python()) return;
  PlotSpec spec{.title = "Joint error", .x_label = "time [s]", .y_label = "e [rad]"};
  std::vector<Vec2> a, b;
  for (int k = 0; k <= 200; ++k) {
    const double t = 0.01 * k;
    a.push_back({t, std::sin(3.0 * t)});
    b.push_back({t, 0.5 * std::cos(2.0 * t)});
  }
  spec.series.push_back(Series{.label = "j1", .points = a, .color = Color{31, 119, 180}});
  spec.series.push_back(
      Series{.label = "j2", .points = b, .color = Color{255, 127, 14}, .dash_px = 5, .gap_px = 3});
  const Scene scene = plot_scene(spec, kMetrics);
  const auto parsed = parse_svg_with_python(scene_svg(scene, scene.width, scene.height));
  INFO(parsed.error);
  REQUIRE(parsed.ok);

  std::vector<const SvgElement*> lines, texts;
  for (const SvgElement& e : parsed.elements) {
    if (e.tag == "polyline" || (e.tag == "polygon" && e.attrs.count("stroke"))) lines.push_back(&e);
    if (e.tag == "text") texts.push_back(&e);
  }
  const auto scene_lines = items_of<Polyline>(scene);
  const auto scene_texts = items_of<Text>(scene);
  REQUIRE(lines.size() == scene_lines.size());
  REQUIRE(texts.size() == scene_texts.size());
  for (std::size_t i = 0; i < lines.size(); ++i) {
    INFO("polyline " << i);
    const auto pts = svg_points(lines[i]->attrs.at("points"));
    std::vector<Vec2> scene_px;
    for (const Vec2& q : scene_lines[i]->points)
      scene_px.push_back(scene_lines[i]->space == Space::world ? scene.view.to_pixel(q) : q);
    // The SVG's points are the scene's, rounded, those simplified_indices keeps.
    const std::vector<std::size_t> kept = simplified_indices(scene_px, kSvgSimplifyPx);
    REQUIRE(pts.size() == std::max<std::size_t>(kept.size(), 2));
    for (std::size_t k = 0; k < kept.size(); ++k) {
      CHECK_THAT(pts[k].first, WithinAbs(scene_px[kept[k]].x, kSvgTol));
      CHECK_THAT(pts[k].second, WithinAbs(scene_px[kept[k]].y, kSvgTol));
    }
    // And the SVG line passes within kSvgSimplifyPx (+ rounding) of every point of the scene.
    for (std::size_t k = 0; k + 1 < kept.size(); ++k) {
      const Vec2 a{pts[k].first, pts[k].second}, b{pts[k + 1].first, pts[k + 1].second};
      for (std::size_t j = kept[k]; j <= kept[k + 1]; ++j) {
        const Vec2 p = scene_px[j];
        const double dx = b.x - a.x, dy = b.y - a.y, l2 = dx * dx + dy * dy;
        const double u =
            l2 > 0 ? std::clamp(((p.x - a.x) * dx + (p.y - a.y) * dy) / l2, 0.0, 1.0) : 0.0;
        CHECK(std::hypot(p.x - a.x - u * dx, p.y - a.y - u * dy) <= kSvgSimplifyPx + 2 * kSvgTol);
      }
    }
    CHECK(lines[i]->attrs.at("stroke") == to_string(scene_lines[i]->color));
  }
  // Every label of the scene, tick labels included, is real text in the SVG.
  std::vector<std::string> shown;
  for (const SvgElement* t : texts)
    shown.push_back(t->text);
  for (std::size_t i = 0; i < scene_texts.size(); ++i)
    CHECK(shown[i] == scene_texts[i]->text);
  const PlotLayout layout = plot_layout(spec, kMetrics);
  REQUIRE_FALSE(layout.y_ticks.labels.empty());
  for (const std::string& tick : layout.y_ticks.labels)
    CHECK(std::find(shown.begin(), shown.end(), tick) != shown.end());
  for (const char* name : {"j1", "j2", "Joint error", "time [s]", "e [rad]"})
    CHECK(std::find(shown.begin(), shown.end(), name) != shown.end());
  // The 201-point series are long enough to be simplified: the SVG holds fewer points.
  std::size_t svg_total = 0, scene_total = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    svg_total += svg_points(lines[i]->attrs.at("points")).size();
    scene_total += std::max<std::size_t>(scene_lines[i]->points.size(), 2);
  }
  CHECK(svg_total + 100 < scene_total);
  // One of the two series is dashed.
  std::size_t dashed = 0;
  for (const SvgElement* l : lines)
    dashed += l->attrs.count("stroke-dasharray");
  CHECK(dashed >= 1);
}

TEST_CASE("scene_svg parses even with odd text and an empty scene", "[svg][scene]") {
  if (!have_python()) return;
  Scene s{.width = 10, .height = 10};
  s.add(Text{.anchor = {1, 5}, .text = std::string("bell\x07 tab\t ]]> </svg> \xc3\xa9")});
  s.add(Polyline{.points = {{3, 3}}, .space = Space::pixel});  // a lone point: a dot
  s.add(Polyline{.points = {}, .space = Space::pixel});        // nothing at all
  const auto parsed = parse_svg_with_python(scene_svg(s, 10, 10));
  INFO(parsed.error);
  REQUIRE(parsed.ok);
  REQUIRE(parsed.elements.size() == 4);
  CHECK(parsed.elements[2].text == "bell tab\t ]]> </svg> \xc3\xa9");
  CHECK(parsed.elements[3].attrs.at("points") == "3,3 3,3");
  const auto empty = parse_svg_with_python(scene_svg(Scene{}, 640, 480));
  CHECK(empty.ok);
  CHECK(empty.elements.size() == 2);  // the root and the background
}
