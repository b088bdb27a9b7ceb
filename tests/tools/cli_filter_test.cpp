// skelarm run with reference filters and recordings (issue 13, issue 11 "Exit codes and
// messages"): a reference case reproduced through the binary, and recordings that cannot drive
// their task refused at the task's key with exit 2 and nothing written.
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

/// A 2-link joint_trajectory_tracking scenario on rec.sklog.npz; [task] is at line 12, its
/// file key at line 14, the filter (when given) at line 15.
std::string tracking_scenario(const std::string& filter_line) {
  return "[skeleton]\n"
         "[[skeleton.link]]\nlength = 1.0\nmass = 1.0\ninertia = 0.1\n"
         "[[skeleton.link]]\nlength = 0.8\nmass = 0.8\ninertia = 0.05\n"
         "[initial]\nq = [0.0, 0.0]\n"
         "[task]\ntype = \"joint_trajectory_tracking\"\nfile = \"rec.sklog.npz\"\n" +
         filter_line + "[controller]\ntype = \"computed_torque\"\n";
}

/// A recording of `frames` frames every 0.02 s with a `q` channel of `columns` columns.
void write_recording(const fs::path& file, std::size_t frames, int columns) {
  StateLog log;
  const int q = log.add_channel({.name = "q", .width = columns, .unit = "rad"});
  for (std::size_t k = 0; k < frames; ++k) {
    log.begin_frame(0.02 * static_cast<double>(k));
    log.set(q, Eigen::VectorXd::Constant(columns, 0.01 * static_cast<double>(k)));
  }
  io::write_state_log(log, file);
}

/// Runs scenario.toml in `dir` and checks exit 2, the message and that no output appeared.
void require_refused(const fs::path& dir, const std::string& message) {
  const auto r = test::run_skelarm({"run", "scenario.toml", "--quiet"}, dir);
  CHECK(r.exit_code == 2);
  CHECK(r.err == "skelarm: scenario.toml:" + message + "\n");
  CHECK(!fs::exists(dir / "out"));
}

}  // namespace

TEST_CASE("a recording that cannot drive its task is refused at task.file", "[cli][filter]") {
  const fs::path dir = test::fresh_dir("recording_refused");
  std::ofstream(dir / "scenario.toml") << tracking_scenario("");
  write_recording(dir / "rec.sklog.npz", 1, 2);
  require_refused(dir,
                  "14:8: task.file: the recording has 1 sample; a tracking task needs at least 2");
  write_recording(dir / "rec.sklog.npz", 50, 7);
  require_refused(dir,
                  "14:8: task.file: the recording's 'q' channel has 7 columns, expected 2 (one "
                  "per joint of the arm)");
  // The same recording with the right columns runs.
  write_recording(dir / "rec.sklog.npz", 50, 2);
  const auto ok = test::run_skelarm({"run", "scenario.toml", "--quiet", "--no-render"}, dir);
  INFO(ok.err);
  CHECK(ok.exit_code == 0);
}

TEST_CASE("a filter the recording cannot take is refused at its key", "[cli][filter]") {
  const fs::path dir = test::fresh_dir("filter_refused");
  write_recording(dir / "rec.sklog.npz", 50, 2);
  std::ofstream(dir / "scenario.toml")
      << tracking_scenario("filter = { kind = \"butterworth\", cutoff_hz = 25.0 }\n");
  require_refused(dir,
                  "15:46: task.filter.cutoff_hz: expected a cutoff below the recording's Nyquist "
                  "frequency 25 Hz (a sample every 0.02 s), got 25");
  std::ofstream(dir / "scenario.toml")
      << tracking_scenario("filter = { kind = \"moving_average\", window = 51 }\n");
  require_refused(dir,
                  "15:46: task.filter.window: expected a window of at most the recording's 50 "
                  "samples, got 51");
}

TEST_CASE("skelarm run reproduces the reference implementation's Butterworth-filtered run",
          "[cli][filter][conformance]") {
  const fs::path toml = test::reference_path("reaching/joint_track__butterworth.toml");
  const fs::path expected_file =
      test::reference_path("reaching/joint_track__butterworth.sklog.npz");
  if (!fs::exists(toml) || !fs::exists(expected_file)) {
    SKELARM_SKIP("reference case " << toml.string() << " not found: skipped");
    return;
  }
  const fs::path dir = test::fresh_dir("reference_butterworth");
  const auto r = test::run_skelarm(
      {"run", toml.string(), "--out", (dir / "bw").string(), "--quiet", "--no-render"});
  INFO(r.err);
  REQUIRE(r.exit_code == 0);
  const StateLog got = io::read_state_log(dir / "bw" / "run.sklog.npz");
  const StateLog expected = io::read_state_log(expected_file);
  REQUIRE(got.frames() == expected.frames());
  for (const char* channel : {"q", "dq", "tau", "q_ref"}) {
    INFO("channel " << channel);
    SKELARM_REQUIRE_NEAR(got.data(got.find(channel)), expected.data(expected.find(channel)), 0,
                         1e-9);
  }
}
