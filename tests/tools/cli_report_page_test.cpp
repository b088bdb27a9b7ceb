// The default run's report.html through the built binary: self-contained with the SVG figures
// inlined, and within the size budget.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "cli_run.hpp"
#include "test_support.hpp"

using namespace skelarm;
namespace fs = std::filesystem;

namespace {

// Issue 14: "report.html of the default run ≤ 1.5 MB" (measured 1 216 202 bytes).
constexpr std::uintmax_t kDefaultReportBudget = 1'500'000;

std::size_t occurrences(const std::string& text, const std::string& needle) {
  std::size_t n = 0;
  for (auto p = text.find(needle); p != std::string::npos; p = text.find(needle, p + 1))
    ++n;
  return n;
}

}  // namespace

TEST_CASE("the default run's report.html inlines its SVG figures and stays within 1.5 MB",
          "[cli][report][svg]") {
  const fs::path dir = test::fresh_dir("report_page_default");
  // No arguments: the built-in default scenario into out/reach/.
  const auto r = test::run_skelarm({}, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const fs::path run = dir / "out/reach";
  const std::string html = test::read_text(run / "report.html");
  INFO("report.html " << html.size() << " bytes");
  CHECK(fs::file_size(run / "report.html") <= kDefaultReportBudget);
  // path.svg and the five plots, each beside its PNG, each inlined instead of the PNG.
  for (const char* svg : {"path.svg", "plots/joint_error.svg", "plots/endpoint_error.svg",
                          "plots/torque.svg", "plots/joint_angle.svg", "plots/path_error.svg"}) {
    INFO(svg);
    CHECK(fs::is_regular_file(run / svg));
    CHECK(html.find(std::string(svg) + ": ") != std::string::npos);
  }
  CHECK(occurrences(html, "<svg ") == 6);
  CHECK(html.find("Images left out") == std::string::npos);
}
