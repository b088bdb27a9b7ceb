#pragma once
/// @file Shard manifests (shard-I-of-N.json, written by `skelarm sweep`) read back for a merge:
/// finding them under folders, reading one, and checking that a set of them covers every run of
/// one sweep exactly once.

#include <cstddef>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/io/sweep.hpp"

namespace skelarm::report {

/// One run a shard manifest lists.
struct ShardRunEntry {
  std::size_t index{0};
  std::string name;
  std::filesystem::path folder;  ///< the run folder: the manifest's folder / its "folder"
  int exit_code{0};
  bool passed{false};
  std::filesystem::path manifest;  ///< the manifest that lists it
};

/// A shard manifest.
struct ShardManifest {
  std::filesystem::path file;
  std::string sweep_id;
  std::size_t runs_total{0};
  std::string scenario;                   ///< the base scenario's name
  nlohmann::ordered_json header;          ///< mode, samples, seed, axes
  std::optional<io::Sweep::Texts> texts;  ///< what re-expands the sweep ("expansion")
  std::vector<ShardRunEntry> runs;
};

/// The shard manifests directly in `dir` (shard-I-of-N.json), sorted by name.
std::vector<std::filesystem::path> find_shard_manifests(const std::filesystem::path& dir);

/// Read one manifest; throws io::InputError ("FILE: key: reason") when it is not one.
ShardManifest read_shard_manifest(const std::filesystem::path& file);

/// Throws io::InputError naming both files unless every manifest has the first one's sweep_id
/// and runs_total.
void check_same_sweep(const std::vector<ShardManifest>& manifests);

/// Which runs a set of manifests holds.
struct RunCoverage {
  /// Per run index: the entry that holds it (nullopt when missing or duplicated).
  std::vector<std::optional<ShardRunEntry>> runs;
  std::vector<std::string> missing;     ///< "NAME (index I)" lines, in index order
  std::vector<std::string> duplicates;  ///< "NAME (index I) in A and B"
};

/// The coverage of `sweep`'s runs by `manifests`. A run is missing when no manifest lists it
/// or its folder has no metrics.json; a listed run whose name is not the expanded one, or an
/// index out of range, is an io::InputError.
RunCoverage run_coverage(const io::Sweep& sweep, const std::vector<ShardManifest>& manifests);

}  // namespace skelarm::report
