// The reference implementation's filtered and Lagrange tracking runs (reference/reaching:
// joint_track__{lowpass,butterworth,moving_average,savgol}, task_track__lagrange), loaded from
// their own TOML files and run through the io pipeline: same frames, and q, dq, tau, q_ref to
// 1e-9 absolute.
#include <catch2/catch.hpp>
#include <filesystem>
#include <string>

#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "test_support.hpp"

using namespace skelarm;
namespace fs = std::filesystem;

namespace {

// Every channel to 1e-9 absolute, the reference README's bound. The 1e-7 allowance it grants
// "where a filter's recursion accumulates rounding" is not needed: the IIR filters run over at
// most 101 + 2·12 samples of a recording, and their rounding (measured 1e-15 in the smoothed
// series, engine/plan filters_test) stays far below 1e-9 through the closed loop.
constexpr double kTolerance = 1e-9;

/// The log of running reference case `name` from its own TOML, or nullopt after a skip.
std::optional<std::pair<StateLog, StateLog>> run_case(const std::string& name) {
  const fs::path toml = test::reference_path("reaching/" + name + ".toml");
  const fs::path expected = test::reference_path("reaching/" + name + ".sklog.npz");
  if (!fs::exists(toml) || !fs::exists(expected)) {
    SKELARM_SKIP("reference case " << toml.string() << " not found: conformance test skipped");
    return std::nullopt;
  }
  const Scenario s = io::load_scenario(toml);
  const StateLog recording = io::read_state_log(io::resolve_task_file(s, toml.parent_path()));
  ControlledRun run = run_scenario(s, &recording);
  REQUIRE(run.status == RunStatus::ok);
  return std::make_pair(std::move(run.log), io::read_state_log(expected));
}

void require_conforms(const std::string& name) {
  INFO("case " << name);
  const auto logs = run_case(name);
  if (!logs) return;
  const auto& [got, expected] = *logs;
  REQUIRE(got.frames() == expected.frames());
  SKELARM_REQUIRE_NEAR(
      Eigen::Map<const Eigen::VectorXd>(got.time().data(), static_cast<Eigen::Index>(got.frames())),
      Eigen::Map<const Eigen::VectorXd>(expected.time().data(),
                                        static_cast<Eigen::Index>(expected.frames())),
      0, 1e-12);
  for (const char* channel : {"q", "dq", "tau", "q_ref"}) {
    INFO("channel " << channel);
    REQUIRE(got.find(channel) >= 0);
    REQUIRE(expected.find(channel) >= 0);
    SKELARM_REQUIRE_NEAR(got.data(got.find(channel)), expected.data(expected.find(channel)), 0,
                         kTolerance);
  }
}

}  // namespace

TEST_CASE("joint_track with a first-order low-pass reference filter conforms",
          "[io][filter][conformance]") {
  require_conforms("joint_track__lowpass");
}

TEST_CASE("joint_track with a Butterworth reference filter conforms", "[io][filter][conformance]") {
  require_conforms("joint_track__butterworth");
}

TEST_CASE("joint_track with a moving-average reference filter conforms",
          "[io][filter][conformance]") {
  require_conforms("joint_track__moving_average");
}

TEST_CASE("joint_track with a Savitzky-Golay reference filter conforms",
          "[io][filter][conformance]") {
  require_conforms("joint_track__savgol");
}

TEST_CASE("task_track with Lagrange interpolation conforms", "[io][filter][conformance]") {
  require_conforms("task_track__lagrange");
}
