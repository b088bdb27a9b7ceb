// skelarm run / rerun / export / export-config / batch, through the built binary.
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>

#include "cli_run.hpp"
#include "engine/io/statelog_file.hpp"
#include "support/skip.hpp"
#include "test_support.hpp"

using namespace skelarm;
namespace fs = std::filesystem;

namespace {

using test::fresh_dir;
using test::scenario_path;

// Channels and time equal (bit for bit), metadata aside.
void require_same_channels(const StateLog& a, const StateLog& b) {
  REQUIRE(a.time() == b.time());
  REQUIRE(a.channels().size() == b.channels().size());
  for (int c = 0; c < static_cast<int>(a.channels().size()); ++c) {
    INFO("channel " << a.info(c).name);
    REQUIRE(a.info(c) == b.info(c));
    REQUIRE(a.raw(c) == b.raw(c));
  }
}

}  // namespace

TEST_CASE("skelarm with no arguments runs the built-in reach into ./out/reach", "[cli][run]") {
  const fs::path dir = fresh_dir("default_run");
  const auto r = test::run_skelarm({}, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  REQUIRE(fs::exists(dir / "out/reach/run.sklog.npz"));
  REQUIRE(fs::exists(dir / "out/reach/scenario.toml"));
  const StateLog log = io::read_state_log(dir / "out/reach/run.sklog.npz");
  CHECK(log.frames() == 1001);
  CHECK(log.producer == "ComputedTorque");
  // Nothing but the run folder is left behind (no temporary folders).
  CHECK(std::distance(fs::directory_iterator(dir / "out"), fs::directory_iterator{}) == 1);
}

TEST_CASE("a bad scenario exits 2 with a located message and writes nothing", "[cli][run]") {
  const fs::path dir = fresh_dir("bad_run");
  const fs::path bad = dir / "bad.toml";
  std::ofstream(bad) << "[skeleton]\n[[skeleton.link]]\nlength = 1.0\nmass = 1.0\ninertia = 0.1\n"
                        "[task]\ntype = \"reaching\"\ntarget = [1.0, 0.0]\n"
                        "[controller]\ntype = \"computed_torque\"\nkp_gain = 3.0\n";
  const auto r = test::run_skelarm({"run", bad.string()}, dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::StartsWith("skelarm: " + bad.string() +
                                      ":11:1: controller.kp_gain: unknown key"));
  CHECK(!fs::exists(dir / "out"));
}

TEST_CASE("an unknown threshold metric exits 2 at its value before anything runs", "[cli][run]") {
  const fs::path dir = fresh_dir("bad_threshold");
  const fs::path bad = dir / "bad.toml";
  std::ofstream(bad) << "[skeleton]\n[[skeleton.link]]\nlength = 1.0\nmass = 1.0\ninertia = 0.1\n"
                        "[task]\ntype = \"reaching\"\ntarget = [1.0, 0.0]\n"
                        "[controller]\ntype = \"computed_torque\"\n"
                        "[report.thresholds]\n\"endpoint.final_eror\" = 0.1\n";
  const auto r = test::run_skelarm({"run", bad.string()}, dir);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Catch::StartsWith("skelarm: " + bad.string() +
                                      ":12:25: report.thresholds.\"endpoint.final_eror\": "));
  CHECK_THAT(r.err, Catch::Contains("endpoint.final_eror"));
  CHECK(!fs::exists(dir / "out"));
}

TEST_CASE("run --out, overrides, and determinism", "[cli][run]") {
  const fs::path dir = fresh_dir("run_out");
  const fs::path ctrl = dir / "pd.toml";
  std::ofstream(ctrl) << "[controller]\ntype = \"joint_pd\"\nkp = 300\nkd = 40\n";
  auto a = test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "a", "--quiet"}, dir);
  auto b = test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "b", "--quiet"}, dir);
  REQUIRE(a.exit_code == 0);
  REQUIRE(b.exit_code == 0);
  CHECK(a.err.empty());  // --quiet
  // Byte-identical logs apart from created_at: every member but __meta__ is identical, and the
  // metadata is identical once created_at is set equal.
  StateLog la = io::read_state_log(dir / "a/run.sklog.npz");
  StateLog lb = io::read_state_log(dir / "b/run.sklog.npz");
  lb.created_at = la.created_at;
  CHECK(la == lb);
  CHECK(io::write_state_log_bytes(la) == io::write_state_log_bytes(lb));

  const auto pd = test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "pd",
                                     "--controller", ctrl.string(), "--pose=30,60", "--quiet"},
                                    dir);
  INFO(pd.err);
  // PD tracks worse than computed torque: the run finishes and fails reach.toml's thresholds.
  REQUIRE(pd.exit_code == 1);
  CHECK_THAT(pd.err, Catch::Contains("thresholds FAILED"));
  const StateLog lp = io::read_state_log(dir / "pd/run.sklog.npz");
  CHECK(lp.producer == "JointPD");
  CHECK_THAT(lp.at(lp.index("q"), 0)[1], Catch::Matchers::WithinAbs(60 * M_PI / 180, 1e-15));
  const auto bad_pose = test::run_skelarm({"run", scenario_path("reach.toml"), "--pose=30"}, dir);
  CHECK(bad_pose.exit_code == 2);
  CHECK_THAT(bad_pose.err, Catch::Contains("--pose: expected 2 values"));
}

TEST_CASE("rerun reproduces a run bit for bit, also from the reference implementation",
          "[cli][rerun]") {
  const fs::path dir = fresh_dir("rerun");
  REQUIRE(test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "first", "--quiet"}, dir)
              .exit_code == 0);
  const auto r =
      test::run_skelarm({"rerun", "first/run.sklog.npz", "--out", "again", "--quiet"}, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  require_same_channels(io::read_state_log(dir / "first/run.sklog.npz"),
                        io::read_state_log(dir / "again/run.sklog.npz"));

  const fs::path ref = test::reference_path("reach_computed_torque.sklog.npz");
  if (!fs::exists(ref)) {
    SKELARM_SKIP("reference log absent: rerun conformance skipped");
    return;
  }
  const auto rr = test::run_skelarm({"rerun", ref.string(), "--out", "ref", "--quiet"}, dir);
  INFO(rr.err);
  REQUIRE(rr.exit_code == 0);
  const StateLog theirs = io::read_state_log(ref);
  const StateLog ours = io::read_state_log(dir / "ref/run.sklog.npz");
  REQUIRE(ours.frames() == theirs.frames());
  for (const ChannelInfo& c : theirs.channels()) {
    INFO("channel " << c.name);
    SKELARM_REQUIRE_NEAR(ours.data(ours.index(c.name)), theirs.data(theirs.index(c.name)), 0, 1e-9);
  }
  for (std::size_t k = 0; k < ours.frames(); ++k)
    REQUIRE(ours.time()[k] == theirs.time()[k]);
}

TEST_CASE("export and export-config", "[cli][export]") {
  const fs::path dir = fresh_dir("export");
  REQUIRE(test::run_skelarm({"run", scenario_path("reach.toml"), "--out", "r", "--quiet"}, dir)
              .exit_code == 0);
  const auto csv = test::run_skelarm({"export", "r/run.sklog.npz", "--format", "csv"}, dir);
  REQUIRE(csv.exit_code == 0);
  CHECK_THAT(csv.out, Catch::StartsWith("time,q.j1,q.j2,dq.j1,dq.j2,tau.j1,tau.j2,q_ref.j1"));
  CHECK(std::count(csv.out.begin(), csv.out.end(), '\n') == 1002);
  const auto json =
      test::run_skelarm({"export", "r/run.sklog.npz", "--format", "json", "-o", "r.json"}, dir);
  REQUIRE(json.exit_code == 0);
  const auto j = nlohmann::json::parse(test::read_text(dir / "r.json"));
  CHECK(j["schema_version"] == 1);
  CHECK(j["channels"]["q"]["data"].size() == 1001);
  CHECK(j["time"][1].get<double>() == 0.002);

  const auto cfg = test::run_skelarm({"export-config", "r/run.sklog.npz", "-o", "again.toml"}, dir);
  REQUIRE(cfg.exit_code == 0);
  const auto again = test::run_skelarm({"run", "again.toml", "--out", "again", "--quiet"}, dir);
  REQUIRE(again.exit_code == 0);
  require_same_channels(io::read_state_log(dir / "r/run.sklog.npz"),
                        io::read_state_log(dir / "again/run.sklog.npz"));

  const auto missing = test::run_skelarm({"export", "nope.sklog.npz"}, dir);
  CHECK(missing.exit_code == 2);
  CHECK_THAT(missing.err, Catch::Contains("nope.sklog.npz"));
}

TEST_CASE("batch runs scenarios x controllers in parallel, one folder each", "[cli][batch]") {
  const fs::path dir = fresh_dir("batch");
  const fs::path ff = dir / "ff.toml";
  std::ofstream(ff) << "[controller]\ntype = \"inverse_dynamics_pd\"\n";
  const fs::path ct = dir / "ct.toml";
  std::ofstream(ct) << "[controller]\ntype = \"computed_torque\"\n";
  const auto r = test::run_skelarm(
      {"batch", scenario_path("reach.toml"), scenario_path("joint_reach.toml"), "--controller",
       ff.string(), "--controller", ct.string(), "--jobs", "2", "--out", "cmp", "--quiet"},
      dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  for (const char* f : {"reach-ff", "reach-ct", "joint_reach-ff", "joint_reach-ct"})
    CHECK(fs::exists(dir / "cmp" / f / "run.sklog.npz"));
  const auto bad = test::run_skelarm(
      {"batch", scenario_path("reach.toml"), "missing.toml", "--out", "cmp2"}, dir);
  CHECK(bad.exit_code == 2);
  CHECK(!fs::exists(dir / "cmp2"));
}

TEST_CASE("every subcommand's help has an example", "[cli][help]") {
  for (const char* sub : {"run", "rerun", "batch", "export", "export-config", "inspect", "ik"}) {
    const auto r = test::run_skelarm({sub, "--help"});
    INFO(sub);
    CHECK(r.exit_code == 0);
    CHECK_THAT(r.out, Catch::Contains("Example"));
  }
}

TEST_CASE("every example scenario runs", "[cli][scenarios]") {
  const fs::path dir = fresh_dir("all_scenarios");
  std::vector<std::string> args{"batch"};
  for (const auto& e : fs::directory_iterator(fs::path(SKELARM_SOURCE_DIR) / "scenarios"))
    if (e.path().extension() == ".toml") args.push_back(e.path().string());
  const std::vector<std::string> files(args.begin() + 1, args.end());
  REQUIRE(files.size() >= 12);
  args.insert(args.end(), {"--jobs", "2", "--out", "all", "--quiet"});
  const auto r = test::run_skelarm(args, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  for (const std::string& f : files)
    CHECK(fs::exists(dir / "all" / fs::path(f).stem() / "run.sklog.npz"));
}

TEST_CASE("the reference implementation's recording drives a tracking task", "[cli][scenarios]") {
  const fs::path demo = test::reference_path("demo_recording.sklog.npz");
  if (!fs::exists(demo)) {
    SKELARM_SKIP("reference recording absent: skipped");
    return;
  }
  const fs::path dir = fresh_dir("reference_demo");
  std::string text = test::read_text(scenario_path("demo_tracking.toml"));
  const std::string from = "file = \"data/demo.sklog.npz\"";
  const auto at = text.find(from);
  REQUIRE(at != std::string::npos);
  text.replace(at, from.size(), "file = \"" + demo.string() + "\"");
  std::ofstream(dir / "ref_demo.toml") << text;
  const auto r = test::run_skelarm({"run", "ref_demo.toml", "--quiet"}, dir);
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const StateLog log = io::read_state_log(dir / "out/ref_demo/run.sklog.npz");
  // The recording is the reference reach: tracking it ends at the reach target.
  const auto tip = log.at(log.index("tip"), log.frames() - 1);
  CHECK((Eigen::Vector2d(tip) - Eigen::Vector2d(0.55, 1.21)).norm() < 1e-3);
}
