// A reaching case of the reference implementation through the built binary: `skelarm run
// CASE.toml` exits 0 and writes a log with the endpoint controller's channels; its metrics have
// no joint error (with the reason) and the endpoint block against the target; `render LOG` and
// `report LOG` of that log work.
#include <catch2/catch.hpp>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "cli_run.hpp"
#include "engine/io/statelog_file.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

using namespace skelarm;
namespace fs = std::filesystem;

TEST_CASE("run CASE.toml of a reference reaching case: log channels, metrics, render, report",
          "[cli][reaching]") {
  const fs::path toml =
      test::reference_path("reaching/reach2__time_varying_stiffness__k0-100.toml");
  if (!fs::exists(toml)) {
    SKELARM_SKIP("reference case " << toml.string() << " not found: skipped");
    return;
  }
  const fs::path dir = test::fresh_dir("reaching_run");
  const auto r = test::run_skelarm(
      {"run", toml.string(), "--out", "reach", "--quiet", "--fps", "5", "--size", "160x120"}, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const fs::path out = dir / "reach";
  const StateLog log = io::read_state_log(out / "run.sklog.npz");
  CHECK(log.producer == "TimeVaryingStiffness");
  CHECK(log.frames() == 1001);
  for (const char* c : {"q", "dq", "tau", "endpoint", "equilibrium", "stiffness"}) {
    INFO(c);
    CHECK(log.find(c) >= 0);
  }
  CHECK(log.find("q_ref") < 0);
  CHECK(log.find("apparent_initial") < 0);
  CHECK(std::max(log.info(log.index("stiffness")).width, 1) == 1);
  CHECK(log.info(log.index("equilibrium")).width == 2);

  const auto m = nlohmann::json::parse(test::read_text(out / "metrics.json"));
  CHECK(m["run"]["controller"] == "time_varying_stiffness");
  CHECK(m["joint_error"]["rms_norm"].is_null());
  CHECK_THAT(m["unavailable"]["joint_error.rms_norm"].get<std::string>(),
             Catch::Contains("no joint reference"));
  CHECK(m["endpoint"]["target"] == nlohmann::json::array({0.55, 1.21}));
  CHECK(m["endpoint"]["final_error"].get<double>() < 0.02);
  CHECK(m["endpoint"]["reached"] == true);
  CHECK(fs::exists(out / "junit.xml"));
  CHECK(fs::exists(out / "report.html"));
  CHECK(fs::exists(out / "frames/frame_00000.png"));

  // The log alone: render and report work without the scenario.
  const auto rend = test::run_skelarm({"render", "reach/run.sklog.npz", "--out", "again", "--quiet",
                                       "--fps", "5", "--size", "160x120"},
                                      dir);
  INFO(rend.err);
  CHECK(rend.exit_code == 0);
  CHECK(fs::exists(dir / "again/path.png"));
  const auto rep =
      test::run_skelarm({"report", "reach/run.sklog.npz", "--out", "again", "--quiet"}, dir);
  INFO(rep.err);
  CHECK(rep.exit_code == 0);
  const auto again = nlohmann::json::parse(test::read_text(dir / "again/metrics.json"));
  CHECK(again["joint_error"]["rms_norm"].is_null());
  CHECK_THAT(again["unavailable"]["joint_error.rms_norm"].get<std::string>(),
             Catch::Contains("no joint reference"));
}

TEST_CASE("an MPC horizon of 2e9 is a located input error: exit 2, nothing written",
          "[cli][errors]") {
  const fs::path dir = test::fresh_dir("mpc_horizon");
  const fs::path toml =
      test::write_scratch_file("mpc_horizon.toml",
                               "[[skeleton.link]]\nlength = 1.0\nmass = 1.0\ninertia = 0.1\n"
                               "[task]\ntype = \"reaching\"\ntarget = [0.5, 0.5]\n"
                               "[controller]\ntype = \"mpc\"\nhorizon = 2e9\n");
  const auto r = test::run_skelarm({"run", toml.string(), "--out", "out"}, dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::Contains("mpc_horizon.toml:10:11: controller.horizon: expected an "
                                    "integer in [1, 10000], got 2e+09"));
  CHECK(!fs::exists(dir / "out"));
}
