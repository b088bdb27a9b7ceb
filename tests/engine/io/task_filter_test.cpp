// [task] filter and interpolator = "lagrange" of the tracking tasks (engine/io/task_section.cpp),
// their save → load round trip (scenario_save.cpp) and the checks against the loaded recording
// (check_recording in scenario.cpp): every bad value is a located input error.
#include <catch2/catch.hpp>
#include <cmath>
#include <string>

#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"
#include "engine/io/statelog_file.hpp"
#include "scenario_test_support.hpp"
#include "test_support.hpp"

using namespace skelarm;
using skelarm::test::scenario_error;
using skelarm::test::with_task;

namespace {

/// A joint_trajectory_tracking task (line 12 type, 13 file, 14 filter) with `filter` as its
/// inline filter table.
std::string joint_track(const std::string& filter) {
  return with_task(
      "type = \"joint_trajectory_tracking\"\nfile = \"rec.sklog.npz\"\nfilter = " + filter + "\n");
}

FilterSpec filter_of(const std::string& filter) {
  const Scenario s = io::parse_scenario(joint_track(filter), "f.toml");
  return std::get<JointTrajectoryTrackingTaskSpec>(s.task.settings).filter;
}

/// A recording of `frames` frames every `dt` s with a `q` channel of `columns` columns and a
/// `tip` channel (values: smooth functions of time).
StateLog recording(std::size_t frames, int columns, double dt = 0.02) {
  StateLog log;
  const int q = log.add_channel({.name = "q", .width = columns, .unit = "rad"});
  const int tip = log.add_channel({.name = "tip", .width = 2, .unit = "m"});
  for (std::size_t k = 0; k < frames; ++k) {
    const double t = static_cast<double>(k) * dt;
    log.begin_frame(t);
    log.set(q, Eigen::VectorXd::Constant(columns, std::sin(t)));
    log.set(tip, Eigen::Vector2d(1.0 + 0.1 * t, 0.5));
  }
  return log;
}

/// The what() of check_recording(parse(text as "f.toml"), log).
std::string recording_error(const std::string& text, const StateLog& log) {
  const Scenario s = io::parse_scenario(text, "f.toml");
  try {
    check_recording(s, log);
  } catch (const io::InputError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace

TEST_CASE("filter: each kind reads its keys, with the spec's defaults", "[io][scenario][filter]") {
  CHECK(filter_of("{ kind = \"none\" }") == FilterSpec{NoFilter{}});
  CHECK(filter_of("{ kind = \"lowpass\", cutoff_hz = 5.0 }") ==
        FilterSpec{LowpassFilter{.cutoff_hz = 5.0}});
  CHECK(filter_of("{ kind = \"butterworth\", cutoff_hz = 8 }") ==
        FilterSpec{ButterworthFilter{.cutoff_hz = 8.0, .order = 2}});
  CHECK(filter_of("{ kind = \"butterworth\", cutoff_hz = 8, order = 4 }") ==
        FilterSpec{ButterworthFilter{.cutoff_hz = 8.0, .order = 4}});
  CHECK(filter_of("{ kind = \"moving_average\", window = 5 }") ==
        FilterSpec{MovingAverageFilter{.window = 5}});
  CHECK(filter_of("{ kind = \"savgol\", window = 7 }") ==
        FilterSpec{SavgolFilter{.window = 7, .polyorder = 2}});
  CHECK(filter_of("{ kind = \"savgol\", window = 7, polyorder = 3 }") ==
        FilterSpec{SavgolFilter{.window = 7, .polyorder = 3}});
  // No filter key: no filter; a [task.filter] sub-table reads as the inline table.
  const Scenario plain = io::parse_scenario(
      with_task("type = \"trajectory_tracking\"\nfile = \"rec.sklog.npz\"\n"), "f.toml");
  CHECK(std::get<TrajectoryTrackingTaskSpec>(plain.task.settings).filter == FilterSpec{});
  const Scenario table =
      io::parse_scenario(test::kTwoLinks +
                             "[task]\ntype = \"trajectory_tracking\"\nfile = \"rec.sklog.npz\"\n"
                             "[task.filter]\nkind = \"lowpass\"\ncutoff_hz = 2.5\n"
                             "[controller]\ntype = \"joint_pd\"\n",
                         "f.toml");
  CHECK(std::get<TrajectoryTrackingTaskSpec>(table.task.settings).filter ==
        FilterSpec{LowpassFilter{.cutoff_hz = 2.5}});
}

TEST_CASE("filter: bad values and keys of another kind are located errors",
          "[io][scenario][filter]") {
  const std::string at = "bad.toml:14:";
  CHECK(scenario_error(joint_track("\"lowpass\"")) ==
        at + "10: task.filter: expected a table { kind, cutoff_hz, order, window, polyorder }, "
             "got a string \"lowpass\"");
  CHECK_THAT(scenario_error(joint_track("{ kind = \"median\" }")),
             Catch::StartsWith(at + "19: task.filter.kind: expected one of"));
  CHECK(scenario_error(joint_track("{ kind = \"lowpass\", cutoff_hz = 5, window = 5 }")) ==
        at + "54: task.filter.window: not used by filter kind \"lowpass\" (it is a key of: "
             "moving_average, savgol)");
  CHECK(scenario_error(joint_track("{ kind = \"none\", order = 3 }")) ==
        at + "35: task.filter.order: not used by filter kind \"none\" (it is a key of: "
             "butterworth)");
  CHECK(scenario_error(joint_track("{ kind = \"lowpass\" }")) ==
        at + "10: task.filter.cutoff_hz: missing required key; expected a cutoff frequency in Hz "
             "(a number > 0)");
  CHECK(scenario_error(joint_track("{ kind = \"lowpass\", cutoff_hz = 0 }")) ==
        at + "42: task.filter.cutoff_hz: expected a number > 0, got 0");
  CHECK(scenario_error(joint_track("{ kind = \"butterworth\", cutoff_hz = 5, order = 0 }")) ==
        at + "57: task.filter.order: expected an integer >= 1, got 0");
  CHECK(scenario_error(joint_track("{ kind = \"moving_average\", window = 4 }")) ==
        at + "46: task.filter.window: expected an odd integer >= 1 (samples), got 4");
  CHECK(scenario_error(joint_track("{ kind = \"savgol\", window = 5, polyorder = 5 }")) ==
        at + "53: task.filter.polyorder: expected an integer in [0, 4] (below window = 5), "
             "got 5");
  CHECK(scenario_error(joint_track("{ kind = \"savgol\", window = 1 }")) ==
        at + "10: task.filter.polyorder: missing; the default 2 is not below window = 1; "
             "expected an integer in [0, 0] (below window = 1)");
}

TEST_CASE("interpolator = \"lagrange\" is read and listed", "[io][scenario][filter]") {
  const Scenario s =
      io::parse_scenario(with_task("type = \"joint_trajectory_tracking\"\nfile = \"r.sklog.npz\"\n"
                                   "interpolator = \"lagrange\"\n"),
                         "f.toml");
  CHECK(std::get<JointTrajectoryTrackingTaskSpec>(s.task.settings).interpolator ==
        Interpolator::lagrange);
  CHECK_THAT(scenario_error(with_task("type = \"trajectory_tracking\"\nfile = \"r.sklog.npz\"\n"
                                      "interpolator = \"chebyshev\"\n")),
             Catch::Contains("linear, cubic_spline, lagrange"));
}

TEST_CASE("filter and lagrange survive save → load", "[io][scenario][filter]") {
  for (const FilterSpec& f : {FilterSpec{NoFilter{}}, FilterSpec{LowpassFilter{.cutoff_hz = 5.0}},
                              FilterSpec{ButterworthFilter{.cutoff_hz = 8.25, .order = 4}},
                              FilterSpec{MovingAverageFilter{.window = 5}},
                              FilterSpec{SavgolFilter{.window = 7, .polyorder = 3}}}) {
    INFO(filter_kind(f));
    Scenario s = io::parse_scenario(
        with_task("type = \"trajectory_tracking\"\nfile = \"r.sklog.npz\"\n"), "f.toml");
    auto& task = std::get<TrajectoryTrackingTaskSpec>(s.task.settings);
    task.filter = f;
    task.interpolator = Interpolator::lagrange;
    const std::string saved = io::save_scenario(s);
    CHECK((saved.find("filter = ") != std::string::npos) == !std::holds_alternative<NoFilter>(f));
    const Scenario back = io::parse_scenario(saved, "saved.toml");
    CHECK(back.task == s.task);
    auto joint = s;
    joint.task.settings = JointTrajectoryTrackingTaskSpec{
        .file = "r.sklog.npz", .interpolator = Interpolator::linear, .filter = f};
    CHECK(io::parse_scenario(io::save_scenario(joint), "saved.toml").task == joint.task);
  }
}

TEST_CASE(
    "check_recording: short recordings, wrong columns and impossible filters fail at "
    "their key",
    "[io][scenario][filter]") {
  const std::string joint = "type = \"joint_trajectory_tracking\"\nfile = \"rec.sklog.npz\"\n";
  const std::string task = "type = \"trajectory_tracking\"\nfile = \"rec.sklog.npz\"\n";
  CHECK(recording_error(with_task(joint), recording(101, 2)) == "(no error)");
  CHECK(recording_error(with_task(joint), recording(1, 2)) ==
        "f.toml:13:8: task.file: the recording has 1 sample; a tracking task needs at least 2");
  CHECK(recording_error(with_task(joint), recording(101, 7)) ==
        "f.toml:13:8: task.file: the recording's 'q' channel has 7 columns, expected 2 (one per "
        "joint of the arm)");
  CHECK(recording_error(with_task(task), recording(1, 7)) ==
        "f.toml:13:8: task.file: the recording has 1 sample; a tracking task needs at least 2");
  StateLog no_tip;
  (void)no_tip.add_channel({.name = "q", .width = 2});
  for (int k = 0; k < 3; ++k)
    no_tip.begin_frame(0.1 * k);
  CHECK(recording_error(with_task(task), no_tip) ==
        "f.toml:13:8: task.file: the recording has no 'tip' channel");

  // A sample every 0.02 s: Nyquist 25 Hz.
  CHECK(recording_error(joint_track("{ kind = \"lowpass\", cutoff_hz = 24.9 }"),
                        recording(101, 2)) == "(no error)");
  CHECK(recording_error(joint_track("{ kind = \"lowpass\", cutoff_hz = 25 }"), recording(101, 2)) ==
        "f.toml:14:42: task.filter.cutoff_hz: expected a cutoff below the recording's Nyquist "
        "frequency 25 Hz (a sample every 0.02 s), got 25");
  CHECK(recording_error(joint_track("{ kind = \"butterworth\", cutoff_hz = 30, order = 2 }"),
                        recording(101, 2)) ==
        "f.toml:14:46: task.filter.cutoff_hz: expected a cutoff below the recording's Nyquist "
        "frequency 25 Hz (a sample every 0.02 s), got 30");
  CHECK(recording_error(joint_track("{ kind = \"butterworth\", cutoff_hz = 5, order = 4 }"),
                        recording(12, 2)) ==
        "f.toml:14:57: task.filter.order: expected an order below a third of the recording's 12 "
        "samples (3·order are padded at each end), got 4");
  CHECK(recording_error(joint_track("{ kind = \"moving_average\", window = 101 }"),
                        recording(101, 2)) == "(no error)");
  CHECK(recording_error(joint_track("{ kind = \"moving_average\", window = 103 }"),
                        recording(101, 2)) ==
        "f.toml:14:46: task.filter.window: expected a window of at most the recording's 101 "
        "samples, got 103");
  CHECK(recording_error(joint_track("{ kind = \"savgol\", window = 9 }"), recording(7, 2)) ==
        "f.toml:14:38: task.filter.window: expected a window of at most the recording's 7 "
        "samples, got 9");
}
