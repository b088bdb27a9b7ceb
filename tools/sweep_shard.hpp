#pragma once
/// @file Which runs of a sweep one shard runs: the shard's index and count from `--shard I/N` or
/// from the job-array variables of the scheduler it runs under, and the partition rule.
///
/// Rule: shard I of N runs the runs whose index ≡ I (mod N). Round-robin rather than contiguous
/// blocks, because a sweep's cost varies along its axes (a horizon or duration axis makes
/// neighbouring runs alike): striding spreads the expensive runs over every shard. The rule
/// depends on nothing but (I, N), so any shard can be rerun alone.

#include <cstddef>
#include <functional>
#include <optional>
#include <string>

namespace skelarm::cli {

/// One shard of a sweep.
struct Shard {
  std::size_t index{0};  ///< 0-based, < count
  std::size_t count{1};
  std::string source;  ///< where it came from: "--shard", "SLURM_ARRAY_TASK_ID", …
  /// Whether run `run_index` belongs to this shard.
  bool has(std::size_t run_index) const { return run_index % count == index; }
};

/// The environment, as a function from a name to its value (std::getenv in the program).
using Environment = std::function<std::optional<std::string>(const std::string&)>;

/// The shard: `--shard I/N` when given; else Slurm's SLURM_ARRAY_TASK_ID with
/// SLURM_ARRAY_TASK_COUNT, _MIN and _STEP; else Kubernetes' JOB_COMPLETION_INDEX with `shards`
/// (--shards N); else the whole sweep (0/1). Throws UsageError on malformed or inconsistent
/// values, naming the option or variable.
Shard resolve_shard(const std::optional<std::string>& shard_option,
                    const std::optional<std::size_t>& shards, const Environment& env);

/// The process environment.
Environment process_environment();

}  // namespace skelarm::cli
