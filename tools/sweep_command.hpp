#pragma once
/// @file `skelarm sweep`: expand a scenario's `[sweep]`, list the runs, or run one shard of them
/// into run folders with a shard manifest.

#include <CLI/CLI.hpp>
#include <functional>
#include <utility>

namespace skelarm::cli {

/// Registers `sweep` on `app`; the function runs it once parsing chose it.
std::pair<CLI::App*, std::function<int()>> add_sweep(CLI::App& app);

}  // namespace skelarm::cli
