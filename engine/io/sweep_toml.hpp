#pragma once
/// @file The TOML side of sweeps (internal to skelarm::io): where a scenario's `[sweep]` is, the
/// scenario text without it (its lines blanked, so that every other location stays exact), and
/// a scenario with some keys replaced by a run's values.

#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/io/input_error.hpp"
#include "engine/io/scenario.hpp"
#include "engine/io/sweep.hpp"

namespace skelarm::io {

/// One key of a run and its value.
struct SweepAssignment {
  const SweepAxis* axis;
  const SweepValue* value;
};

/// Where the text's `[sweep]` table is, or nullopt when it has none.
std::optional<SourceLocation> sweep_table_location(std::string_view text,
                                                   const std::string& source_name);

/// `text` with every line of its `[sweep]` table (header and entries) made empty.
std::string without_sweep_lines(std::string_view text, const std::string& source_name);

/// Throws a located InputError when a sweep file holds anything but its `[sweep]` table.
void check_only_sweep(std::string_view text, const std::string& source_name);

/// The scenario of `text` (a scenario without `[sweep]`) with each assignment's key set to its
/// value. An error caused by an assigned value is located at that axis' entry in the sweep
/// table ("value V: reason"); `base_dir` resolves task files as in parse_scenario.
Scenario scenario_with(std::string_view text, const std::string& source_name,
                       const std::filesystem::path& base_dir,
                       const std::vector<SweepAssignment>& assignments);

}  // namespace skelarm::io
