// Tests of report/html.cpp: what report.html contains for hand-written metrics documents and
// fixture run folders (self-containment, escaping, frame selection, sections, sizes).

#include "report/html.hpp"

#include <catch2/catch.hpp>
#include <regex>
#include <set>
#include <string>

#include "html_fixture.hpp"

namespace fs = std::filesystem;
using skelarm::report::pick_frames;
using skelarm::report::report_html;
using skelarm::report::ReportPage;
using skelarm::report::ReportStats;
using skelarm::test::html::count;
using skelarm::test::html::Json;
using skelarm::test::html::make_run_folder;
using skelarm::test::html::sample_metrics;
using skelarm::test::html::scratch_folder;
using skelarm::test::html::solid_png;
using skelarm::test::html::write_bytes;

namespace {

// Text put into every input string of a page: it would open a script and break out of a quoted
// attribute if it were not escaped.
const std::string kHostile = "<script>alert(1)</script>\"' onerror=\"x\"&";
const std::string kHostileEscaped =
    "&lt;script&gt;alert(1)&lt;/script&gt;&quot;&#39; onerror=&quot;x&quot;&amp;";

// Bytes a data: URI takes for a file of n bytes: the prefix and 4 characters per 3 bytes.
std::size_t data_uri_size(std::uintmax_t n) {
  return std::string("data:image/png;base64,").size() + (n + 2) / 3 * 4;
}

// The JSON inside <script type="application/json" id="frame-data">.
Json frame_data(const std::string& html) {
  const std::string open = "<script type=\"application/json\" id=\"frame-data\">";
  const auto a = html.find(open);
  REQUIRE(a != std::string::npos);
  const auto b = html.find("</script>", a);
  return Json::parse(html.substr(a + open.size(), b - a - open.size()));
}

ReportPage page_for(const fs::path& dir, Json metrics = sample_metrics()) {
  ReportPage page;
  page.metrics = std::move(metrics);
  page.run_dir = dir;
  page.scenario_toml = "[task]\ntype = \"reaching\"\n";
  return page;
}

}  // namespace

TEST_CASE("report.html embeds every image as a data: URI and refers to nothing outside",
          "[html][report]") {
  const fs::path dir = make_run_folder("embed", 10);
  ReportStats stats;
  const std::string html = report_html(page_for(dir), &stats);

  // 1 path + 2 plots + 10 frames, each exactly once, each a data: URI.
  CHECK(count(html, "<img ") == 13);
  CHECK(count(html, "<img src=\"data:image/png;base64,") == 13);
  CHECK(count(html, "src=") == 13);
  CHECK(html.find("http://") == std::string::npos);
  CHECK(html.find("https://") == std::string::npos);
  CHECK(html.find("src=\"/") == std::string::npos);
  CHECK(html.find("href=") == std::string::npos);  // the report has no links at all
  CHECK(html.find("url(") == std::string::npos);   // nor CSS fetches
  CHECK(html.find("<link") == std::string::npos);
  // The CSP forbids every fetch but data: images, in case something slips through.
  CHECK(html.find("default-src 'none'; img-src data:;") != std::string::npos);

  // Sizes add up to the files' base64 lengths.
  const auto fsize = [&](const fs::path& p) { return data_uri_size(fs::file_size(dir / p)); };
  CHECK(stats.path_bytes == fsize("path.png"));
  CHECK(stats.plot_bytes == fsize("plots/joint_error.png") + fsize("plots/torque.png"));
  std::size_t frames = 0;
  for (const auto& e : fs::directory_iterator(dir / "frames"))
    frames += fsize(e.path());
  CHECK(stats.frame_bytes == frames);
  CHECK(stats.total_bytes == html.size());
  CHECK(stats.frames_found == 10);
  CHECK(stats.frames_shown == 10);
  CHECK(stats.skipped.empty());

  // Known plots come in pipeline order with their captions; the image sizes are declared.
  const auto joint = html.find("plots/joint_error.png: Joint tracking error");
  const auto torque = html.find("plots/torque.png: Joint torques");
  CHECK(joint != std::string::npos);
  CHECK(torque != std::string::npos);
  CHECK(joint < torque);
  CHECK(html.find("width=\"128\" height=\"96\" alt=\"endpoint path\"") != std::string::npos);

  // Only the first frame is visible before the script runs.
  CHECK(count(html, "class=\"frame\"") == 10);
  CHECK(count(html, "class=\"frame\" hidden") == 9);
}

TEST_CASE("report.html escapes every string that comes from its input", "[html][report]") {
  const fs::path dir = make_run_folder("escape", 3);
  // A file name cannot hold "/", so the plot's name is a slash-free attack.
  const std::string hostile_file = "<img src=x onerror=alert(1)>\"'&.png";
  write_bytes(dir / "plots" / hostile_file, solid_png(8, 8, skelarm::test::html::kPlotColour));
  Json m = sample_metrics();
  m["context"]["scenario"] = kHostile;
  m["context"]["renderer"] = kHostile;
  m["context"]["git_revision"] = kHostile;
  m["context"]["wall_time_s"][kHostile] = 0.5;
  m["run"]["controller"] = kHostile;
  m["run"]["task"] = kHostile;
  m["run"]["diverged"] = true;
  m["run"]["reason"] = kHostile;
  m["joint_error"]["per_joint"]["columns"] = {kHostile, "j2"};
  m["endpoint_error"]["per_axis"]["columns"] = {kHostile, "y"};
  m["thresholds"][0]["metric"] = kHostile;
  m["thresholds"][0]["message"] = kHostile;
  m["thresholds"][0]["source"] = kHostile;
  m["endpoint"]["settle_time"] = nullptr;
  m["unavailable"]["endpoint.settle_time"] = kHostile;  // shown as a title attribute and a list
  m["unavailable"][kHostile] = kHostile;
  m["mpc"] = skelarm::test::html::sample_mpc_metrics()["mpc"];
  m["mpc"]["status_counts"][kHostile] = 1;
  ReportPage page = page_for(dir, m);
  page.scenario_toml = "name = \"" + kHostile + "\"\n";
  const std::string html = report_html(page);

  CHECK(html.find(kHostile) == std::string::npos);
  CHECK(html.find("<script>alert") == std::string::npos);
  CHECK(html.find("onerror=\"") == std::string::npos);
  // The page's own two scripts (frame data, code) and nothing else.
  CHECK(count(html, "<script") == 2);
  CHECK(count(html, "</script>") == 2);
  // Each input appears escaped: scenario (title, heading, summary, note), renderer, git revision,
  // stage, controller, task, reason, columns, threshold texts, reasons, status code, file name,
  // TOML.
  CHECK(count(html, kHostileEscaped) >= 20);
  CHECK(html.find("<pre id=\"scenario-toml\"><code>name = &quot;" + kHostileEscaped) !=
        std::string::npos);
  CHECK(html.find("<title>skelarm report — " + kHostileEscaped + "</title>") != std::string::npos);
  CHECK(html.find("title=\"" + kHostileEscaped + "\">n/a<") != std::string::npos);
  // The plot file name as alt text and caption.
  const std::string file_escaped = "plots/&lt;img src=x onerror=alert(1)&gt;&quot;&#39;&amp;.png";
  CHECK(html.find("alt=\"" + file_escaped + "\">") != std::string::npos);
  CHECK(html.find("<figcaption>" + file_escaped + ": Plot ") != std::string::npos);
  CHECK(html.find("<img src=x") == std::string::npos);
  CHECK(count(html, "<img ") == 1 + 3 + 3);  // path, 3 plots, 3 frames
}

TEST_CASE("pick_frames spaces frames evenly and keeps the first and last", "[html][frames]") {
  CHECK(pick_frames(0, 120).empty());
  CHECK(pick_frames(10, 0).empty());
  CHECK(pick_frames(10, -3).empty());
  CHECK(pick_frames(5, 1) == std::vector<std::size_t>{0});
  CHECK(pick_frames(5, 2) == std::vector<std::size_t>{0, 4});
  CHECK(pick_frames(4, 3) == std::vector<std::size_t>{0, 2, 3});  // 1.5 rounds half up

  // All of a 61-frame run fit.
  const auto all = pick_frames(61, 120);
  REQUIRE(all.size() == 61);
  for (std::size_t i = 0; i < all.size(); ++i)
    CHECK(all[i] == i);

  // 120 of 1001: spacing 1000/119 = 8.40, so every gap is 8 or 9.
  for (const auto& [total, shown] :
       {std::pair<std::size_t, int>{1001, 120}, {250, 20}, {121, 120}}) {
    const auto p = pick_frames(total, shown);
    INFO(shown << " of " << total);
    REQUIRE(p.size() == static_cast<std::size_t>(shown));
    CHECK(p.front() == 0);
    CHECK(p.back() == total - 1);
    const double spacing = static_cast<double>(total - 1) / (shown - 1);
    for (std::size_t i = 1; i < p.size(); ++i) {
      CHECK(p[i] > p[i - 1]);
      CHECK(static_cast<double>(p[i] - p[i - 1]) >= std::floor(spacing));
      CHECK(static_cast<double>(p[i] - p[i - 1]) <= std::ceil(spacing));
    }
  }
}

TEST_CASE("report.html embeds at most max_frames frames and says how many of how many",
          "[html][frames]") {
  const fs::path dir = make_run_folder("cap", 250, 8, 6);
  ReportPage page = page_for(dir);
  page.max_frames = 20;
  ReportStats stats;
  const std::string html = report_html(page, &stats);
  CHECK(stats.frames_found == 250);
  CHECK(stats.frames_shown == 20);
  CHECK(count(html, "class=\"frame\"") == 20);
  CHECK(html.find("Showing 20 of 250 frames (evenly spaced; at most 20 are embedded)") !=
        std::string::npos);

  // Frame numbers are 1-based file order; times spread over run.final_time = 2 s when the
  // caller gives none.
  const Json data = frame_data(html);
  const auto picked = pick_frames(250, 20);
  REQUIRE(data["frames"].size() == 20);
  REQUIRE(data["times"].size() == 20);
  CHECK(data["total"] == 250);
  for (std::size_t i = 0; i < 20; ++i) {
    CHECK(data["frames"][i] == picked[i] + 1);
    CHECK_THAT(data["times"][i].get<double>(),
               Catch::Matchers::WithinAbs(2.0 * static_cast<double>(picked[i]) / 249, 1e-15));
  }
  CHECK(html.find("frame times are approximate") != std::string::npos);

  // Given times are used as they are.
  page.frame_times.resize(250);
  for (std::size_t k = 0; k < 250; ++k)
    page.frame_times[k] = 0.5 + static_cast<double>(k) / 30;
  const std::string exact = report_html(page);
  const Json exact_data = frame_data(exact);
  for (std::size_t i = 0; i < 20; ++i)
    CHECK(exact_data["times"][i].get<double>() == page.frame_times[picked[i]]);
  CHECK(exact.find("approximate") == std::string::npos);

  // max_frames 0: no animation at all.
  page.max_frames = 0;
  const std::string none = report_html(page, &stats);
  CHECK(stats.frames_shown == 0);
  CHECK(none.find("class=\"frame\"") == std::string::npos);
  CHECK(none.find("id=\"frame-data\"") == std::string::npos);
}

TEST_CASE("list_frames orders frames by number and ignores other files", "[html][frames]") {
  const fs::path dir = scratch_folder("list");
  for (const char* name : {"frame_00010.png", "frame_00002.png", "frame_100000.png",
                           "frame_00001.png.tmp", "frame_x.png", "notes.txt", "frame_.png"})
    write_bytes(dir / "frames" / name, {1});
  std::vector<std::string> names;
  for (const auto& p : skelarm::report::list_frames(dir))
    names.push_back(p.filename().string());
  CHECK(names ==
        std::vector<std::string>{"frame_00002.png", "frame_00010.png", "frame_100000.png"});
  CHECK(skelarm::report::list_frames(dir / "absent").empty());
}

TEST_CASE("a run folder without images gives a page that says so", "[html][report]") {
  const fs::path dir = scratch_folder("bare");
  ReportStats stats;
  const std::string html = report_html(page_for(dir), &stats);
  CHECK(html.find("<img") == std::string::npos);
  CHECK(html.find("id=\"no-frames\"") != std::string::npos);
  CHECK(html.find("id=\"no-figures\"") != std::string::npos);
  CHECK(html.find("--no-render") != std::string::npos);
  CHECK(html.find("id=\"frame-data\"") == std::string::npos);
  CHECK(count(html, "<script") == 1);  // just the self-check
  CHECK(stats.skipped == std::vector<std::string>{"path.png: missing"});

  // A file that is not a PNG is left out by name.
  write_bytes(dir / "path.png", {'G', 'I', 'F', '8', '9', 'a'});
  write_bytes(dir / "plots" / "torque.png", std::vector<std::uint8_t>(40, 0));
  const std::string bad = report_html(page_for(dir), &stats);
  CHECK(bad.find("<img") == std::string::npos);
  CHECK(stats.skipped ==
        std::vector<std::string>{"path.png: not a PNG file", "plots/torque.png: not a PNG file"});
  CHECK(bad.find("<li>plots/torque.png: not a PNG file</li>") != std::string::npos);
}

TEST_CASE("the summary shows the verdict, thresholds and headline figures", "[html][report]") {
  const fs::path dir = scratch_folder("summary");
  const std::string ok = report_html(page_for(dir));
  CHECK(ok.find("<span id=\"overall\" class=\"badge big pass\">PASS</span>") != std::string::npos);
  CHECK(ok.find("id=\"diverged\"") == std::string::npos);
  CHECK(count(ok, "<tr class=\"pass\">") == 2);
  CHECK(ok.find("endpoint.final_error = 1.85e-05 &lt;= 0.0001") != std::string::npos);
  CHECK(ok.find("<td class=\"num\" title=\"0.0001\">&lt;= 1e-4</td>") != std::string::npos);
  // Headline: readable value with unit, exact value as the title.
  for (const auto& [metric, shown] : std::vector<std::pair<std::string, std::string>>{
           {"endpoint.final_error", "title=\"1.85e-05\">1.85e-5 m<"},
           {"endpoint_error.rms_norm", "title=\"4.2e-05\">4.2e-5 m<"},
           {"joint_error.rms_norm", "title=\"7.3e-05\">7.3e-5 rad<"},
           {"endpoint.reached", "title=\"true\">yes<"},
           {"endpoint.settle_time", "title=\"1.58\">1.58 s<"},
           {"torque.peak_abs", "title=\"0.093\">0.093 N·m<"}}) {
    INFO(metric);
    const auto at = ok.find("data-metric=\"" + metric + "\"");
    REQUIRE(at != std::string::npos);
    CHECK(ok.substr(at, 300).find(shown) != std::string::npos);
  }

  // A failed, diverged run.
  Json m = sample_metrics();
  m["passed"] = false;
  m["run"]["status"] = "diverged";
  m["run"]["diverged"] = true;
  m["run"]["diverged_at"] = 0.734;
  m["run"]["reason"] = "state is not finite";
  m["thresholds"][0]["passed"] = false;
  m["thresholds"][0]["value"] = nullptr;
  m["thresholds"][0]["message"] = "endpoint.final_error is not available";
  m["endpoint"]["final_error"] = nullptr;
  m["unavailable"]["endpoint.final_error"] = "the run diverged";
  const std::string bad = report_html(page_for(dir, m));
  // Diverged, whatever the thresholds say: the badge names it, as the batch index does.
  CHECK(bad.find("<span id=\"overall\" class=\"badge big fail\">DIVERGED</span>") !=
        std::string::npos);
  Json pinned = m;  // ended pinned at a stop: the badge names that too
  pinned["run"]["status"] = "pinned";
  pinned["run"]["diverged"] = false;
  CHECK(report_html(page_for(dir, pinned))
            .find("<span id=\"overall\" class=\"badge big fail\">PINNED</span>") !=
        std::string::npos);
  Json failed = m;  // the same failed threshold without the divergence: FAIL
  failed["run"]["status"] = "ok";
  failed["run"]["diverged"] = false;
  CHECK(report_html(page_for(dir, failed))
            .find("<span id=\"overall\" class=\"badge big fail\">FAIL</span>") !=
        std::string::npos);
  CHECK(bad.find("The simulation diverged at t = 0.734 s: state is not finite.") !=
        std::string::npos);
  CHECK(count(bad, "<tr class=\"fail\">") == 1);
  CHECK(bad.find("endpoint.final_error is not available") != std::string::npos);
  const auto at = bad.find("data-metric=\"endpoint.final_error\"");
  REQUIRE(at != std::string::npos);
  CHECK(bad.substr(at, 300).find("title=\"the run diverged\">n/a<") != std::string::npos);
  CHECK(bad.find("<li><code>endpoint.final_error</code>: the run diverged</li>") !=
        std::string::npos);
}

TEST_CASE("the tables show per-joint, per-axis, effort, IK and MPC figures", "[html][report]") {
  const fs::path dir = scratch_folder("tables");
  const std::string plain = report_html(page_for(dir));
  CHECK(plain.find("id=\"no-mpc\"") != std::string::npos);
  CHECK(plain.find("id=\"mpc-status\"") == std::string::npos);
  // Per joint row j2: error RMS, max, torque peak, RMS, bound (unbounded → n/a), contacts.
  CHECK(plain.find("<tr><th scope=\"row\">j2</th><td class=\"num\" title=\"5.2e-05\">5.2e-5 rad"
                   "</td><td class=\"num\" title=\"0.000101\">1.01e-4 rad</td>"
                   "<td class=\"num\" title=\"0.093\">0.093 N·m</td>"
                   "<td class=\"num\" title=\"0.028\">0.028 N·m</td><td class=\"na\">n/a</td>"
                   "<td class=\"num\" title=\"0\">0</td></tr>") != std::string::npos);
  CHECK(plain.find("<tr><th scope=\"row\">x</th><td class=\"num\" title=\"3e-05\">3e-5 m</td>"
                   "<td class=\"num\" title=\"5.5e-05\">5.5e-5 m</td></tr>") != std::string::npos);
  CHECK(plain.find("title=\"[0.55,1.21]\">(0.55, 1.21) m<") != std::string::npos);
  CHECK(plain.find("title=\"3.1e-13\">3.1e-13 m<") != std::string::npos);  // IK residual
  CHECK(plain.find("title=\"0.0034\">0.0034 N²·m²·s<") != std::string::npos);

  const std::string mpc = report_html(page_for(dir, skelarm::test::html::sample_mpc_metrics()));
  CHECK(mpc.find("id=\"no-mpc\"") == std::string::npos);
  CHECK(mpc.find("title=\"0.0021\">0.0021 s<") != std::string::npos);
  CHECK(mpc.find("<tr><td><code>4</code> xtol reached</td><td class=\"num\">97</td></tr>") !=
        std::string::npos);
  CHECK(mpc.find("<tr><td><code>-4</code> roundoff limited</td><td class=\"num\">3</td></tr>") !=
        std::string::npos);
  CHECK(mpc.find("title=\"the MPC had no constraints\">n/a<") != std::string::npos);
}

TEST_CASE("the scenario text and the provenance are shown", "[html][report]") {
  const fs::path dir = scratch_folder("provenance");
  ReportPage page = page_for(dir);
  page.scenario_toml = "[controller]\ntype = \"pd\" # a & b\n";
  const std::string html = report_html(page);
  CHECK(html.find("<pre id=\"scenario-toml\"><code>[controller]\ntype = &quot;pd&quot; # a &amp; "
                  "b\n</code></pre>") != std::string::npos);
  CHECK(html.find("llvmpipe (LLVM 15.0.6, 256 bits)") != std::string::npos);
  CHECK(html.find("3f0a1c9e0b7d4e2a5c6b8d9e0f1a2b3c4d5e6f708192a3b4c5d6e7f8091a2b3c") !=
        std::string::npos);
  CHECK(html.find("<tr><td>render</td><td class=\"num\" title=\"0.84\">0.84 s</td></tr>") !=
        std::string::npos);
  // 0.0012 + 0.031 + 0.84 + 0.05 = 0.9222 s.
  CHECK(html.find("<th scope=\"row\">total</th><td class=\"num\">0.922 s</td>") !=
        std::string::npos);
  CHECK(html.find("<footer>Written by skelarm 0.1.0 (skelarm run) at 2024-06-01T12:00:00Z.") !=
        std::string::npos);

  page.scenario_toml.clear();
  CHECK(report_html(page).find("The resolved scenario was not provided.") != std::string::npos);
}

TEST_CASE("report_html rejects a document that is not a metrics.json", "[html][report]") {
  ReportPage page;
  page.metrics = Json::array();
  CHECK_THROWS_WITH(report_html(page),
                    "report_html: expected a metrics document with schema_version 1, got a JSON "
                    "array");
  page.metrics = {{"schema_version", 2}};
  CHECK_THROWS_WITH(report_html(page),
                    "report_html: expected a metrics document with schema_version 1, got "
                    "schema_version 2");
  page.metrics = {{"passed", true}};
  CHECK_THROWS_WITH(report_html(page),
                    "report_html: expected a metrics document with schema_version 1, got no "
                    "schema_version");
}

TEST_CASE("the page's own text and code are small next to its images", "[html][size]") {
  // A default-like run folder: 61 frames and 4 plots; the images are stored PNGs, so the
  // numbers here are about the page, not about PNG compression.
  const fs::path dir = make_run_folder("size", 61, 64, 48);
  write_bytes(dir / "plots" / "endpoint_error.png",
              solid_png(128, 48, skelarm::test::html::kPlotColour));
  write_bytes(dir / "plots" / "mpc_solve_time.png",
              solid_png(128, 48, skelarm::test::html::kPlotColour));
  ReportStats stats;
  const std::string html =
      report_html(page_for(dir, skelarm::test::html::sample_mpc_metrics()), &stats);
  const std::size_t images =
      stats.frame_bytes + stats.plot_bytes + stats.path_bytes + stats.svg_bytes;
  const std::size_t text = stats.total_bytes - images;
  // Measured ≈ 33 kB (style sheet, scripts, tables, 65 img tags); 48 kB leaves room for more
  // rows without letting the page grow per frame unnoticed.
  constexpr std::size_t kTextBudget = 48 * 1024;
  INFO("page text " << text << " B, images " << images << " B");
  CHECK(text < kTextBudget);
  CHECK(stats.frames_shown == 61);
}

TEST_CASE("the sign convention is stated once, and the reference note captions the joint error",
          "[html][report]") {
  const fs::path dir = make_run_folder("reference_note", 2);
  ReportPage page = page_for(dir);
  const std::string plain = report_html(page);
  CHECK(count(plain, "reference minus actual") == 1);
  CHECK(plain.find("id=\"reference-note\"") == std::string::npos);
  CHECK(plain.find("p − p_r") == std::string::npos);  // the old sign

  page.reference_note = "The reference is interpolated linearly between samples.";
  const std::string noted = report_html(page);
  CHECK(count(noted, "id=\"reference-note\"") == 1);
  // In the note above the figures and in the joint-error plot's caption, nowhere else.
  CHECK(count(noted, "The reference is interpolated linearly between samples.") == 2);
  const std::size_t caption = noted.find("plots/joint_error.png: Joint tracking error");
  REQUIRE(caption != std::string::npos);
  CHECK(noted.find("interpolated linearly", caption) < noted.find("</figcaption>", caption));
}
