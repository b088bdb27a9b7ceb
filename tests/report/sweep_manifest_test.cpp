// Tests of report/sweep_manifest.cpp: reading shard manifests, refusing foreign or malformed
// ones, and the coverage of a sweep's runs (missing, duplicated, renamed) by hand-written ones.

#include "report/sweep_manifest.hpp"

#include <catch2/catch.hpp>
#include <fstream>
#include <iterator>

#include "engine/io/input_error.hpp"

using namespace skelarm;
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

namespace {

std::string reach_text() {
  std::ifstream in(fs::path(SKELARM_SOURCE_DIR) / "scenarios" / "reach.toml");
  return std::string(std::istreambuf_iterator<char>(in), {}) +
         "\n[sweep]\n\"controller.kp\" = [100, 200, 400]\n";
}

fs::path fresh(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("skelarm-manifest-" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

/// A manifest in `dir` listing `indices` of the kp sweep (kp-100, kp-200, kp-400), each with a
/// run folder holding a metrics.json.
fs::path manifest(const fs::path& dir, const std::string& file, std::vector<int> indices,
                  const std::string& id = "abc") {
  const char* names[] = {"kp-100", "kp-200", "kp-400"};
  Json runs = Json::array();
  for (const int i : indices) {
    runs.push_back({{"index", i},
                    {"name", names[i]},
                    {"folder", names[i]},
                    {"exit_code", 0},
                    {"passed", true}});
    fs::create_directories(dir / names[i]);
    std::ofstream(dir / names[i] / "metrics.json") << "{}";
  }
  const Json doc{{"scenario", "reach"},
                 {"sweep_id", id},
                 {"runs_total", 3},
                 {"axes", Json::array()},
                 {"runs", runs},
                 {"expansion",
                  {{"source_name", "gains.toml"},
                   {"scenario_text", reach_text()},
                   {"sweep_source_name", ""},
                   {"sweep_text", nullptr}}}};
  std::ofstream(dir / file) << doc.dump(1);
  return dir / file;
}

io::Sweep sweep_of(const report::ShardManifest& m) {
  io::Sweep::Texts t = *m.texts;
  t.base_dir.clear();
  return io::Sweep::from_texts(t);
}

}  // namespace

TEST_CASE("a shard manifest is read with its runs and the texts that re-expand the sweep",
          "[report][sweep]") {
  const fs::path dir = fresh("read");
  manifest(dir, "shard-0-of-2.json", {0, 2});
  manifest(dir, "shard-1-of-2.json", {1});
  std::ofstream(dir / "notes.json") << "{}";  // not a manifest
  const auto files = report::find_shard_manifests(dir);
  REQUIRE(files.size() == 2);
  CHECK(files[0].filename() == "shard-0-of-2.json");
  const report::ShardManifest m = report::read_shard_manifest(files[0]);
  CHECK(m.sweep_id == "abc");
  CHECK(m.runs_total == 3);
  REQUIRE(m.runs.size() == 2);
  CHECK(m.runs[1].name == "kp-400");
  CHECK(m.runs[1].folder == dir / "kp-400");
  REQUIRE(m.texts);
  CHECK_FALSE(m.texts->sweep);
  const io::Sweep w = sweep_of(m);
  CHECK(w.size() == 3);
  const auto c = report::run_coverage(w, {m, report::read_shard_manifest(files[1])});
  CHECK(c.missing.empty());
  CHECK(c.duplicates.empty());
  CHECK(c.runs[1]->name == "kp-200");
}

TEST_CASE("coverage names missing and duplicated runs", "[report][sweep]") {
  const fs::path dir = fresh("coverage");
  const auto a = report::read_shard_manifest(manifest(dir, "shard-0-of-2.json", {0, 2}));
  const auto b = report::read_shard_manifest(manifest(dir, "shard-0-of-3.json", {0}));
  const auto c = report::run_coverage(sweep_of(a), {a, b});
  CHECK(c.missing == std::vector<std::string>{"kp-200 (index 1)"});
  REQUIRE(c.duplicates.size() == 1);
  CHECK(c.duplicates[0].starts_with("kp-100 (index 0) in "));
  CHECK_FALSE(c.runs[0]);
  CHECK(c.runs[2]);
  fs::remove(dir / "kp-400" / "metrics.json");
  const auto lost = report::run_coverage(sweep_of(a), {a});
  CHECK(lost.missing.back().starts_with("kp-400 (index 2, no metrics.json"));
}

TEST_CASE("manifests of another sweep, malformed ones and renamed runs are input errors",
          "[report][sweep]") {
  const fs::path dir = fresh("bad");
  const auto a = report::read_shard_manifest(manifest(dir, "shard-0-of-2.json", {0}));
  const auto b = report::read_shard_manifest(manifest(dir, "shard-1-of-2.json", {1}, "xyz"));
  CHECK_THROWS_WITH(report::check_same_sweep({a, b}),
                    Catch::Contains("shard-1-of-2.json: sweep_id: belongs to another sweep "
                                    "than") &&
                        Catch::Contains("shard-0-of-2.json"));
  std::ofstream(dir / "shard-5-of-9.json") << R"({"sweep_id": "abc", "runs_total": "3"})";
  CHECK_THROWS_WITH(report::read_shard_manifest(dir / "shard-5-of-9.json"),
                    Catch::Contains("runs_total: missing or of the wrong type"));
  std::ofstream(dir / "shard-6-of-9.json") << "{";
  CHECK_THROWS_AS(report::read_shard_manifest(dir / "shard-6-of-9.json"), io::InputError);
  report::ShardManifest renamed = a;
  renamed.runs[0].name = "kp-999";
  CHECK_THROWS_WITH(report::run_coverage(sweep_of(a), {renamed}),
                    Catch::Contains("run 0 is 'kp-100', not 'kp-999'"));
}
