// CI gating through the built binary: --baseline / --max-regression and [report.baseline], the
// pinned status, --json on run, report and batch, summary.md and $GITHUB_STEP_SUMMARY, the
// batch's combined junit.xml, and every metrics.json produced for the example scenarios checked
// against report/metrics.schema.json with Debian's python3-jsonschema.
#include <catch2/catch.hpp>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"
#include "support/skip.hpp"

namespace fs = std::filesystem;
namespace test = skelarm::test;
using Catch::Contains;
using json = nlohmann::json;

namespace {

/// A two-link arm whose elbow stop (60°) lies short of its target (100°) under a stiff joint PD:
/// the elbow ends pressed against its stop with a torque ~200× Σ m g l.
constexpr const char* kPinnedScenario = R"([skeleton]
base_length = 0.0
[[skeleton.link]]
length = 1.0
mass = 1.0
inertia = 0.1
com = [0.5, 0.0]
limits = [-180.0, 180.0]
[[skeleton.link]]
length = 0.8
mass = 0.8
inertia = 0.05
com = [0.4, 0.0]
limits = [-90.0, 60.0]
[initial]
q = [30.0, 30.0]
[task]
type = "joint_reaching"
q_target = [100.0, 100.0]
duration = 1.0
schedule = "minimum_jerk"
[simulator]
dt = 0.002
enforce_limits = true
[controller]
type = "joint_pd"
kp = 5000.0
kd = 200.0
)";

/// The one JSON line --json prints (and that it is the whole of stdout).
json json_line(const test::RunResult& r) {
  INFO(r.out << r.err);
  REQUIRE(!r.out.empty());
  REQUIRE(r.out.back() == '\n');
  REQUIRE(r.out.find('\n') == r.out.size() - 1);
  return json::parse(r.out);
}

/// A baseline: `good`'s metrics.json with torque.rms halved (so the new run is 100 % worse).
fs::path worse_baseline(const fs::path& good, const std::string& name) {
  json m = json::parse(test::read_text(good / "metrics.json"));
  m["torque"]["rms"] = m["torque"]["rms"].get<double>() / 2;
  return test::write_scratch_file(name, m.dump());
}

}  // namespace

TEST_CASE("baseline gating: a regression beyond the margin fails with its own JUnit case and row",
          "[cli][baseline]") {
  const fs::path dir = test::fresh_dir("gate_baseline");
  const auto base = test::run_skelarm({"run", "--no-render", "--out", (dir / "a").string()});
  REQUIRE(base.exit_code == 0);

  // The same run against itself: every change is 0 %, passes.
  const auto same = test::run_skelarm({"run", "--no-render", "--out", (dir / "b").string(),
                                       "--baseline", (dir / "a/metrics.json").string(), "--json"});
  CHECK(same.exit_code == 0);
  CHECK(json_line(same)["verdict"] == "passed");
  const json b = json::parse(test::read_text(dir / "b/metrics.json"));
  CHECK(b["baseline"]["passed"] == true);
  CHECK(b["baseline"]["metrics"]["torque.rms"]["change"] == 0.0);
  CHECK(b["baseline"]["metrics"]["torque.rms"]["margin"] == 10.0);  // the default

  // torque.rms 100 % worse: fails unless its margin allows it.
  const fs::path old = worse_baseline(dir / "a", "gate_old.json");
  const auto worse = test::run_skelarm(
      {"run", "--no-render", "--out", (dir / "c").string(), "--baseline", old.string(), "--json"});
  CHECK(worse.exit_code == 1);
  const json line = json_line(worse);
  CHECK(line["verdict"] == "failed");
  REQUIRE(line["failures"].size() == 1);
  CHECK(line["failures"][0]["check"] == "baseline:torque.rms");
  const json c = json::parse(test::read_text(dir / "c/metrics.json"));
  CHECK(c["passed"] == false);
  CHECK(c["baseline"]["metrics"]["torque.rms"]["status"] == "failed");
  CHECK(c["baseline"]["metrics"]["torque.rms"]["change"].get<double>() == Approx(100.0));
  const std::string junit = test::read_text(dir / "c/junit.xml");
  CHECK_THAT(junit, Contains("name=\"baseline:torque.rms\"") && Contains("type=\"baseline\""));
  CHECK_THAT(test::read_text(dir / "c/summary.md"), Contains("| `baseline:torque.rms` |"));
  CHECK_THAT(test::read_text(dir / "c/report.html"), Contains("baseline:torque.rms"));

  const auto allowed =
      test::run_skelarm({"run", "--no-render", "--out", (dir / "d").string(), "--baseline",
                         old.string(), "--max-regression", "torque.rms<=+150%"});
  CHECK(allowed.exit_code == 0);
  const auto all = test::run_skelarm({"run", "--no-render", "--out", (dir / "e").string(),
                                      "--baseline", old.string(), "--max-regression", "200%"});
  CHECK(all.exit_code == 0);
}

TEST_CASE("a bad baseline or margin is exit 2 with the file named, nothing written",
          "[cli][baseline]") {
  const fs::path dir = test::fresh_dir("gate_bad");
  const fs::path bad = test::write_scratch_file("gate_bad.json", "{\"schema_version\": 7}");
  const auto r = test::run_skelarm(
      {"run", "--no-render", "--out", (dir / "x").string(), "--baseline", bad.string()});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains(bad.string() + ": expected a metrics.json"));
  CHECK_FALSE(fs::exists(dir / "x"));
  const auto missing = test::run_skelarm({"run", "--no-render", "--out", (dir / "x").string(),
                                          "--baseline", (dir / "none.json").string()});
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Contains("none.json: cannot read the baseline"));
  const auto spec = test::run_skelarm({"run", "--no-render", "--out", (dir / "x").string(),
                                       "--baseline", bad.string(), "--max-regression", "ten"});
  CHECK(spec.exit_code == 2);
  const auto alone = test::run_skelarm(
      {"run", "--no-render", "--out", (dir / "x").string(), "--max-regression", "5%"});
  CHECK(alone.exit_code == 2);
  CHECK_THAT(alone.err, Contains("--max-regression needs a baseline"));
  CHECK_FALSE(fs::exists(dir / "x"));
}

TEST_CASE("report.baseline in a scenario: a file relative to the scenario, margins, located errors",
          "[cli][baseline]") {
  const fs::path dir = test::fresh_dir("gate_scenario");
  REQUIRE(test::run_skelarm({"run", "--no-render", "--out", (dir / "a").string()}).exit_code == 0);
  fs::copy_file(worse_baseline(dir / "a", "gate_scn_old.json"), dir / "old.json");
  const std::string reach = test::read_text(test::scenario_path("reach.toml"));
  const fs::path scn = dir / "gated.toml";
  std::ofstream(scn) << reach
                     << "\n[report.baseline]\nfile = \"old.json\"\nmax_regression = \"5%\"\n"
                        "per_metric = { \"torque.rms\" = \"150%\" }\n";
  const auto ok = test::run_skelarm(
      {"run", scn.string(), "--no-render", "--out", (dir / "g").string(), "--json"});
  CHECK(ok.exit_code == 0);
  const json g = json::parse(test::read_text(dir / "g/metrics.json"));
  CHECK(g["baseline"]["file"] == fs::absolute(dir / "old.json").lexically_normal().string());
  CHECK(g["baseline"]["metrics"]["torque.rms"]["margin"] == 150.0);
  CHECK(g["baseline"]["metrics"]["endpoint.final_error"]["margin"] == 5.0);
  // The saved scenario keeps the baseline (absolute): a rerun gates the same way.
  CHECK_THAT(test::read_text(dir / "g/scenario.toml"), Contains("[report.baseline]"));
  const auto again = test::run_skelarm(
      {"rerun", (dir / "g/run.sklog.npz").string(), "--no-render", "--out", (dir / "r").string()});
  CHECK(again.exit_code == 0);
  // The command line overrides the margin: 1 % for torque.rms fails.
  const auto strict =
      test::run_skelarm({"run", scn.string(), "--no-render", "--out", (dir / "s").string(),
                         "--max-regression", "torque.rms<=1%"});
  CHECK(strict.exit_code == 1);

  const fs::path typo = dir / "typo.toml";
  std::ofstream(typo) << reach
                      << "\n[report.baseline]\nfile = \"old.json\"\nmax_regresion = \"5%\"\n";
  const auto t =
      test::run_skelarm({"run", typo.string(), "--no-render", "--out", (dir / "t").string()});
  CHECK(t.exit_code == 2);
  CHECK_THAT(t.err, Contains("typo.toml:") && Contains("max_regresion"));
  const fs::path pct = dir / "pct.toml";
  std::ofstream(pct) << reach << "\n[report.baseline]\nfile = \"old.json\"\nmax_regression = 5\n";
  const auto p =
      test::run_skelarm({"run", pct.string(), "--no-render", "--out", (dir / "p").string()});
  CHECK(p.exit_code == 2);
  CHECK_THAT(p.err, Contains("report.baseline.max_regression: expected a percentage"));
  const fs::path metric = dir / "metric.toml";
  std::ofstream(metric) << reach
                        << "\n[report.baseline]\nfile = \"old.json\"\nper_metric = { "
                           "\"limits.contacts\" = \"5%\" }\n";
  const auto m =
      test::run_skelarm({"run", metric.string(), "--no-render", "--out", (dir / "m").string()});
  CHECK(m.exit_code == 2);
  CHECK_THAT(m.err, Contains("metric.toml:") && Contains("has no better direction"));
  CHECK_FALSE(fs::exists(dir / "m"));
}

TEST_CASE("a run pinned at its stops under a huge torque is 'pinned': exit 1, named joint",
          "[cli][pinned]") {
  const fs::path dir = test::fresh_dir("gate_pinned");
  const fs::path scn = test::write_scratch_file("pinned.toml", kPinnedScenario);
  const auto r = test::run_skelarm(
      {"run", scn.string(), "--no-render", "--out", (dir / "p").string(), "--json"});
  CHECK(r.exit_code == 1);
  CHECK_THAT(r.err, Contains("PINNED: joint 2 is pinned at its upper limit"));
  const json line = json_line(r);
  CHECK(line["verdict"] == "pinned");
  const json m = json::parse(test::read_text(dir / "p/metrics.json"));
  CHECK(m["run"]["status"] == "pinned");
  CHECK(m["run"]["diverged"] == false);
  CHECK_THAT(m["run"]["reason"].get<std::string>(), Contains("joint 2"));
  CHECK(m["passed"] == false);
  CHECK_THAT(test::read_text(dir / "p/junit.xml"), Contains("type=\"pinned\""));
  // The same arm with a gentle gain sits short of its stop: ok.
  std::string gentle = kPinnedScenario;
  gentle.replace(gentle.find("kp = 5000.0"), 11, "kp = 20.0");
  const fs::path soft = test::write_scratch_file("gentle.toml", gentle);
  CHECK(test::run_skelarm({"run", soft.string(), "--no-render", "--out", (dir / "s").string()})
            .exit_code == 0);
}

TEST_CASE(
    "every example scenario keeps its status; each metrics.json fits the schema; batch "
    "junit.xml, summary.md and --json",
    "[cli][schema][batch]") {
  const fs::path dir = test::fresh_dir("gate_examples");
  std::vector<std::string> args = {"batch",  "--no-render", "--quiet",
                                   "--json", "--out",       (dir / "b").string()};
  for (const auto& e : fs::directory_iterator(fs::path(SKELARM_SOURCE_DIR) / "scenarios"))
    if (e.path().extension() == ".toml") args.push_back(e.path().string());
  const fs::path summary = dir / "step_summary.md";
  std::ofstream(summary) << "earlier step\n";
  const auto r = test::run_skelarm(args, {}, {"GITHUB_STEP_SUMMARY=" + summary.string()});
  REQUIRE(r.exit_code == 0);
  const json line = json_line(r);
  CHECK(line["verdict"] == "passed");
  const std::size_t runs = args.size() - 6;
  REQUIRE(line["runs"].size() == runs);
  for (const json& run : line["runs"]) {
    INFO(run.dump());
    CHECK(run["verdict"] == "passed");  // every example is ok (none pinned) and passes
    CHECK(fs::exists(run["files"]["summary"].get<std::string>()));
  }
  // One combined junit.xml, one suite per run; summary.md with one row per run, appended.
  const std::string junit = test::read_text(dir / "b/junit.xml");
  std::size_t suites = 0;
  for (std::size_t at = 0; (at = junit.find("<testsuite ", at)) != std::string::npos; ++at)
    ++suites;
  CHECK(suites == runs);
  CHECK_THAT(junit, Contains("classname=\"reach\" name=\"run completes\""));
  const std::string md = test::read_text(dir / "b/summary.md");
  CHECK_THAT(md, Contains("| reach | ✅ passed |"));
  const std::string appended = test::read_text(summary);
  CHECK_THAT(appended, Catch::StartsWith("earlier step\n") && Contains(md));

  if (!fs::exists("/usr/bin/python3") ||
      std::system("/usr/bin/python3 -c 'import jsonschema' 2>/dev/null") != 0) {
    SKELARM_SKIP("python3-jsonschema is not installed: metrics.json schema check skipped");
    return;
  }
  // Every metrics.json of the batch, and a hostile one the validator must reject.
  json bad = json::parse(test::read_text(dir / "b/reach/metrics.json"));
  bad["run"]["status"] = "fine";
  std::ofstream(dir / "bad.json") << bad.dump();
  const fs::path script = test::write_scratch_file("validate.py", R"(
import glob, json, sys, jsonschema
v = jsonschema.Draft202012Validator(json.load(open(sys.argv[1])))
jsonschema.Draft202012Validator.check_schema(v.schema)
files = sorted(glob.glob(sys.argv[2] + "/*/metrics.json"))
assert len(files) == int(sys.argv[4]), files
for f in files:
    v.validate(json.load(open(f)))
if v.is_valid(json.load(open(sys.argv[3]))):
    sys.exit("the schema accepted a run.status outside its enum")
)");
  const std::string cmd = "/usr/bin/python3 " + test::shell_quote(script.string()) + " " +
                          test::shell_quote(SKELARM_SOURCE_DIR "/report/metrics.schema.json") +
                          " " + test::shell_quote((dir / "b").string()) + " " +
                          test::shell_quote((dir / "bad.json").string()) + " " +
                          std::to_string(runs);
  CHECK(std::system(cmd.c_str()) == 0);
}

TEST_CASE("report --json: one line, paths of the files written", "[cli][json]") {
  const fs::path dir = test::fresh_dir("gate_json");
  REQUIRE(test::run_skelarm({"run", "--no-render", "--out", (dir / "a").string()}).exit_code == 0);
  const fs::path summary = dir / "gh.md";
  const auto r = test::run_skelarm({"report", (dir / "a/run.sklog.npz").string(), "--json",
                                    "--threshold", "endpoint.final_error<=1e-9"},
                                   {}, {"GITHUB_STEP_SUMMARY=" + summary.string()});
  CHECK(r.exit_code == 1);
  const json line = json_line(r);
  CHECK(line["verdict"] == "failed");
  CHECK(line["run_dir"] == (dir / "a").string());
  CHECK(line["files"]["junit"] == (dir / "a/junit.xml").string());
  CHECK(line["files"]["log"] == (dir / "a/run.sklog.npz").string());
  CHECK(line["metrics"].contains("endpoint.final_error"));
  CHECK(line["failures"][0]["check"] == "endpoint.final_error");
  CHECK(line["failures"][0]["bound"] == "<= 1e-9");
  CHECK_THAT(r.err, Contains("FAILED"));  // the human text stays on stderr
  CHECK_THAT(test::read_text(summary), Contains("❌ failed"));
}
