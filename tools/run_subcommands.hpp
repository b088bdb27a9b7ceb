#pragma once
/// @file The run-family subcommands of the CLI: run, rerun, batch, export, export-config.

#include <CLI/CLI.hpp>
#include <functional>

namespace skelarm::cli {

/// Registers the subcommands on `app`; returns a function that, after parsing, runs the one
/// that was chosen (returning its exit code) or returns -1 when none of them was.
std::function<int()> add_run_subcommands(CLI::App& app);

/// `skelarm` with no arguments: run the built-in default scenario into ./out/reach/.
int run_default();

}  // namespace skelarm::cli
