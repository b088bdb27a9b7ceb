#pragma once
/// @file CLI11 validators as --help shows them: the check without its tag, so an option reads
/// `--jobs N` rather than `--jobs N:POSITIVE` (the option's text says what it accepts).

#include <CLI/CLI.hpp>

namespace skelarm::cli {

/// `v` with an empty description: CLI11 then appends nothing to the option's type name.
inline CLI::Validator untagged(CLI::Validator v) {
  v.description("");
  return v;
}

}  // namespace skelarm::cli
