#include "engine/io/suggest.hpp"

#include <algorithm>
#include <utility>

namespace skelarm::io {
namespace {

/// Levenshtein distance (insertions, deletions, substitutions).
std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j)
    row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

}  // namespace

std::string in_quotes(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out += '"';
}

/// The candidates that `name` probably meant: a small edit distance away, or `name` being the
/// last dotted segment of a candidate. Closest first.
std::vector<std::string_view> close_matches(std::string_view name,
                                            const std::vector<std::string_view>& candidates) {
  constexpr std::size_t kLongest = 200;  // bounds the quadratic distance on hostile input
  std::vector<std::pair<std::size_t, std::string_view>> scored;
  if (name.empty() || name.size() > kLongest) return {};
  const std::size_t limit = std::max<std::size_t>(2, name.size() / 4);
  for (std::string_view c : candidates) {
    const std::size_t d = edit_distance(name, c);
    const bool suffix = c.size() > name.size() && c.substr(c.size() - name.size()) == name &&
                        c[c.size() - name.size() - 1] == '.';
    if (d <= limit || suffix) scored.emplace_back(suffix ? 0 : d, c);
  }
  std::stable_sort(scored.begin(), scored.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  std::vector<std::string_view> out;
  for (const auto& s : scored)
    if (out.size() < 4) out.push_back(s.second);
  return out;
}

std::string did_you_mean(const std::vector<std::string_view>& matches) {
  std::string out = "did you mean ";
  for (std::size_t i = 0; i < matches.size(); ++i)
    out += (i == 0 ? "" : i + 1 == matches.size() ? " or " : ", ") + in_quotes(matches[i]);
  return out + "?";
}

}  // namespace skelarm::io
