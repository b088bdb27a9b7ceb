// Sweeps: parsing the [sweep] table, expanding runs (grid, zip, ranges, seeded draws), names,
// and each run's scenario.

#include "engine/io/sweep.hpp"

#include <catch2/catch.hpp>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <string>

#include "engine/io/scenario_file.hpp"
#include "engine/io/scenario_test_support.hpp"
#include "support/common.hpp"

namespace fs = std::filesystem;
using namespace skelarm;
using skelarm::io::Sweep;

namespace {

const fs::path kReach = fs::path(SKELARM_SOURCE_DIR) / "scenarios" / "reach.toml";

std::string reach_text() {
  std::ifstream in(kReach);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

/// A folder under the temp dir with `name.toml` = reach.toml + `sweep`; returns its path.
fs::path write_sweep(const std::string& name, const std::string& sweep) {
  const fs::path dir = fs::temp_directory_path() / ("skelarm-sweep-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const fs::path file = dir / (name + ".toml");
  std::ofstream(file) << reach_text() << "\n" << sweep;
  return file;
}

std::string load_error(const std::string& sweep) {
  try {
    (void)Sweep::load(write_sweep("bad", sweep));
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

double as_double(const io::SweepValue& v) {
  if (const auto* i = std::get_if<std::int64_t>(&v)) return double(*i);
  return std::get<double>(v);
}

}  // namespace

TEST_CASE("sweep: a grid is the cartesian product, first axis slowest", "[io][sweep]") {
  const Sweep w = Sweep::load(write_sweep("grid",
                                          "[sweep]\n\"controller.kp\" = [100, 200, 400]\n"
                                          "\"controller.kd\" = [20.0, 30.5]\n"));
  REQUIRE(w.size() == 6);
  CHECK(w.run(0).name == "kp-100__kd-20");
  CHECK(w.run(1).name == "kp-100__kd-30.5");
  CHECK(w.run(2).name == "kp-200__kd-20");
  CHECK(w.run(5).name == "kp-400__kd-30.5");
  const Scenario s = w.scenario(w.run(3));
  CHECK(s.name == "kp-200__kd-30.5");
  CHECK(test::controller_of<ComputedTorqueSettings>(s).kp == std::vector<double>{200.0});
  CHECK(test::controller_of<ComputedTorqueSettings>(s).kd == std::vector<double>{30.5});
  // Everything else is the base scenario's.
  Scenario expected = w.base();
  test::controller_of<ComputedTorqueSettings>(expected).kp = {200.0};
  test::controller_of<ComputedTorqueSettings>(expected).kd = {30.5};
  expected.name = s.name;
  CHECK(s.skeleton == expected.skeleton);
  CHECK(s.initial == expected.initial);
  CHECK(s.task == expected.task);
  CHECK(s.simulator == expected.simulator);
  CHECK(s.controller == expected.controller);
  CHECK(s.render == expected.render);
  CHECK(s.report == expected.report);
  CHECK(s == expected);
}

TEST_CASE("sweep: zip pairs the lists element-wise", "[io][sweep]") {
  const Sweep w =
      Sweep::load(write_sweep("zip",
                              "[sweep]\nmode = \"zip\"\n\"controller.kp\" = [100, 200]\n"
                              "\"controller.kd\" = [10, 20]\n"));
  REQUIRE(w.size() == 2);
  CHECK(w.run(1).name == "kp-200__kd-20");
  CHECK(load_error("[sweep]\nmode = \"zip\"\n\"controller.kp\" = [100, 200]\n"
                   "\"controller.kd\" = [10, 20, 30]\n")
            .find("same length") != std::string::npos);
}

TEST_CASE("sweep: a range gives count values with exact decimal ends", "[io][sweep]") {
  const Sweep w = Sweep::load(write_sweep(
      "range",
      "[sweep]\n\"controller.model_error.mass_scale\" = { from = 0.8, to = 1.2, count = 5 }\n"));
  REQUIRE(w.size() == 5);
  CHECK(w.run(1).name == "mass_scale-0.9");
  CHECK(as_double(w.run(4).values[0]) == 1.2);
  CHECK(w.scenario(w.run(1)).controller.model_error.mass_scale == 0.9);
  // Integer ends with an integral step stay integers (an MPC horizon must be one).
  const io::SweepSpec spec = io::parse_sweep_table(
      "[sweep]\n\"controller.horizon\" = { from = 4, to = 20, count = 5 }\n", "s.toml");
  REQUIRE(spec.axes.size() == 1);
  CHECK(std::get<std::int64_t>(spec.axes[0].values[1]) == 8);
}

TEST_CASE("sweep: seeded draws are a function of seed, sample and axis alone", "[io][sweep]") {
  const std::string table =
      "[sweep]\nsamples = 50\nseed = 7\n\"controller.kp\" = [100, 200]\n"
      "\"controller.model_error.mass_scale\" = { uniform = [0.8, 1.2] }\n"
      "\"controller.model_error.inertia_scale\" = { normal = [1.0, 0.05] }\n";
  const Sweep a = Sweep::load(write_sweep("mc", table));
  const Sweep b = Sweep::load(write_sweep("mc2", table));
  REQUIRE(a.size() == 100);
  CHECK(a.run(0).name == "kp-100__sample-00");
  CHECK(a.run(99).name == "kp-200__sample-49");
  double sum = 0.0, sq = 0.0, lo = 9, hi = 0;
  for (std::size_t i = 0; i < a.size(); ++i) {
    const io::SweepRun r = a.run(i);
    CHECK(r.values == b.run(i).values);  // another process expands the same values
    const double m = as_double(r.values[1]);
    lo = std::min(lo, m);
    hi = std::max(hi, m);
    const double z = as_double(r.values[2]);
    sum += z;
    sq += z * z;
  }
  CHECK(lo >= 0.8);
  CHECK(hi < 1.2);
  CHECK(hi - lo > 0.3);  // spread over the interval
  const double mean = sum / 100.0, sd = std::sqrt(sq / 100.0 - mean * mean);
  CHECK(mean == Approx(1.0).margin(0.02));
  CHECK(sd == Approx(0.05).margin(0.02));
  // Common random numbers: every gain sees the same model errors in sample k.
  CHECK(a.run(3).values[1] == a.run(53).values[1]);
  // Another seed, other draws.
  const Sweep c = Sweep::load(write_sweep("mc3",
                                          "[sweep]\nsamples = 50\nseed = 8\n"
                                          "\"controller.kp\" = [100, 200]\n"
                                          "\"controller.model_error.mass_scale\" = "
                                          "{ uniform = [0.8, 1.2] }\n"
                                          "\"controller.model_error.inertia_scale\" = "
                                          "{ normal = [1.0, 0.05] }\n"));
  CHECK(c.run(0).values[1] != a.run(0).values[1]);
}

TEST_CASE("sweep: names are unique and folder-safe", "[io][sweep]") {
  const Sweep w = Sweep::load(write_sweep(
      "names",
      "[sweep]\n\"skeleton.link[0].mass\" = [1.0, 2.0]\n\"skeleton.link[1].mass\" = [0.5, "
      "0.8]\n\"task.schedule\" = [\"cubic\", \"linear\"]\n"));
  std::set<std::string> names;
  for (std::size_t i = 0; i < w.size(); ++i)
    names.insert(w.run(i).name);
  CHECK(names.size() == w.size());
  CHECK(w.run(0).name == "link0_mass-1__link1_mass-0.5__schedule-cubic");
  CHECK(w.scenario(w.run(7)).skeleton.links[1].mass == 0.8);
}

TEST_CASE("sweep: bad tables are located input errors", "[io][sweep]") {
  CHECK_THAT(load_error("[sweep]\n\"controller.kpp\" = [1, 2]\n"),
             Catch::Matches(".*bad\\.toml:[0-9]+:[0-9]+: sweep\\.\"controller\\.kpp\": value 1: "
                            "controller\\.kpp: unknown key.*"));
  CHECK_THAT(load_error("[sweep]\n\"controller.kp\" = [100, \"high\"]\n"),
             Catch::Matches(".*bad\\.toml:[0-9]+:[0-9]+: .*value high: .*expected.*"));
  CHECK_THAT(load_error("[sweep]\n\"controller.kp\" = [100, -5]\n"),
             Catch::Matches(".*bad\\.toml:[0-9]+:[0-9]+: .*value -5: .*"));
  CHECK(load_error("[sweep]\n").find("empty sweep") != std::string::npos);
  CHECK(load_error("[sweep]\n\"controller.kp\" = []\n").find("empty list") != std::string::npos);
  CHECK(load_error("[sweep]\n\"controller.kp\" = [1, 1]\n").find("twice") != std::string::npos);
  CHECK(load_error("[sweep]\n\"controller.kp\" = { uniform = [1, 2] }\n").find("samples") !=
        std::string::npos);
  CHECK(load_error("[sweep]\n\"skeleton.link[5].mass\" = [1, 2]\n").find("has 2 entries") !=
        std::string::npos);
  CHECK(load_error("[sweep]\n\"skeleton\" = [1, 2]\n").find("names a table") != std::string::npos);
  CHECK(load_error("[sweep]\nsamples = 20000000\n\"controller.kp\" = { uniform = [1, 2] }\n")
            .find("sweep.samples") != std::string::npos);
}

TEST_CASE("sweep: errors elsewhere keep their place in the scenario file", "[io][sweep]") {
  // The [sweep] lines are blanked, not removed: a later error is on its own line.
  const std::string err =
      load_error("[sweep]\n\"controller.kp\" = [\n  100,\n  200,\n]\n[report]\nbogus = 1\n");
  const std::string base = reach_text();
  const int lines = static_cast<int>(std::count(base.begin(), base.end(), '\n'));
  CHECK_THAT(err, Catch::Matches(".*bad\\.toml:" + std::to_string(lines + 8) +
                                 ":1: report\\.bogus: "
                                 "unknown key.*"));
}

TEST_CASE("sweep: a 100 000-run sweep expands lazily", "[io][sweep]") {
  const Sweep w = Sweep::load(write_sweep(
      "big",
      "[sweep]\nsamples = 1000\n\"controller.kp\" = { from = 100, to = 1090, count = 100 }\n"
      "\"controller.model_error.mass_scale\" = { uniform = [0.9, 1.1] }\n"));
  REQUIRE(w.size() == 100000);
  std::set<std::string> names;
  for (std::size_t i = 0; i < w.size(); ++i)
    names.insert(w.run(i).name);
  CHECK(names.size() == 100000);
  CHECK(w.run(99999).name == "kp-1090__sample-999");
}
