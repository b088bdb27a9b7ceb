#include "did_you_mean.hpp"

#include "engine/io/suggest.hpp"

namespace skelarm::cli {

std::string did_you_mean(std::string_view word, const std::vector<std::string>& candidates) {
  const std::vector<std::string_view> names(candidates.begin(), candidates.end());
  const std::vector<std::string_view> close = io::close_matches(word, names);
  return close.empty() ? std::string() : " (did you mean '" + std::string(close.front()) + "'?)";
}

}  // namespace skelarm::cli
