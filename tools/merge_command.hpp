#pragma once
/// @file `skelarm merge DIR… --out DIR`: gather the shard manifests and run folders of one
/// sweep, check that every run is there exactly once, and write the sweep's products
/// (summary.json, junit.xml, summary.md, index.html) into a batch folder.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <utility>
#include <vector>

namespace skelarm::cli {

/// How a merge treats gaps and what it prints.
struct MergeOptions {
  bool allow_missing{false};  ///< merge what is there when runs are missing
  bool quiet{false};          ///< only problems on stderr
};

/// Merge the shards found directly in each of `dirs` into `out` (claimed as a batch folder).
/// Exit 0 when every merged run passed, 1 when a run is missing or duplicated (nothing written
/// then, unless allow_missing merges the runs that are there; duplicates are never merged) or a
/// merged run failed; throws io::InputError
/// (exit 2) for manifests of different sweeps or a folder without any.
int merge_shards(const std::vector<std::filesystem::path>& dirs, const std::filesystem::path& out,
                 const MergeOptions& options);

/// Registers `merge` on `app`; the function runs it once parsing chose it.
std::pair<CLI::App*, std::function<int()>> add_merge(CLI::App& app);

}  // namespace skelarm::cli
