// skelarm sweep: listing, sharding by option and by scheduler variables, and shard runs that
// equal the unsharded runs.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <set>
#include <sstream>

#include "cli_run.hpp"
#include "engine/io/statelog_file.hpp"
#include "test_support.hpp"

using namespace skelarm;
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

/// reach.toml with a 3 × 2 gain grid, in a fresh folder `name`; returns the scenario's path.
fs::path gain_sweep(const std::string& name) {
  const fs::path dir = test::fresh_dir(name);
  const fs::path file = dir / "gains.toml";
  std::ofstream(file) << test::read_text(test::scenario_path("reach.toml"))
                      << "\n[sweep]\n\"controller.kp\" = [100, 200, 400]\n"
                         "\"controller.kd\" = { from = 20, to = 40, count = 2 }\n";
  return file;
}

std::vector<std::string> listed_names(const std::string& text) {
  std::vector<std::string> names;
  std::istringstream in(text);
  for (std::string line; std::getline(in, line);)
    names.push_back(line.substr(line.find('\t') + 1,
                                line.find('\t', line.find('\t') + 1) - line.find('\t') - 1));
  return names;
}

}  // namespace

TEST_CASE("sweep --list prints every run, --json as a document", "[cli][sweep]") {
  const fs::path s = gain_sweep("sweep_list");
  const auto r = test::run_skelarm({"sweep", s.string(), "--list"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  CHECK(listed_names(r.out) == std::vector<std::string>{"kp-100__kd-20", "kp-100__kd-40",
                                                        "kp-200__kd-20", "kp-200__kd-40",
                                                        "kp-400__kd-20", "kp-400__kd-40"});
  CHECK(r.out.find("0\tkp-100__kd-20\tcontroller.kp=100\tcontroller.kd=20\n") == 0);
  const auto j = test::run_skelarm({"sweep", s.string(), "--list", "--json"});
  REQUIRE(j.exit_code == 0);
  const Json doc = Json::parse(j.out);
  CHECK(doc["runs_total"] == 6);
  CHECK(doc["runs"].size() == 6);
  CHECK(doc["runs"][3]["values"]["controller.kp"] == 200);
  CHECK(doc["axes"][1]["kind"] == "range");
  CHECK(doc["sweep_id"].get<std::string>().size() == 64);
  CHECK_FALSE(fs::exists(s.parent_path() / "out"));  // listing writes nothing
}

TEST_CASE("sweep shards partition the runs by index modulo the count", "[cli][sweep]") {
  const fs::path s = gain_sweep("sweep_shards");
  std::multiset<std::string> seen;
  for (int i = 0; i < 4; ++i) {
    const auto r =
        test::run_skelarm({"sweep", s.string(), "--list", "--shard", std::to_string(i) + "/4"});
    REQUIRE(r.exit_code == 0);
    for (const std::string& n : listed_names(r.out))
      seen.insert(n);
    if (i == 1)
      CHECK(listed_names(r.out) == std::vector<std::string>{"kp-100__kd-40", "kp-400__kd-40"});
  }
  CHECK(seen.size() == 6);
  CHECK(std::set<std::string>(seen.begin(), seen.end()).size() == 6);
  // Slurm numbers array tasks by ID (here --array=10-14:2, task 12 → shard 1 of 3); Kubernetes
  // gives the completion index and the job says how many.
  const auto slurm = test::run_skelarm({"sweep", s.string(), "--list"}, {},
                                       {"SLURM_ARRAY_TASK_ID=12", "SLURM_ARRAY_TASK_COUNT=3",
                                        "SLURM_ARRAY_TASK_MIN=10", "SLURM_ARRAY_TASK_STEP=2"});
  INFO(slurm.err);
  REQUIRE(slurm.exit_code == 0);
  CHECK(listed_names(slurm.out) == std::vector<std::string>{"kp-100__kd-40", "kp-400__kd-20"});
  const auto k8s = test::run_skelarm({"sweep", s.string(), "--list", "--shards", "2"}, {},
                                     {"JOB_COMPLETION_INDEX=1"});
  REQUIRE(k8s.exit_code == 0);
  CHECK(listed_names(k8s.out).size() == 3);
}

TEST_CASE("sweep refuses bad shards and bad sweeps with exit 2", "[cli][sweep]") {
  const fs::path s = gain_sweep("sweep_bad");
  for (const std::string& shard : {"4/4", "1/0", "x/2", "1"}) {
    const auto r = test::run_skelarm({"sweep", s.string(), "--list", "--shard", shard});
    INFO(shard << ": " << r.err);
    CHECK(r.exit_code == 2);
    CHECK(r.err.find("--shard") != std::string::npos);
  }
  const auto env =
      test::run_skelarm({"sweep", s.string(), "--list"}, {}, {"SLURM_ARRAY_TASK_ID=3"});
  CHECK(env.exit_code == 2);
  CHECK(env.err.find("SLURM_ARRAY_TASK_COUNT") != std::string::npos);
  std::ofstream(s, std::ios::app) << "\"controller.gain\" = [1, 2]\n";
  const auto bad = test::run_skelarm({"sweep", s.string(), "--list"});
  INFO(bad.err);
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Catch::Matches(".*gains\\.toml:[0-9]+:[0-9]+: sweep\\.\"controller\\.gain\": "
                                     "value 1: controller\\.gain: unknown key(.|\n)*"));
}

TEST_CASE("a sharded sweep writes the same runs as the unsharded one", "[cli][sweep]") {
  const fs::path s = gain_sweep("sweep_runs");
  const fs::path dir = s.parent_path();
  const auto whole = test::run_skelarm({"sweep", s.string(), "--no-render", "--out", "whole"}, dir);
  INFO(whole.err);
  REQUIRE((whole.exit_code == 0 || whole.exit_code == 1));
  for (const char* shard : {"0/2", "1/2"}) {
    const auto r = test::run_skelarm(
        {"sweep", s.string(), "--no-render", "--out", "sharded", "--shard", shard, "--jobs", "1"},
        dir);
    REQUIRE(r.exit_code == whole.exit_code);
  }
  const Json m0 = Json::parse(test::read_text(dir / "sharded/shard-0-of-2.json"));
  const Json m1 = Json::parse(test::read_text(dir / "sharded/shard-1-of-2.json"));
  CHECK(m0["runs"].size() == 3);
  CHECK(m1["runs"][0]["index"] == 1);
  CHECK(m0["sweep_id"] == m1["sweep_id"]);
  CHECK(fs::exists(dir / "sharded/.skelarm-batch"));
  for (const auto& e : fs::directory_iterator(dir / "whole")) {
    if (!e.is_directory()) continue;
    const std::string name = e.path().filename().string();
    INFO(name);
    const StateLog a = io::read_state_log(e.path() / "run.sklog.npz");
    const StateLog b = io::read_state_log(dir / "sharded" / name / "run.sklog.npz");
    REQUIRE(a.time() == b.time());
    for (int c = 0; c < static_cast<int>(a.channels().size()); ++c)
      CHECK(a.raw(c) == b.raw(c));
    CHECK(test::read_text(e.path() / "scenario.toml") ==
          test::read_text(dir / "sharded" / name / "scenario.toml"));
  }
  // The run's scenario is an ordinary scenario with the run's values.
  CHECK(test::read_text(dir / "whole/kp-400__kd-40/scenario.toml").find("kp = 400") !=
        std::string::npos);
}

TEST_CASE("the example sweep files expand, and run points a [sweep] to sweep", "[cli][sweep]") {
  for (const auto& [file, runs] :
       {std::pair{"gains.toml", 40}, std::pair{"model_error_mc.toml", 150}}) {
    const std::string sweep = (fs::path(SKELARM_SOURCE_DIR) / "scenarios/sweeps" / file).string();
    const auto r =
        test::run_skelarm({"sweep", test::scenario_path("reach.toml"), "--sweep", sweep, "--list"});
    INFO(file << ": " << r.err);
    REQUIRE(r.exit_code == 0);
    CHECK(listed_names(r.out).size() == static_cast<std::size_t>(runs));
  }
  const fs::path s = gain_sweep("sweep_run_hint");
  const auto r = test::run_skelarm({"run", s.string(), "--out", (s.parent_path() / "o").string()});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("gains.toml:") && Catch::Contains("sweep: a [sweep] expands") &&
                        Catch::Contains("skelarm sweep FILE"));
  CHECK_FALSE(fs::exists(s.parent_path() / "o"));
}

TEST_CASE("sweep refuses a folder holding the shards of another sweep or shard count",
          "[cli][sweep]") {
  const fs::path dir = test::fresh_dir("sweep_foreign_out");
  const fs::path s = dir / "two.toml", other = dir / "other.toml";
  const std::string reach = test::read_text(test::scenario_path("reach.toml"));
  std::ofstream(s) << reach << "\n[sweep]\n\"controller.kp\" = [100, 200]\n";
  std::ofstream(other) << reach << "\n[sweep]\n\"controller.kp\" = [100, 300]\n";
  const auto sweep = [&](const fs::path& file, const char* shard) {
    return test::run_skelarm(
        {"sweep", file.string(), "--no-render", "--quiet", "--out", "o", "--shard", shard}, dir);
  };
  const auto first = sweep(s, "0/2");
  INFO(first.err);
  REQUIRE(first.exit_code == 0);
  const auto listing = [&] {
    std::set<std::string> names;
    for (const auto& e : fs::recursive_directory_iterator(dir / "o"))
      names.insert(e.path().string() + " " +
                   std::to_string(fs::last_write_time(e.path()).time_since_epoch().count()));
    return names;
  };
  const std::set<std::string> before = listing();
  // The same sweep in another shard count: its runs would be there twice.
  const auto recut = sweep(s, "0/3");
  CHECK(recut.exit_code == 2);
  CHECK_THAT(recut.err, Catch::Contains("holds shard-0-of-2.json: this sweep in 2 shards, not 3"));
  // Another sweep: refused, naming the manifest.
  const auto foreign = sweep(other, "0/2");
  CHECK(foreign.exit_code == 2);
  CHECK_THAT(foreign.err, Catch::Contains("holds shard-0-of-2.json of another sweep"));
  CHECK(listing() == before);  // nothing written
  // The same shard again (a rerun) and the other shard of the same sweep are fine.
  CHECK(sweep(s, "0/2").exit_code == 0);
  CHECK(sweep(s, "1/2").exit_code == 0);
  CHECK(fs::exists(dir / "o/shard-1-of-2.json"));
}
