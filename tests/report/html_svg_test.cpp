// report.html and SVG figures: path.svg and plots/*.svg are inlined (vector text, no base64),
// a PNG is embedded only where no usable SVG exists, a planted SVG with script or links is not
// inlined, and the figures open in the lightbox.

#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

#include "html_fixture.hpp"
#include "render/scene/plot.hpp"
#include "render/scene/svg.hpp"
#include "report/html.hpp"

namespace fs = std::filesystem;
using skelarm::report::report_html;
using skelarm::report::ReportPage;
using skelarm::report::ReportStats;
using skelarm::test::html::count;
using skelarm::test::html::make_run_folder;
using skelarm::test::html::sample_metrics;
using skelarm::test::html::write_bytes;
using namespace skelarm::render;

namespace {

void write_text(const fs::path& file, const std::string& text) {
  write_bytes(file, std::vector<std::uint8_t>(text.begin(), text.end()));
}

// The SVG render_run writes for a small plot: scene_svg's real output, ticks and all.
std::string plot_svg(const std::string& title) {
  PlotSpec spec{.width = 320, .height = 240, .title = title, .x_label = "time [s]"};
  std::vector<Vec2> pts;
  for (int k = 0; k <= 50; ++k)
    pts.push_back({0.02 * k, std::sin(0.1 * k)});
  spec.series.push_back(Series{.label = "j1", .points = pts, .color = Color{31, 119, 180}});
  spec.series.push_back(Series{
      .label = "j2", .points = pts, .color = Color{255, 127, 14}, .dash_px = 4, .gap_px = 2});
  const Scene scene = plot_scene(spec, ApproxTextMetrics{});
  return scene_svg(scene, scene.width, scene.height);
}

ReportPage page_for(const fs::path& dir) {
  ReportPage page;
  page.metrics = sample_metrics();
  page.run_dir = dir;
  return page;
}

}  // namespace

TEST_CASE("report.html inlines the SVG figures and keeps PNGs only where no SVG exists",
          "[html][svg]") {
  const fs::path dir = make_run_folder("svg_inline", 3);
  // path and joint_error have SVGs; torque only its PNG; an SVG-only plot is shown too.
  write_text(dir / "path.svg", plot_svg("Endpoint path"));
  write_text(dir / "plots/joint_error.svg", plot_svg("Joint error"));
  write_text(dir / "plots/extra.svg", plot_svg("Extra plot"));
  ReportStats stats;
  const std::string html = report_html(page_for(dir), &stats);
  CHECK(count(html, "<svg ") == 3);
  CHECK(stats.svg_bytes > 0);
  CHECK(stats.path_bytes == 0);
  // Images: torque.png and the 3 frames; no PNG for path or joint_error.
  CHECK(count(html, "<img ") == 1 + 3);
  CHECK(html.find("path.svg: the endpoint path") != std::string::npos);
  CHECK(html.find("plots/joint_error.svg: Joint tracking error") != std::string::npos);
  CHECK(html.find("plots/torque.png: Joint torques") != std::string::npos);
  CHECK(html.find("plots/extra.svg: Plot extra.") != std::string::npos);
  // Known plots first in pipeline order, then the others by name.
  CHECK(html.find("plots/joint_error.svg") < html.find("plots/torque.png"));
  CHECK(html.find("plots/torque.png") < html.find("plots/extra.svg"));
  // Vector text: the titles are <text> in the page, searchable.
  CHECK(html.find(">Joint error</text>") != std::string::npos);
  CHECK(html.find("font-family=\"DejaVu Sans\"") != std::string::npos);
  // Every figure opens in the lightbox; figures take the full width.
  CHECK(count(html, "class=\"plot zoom\" tabindex=\"0\"") == 3);
  CHECK(html.find("<figure id=\"fig-path\" class=\"zoom\"") != std::string::npos);
  CHECK(html.find("id=\"lightbox\"") != std::string::npos);
  CHECK(html.find(".pic.svg svg{display:block;width:100%;height:auto}") != std::string::npos);
  CHECK(stats.skipped.empty());
}

TEST_CASE("an SVG that is not of the subset skelarm writes is not inlined", "[html][svg]") {
  const std::string good = plot_svg("Fine");
  const std::vector<std::string> planted = {
      "<svg xmlns=\"http://www.w3.org/2000/svg\"><script>alert(1)</script></svg>",
      "<svg xmlns=\"http://www.w3.org/2000/svg\" onload=\"alert(1)\"></svg>",
      "<svg xmlns=\"http://www.w3.org/2000/svg\"><a href=\"https://x\"><text>x</text></a></svg>",
      "<svg xmlns=\"http://www.w3.org/2000/svg\"><rect style=\"fill:url(x)\"/></svg>",
      "<svg xmlns=\"http://www.w3.org/2000/svg\"><foreignObject/></svg>",
      "<svg xmlns=\"http://www.w3.org/2000/svg\"><!-- --><rect/></svg>",
      "<svg xmlns=\"http://www.w3.org/2000/svg\"><rect x=1/></svg>",
      "<svg xmlns=\"http://www.w3.org/2000/svg\"><rect x=\"<script>\"/></svg>",
      "<svg xmlns=\"http://www.w3.org/2000/svg\"><rect ONCLICK=\"x\"/></svg>",
      "<svg xmlns=\"http://www.w3.org/2000/svg\"><rect xlink:href=\"x\"/></svg>",
      good.substr(0, good.size() / 2),  // cut off
      "<html><svg></svg></html>",
  };
  for (const std::string& svg : planted) {
    INFO(svg.substr(0, 120));
    const fs::path dir = make_run_folder("svg_planted", 0);
    write_text(dir / "plots/torque.svg", svg);
    ReportStats stats;
    const std::string html = report_html(page_for(dir), &stats);
    CHECK(count(html, "<svg") == 0);
    CHECK(html.find("alert(1)") == std::string::npos);
    // The PNG beside it is shown instead, and the page says why the SVG was left out.
    CHECK(html.find("plots/torque.png: Joint torques") != std::string::npos);
    REQUIRE(stats.skipped.size() == 1);
    CHECK(stats.skipped[0] ==
          "plots/torque.svg: not an SVG of the elements skelarm writes (not inlined)");
  }
}

TEST_CASE("figures passed in memory are inlined without reading their files, with the same checks",
          "[html][svg]") {
  const fs::path dir = make_run_folder("svg_memory", 1);
  // On disk: a path.svg the page must not read (the caller's copy wins) and no plot SVGs.
  write_text(dir / "path.svg", plot_svg("On disk"));
  ReportPage page = page_for(dir);
  page.svg_markup = {{"path.svg", plot_svg("In memory") + "\n"},
                     {"plots/joint_error.svg", plot_svg("Joint error in memory")},
                     {"plots/torque.svg",
                      "<svg xmlns=\"http://www.w3.org/2000/svg\"><script>"
                      "alert(1)</script></svg>"}};
  ReportStats stats;
  const std::string html = report_html(page, &stats);
  CHECK(html.find(">In memory</text>") != std::string::npos);
  CHECK(html.find(">On disk</text>") == std::string::npos);
  CHECK(html.find(">Joint error in memory</text>") != std::string::npos);
  CHECK(html.find("path.svg: the endpoint path") != std::string::npos);
  CHECK(html.find("plots/joint_error.svg: Joint tracking error") != std::string::npos);
  // The markup in memory passes the same check as a file: a script is not inlined, the PNG
  // beside it is shown and the page says why.
  CHECK(html.find("alert(1)") == std::string::npos);
  CHECK(html.find("plots/torque.png: Joint torques") != std::string::npos);
  REQUIRE(stats.skipped.size() == 1);
  CHECK(stats.skipped[0] ==
        "plots/torque.svg: not an SVG of the elements skelarm writes (not inlined)");
  CHECK(count(html, "<svg ") == 2);
  CHECK(count(html, "<img ") == 1 + 1);  // torque.png and the frame
}
