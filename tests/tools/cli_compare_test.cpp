// `skelarm compare` and the comparisons of `batch --controller`, by spawning the binary on real
// runs of reach.toml with three controllers: the files written, compare.json's values against
// each run's metrics.json, the best marks, --json, labels, and the refusals (exit 2, nothing
// written) of runs of different tasks and of an --out among the runs.

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "cli_run.hpp"

namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;
using skelarm::test::fresh_dir;
using skelarm::test::read_text;
using skelarm::test::run_skelarm;
using skelarm::test::scenario_path;

namespace {

Json read_json(const fs::path& p) {
  return Json::parse(read_text(p));
}

const Json* find(const Json& doc, const std::string& dotted) {
  const Json* v = &doc;
  std::size_t start = 0;
  while (v->is_object()) {
    const std::size_t dot = dotted.find('.', start);
    const std::string key = dotted.substr(start, dot - start);
    if (!v->contains(key)) return nullptr;
    v = &(*v)[key];
    if (dot == std::string::npos) return v;
    start = dot + 1;
  }
  return nullptr;
}

/// Three runs of reach.toml in one folder (made once per test process): ct (computed torque),
/// pd (joint PD) and ff (inverse dynamics + PD), without pictures, plus one of a shorter second
/// link ("short") and one with another target ("far").
const fs::path& runs_dir() {
  static const fs::path dir = [] {
    const fs::path d = fresh_dir("compare_runs");
    std::ofstream(d / "ct.toml") << "[controller]\ntype = \"computed_torque\"\n";
    std::ofstream(d / "pd.toml") << "[controller]\ntype = \"joint_pd\"\nkp = 300\nkd = 40\n";
    std::ofstream(d / "ff.toml") << "[controller]\ntype = \"inverse_dynamics_pd\"\n";
    std::string text = read_text(scenario_path("reach.toml"));
    const std::string second = "length = 0.8\nmass = 0.8";
    std::string shorter = text;
    shorter.replace(shorter.find(second), second.size(), "length = 0.45\nmass = 0.8");
    std::ofstream(d / "short.toml") << shorter;
    std::string far = text;
    const std::string target = "pos = [0.55, 1.21]";
    far.replace(far.find(target), target.size(), "pos = [0.5, 1.2]");
    std::ofstream(d / "far.toml") << far;
    for (const char* c : {"ct", "pd", "ff"}) {
      const auto r = run_skelarm(
          {"run", scenario_path("reach.toml"), "--controller",
           (d / (std::string(c) + ".toml")).string(), "--out", c, "--no-render", "--quiet"},
          d);
      INFO(r.err);
      REQUIRE((r.exit_code == 0 || r.exit_code == 1));  // PD may miss reach.toml's thresholds
    }
    for (const char* s : {"short", "far"}) {
      const auto r = run_skelarm(
          {"run", (d / (std::string(s) + ".toml")).string(), "--out", s, "--no-render", "--quiet"},
          d);
      INFO(r.err);
      REQUIRE((r.exit_code == 0 || r.exit_code == 1));
    }
    return d;
  }();
  return dir;
}

/// The labels holding the best value of `path` among the runs' metrics.json files, lower or
/// higher being better.
std::vector<std::string> best_of(const std::vector<std::string>& runs, const std::string& path,
                                 bool lower) {
  std::vector<std::string> best;
  double top = 0;
  for (const std::string& r : runs) {
    const Json doc = read_json(runs_dir() / r / "metrics.json");
    const Json* v = find(doc, path);
    if (!v || !v->is_number()) continue;
    const double x = v->get<double>();
    if (best.empty() || (lower ? x < top : x > top)) {
      best = {r};
      top = x;
    } else if (x == top) {
      best.push_back(r);
    }
  }
  return best;
}

}  // namespace

TEST_CASE("compare writes compare.html, compare.json and overlay plots of three runs",
          "[cli][compare]") {
  const fs::path d = runs_dir();
  const auto r = run_skelarm({"compare", "ct", "pd", "ff", "--out", "cmp3"}, d);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.out.empty());
  CHECK_THAT(r.err, Catch::Contains("compare: 3 runs ->"));
  for (const char* f : {"compare.html", "compare.json", "plots/endpoint_path_compare.png",
                        "plots/joint_error_compare.png", "plots/torque_compare.png",
                        "plots/endpoint_path_compare.svg", "plots/joint_error_compare.svg",
                        "plots/torque_compare.svg"}) {
    INFO(f);
    CHECK(fs::is_regular_file(d / "cmp3" / f));
  }
  CHECK(read_text(d / "cmp3/plots/torque_compare.png").substr(1, 3) == "PNG");
  // The SVG twin is the same plot as vector text: its legend has every run's label.
  const std::string svg = read_text(d / "cmp3/plots/torque_compare.svg");
  CHECK_THAT(svg, Catch::Contains("<svg") && Catch::Contains(">ct</text>") &&
                      Catch::Contains(">pd</text>") && Catch::Contains(">ff</text>"));

  const Json j = read_json(d / "cmp3/compare.json");
  REQUIRE(j["runs"].size() == 3);
  CHECK(j["runs"][0]["label"] == "ct");  // labels default to the folder names
  CHECK(j["runs"][2]["label"] == "ff");
  // Every value equals the one in its run's metrics.json.
  int compared = 0;
  for (const std::string run : {"ct", "pd", "ff"}) {
    const Json m = read_json(d / run / "metrics.json");
    for (const Json& metric : j["metrics"]) {
      const Json* v = find(m, metric["path"].get<std::string>());
      const Json expected = v && (v->is_number() || v->is_boolean()) ? *v : Json(nullptr);
      INFO(run << " " << metric["path"]);
      CHECK(metric["values"][run] == expected);
      compared += !expected.is_null();
    }
  }
  CHECK(compared > 30);
  // The best marks follow the catalogue's direction, computed here from the metrics.json files.
  const std::vector<std::string> all{"ct", "pd", "ff"};
  for (const char* path : {"endpoint.final_error", "joint_error.rms_norm", "torque.peak_abs"})
    CHECK(j["best"][path].get<std::vector<std::string>>() == best_of(all, path, true));
  CHECK(!j["best"].contains("mpc.solve_time_mean"));

  const std::string html = read_text(d / "cmp3/compare.html");
  const std::string best = j["best"]["endpoint.final_error"][0];
  const auto row = html.find("<tr data-metric=\"endpoint.final_error\">");
  REQUIRE(row != std::string::npos);
  const std::string tr = html.substr(row, html.find("</tr>", row) - row);
  CHECK(tr.find("<td class=\"num best\" data-run=\"" + best + "\"") != std::string::npos);
  CHECK(html.find("<a href=\"../ct/report.html\">ct</a>") != std::string::npos);
  CHECK(html.find("src=\"data:image/png;base64,") != std::string::npos);
  CHECK(html.find("http://") == std::string::npos);
}

TEST_CASE("compare --json prints one line; --labels names the runs", "[cli][compare]") {
  const fs::path d = runs_dir();
  const auto r = run_skelarm({"compare", "ct", "pd", "--labels", "computed,joint-pd", "--out",
                              "cmpj", "--json", "--quiet"},
                             d);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(r.err.empty());
  REQUIRE(std::count(r.out.begin(), r.out.end(), '\n') == 1);
  const Json line = Json::parse(r.out);
  const Json j = read_json(d / "cmpj/compare.json");
  const bool both = read_json(d / "ct/metrics.json")["passed"].get<bool>() &&
                    read_json(d / "pd/metrics.json")["passed"].get<bool>();
  CHECK(line["verdict"] == (both ? "passed" : "failed"));
  CHECK(fs::equivalent(line["out"].get<std::string>(), d / "cmpj"));
  CHECK(fs::equivalent(line["compare_json"].get<std::string>(), d / "cmpj/compare.json"));
  REQUIRE(line["runs"].size() == 2);
  CHECK(line["runs"][0]["label"] == "computed");
  CHECK(line["runs"][1]["label"] == "joint-pd");
  CHECK(line["runs"][1]["dir"] == "pd");
  CHECK(line["runs"][1]["passed"] == read_json(d / "pd/metrics.json")["passed"]);
  CHECK(line["best"] == j["best"]);
  CHECK(j["metrics"][0]["values"].contains("joint-pd"));
}

TEST_CASE("compare refuses bad labels, a single run and folders that are no runs",
          "[cli][compare]") {
  const fs::path d = runs_dir();
  const auto dup = run_skelarm({"compare", "ct", "pd", "ff", "--labels", "a,a,b", "--out", "x"}, d);
  CHECK(dup.exit_code == 2);
  CHECK_THAT(dup.err, Catch::Contains("two runs are labelled \"a\""));
  const auto count = run_skelarm({"compare", "ct", "pd", "ff", "--labels", "a,b", "--out", "x"}, d);
  CHECK(count.exit_code == 2);
  CHECK_THAT(count.err, Catch::Contains("--labels has 2 labels for 3 runs"));
  const auto one = run_skelarm({"compare", "ct", "--out", "x"}, d);
  CHECK(one.exit_code == 2);
  CHECK_THAT(one.err, Catch::Contains("needs two or more run folders, got 1"));
  fs::create_directories(d / "empty");
  const auto none = run_skelarm({"compare", "ct", "empty", "--out", "x"}, d);
  CHECK(none.exit_code == 2);
  CHECK_THAT(none.err, Catch::Contains("empty: not a run folder: it has no run.sklog.npz"));
  CHECK(!fs::exists(d / "x"));
}

TEST_CASE("compare refuses runs of different tasks, naming the difference", "[cli][compare]") {
  const fs::path d = runs_dir();
  const auto arm = run_skelarm({"compare", "ct", "short", "--out", "x"}, d);
  CHECK(arm.exit_code == 2);
  CHECK_THAT(arm.err, Catch::Contains("runs ct and short: link 2 length 0.8 vs 0.45"));
  const auto target = run_skelarm({"compare", "ct", "pd", "far", "--out", "x"}, d);
  CHECK(target.exit_code == 2);
  CHECK_THAT(target.err, Catch::Contains("runs ct and far: reference p_r at t = "));
  CHECK(!fs::exists(d / "x"));
}

TEST_CASE("compare does not write into a run folder or over the runs", "[cli][compare]") {
  const fs::path d = runs_dir();
  const std::string before = read_text(d / "pd/metrics.json");
  for (const std::string out : {"pd", "pd/cmp", "."}) {
    const auto r = run_skelarm({"compare", "ct", "pd", "--out", out}, d);
    INFO(out << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK_THAT(r.err, Catch::Contains("the run folder"));
  }
  const auto other = run_skelarm({"compare", "ct", "pd", "--out", "ff"}, d);
  CHECK(other.exit_code == 2);
  CHECK_THAT(other.err, Catch::Contains("is a run folder (it holds run.sklog.npz)"));
  CHECK(read_text(d / "pd/metrics.json") == before);
  CHECK(!fs::exists(d / "pd/compare.html"));
  CHECK(!fs::exists(d / "pd/cmp"));
  CHECK(fs::exists(d / "ff/run.sklog.npz"));
}

TEST_CASE("batch --controller writes a comparison per scenario and an index that ranks within one",
          "[cli][compare][batch]") {
  const fs::path d = runs_dir();
  const auto r = run_skelarm(
      {"batch", scenario_path("reach.toml"), scenario_path("joint_reach.toml"), "--controller",
       (d / "ct.toml").string(), "--controller", (d / "pd.toml").string(), "--out", "b",
       "--no-frames", "--quiet", "--threshold", "joint_error.max_norm<=1e-12"},
      d);
  INFO(r.err);
  CHECK(r.exit_code == 1);  // the threshold fails every run
  for (const char* s : {"reach", "joint_reach"}) {
    INFO(s);
    const Json j = read_json(d / "b" / s / "compare.json");
    REQUIRE(j["runs"].size() == 2);
    CHECK(j["runs"][0]["label"] == "ct");
    CHECK(j["runs"][1]["label"] == "pd");
    CHECK(fs::is_regular_file(d / "b" / s / "compare.html"));
    CHECK(fs::is_regular_file(d / "b" / s / "plots/torque_compare.png"));
    const std::vector<std::string> runs{std::string(s) + "-ct", std::string(s) + "-pd"};
    const Json ct = read_json(d / "b" / runs[0] / "metrics.json");
    CHECK(j["metrics"][0]["values"]["ct"] == *find(ct, j["metrics"][0]["path"]));
  }
  const std::string index = read_text(d / "b/index.html");
  CHECK(index.find("href=\"reach/compare.html\">compare</a>") != std::string::npos);
  CHECK(index.find("href=\"joint_reach/compare.html\">compare</a>") != std::string::npos);
  CHECK(std::count(index.begin(), index.end(), '\n') > 0);
  // A thumbnail per run, and the failed threshold with its bound in each row.
  const auto occurrences = [&](const std::string& what) {
    std::size_t n = 0;
    for (auto p = index.find(what); p != std::string::npos; p = index.find(what, p + 1))
      ++n;
    return n;
  };
  CHECK(occurrences("<img class=\"thumb\"") == 4);
  CHECK(occurrences("<ul class=\"failed\">") == 4);
  CHECK(occurrences("\">joint_error.max_norm = ") == 4);
  CHECK(occurrences(" &gt; 1e-12</li>") == 4);
  // Within one scenario only: each scenario has its own best joint error.
  const Json summary = read_json(d / "b/summary.json");
  const auto best = summary["best"]["joint_error.rms_norm"].get<std::vector<std::string>>();
  REQUIRE(best.size() == 2);
  CHECK(best[0].rfind("reach-", 0) == 0);
  CHECK(best[1].rfind("joint_reach-", 0) == 0);
}
