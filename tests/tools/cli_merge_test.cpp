// skelarm merge: the merge of a sweep's shards equals the sweep run whole; missing, duplicate and
// foreign shards are reported.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>

#include "cli_run.hpp"

using namespace skelarm;
namespace fs = std::filesystem;
using Json = nlohmann::json;

namespace {

/// reach.toml with a 3 × 2 gain grid (plus `extra` sweep lines) in a fresh folder.
fs::path merge_sweep(const std::string& name, const std::string& kp = "[100, 200, 400]") {
  const fs::path dir = test::fresh_dir(name);
  const fs::path file = dir / "gains.toml";
  std::ofstream(file) << test::read_text(test::scenario_path("reach.toml"))
                      << "\n[sweep]\n\"controller.kp\" = " << kp
                      << "\n\"controller.kd\" = { from = 20, to = 40, count = 2 }\n";
  return file;
}

/// Run shard `shard` of `s` into `out` (relative to the sweep's folder).
void run_shard(const fs::path& s, const std::string& shard, const std::string& out) {
  const auto r = test::run_skelarm(
      {"sweep", s.string(), "--no-render", "--quiet", "--out", out, "--shard", shard},
      s.parent_path());
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
}

}  // namespace

TEST_CASE("merging two shards gives the products of the whole sweep byte for byte",
          "[cli][merge]") {
  const fs::path s = merge_sweep("merge_equal");
  const fs::path dir = s.parent_path();
  const auto whole = test::run_skelarm({"sweep", s.string(), "--no-render", "--out", "whole"}, dir);
  INFO(whole.err);
  REQUIRE(whole.exit_code == 0);
  run_shard(s, "0/2", "sharded");
  run_shard(s, "1/2", "sharded");
  CHECK_FALSE(fs::exists(dir / "sharded/summary.json"));  // a shard alone writes no products
  const auto m = test::run_skelarm({"merge", "sharded", "--out", "sharded"}, dir);
  INFO(m.err);
  REQUIRE(m.exit_code == 0);
  for (const char* product : {"summary.json", "junit.xml", "summary.md", "index.html"}) {
    INFO(product);
    REQUIRE(fs::exists(dir / "whole" / product));
    CHECK(test::read_text(dir / "whole" / product) == test::read_text(dir / "sharded" / product));
  }
  const Json doc = Json::parse(test::read_text(dir / "sharded/summary.json"));
  CHECK(doc["runs_total"] == 6);
  CHECK(doc["runs"].size() == 6);
  CHECK(doc["runs"][3]["name"] == "kp-200__kd-40");
  CHECK(doc["runs"][3]["values"]["controller.kp"] == 200);
  CHECK(doc["runs"][3]["folder"] == "kp-200__kd-40");
  CHECK(doc["runs"][3]["metrics"]["endpoint.final_error"].is_number());
  CHECK_FALSE(doc["runs"][3]["metrics"].contains("mpc.solve_time_mean"));  // wall-clock time
  CHECK(doc["axes"][1]["key"] == "controller.kd");
  const std::string junit = test::read_text(dir / "sharded/junit.xml");
  CHECK(junit.find("<testsuite name=\"kp-400__kd-20\"") != std::string::npos);
  CHECK(junit.find("classname=\"gains.kp-400__kd-20\" name=\"endpoint.final_error\"") !=
        std::string::npos);
  CHECK(test::read_text(dir / "sharded/index.html").find("<svg") != std::string::npos);
  // Shards in separate folders (artifacts copied back) merge into a third one.
  run_shard(s, "0/2", "a");
  run_shard(s, "1/2", "b");
  const auto apart = test::run_skelarm({"merge", "a", "b", "--out", "merged"}, dir);
  INFO(apart.err);
  REQUIRE(apart.exit_code == 0);
  CHECK(Json::parse(test::read_text(dir / "merged/summary.json"))["runs"][1]["folder"] ==
        "../b/kp-100__kd-40");
}

TEST_CASE("a missing shard is reported by run names, exit 1; --allow-missing merges the rest",
          "[cli][merge]") {
  const fs::path s = merge_sweep("merge_missing");
  const fs::path dir = s.parent_path();
  run_shard(s, "0/2", "sharded");
  const auto m = test::run_skelarm({"merge", "sharded", "--out", "merged"}, dir);
  CHECK(m.exit_code == 1);
  for (const char* name : {"kp-100__kd-40", "kp-200__kd-40", "kp-400__kd-40"})
    CHECK(m.err.find(std::string("missing run ") + name) != std::string::npos);
  CHECK(m.err.find("missing run kp-100__kd-20") == std::string::npos);
  CHECK_FALSE(fs::exists(dir / "merged"));  // nothing written
  const auto allowed =
      test::run_skelarm({"merge", "sharded", "--out", "merged", "--allow-missing"}, dir);
  INFO(allowed.err);
  CHECK(allowed.exit_code == 0);
  CHECK(allowed.err.find("missing run kp-200__kd-40") != std::string::npos);
  const Json doc = Json::parse(test::read_text(dir / "merged/summary.json"));
  CHECK(doc["runs"].size() == 3);
  CHECK(doc["counts"]["missing"] == 3);
  CHECK(doc["passed"] == false);
  CHECK(doc["missing"][0] == "kp-100__kd-40 (index 1)");
  // Each missing run is a failed test case of its own, and summary.md lists it.
  const std::string junit = test::read_text(dir / "merged/junit.xml");
  CHECK(junit.find("<testsuite name=\"kp-100__kd-40 (index 1)\" tests=\"1\" failures=\"1\"") !=
        std::string::npos);
  CHECK(junit.find("<failure message=\"missing from the shards\"/>") != std::string::npos);
  CHECK(test::read_text(dir / "merged/summary.md").find("- kp-400__kd-40 (index 5)") !=
        std::string::npos);
  // A run folder that lost its metrics.json is missing too.
  fs::remove(dir / "sharded/kp-200__kd-20/metrics.json");
  const auto lost =
      test::run_skelarm({"merge", "sharded", "--out", "merged", "--allow-missing"}, dir);
  CHECK(lost.err.find("missing run kp-200__kd-20 (index 2, no metrics.json") != std::string::npos);
}

TEST_CASE("merge reports duplicate runs by name and refuses shards of another sweep",
          "[cli][merge]") {
  const fs::path s = merge_sweep("merge_dup");
  const fs::path dir = s.parent_path();
  run_shard(s, "0/2", "sharded");
  run_shard(s, "1/2", "sharded");
  // Shard 0/3 (runs 0 and 3 a second time), copied in: sweep itself refuses to write another
  // shard count into the folder (cli_sweep_test.cpp).
  run_shard(s, "0/3", "third");
  fs::copy(dir / "third", dir / "sharded",
           fs::copy_options::recursive | fs::copy_options::overwrite_existing);
  const auto dup =
      test::run_skelarm({"merge", "sharded", "--out", "merged", "--allow-missing"}, dir);
  CHECK(dup.exit_code == 1);
  CHECK(dup.err.find("duplicate run kp-100__kd-20 (index 0)") != std::string::npos);
  CHECK(dup.err.find("duplicate run kp-200__kd-40 (index 3)") != std::string::npos);
  CHECK_FALSE(fs::exists(dir / "merged"));
  fs::remove(dir / "sharded/shard-0-of-3.json");
  // Another sweep (other gains) in a second folder: exit 2 naming both manifests.
  const fs::path other = merge_sweep("merge_dup_other", "[100, 300, 400]");
  run_shard(other, "0/1", "o");
  const auto foreign = test::run_skelarm(
      {"merge", "sharded", (other.parent_path() / "o").string(), "--out", "merged"}, dir);
  INFO(foreign.err);
  CHECK(foreign.exit_code == 2);
  CHECK(foreign.err.find("shard-0-of-1.json: sweep_id: belongs to another sweep than") !=
        std::string::npos);
  CHECK(foreign.err.find("shard-0-of-2.json") != std::string::npos);
  const auto none = test::run_skelarm({"merge", ".", "--out", "merged"}, dir);
  CHECK(none.exit_code == 2);
  CHECK(none.err.find("no shard manifest") != std::string::npos);
}
