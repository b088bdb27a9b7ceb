#pragma once
/// @file `skelarm compare RUN_DIR… [--out DIR] [--labels a,b,…] [--json]`: runs of one task
/// (same arm, same reference) side by side: compare.html, compare.json and overlay plots
/// (plots/*_compare.png). Also what `batch --controller …` writes for each scenario.

#include <CLI/CLI.hpp>
#include <filesystem>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <utility>
#include <vector>

#include "render/backend.hpp"

namespace skelarm::cli {

/// What a comparison is made of and where it goes.
struct CompareRequest {
  std::vector<std::filesystem::path> dirs{};  ///< two or more run folders
  std::vector<std::string> labels{};          ///< one per run; empty = the folder names
  std::filesystem::path out{"out/compare"};   ///< the comparison's folder (replaced whole)
  render::Backend backend{render::Backend::automatic};
  bool plots{true};  ///< draw the overlay plots (needs an off-screen GL context)
};

/// What a written comparison says.
struct CompareOutcome {
  std::filesystem::path out{};    ///< the folder written
  nlohmann::ordered_json json{};  ///< the compare.json document
};

/// Load the runs, check they are of one task, draw the overlays and write the folder (staged,
/// then renamed into place). Throws UsageError for fewer than two runs, labels that are not one
/// per run or not distinct, or an --out that is, holds or lies in one of the run folders;
/// io::InputError for a folder that is no run folder or runs of different tasks ("runs a and b:
/// link 2 length 0.5 vs 0.45"); OutputError when the pictures or files cannot be written.
CompareOutcome write_comparison(const CompareRequest& request);

/// Registers `compare` on `app`; the function runs it once parsing chose it.
std::pair<CLI::App*, std::function<int()>> add_compare(CLI::App& app);

}  // namespace skelarm::cli
