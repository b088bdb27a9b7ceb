#pragma once
/// @file Suggestions in input error messages: quoting a name, and the close matches of a
/// misspelt one ("did you mean \"endpoint.final_error\"?").

#include <string>
#include <string_view>
#include <vector>

namespace skelarm::io {

/// `s` in double quotes, with `"` and `\` escaped.
std::string in_quotes(std::string_view s);

/// The candidates that `name` probably meant: a small edit distance away, or `name` being the
/// last dotted segment of a candidate. Closest first, at most four.
std::vector<std::string_view> close_matches(std::string_view name,
                                            const std::vector<std::string_view>& candidates);

/// "did you mean \"a\", \"b\" or \"c\"?" for non-empty `matches`.
std::string did_you_mean(const std::vector<std::string_view>& matches);

}  // namespace skelarm::io
