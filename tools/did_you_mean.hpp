#pragma once
/// @file "Did you mean" for a mistyped option or command: the closest known name by edit
/// distance, when it is close enough to be a typo rather than another word.

#include <string>
#include <string_view>
#include <vector>

namespace skelarm::cli {

/// Edit distance: insertions, deletions, substitutions and swaps of two neighbouring
/// characters each cost 1 (the optimal string alignment distance).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word` when its distance is at most max(1, |word| / 3) (ties: the
/// first in `candidates`); empty when none is that close.
std::string closest_name(std::string_view word, const std::vector<std::string>& candidates);

/// " (did you mean 'X'?)" for the closest name, or "" when there is none.
std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates);

}  // namespace skelarm::cli
