#pragma once
/// @file "Did you mean" for a mistyped option or command on the command line: the closest
/// known name by io::close_matches (the matcher the input files' errors use).

#include <string>
#include <string_view>
#include <vector>

namespace skelarm::cli {

/// " (did you mean 'X'?)" for the closest of `candidates`, or "" when none is close enough.
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace skelarm::cli
