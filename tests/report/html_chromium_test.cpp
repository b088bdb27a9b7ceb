// report.html and the batch index.html in a real browser: Debian's chromium, headless, with no
// network. Each page must finish its load-time self-check (data-ready="1") with no broken image
// and no console message, the screenshot must show the page and its images, and the player and
// the sort buttons must work. Skipped with a warning when /usr/bin/chromium is absent.

#include <sys/wait.h>

#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "html_fixture.hpp"
#include "render/png.hpp"
#include "render/scene/svg.hpp"
#include "report/batch.hpp"
#include "report/html.hpp"
#include "report/html_text.hpp"
#include "support/chromium.hpp"
#include "support/skip.hpp"

namespace fs = std::filesystem;
using skelarm::test::html::Json;

namespace {

using skelarm::test::Browser;
using skelarm::test::file_url;
using skelarm::test::kChromium;
using skelarm::test::run_chromium;

std::string quote(const std::string& s) {
  return skelarm::test::shell_quote(s);
}

/// Console lines chromium logged for `page` (uncaught exceptions, console.* calls, CSP
/// violations); chromium logs them all at INFO level as "CONSOLE(line)] "text", source: URL".
std::vector<std::string> console_lines(const Browser& b, const fs::path& page) {
  std::vector<std::string> lines;
  std::istringstream in(b.log);
  const std::string source = "source: " + file_url(page);
  for (std::string line; std::getline(in, line);)
    if (line.find(":CONSOLE") != std::string::npos &&
        (line.find(source) != std::string::npos || line.find("Uncaught") != std::string::npos))
      lines.push_back(line);
  return lines;
}

/// The value of attribute `name` on <body> in the dumped DOM (entities &quot; &amp; undone), or
/// nullopt.
std::optional<std::string> body_attribute(const std::string& dom, const std::string& name) {
  const std::regex body("<body[^>]*\\s" + name + "=\"([^\"]*)\"");
  std::smatch m;
  if (!std::regex_search(dom, m, body)) return std::nullopt;
  std::string v = m[1].str();
  for (const auto& [entity, c] : {std::pair<std::string, std::string>{"&quot;", "\""},
                                  {"&lt;", "<"},
                                  {"&gt;", ">"},
                                  {"&amp;", "&"}})
    for (auto p = v.find(entity); p != std::string::npos; p = v.find(entity, p + 1))
      v.replace(p, entity.size(), c);
  return v;
}

void check_loaded_cleanly(const Browser& b, const fs::path& page) {
  INFO("chromium stderr:\n" << b.log.substr(0, 4000));
  CHECK(b.exit_code == 0);
  CHECK(body_attribute(b.dom, "data-ready") == "1");
  CHECK(body_attribute(b.dom, "data-broken-images") == "0");
  CHECK(console_lines(b, page).empty());
}

/// Pixels of `image` within `tol` of `rgb` in every channel.
long count_colour(const skelarm::render::Image& image, std::array<std::uint8_t, 3> rgb, int tol) {
  long n = 0;
  for (std::size_t i = 0; i + 2 < image.pixels.size(); i += 3) {
    bool near = true;
    for (int c = 0; c < 3; ++c)
      near = near && std::abs(image.pixels[i + c] - rgb[c]) <= tol;
    n += near;
  }
  return n;
}

// Screen colours of the images may differ from the file's by colour management rounding.
constexpr int kColourTol = 3;

/// Checks a screenshot is a real page: many colours (text is antialiased), not one flat fill.
void check_not_blank(const skelarm::render::Image& shot) {
  std::vector<bool> seen(1 << 15, false);
  long distinct = 0;
  for (std::size_t i = 0; i + 2 < shot.pixels.size(); i += 3) {
    const int key =
        (shot.pixels[i] >> 3) << 10 | (shot.pixels[i + 1] >> 3) << 5 | shot.pixels[i + 2] >> 3;
    if (!seen[key]) {
      seen[key] = true;
      ++distinct;
    }
  }
  // A blank page has 1 colour; a page of text and badges has dozens even at 5 bits per channel.
  CHECK(distinct >= 20);
}

bool have_chromium() {
  if (fs::exists(kChromium)) return true;
  SKELARM_SKIP(kChromium << " not found: headless browser test skipped");
  return false;
}

// Appended to a page to drive it like a user after the load event; results go to
// body[data-probe] as JSON.
const std::string kPlayerProbe = R"js(<script>
window.addEventListener('load', function () {
  var r = {};
  var seek = document.getElementById('seek'), stage = document.getElementById('frames');
  seek.value = '3';
  seek.dispatchEvent(new Event('input'));
  r.afterSeek = Number(stage.dataset.current);
  r.visible = Array.prototype.filter.call(stage.querySelectorAll('img'),
      function (i) { return !i.hidden; }).length;
  r.label = document.getElementById('frame-time').textContent;
  document.getElementById('play').click();
  r.button = document.getElementById('play').textContent;
  setTimeout(function () {
    r.afterPlay = Number(stage.dataset.current);
    document.body.dataset.probe = JSON.stringify(r);
    throw new Error('skelarm-probe');
  }, 500);
});
</script>
)js";

// Keys on the player (←/→ stepping, clamped or wrapping with loop, space), a looping playback
// past the last frame, and the lightbox opened on the SVG figure (where keys leave the player
// alone) and closed by Escape.
const std::string kKeysProbe = R"js(<script>
window.addEventListener('load', function () {
  var r = {};
  var stage = document.getElementById('frames'), play = document.getElementById('play');
  var label = document.getElementById('frame-time'), box = document.getElementById('lightbox');
  function key(k) {
    document.body.dispatchEvent(new KeyboardEvent('keydown', {key: k, bubbles: true}));
  }
  function at() { return Number(stage.dataset.current); }
  key('ArrowRight'); key('ArrowRight');
  r.afterRight = at();
  r.label = label.textContent;
  key('ArrowLeft'); r.afterLeft = at();
  key('ArrowLeft'); key('ArrowLeft'); r.clamped = at();
  document.getElementById('loop').checked = true;
  key('ArrowLeft'); r.wrapped = at();
  r.seekTime = document.getElementById('seek').getAttribute('aria-valuetext');
  key('ArrowLeft'); key('ArrowLeft');  // frame 8 of 10, t = 0.7 s
  key(' ');
  r.button = play.textContent;
  setTimeout(function () {
    // 500 ms at 1x from t = 0.7 s passes the end (0.9 s) and starts over near t = 0.3 s.
    r.afterLoop = at();
    r.stillPlaying = play.textContent;
    key(' ');
    r.paused = play.textContent;
    var figures = document.querySelectorAll('figure.zoom');
    r.figures = figures.length;
    figures[1].click();
    r.open = !box.hidden;
    r.enlarged = document.getElementById('lightbox-body').firstElementChild.tagName;
    var before = at();
    key('ArrowRight');
    r.keyIgnored = at() === before;
    key('Escape');
    r.closed = box.hidden;
    r.empty = document.getElementById('lightbox-body').children.length === 0;
    document.body.dataset.probe = JSON.stringify(r);
  }, 500);
});
</script>
)js";

const std::string kSortProbe = R"js(<script>
window.addEventListener('load', function () {
  function order() {
    return Array.prototype.map.call(document.querySelectorAll('#runs tbody tr'),
        function (tr) { return tr.dataset.run; });
  }
  var buttons = document.querySelectorAll('#runs thead button.sort');
  var r = {};
  buttons[4].click();  r.errorUp = order();
  buttons[4].click();  r.errorDown = order();
  buttons[9].click();  r.settleUp = order();
  buttons[9].click();  r.settleDown = order();
  r.ariaSort = buttons[9].parentNode.getAttribute('aria-sort');
  document.body.dataset.probe = JSON.stringify(r);
});
</script>
)js";

std::string with_probe(std::string html, const std::string& probe) {
  const auto at = html.rfind("</body>");
  REQUIRE(at != std::string::npos);
  return html.insert(at, probe);
}

void write_text(const fs::path& file, const std::string& text) {
  skelarm::test::html::write_bytes(file, std::vector<std::uint8_t>(text.begin(), text.end()));
}

skelarm::report::ReportPage fixture_page(const fs::path& dir) {
  skelarm::report::ReportPage page;
  page.metrics = skelarm::test::html::sample_mpc_metrics();
  page.metrics["context"]["scenario"] = "<script>alert(1)</script>";
  page.run_dir = dir;
  page.scenario_toml = "[task]\ntype = \"reaching\"\n";
  for (int k = 0; k < 10; ++k)
    page.frame_times.push_back(0.1 * k);
  return page;
}

}  // namespace

TEST_CASE("report.html loads in headless chromium with every image and no error",
          "[html][chromium]") {
  if (!have_chromium()) return;
  const fs::path dir = skelarm::test::html::make_run_folder("chromium_report", 10);
  const fs::path page = dir / "report.html";
  write_text(page, skelarm::report::report_html(fixture_page(dir)));

  const Browser dom = run_chromium(page, "--dump-dom");
  check_loaded_cleanly(dom, page);
  // The hostile scenario name stayed text: the DOM has the page's two scripts only.
  CHECK(skelarm::test::html::count(dom.dom, "<script") == 2);
  CHECK(dom.dom.find("&lt;script&gt;alert(1)&lt;/script&gt;") != std::string::npos);

  const fs::path shot_file = dir / "shot.png";
  const Browser shot = run_chromium(page, "--screenshot=" + quote(shot_file.string()));
  INFO("chromium stderr:\n" << shot.log.substr(0, 4000));
  CHECK(shot.exit_code == 0);
  CHECK(console_lines(shot, page).empty());
  REQUIRE(fs::exists(shot_file));
  const skelarm::render::Image image = skelarm::render::read_png(shot_file);
  CHECK(image.width == 1280);
  CHECK(image.height == 2400);
  check_not_blank(image);
  // path.png and the plots were painted; of the frames only the first (green 20) is visible.
  // Interior of a 64×48 frame with a 1-pixel border: 62·46 pixels.
  const long frame_pixels = 62 * 46;
  auto frame_colour = skelarm::test::html::kFrameColour;
  CHECK(count_colour(image, frame_colour, kColourTol) == frame_pixels);
  frame_colour[1] = 30;
  CHECK(count_colour(image, frame_colour, kColourTol) == 0);
  CHECK(count_colour(image, skelarm::test::html::kPathColour, kColourTol) == 126 * 94);
  CHECK(count_colour(image, skelarm::test::html::kPlotColour, kColourTol) == 2 * 126 * 46);
}

TEST_CASE(
    "in chromium the player seeks and plays, and the checks catch broken images and "
    "errors",
    "[html][chromium]") {
  if (!have_chromium()) return;
  const fs::path dir = skelarm::test::html::make_run_folder("chromium_probe", 10);
  // A PNG whose header is fine but whose data is cut off: embedded, but the browser cannot
  // decode it, and the self-check must count it.
  auto png = skelarm::test::html::solid_png(16, 16, skelarm::test::html::kPathColour);
  png.resize(40);
  skelarm::test::html::write_bytes(dir / "path.png", png);
  const fs::path page = dir / "report.html";
  write_text(page, with_probe(skelarm::report::report_html(fixture_page(dir)), kPlayerProbe));

  const Browser b = run_chromium(page, "--dump-dom");
  INFO("chromium stderr:\n" << b.log.substr(0, 4000));
  CHECK(body_attribute(b.dom, "data-ready") == "1");
  CHECK(body_attribute(b.dom, "data-broken-images") == "1");
  // The probe's deliberate exception is seen, so a real one would be too.
  const auto lines = console_lines(b, page);
  REQUIRE(lines.size() == 1);
  CHECK(lines[0].find("Uncaught Error: skelarm-probe") != std::string::npos);

  const auto probe = body_attribute(b.dom, "data-probe");
  REQUIRE(probe);
  const Json r = Json::parse(*probe);
  CHECK(r["afterSeek"] == 3);
  CHECK(r["visible"] == 1);
  CHECK(r["label"] == "t = 0.300 s (frame 4 of 10)");
  CHECK(r["button"] == "Pause");
  // 500 ms at 1× from t = 0.3 s reaches about t = 0.8 s (frames are 0.1 s apart); the browser's
  // frame clock makes it a frame or two either way.
  CHECK(r["afterPlay"].get<int>() >= 6);
  CHECK(r["afterPlay"].get<int>() <= 9);
}

TEST_CASE("in chromium the player steps by keys, loops, and figures enlarge in the lightbox",
          "[html][chromium]") {
  if (!have_chromium()) return;
  const fs::path dir = skelarm::test::html::make_run_folder("chromium_keys", 10);
  // An SVG figure beside the fixture's PNGs, as render_run writes it.
  skelarm::render::Scene scene{.width = 128, .height = 48};
  scene.add(skelarm::render::Text{.anchor = {4, 30}, .text = "joint error", .size_px = 12});
  const std::string svg = skelarm::render::scene_svg(scene, scene.width, scene.height);
  write_text(dir / "plots/joint_error.svg", svg);
  const fs::path page = dir / "report.html";
  write_text(page, with_probe(skelarm::report::report_html(fixture_page(dir)), kKeysProbe));

  const Browser b = run_chromium(page, "--dump-dom");
  check_loaded_cleanly(b, page);
  const auto probe = body_attribute(b.dom, "data-probe");
  REQUIRE(probe);
  INFO(*probe);
  const Json r = Json::parse(*probe);
  CHECK(r["afterRight"] == 2);
  CHECK(r["label"] == "t = 0.200 s (frame 3 of 10)");
  CHECK(r["afterLeft"] == 1);
  CHECK(r["clamped"] == 0);  // without loop ← stops at the first frame
  CHECK(r["wrapped"] == 9);  // with loop it wraps to the last
  CHECK(r["seekTime"] == "0.900 s");
  CHECK(r["button"] == "Pause");
  // Looping: past the end it started over (without loop it would rest on frame 9, paused).
  CHECK(r["afterLoop"].get<int>() <= 5);
  CHECK(r["stillPlaying"] == "Pause");
  CHECK(r["paused"] == "Play");
  CHECK(r["figures"] == 3);  // path.png, joint_error.svg, torque.png
  CHECK(r["open"] == true);
  CHECK(r["enlarged"] == "svg");
  CHECK(r["keyIgnored"] == true);
  CHECK(r["closed"] == true);
  CHECK(r["empty"] == true);
}

TEST_CASE("the batch index loads in chromium and its headings sort the runs", "[html][chromium]") {
  if (!have_chromium()) return;
  const fs::path dir = skelarm::test::html::scratch_folder("chromium_batch");
  const auto rows = skelarm::test::html::controllers();
  const fs::path page = dir / "index.html";
  write_text(page, skelarm::report::batch_index_html(rows));

  const fs::path shot_file = dir / "shot.png";
  const Browser shot = run_chromium(page, "--screenshot=" + quote(shot_file.string()));
  CHECK(shot.exit_code == 0);
  CHECK(console_lines(shot, page).empty());
  REQUIRE(fs::exists(shot_file));
  check_not_blank(skelarm::render::read_png(shot_file));

  const fs::path probed = dir / "probed.html";
  write_text(probed, with_probe(skelarm::report::batch_index_html(rows), kSortProbe));
  const Browser b = run_chromium(probed, "--dump-dom");
  check_loaded_cleanly(b, probed);
  const auto probe = body_attribute(b.dom, "data-probe");
  REQUIRE(probe);
  const Json r = Json::parse(*probe);
  using L = std::vector<std::string>;
  CHECK(r["errorUp"].get<L>() == L{"reach_ct", "reach_mpc", "reach_ff", "reach_pd"});
  CHECK(r["errorDown"].get<L>() == L{"reach_pd", "reach_ff", "reach_mpc", "reach_ct"});
  // Settle time: PD has none and stays last both ways; the FF/MPC tie keeps its order.
  CHECK(r["settleUp"].get<L>() == L{"reach_ff", "reach_mpc", "reach_ct", "reach_pd"});
  CHECK(r["settleDown"].get<L>() == L{"reach_ct", "reach_ff", "reach_mpc", "reach_pd"});
  CHECK(r["ariaSort"] == "descending");
}

namespace {

// The page's widths at load: its scroll width against the window's.
const std::string kWidthProbe = R"js(<script>
window.addEventListener('load', function () {
  document.body.dataset.probe = JSON.stringify({
    scrollWidth: document.documentElement.scrollWidth, innerWidth: window.innerWidth});
});
</script>
)js";

/// A batch of three scenarios x four controllers with long names, thumbnails and failed
/// thresholds: the widest index a batch writes.
std::vector<skelarm::report::BatchRow> wide_batch() {
  std::vector<skelarm::report::BatchRow> rows;
  for (const char* scenario : {"reach_with_a_rather_long_descriptive_scenario_name",
                               "joint_reach_4dof_under_gravity", "ellipse_resolved_rate"})
    for (skelarm::report::BatchRow row : skelarm::test::html::controllers()) {
      row.scenario = scenario;
      row.name = std::string(scenario) + "-" + row.controller + "_tuned_gains_v2";
      row.controller += "_with_feedforward";
      row.thumbnail_png =
          skelarm::test::html::solid_png(160, 120, skelarm::test::html::kPathColour);
      row.compare = std::string(scenario) + "/compare.html";
      row.metrics["thresholds"][0]["passed"] = false;
      row.metrics["thresholds"][0]["message"] =
          "endpoint.final_error = 0.0310000000001 > 0.0001 (scenario threshold)";
      rows.push_back(std::move(row));
    }
  return rows;
}

}  // namespace

TEST_CASE("the batch index fits a 1280 px window without horizontal scrolling",
          "[html][chromium][batch]") {
  if (!have_chromium()) return;
  const fs::path dir = skelarm::test::html::scratch_folder("chromium_batch_width");
  const std::string html = skelarm::report::batch_index_html(wide_batch());
  const fs::path page = dir / "index.html";
  write_text(page, with_probe(html, kWidthProbe));
  const Browser b = run_chromium(page, "--dump-dom");
  check_loaded_cleanly(b, page);
  const auto probe = body_attribute(b.dom, "data-probe");
  REQUIRE(probe);
  const Json r = Json::parse(*probe);
  CHECK(r["innerWidth"] == 1280);
  CHECK(r["scrollWidth"].get<int>() <= 1280);

  // The probe sees an overflow: the same page with one element wider than the window.
  const fs::path wide = dir / "wide.html";
  write_text(wide, with_probe(html, "<div style=\"width:2000px\">x</div>" + kWidthProbe));
  const Browser w = run_chromium(wide, "--dump-dom");
  const auto wide_probe = body_attribute(w.dom, "data-probe");
  REQUIRE(wide_probe);
  CHECK(Json::parse(*wide_probe)["scrollWidth"].get<int>() > 1280);
}
