// libFuzzer target for the scenario loader: skelarm::io::parse_scenario, and the section
// overrides of `skelarm run` (override_section_text).
//
// Contract checked: every input either parses into a Scenario or throws InputError (the one
// documented exception, scenario_file.hpp: "Any input, however malformed, either parses or
// throws InputError"). Anything else escaping (std::invalid_argument, std::out_of_range,
// toml++'s own exceptions, a std::bad_alloc on an input of a few KB, ...), a sanitizer report,
// a failed assertion or a hang is a finding. base_dir stays empty, so the loader does not
// touch the file system.
//
// Oracles for inputs that parse:
//  - round trip (scenario_file.hpp: load(save(s)) == s): save_scenario(s) parses again into a
//    Scenario equal to s, and saving that gives the same text again;
//  - the arm and start state build from what the loader accepted (the loader range-checks
//    every value, so build_arm must not reject it);
//  - when that is cheap (few joints, a short reference, a small MPC), build_run builds the
//    whole run (a 5-frame recording stands in for task.file) and the controller takes one
//    step, under the sanitizers; build_run may reject with its documented
//    std::invalid_argument (with SKELARM_FUZZ_STRICT=1 that is a finding too);
//  - differential: parse_robot_file reads the same arm and q0 from the same text.
// Rejections must be InputErrors naming kSource with a position inside the text (with
// SKELARM_FUZZ_STRICT=1, one without a position is a finding too). An input that is not a
// scenario is also read as a robot file (robot_file.hpp), with the same contract; and when it
// starts with the header of an overridable section ("[controller]", "[[disturbance]]", ...),
// it is applied with override_section_text to a fixed two-link scenario, with the same
// contract and oracles.

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>

#include "engine/io/input_error.hpp"
#include "engine/io/robot_file.hpp"
#include "engine/io/scenario.hpp"
#include "engine/io/scenario_file.hpp"

namespace {

using skelarm::Scenario;
using skelarm::io::InputError;

/// The name messages use; the scenario's `name` is its stem, so every parse uses it.
const std::string kSource = "fuzz.toml";

/// A two-link scenario, the one overrides are applied to.
constexpr std::string_view kBaseScenario = R"(
[skeleton]
[[skeleton.link]]
length = 1.0
mass = 1.0
inertia = 0.1
com = [0.5, 0.0]
[[skeleton.link]]
length = 0.8
mass = 0.8
inertia = 0.05
limits = [-90.0, 60.0]
[task]
type = "joint_reaching"
q_target = [10.0, 20.0]
[controller]
type = "joint_pd"
)";

/// The scenario overrides are applied to.
const Scenario& base_scenario() {
  static const Scenario s = skelarm::io::parse_scenario(kBaseScenario, kSource);
  return s;
}

/// Report a broken oracle (libFuzzer saves the input as crash-*). `detail`: the saved text or
/// the error message.
[[noreturn]] void finding(const char* what, const std::string& detail) {
  std::fprintf(stderr, "scenario_fuzz: ORACLE FAILURE: %s\n--- detail ---\n%s\n---\n", what,
               detail.c_str());
  std::fflush(stderr);
  std::abort();
}

/// SKELARM_FUZZ_STRICT=1: an InputError without a position is a finding too. Only the loader's
/// last-resort wrapper (an engine constructor rejecting what the located checks let through)
/// throws one, which the contract allows but the spec's "names the file, line, column" does
/// not want.
bool strict() {
  static const bool on = [] {
    const char* v = std::getenv("SKELARM_FUZZ_STRICT");
    return v && *v && std::string_view(v) != "0";
  }();
  return on;
}

/// The documented shape of a rejection: named after the source, positioned inside the text.
void check_error(const InputError& e, std::string_view text) {
  if (e.file() != kSource) finding("InputError names another file", e.what());
  const auto lines = static_cast<int>(std::count(text.begin(), text.end(), '\n')) + 1;
  if (e.line() < 0 || e.column() < 0 || e.line() > lines ||
      static_cast<std::size_t>(e.column()) > text.size() + 1)
    finding("InputError position outside the text", e.what());
  if ((e.line() == 0) != (e.column() == 0)) finding("InputError with half a position", e.what());
  if (strict() && e.line() == 0) finding("InputError without a position", e.what());
}

/// Whether building `s` is cheap enough for a fuzz iteration: few joints, a short sampled
/// reference, a small MPC. (Very long references are rejected up front by the engine, so they
/// are cheap again.)
bool cheap_to_build(const Scenario& s) {
  if (s.skeleton.links.size() > 6) return false;
  if (const skelarm::TaskToJoints* to = skelarm::task_to_joints(s.task)) {
    const double samples = s.task.duration / to->reference_dt;
    if (samples > 400 && samples < 1e8) return false;
  }
  if (const auto* mpc = std::get_if<skelarm::MpcSettings>(&s.controller.settings))
    if (mpc->horizon > 20 || mpc->max_iter > 50) return false;
  return true;
}

/// A recording for the trajectory-tracking tasks: 5 frames of `tip` and of `q` (n joints).
skelarm::StateLog recording(int n) {
  skelarm::StateLog log;
  const int tip = log.add_channel({"tip", 2, "m", "", {"x", "y"}});
  const int q = log.add_channel({"q", n, "rad", "", skelarm::joint_columns(n)});
  for (int k = 0; k < 5; ++k) {
    log.begin_frame(0.25 * k);
    log.set(tip, Eigen::Vector2d(0.8 + 0.05 * k, 0.9 - 0.05 * k));
    log.set(q, Eigen::VectorXd::Constant(n, 0.1 * k));
  }
  return log;
}

/// Build the run of an accepted scenario and take one control step. build_run documents
/// std::invalid_argument (which SKELARM_FUZZ_STRICT=1 turns into a finding: the loader let
/// through what the engine rejects) and, for a tracking task, the located InputError of a
/// recording that does not fit the task (check_recording: here the fixed 5-sample recording
/// against e.g. a longer filter window); anything else is a finding.
void build(const Scenario& s) {
  if (!cheap_to_build(s)) return;
  const skelarm::StateLog rec = recording(static_cast<int>(s.skeleton.links.size()));
  try {
    skelarm::BuiltRun run = skelarm::build_run(s, &rec);
    Eigen::VectorXd tau = Eigen::VectorXd::Zero(run.plant.dof());
    run.controller->reset(0.0, run.initial);
    run.controller->update(0.0, run.initial);
    run.controller->control(0.0, run.initial, tau);
  } catch (const InputError&) {
    return;  // the recording does not fit the task: the documented rejection
  } catch (const std::invalid_argument& e) {
    if (strict()) finding("build_run rejects a scenario the loader accepted", e.what());
  }
}

/// Differential oracle: a scenario's robot, read by the robot-file reader from the same text,
/// is the same arm (the scenario's, without its simulator gravity) with the same q0.
void check_robot(const Scenario& s, std::string_view text) {
  std::optional<skelarm::io::RobotFile> parsed;
  try {
    parsed = skelarm::io::parse_robot_file(text, kSource);
  } catch (const InputError& e) {
    finding("parse_robot_file rejects the robot of a scenario parse_scenario accepts", e.what());
  }
  const skelarm::io::RobotFile& robot = *parsed;
  Scenario no_gravity = s;
  no_gravity.simulator.gravity.setZero();
  if (!(robot.arm == skelarm::build_arm(no_gravity)))
    finding("parse_robot_file and parse_scenario read different arms",
            skelarm::to_string(robot.arm) + "\nvs\n" +
                skelarm::to_string(skelarm::build_arm(no_gravity)));
  if (robot.q0_deg.size() != s.skeleton.links.size()) finding("q0 count differs", "");
  for (std::size_t i = 0; i < robot.q0_deg.size(); ++i)
    if (robot.q0_deg[i] != s.skeleton.links[i].q0_deg.value_or(0.0))
      finding("parse_robot_file and parse_scenario read different q0", std::to_string(i));
}

/// The oracles for a scenario the loader (or an override) produced.
void check(const Scenario& s) {
  const std::string saved = skelarm::io::save_scenario(s);
  Scenario again;
  try {
    again = skelarm::io::parse_scenario(saved, kSource);
  } catch (const InputError& e) {
    std::fprintf(stderr, "scenario_fuzz: the saved scenario does not load: %s\n", e.what());
    finding("save_scenario wrote a file parse_scenario rejects", saved);
  }
  if (!(again == s)) {
    // Which part, for the report.
    const char* part = again.name != s.name                      ? "name"
                       : !(again.skeleton == s.skeleton)         ? "skeleton"
                       : !(again.initial == s.initial)           ? "initial"
                       : !(again.task == s.task)                 ? "task"
                       : !(again.simulator == s.simulator)       ? "simulator"
                       : !(again.controller == s.controller)     ? "controller"
                       : !(again.disturbances == s.disturbances) ? "disturbances"
                       : !(again.render == s.render)             ? "render"
                                                                 : "report";
    std::fprintf(stderr, "scenario_fuzz: the scenarios differ in %s\n", part);
    finding("parse(save(s)) != s", saved);
  }
  if (skelarm::io::save_scenario(again) != saved) finding("save(parse(save(s))) != save(s)", saved);

  const skelarm::ArmModel arm = skelarm::build_arm(s);
  (void)skelarm::build_initial_state(s, arm);
  (void)skelarm::active_target(s);
  try {
    (void)skelarm::to_run_spec(s);
  } catch (const std::invalid_argument& e) {
    if (strict()) finding("to_run_spec rejects a scenario the loader accepted", e.what());
  }
  build(s);
}

/// The overridable section whose header starts `text` (after blank and comment lines).
std::optional<std::string_view> leading_section(std::string_view text) {
  std::size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if (c == ' ' || c == '\t' || c == '\r' || c == '\n') {
      ++i;
    } else if (c == '#') {
      const std::size_t nl = text.find('\n', i);
      i = nl == std::string_view::npos ? text.size() : nl + 1;
    } else {
      break;
    }
  }
  text.remove_prefix(i);
  text.remove_prefix(std::min(text.find_first_not_of('['), text.size()));
  for (std::string_view name : skelarm::io::kOverridableSections)
    if (text.starts_with(name) && text.size() > name.size() &&
        (text[name.size()] == ']' || text[name.size()] == '.'))
      return name;
  return std::nullopt;
}

}  // namespace

extern "C" int LLVMFuzzerInitialize(int*, char***) {
  (void)base_scenario();  // outside the timed runs; a failure here is a broken harness
  return 0;
}

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  std::optional<Scenario> s;
  try {
    s = skelarm::io::parse_scenario(text, kSource);
  } catch (const InputError& e) {
    check_error(e, text);
    // Maybe a robot file (a scenario without the run), e.g. the reference's simple_robot.toml.
    try {
      const skelarm::io::RobotFile robot = skelarm::io::parse_robot_file(text, kSource);
      (void)robot.q0();
    } catch (const InputError& e2) {
      check_error(e2, text);
    }
    // Not a whole scenario: maybe one section of `skelarm run --task F` and friends.
    if (const auto section = leading_section(text)) {
      Scenario overridden = base_scenario();
      try {
        skelarm::io::override_section_text(overridden, *section, text, kSource);
      } catch (const InputError& e2) {
        check_error(e2, text);
        return 0;  // the documented rejection
      }
      check(overridden);
    }
    return 0;
  }
  // Everything below must succeed for a scenario that parsed: exceptions escape as findings.
  check(*s);
  check_robot(*s, text);
  return 0;
}
