#pragma once
/// @file Parameter sweeps: the `[sweep]` table of a scenario (or of a separate sweep file),
/// its expansion into numbered runs, and the ordinary scenario of each run.
///
///     [sweep]
///     mode = "grid"                 # "grid" (cartesian product, default) or "zip"
///     samples = 20                  # draws of the random axes (required when there are any)
///     seed = 7                      # of the random draws (default 0)
///     "controller.kp" = [100, 200, 400]                                  # a list
///     "controller.model_error.mass_scale" = { from = 0.8, to = 1.2, count = 5 }  # a range
///     "skeleton.link[1].mass" = { uniform = [0.8, 1.2] }                 # a random draw
///     "simulator.dt" = { normal = [0.002, 0.0001] }
///
/// Lists and ranges are the deterministic axes. Under "grid" the runs are their cartesian
/// product, the first axis varying slowest, times `samples` when there are random axes (the
/// sample number varying fastest). Under "zip" every deterministic axis has the same length L
/// and run k takes the k-th value of each; `samples` then defaults to L and must equal it
/// (with only random axes, there are `samples` runs).
///
/// A random value is a pure function of (seed, run index, axis), so a run's values do not depend
/// on which shard or machine expands it. Run i is computed from i alone (no table of runs): a
/// 100 000-run sweep costs nothing to hold.

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <variant>
#include <vector>

#include "engine/io/input_error.hpp"
#include "engine/io/scenario.hpp"

namespace skelarm::io {

/// A TOML scalar a sweep assigns: an integer, a float, a boolean or a string.
using SweepValue = std::variant<std::int64_t, double, bool, std::string>;

/// The text of a value in a run's name and listings ("200", "0.9", "true", "rk4").
std::string sweep_value_text(const SweepValue& v);

/// How one swept key takes its values.
enum class SweepAxisKind { list, range, uniform, normal };

/// One swept key.
struct SweepAxis {
  std::string key_path;  ///< "controller.kp", "skeleton.link[1].mass"
  SweepAxisKind kind{SweepAxisKind::list};
  std::vector<SweepValue> values;  ///< list and range: every value, in order
  double a{0.0};                   ///< uniform: low; normal: mean
  double b{0.0};                   ///< uniform: high; normal: standard deviation
  SourceLocation where;            ///< the entry in the sweep table
  std::string label;               ///< the name part ("kp"); unique among the axes

  /// A list or a range.
  bool deterministic() const { return kind == SweepAxisKind::list || kind == SweepAxisKind::range; }
};

/// "grid" (cartesian product) or "zip" (element-wise).
enum class SweepMode { grid, zip };

/// A parsed `[sweep]` table.
struct SweepSpec {
  std::vector<SweepAxis> axes;
  SweepMode mode{SweepMode::grid};
  std::size_t samples{0};  ///< draws of the random axes (0 when there are none)
  std::uint64_t seed{0};
  SourceLocation where;  ///< the table
};

/// One expanded run.
struct SweepRun {
  std::size_t index{0};
  std::string name;  ///< "kp-200__mass_scale-0.9", "kp-200__sample-03"; unique in the sweep
  /// One value per axis, in the axes' order.
  std::vector<SweepValue> values;
};

/// A sweep over one scenario: the base scenario text (its `[sweep]` removed) and the spec.
class Sweep {
 public:
  /// The sweep of `scenario_file`: its own `[sweep]` table, or the one of `sweep_file` when
  /// given (which then holds a `[sweep]` table and nothing else, and the scenario none).
  /// Checks the spec, the base scenario, and every axis' extreme values substituted alone into
  /// the base; throws a located InputError otherwise.
  static Sweep load(const std::filesystem::path& scenario_file,
                    const std::optional<std::filesystem::path>& sweep_file = std::nullopt);

  /// The texts of a sweep (what a shard manifest carries): the scenario text named
  /// `source_name`, and when the `[sweep]` came from a separate file, its text and name. Checks
  /// as load() does; `base_dir` resolves task files (an empty one skips reading them, so that
  /// a sweep can be re-expanded away from its input files).
  struct Texts {
    std::string scenario;              ///< the scenario file's text
    std::string source_name;           ///< its name in messages
    std::optional<std::string> sweep;  ///< the --sweep file's text, when one was given
    std::string sweep_source_name;     ///< its name in messages
    std::filesystem::path base_dir;    ///< where task files are found ("" = not read)
  };
  /// The sweep of `texts` (see Texts); throws a located InputError.
  static Sweep from_texts(const Texts& texts);

  const SweepSpec& spec() const { return spec_; }
  /// The number of runs.
  std::size_t size() const { return size_; }
  /// Run `index` (< size()).
  SweepRun run(std::size_t index) const;
  /// The ordinary scenario of a run: the base with the run's values; named by the run.
  Scenario scenario(const SweepRun& run) const;
  /// The base scenario (no values substituted).
  const Scenario& base() const { return base_; }

 private:
  Sweep() = default;
  SweepValue value_of(const SweepAxis& axis, std::size_t axis_number, std::size_t index,
                      std::size_t position) const;
  std::string name_of(const SweepRun& run, std::size_t sample) const;
  std::vector<SweepValue> extremes(std::size_t axis_number) const;
  void check_extremes() const;

  SweepSpec spec_;
  std::size_t size_{0};
  std::vector<std::size_t> strides_;  // grid: the index stride of each deterministic axis
  std::string base_text_;             // the scenario text with its [sweep] lines blanked
  std::string source_name_;
  std::filesystem::path base_dir_;
  Scenario base_;
};

/// Parse a `[sweep]` table from TOML text (internal; exposed for tests): `source_name` is the
/// file messages name. Throws a located InputError.
SweepSpec parse_sweep_table(std::string_view toml_text, const std::string& source_name);

}  // namespace skelarm::io
