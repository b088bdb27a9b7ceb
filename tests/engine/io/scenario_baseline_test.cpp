// [report.baseline]: the file (relative to the scenario, stored absolute), max_regression and
// per_metric as "N%" strings, strict keys with located errors, and the save round trip.
#include <catch2/catch.hpp>
#include <filesystem>

#include "engine/io/scenario_file.hpp"
#include "scenario_test_support.hpp"

namespace fs = std::filesystem;
using Catch::Contains;
using skelarm::test::kMinimal;
using skelarm::test::scenario_error;

TEST_CASE("parse_percent: a number >= 0 followed by %", "[io][baseline]") {
  CHECK(skelarm::parse_percent("10%") == 10.0);
  CHECK(skelarm::parse_percent(" 2.5 % ") == 2.5);
  CHECK(skelarm::parse_percent("+5%") == 5.0);
  CHECK(skelarm::parse_percent("0%") == 0.0);
  CHECK_FALSE(skelarm::parse_percent("10"));
  CHECK_FALSE(skelarm::parse_percent("%"));
  CHECK_FALSE(skelarm::parse_percent("-1%"));
  CHECK_FALSE(skelarm::parse_percent("ten%"));
  CHECK_FALSE(skelarm::parse_percent("inf%"));
}

TEST_CASE("report.baseline is read, resolved against the scenario folder and saved",
          "[io][baseline]") {
  const std::string text = kMinimal + R"(
[report.baseline]
file = "old/metrics.json"
max_regression = "10%"
per_metric = { "endpoint_error.max_norm" = "5%", torque.rms = "20%" }
)";
  const skelarm::Scenario s =
      skelarm::io::parse_scenario(text, "gated.toml", fs::path("/data/scenarios"));
  REQUIRE(s.report.baseline);
  const skelarm::BaselineSpec& b = *s.report.baseline;
  CHECK(b.file == "/data/scenarios/old/metrics.json");
  CHECK(b.max_regression == 10.0);
  REQUIRE(b.per_metric.size() == 2);
  CHECK(b.per_metric[0] == std::pair<std::string, double>{"endpoint_error.max_norm", 5.0});
  CHECK(b.per_metric[1] == std::pair<std::string, double>{"torque.rms", 20.0});
  CHECK(b.where.line == 20);
  REQUIRE(b.per_metric_where.size() == 2);
  CHECK(b.per_metric_where[0].line == 22);

  const std::string saved = skelarm::io::save_scenario(s);
  CHECK_THAT(saved, Contains("[report.baseline]\nfile = \"/data/scenarios/old/metrics.json\""));
  const skelarm::Scenario again = skelarm::io::parse_scenario(saved, "gated.toml");
  CHECK(again == s);
  // Without the table nothing is written (existing scenarios save byte-identically).
  CHECK_THAT(skelarm::io::save_scenario(skelarm::io::parse_scenario(kMinimal, "m.toml")),
             !Contains("baseline"));
}

TEST_CASE("report.baseline: strict keys and located errors", "[io][baseline]") {
  CHECK_THAT(scenario_error(kMinimal + "\n[report.baseline]\nmax_regression = \"5%\"\n"),
             Contains("bad.toml:19:") && Contains("file"));
  CHECK_THAT(scenario_error(kMinimal + "\n[report.baseline]\nfile = \"\"\n"),
             Contains("bad.toml:20:") && Contains("report.baseline.file: expected a non-empty"));
  CHECK_THAT(
      scenario_error(kMinimal + "\n[report.baseline]\nfile = \"a.json\"\nmax_regression = 5\n"),
      Contains("bad.toml:21:") && Contains("report.baseline.max_regression: expected a "
                                           "percentage"));
  CHECK_THAT(
      scenario_error(kMinimal +
                     "\n[report.baseline]\nfile = \"a.json\"\nper_metric = { x = \"-1%\" }\n"),
      Contains("bad.toml:21:") && Contains("report.baseline.per_metric.x"));
  CHECK_THAT(scenario_error(kMinimal + "\n[report.baseline]\nfile = \"a.json\"\nmargin = \"5%\"\n"),
             Contains("bad.toml:21:") && Contains("margin"));
}
