#include "cli_values.hpp"

#include <charconv>
#include <cmath>
#include <limits>
#include <vector>

namespace skelarm::cli {
namespace {

std::string quoted(std::string_view s) {
  std::string out = "\"";
  out += s;
  return out += '"';
}

std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t'))
    s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t'))
    s.remove_suffix(1);
  return s;
}

/// Whole-string number; nullopt-like false when `s` is not exactly one finite number.
bool to_double(std::string_view s, double& out) {
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  if (s.empty()) return false;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), out);
  return res.ec == std::errc() && res.ptr == s.data() + s.size() && std::isfinite(out);
}

std::vector<std::string_view> split(std::string_view text) {
  std::vector<std::string_view> items;
  std::size_t start = 0;
  while (true) {
    const std::size_t comma = text.find(',', start);
    items.push_back(
        trim(text.substr(start, comma == std::string_view::npos ? comma : comma - start)));
    if (comma == std::string_view::npos) break;
    start = comma + 1;
  }
  return items;
}

}  // namespace

void ValueParser::fail(std::string_view option, const std::string& message) const {
  std::string out = context_.empty() ? std::string() : context_ + ": ";
  out += option;
  out += ": ";
  throw UsageError(out + message);
}

Eigen::VectorXd ValueParser::list(std::string_view option, const std::string& text, std::size_t n,
                                  std::string_view what_n) const {
  const std::vector<std::string_view> items = split(text);
  if (items.size() != n) {
    std::string msg = "expected " + std::to_string(n) + (n == 1 ? " value" : " values");
    if (!what_n.empty()) msg.append(" (").append(what_n).append(")");
    msg += ", got " + std::to_string(items.size()) + " (" + quoted(text) + ")";
    fail(option, msg);
  }
  Eigen::VectorXd v(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i) {
    double x = 0;
    if (!to_double(items[i], x))
      fail(option, "expected a finite number, got " + quoted(items[i]) + " (value " +
                       std::to_string(i + 1) + " of " + quoted(text) + ")");
    v[static_cast<Eigen::Index>(i)] = x;
  }
  return v;
}

double ValueParser::number_at_least(std::string_view option, const std::string& text,
                                    double min) const {
  double x = 0;
  if (!to_double(trim(text), x) || !(x >= min)) {
    char buf[32];
    const auto res = std::to_chars(buf, buf + sizeof buf, min);
    fail(option, "expected a number >= " + std::string(buf, res.ptr) + ", got " + quoted(text));
  }
  return x;
}

int ValueParser::integer_at_least(std::string_view option, const std::string& text, int min) const {
  std::string_view s = trim(text);
  if (!s.empty() && s.front() == '+') s.remove_prefix(1);
  int x = 0;
  const auto res = std::from_chars(s.data(), s.data() + s.size(), x);
  if (s.empty() || res.ec != std::errc() || res.ptr != s.data() + s.size() || x < min)
    fail(option, "expected an integer >= " + std::to_string(min) + ", got " + quoted(text));
  return x;
}

}  // namespace skelarm::cli
