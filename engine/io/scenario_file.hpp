#pragma once
/// @file Scenario files (spec/scenario-format.md): strict loading with located errors, saving
/// the fully resolved scenario as TOML, and the section overrides of the command line.
///
/// Loading is strict: an unknown section or key, a value of the wrong type or out of range, a
/// vector of the wrong length, a missing required key, or a key that belongs to another task,
/// curve, conversion or controller type is an InputError
/// "file:line:column: key.path: what was expected, what was found". The result is resolved:
/// every key the spec gives a default is filled in (gains per controller type, curve
/// parameters per curve with the period defaulting to the duration, [initial] q from each
/// link's q0 else 0, dq zeros), so save_scenario writes every key explicitly and
/// load(save(s)) == s. Values stay in file units (degrees where the file has degrees; the
/// curve phase is in radians, as in the reference implementation).
///
/// What the data model keeps in a resolved scenario (the canonical form of round trips):
/// - Fields a type does not read keep the value of a default-constructed spec (for example
///   ControllerSpec{}.horizon under computed_torque, and kp/kd under mpc); TaskSpec::curve is
///   CurveParams{} unless the task is a periodic_curve, whose unread fields are
///   default_curve_params(type)'s.
/// - Optional where the spec has no default: a link's q0, a target's tolerance, tau_max
///   (empty = unbounded).
/// - task.file as written (relative paths are relative to the scenario file's folder; see
///   resolve_task_file).
/// - [report.thresholds] in source order; a boolean metric sets `equals` (max stays 0), a
///   numeric one `max`. Keys may be quoted ("endpoint.final_error" = 1e-3) or dotted
///   (endpoint.final_error = 1e-3); the saver writes them quoted.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/io/input_error.hpp"
#include "engine/io/scenario.hpp"

namespace skelarm::io {

/// Load a scenario file. The name is the file's stem; a relative task.file must exist
/// beside the file. Throws InputError on bad input or an unreadable file.
Scenario load_scenario(const std::filesystem::path& file);

/// Parse scenario text. `source_name` is the file name messages use; the scenario's name is
/// its stem ("scenario" when it has none). When `base_dir` is set, task.file must name an
/// existing file (relative paths resolved against base_dir); when it is empty the file
/// system is not touched. Any input, however malformed, either parses or throws InputError.
Scenario parse_scenario(std::string_view toml, const std::string& source_name,
                        const std::filesystem::path& base_dir = {});

/// The fully resolved scenario as TOML: the [skeleton] layout, every key explicit with the
/// names the loader reads, doubles written so that they read back exactly. The name is not
/// written (a file's name is its stem).
std::string save_scenario(const Scenario& s);

/// Write save_scenario(s) to `file` atomically (a temporary file in the same folder, renamed
/// over `file`). Throws std::filesystem::filesystem_error naming `file` when it cannot.
void save_scenario(const Scenario& s, const std::filesystem::path& file);

/// The recording a trajectory_tracking / joint_trajectory_tracking task reads: task.file,
/// relative to `scenario_dir` unless absolute.
std::filesystem::path resolve_task_file(const Scenario& s,
                                        const std::filesystem::path& scenario_dir);

/// Make a relative task.file absolute (relative to `scenario_dir`), e.g. before writing the
/// resolved scenario somewhere else (out/<name>/scenario.toml, a log's embedded config), where
/// the relative path would no longer lead to the recording. Empty and absolute paths stay.
void make_task_file_absolute(Scenario& s, const std::filesystem::path& scenario_dir);

/// The sections override_section can replace.
inline constexpr std::string_view kOverridableSections[] = {
    "initial", "task", "simulator", "controller", "disturbance", "render", "report"};

/// Replace one whole section of `s` with the one in the TOML file `file` (e.g. `--controller
/// F`): keys the file leaves out take their defaults, not the values `s` had. The file must
/// hold that section and nothing else ([controller] may include [controller.model_error];
/// "disturbance" replaces the whole [[disturbance]] list). The section is checked as the
/// loader checks it, against s's skeleton, and errors are located in `file`. A relative
/// task.file in a [task] override is relative to `file` and is stored as an absolute path.
/// Throws InputError; std::invalid_argument for a section name not in kOverridableSections.
void override_section(Scenario& s, std::string_view section, const std::filesystem::path& file);

/// As override_section, from text; `source_name` names it in messages. With `base_dir` set,
/// a relative task.file must exist there and is stored as an absolute path; with it empty
/// task.file is stored as written.
void override_section_text(Scenario& s, std::string_view section, std::string_view toml,
                           const std::string& source_name,
                           const std::filesystem::path& base_dir = {});

/// `--pose a,b,…`: replace initial.q (degrees, one per joint; dq is kept). Throws
/// std::invalid_argument ("--pose: expected 2 values (one per joint), got 3") on a wrong
/// count or a value that is not finite. Angles outside the limits are clamped at build time.
void override_pose(Scenario& s, const std::vector<double>& q_deg);

/// The overrides of `skelarm run`, applied in this order: initial, task, controller, pose.
struct ScenarioOverrides {
  std::optional<std::filesystem::path> initial;     ///< --initial F
  std::optional<std::filesystem::path> task;        ///< --task F
  std::optional<std::filesystem::path> controller;  ///< --controller F
  std::optional<std::vector<double>> pose_deg;      ///< --pose a,b,… (degrees)
};

/// `base` with `overrides` applied; throws as override_section and override_pose.
Scenario apply_overrides(Scenario base, const ScenarioOverrides& overrides);

}  // namespace skelarm::io
