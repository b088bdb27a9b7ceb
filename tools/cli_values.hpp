#pragma once
/// @file Command-line values: comma-separated number lists and scalars, with one-line errors.

#include <Eigen/Core>
#include <cstddef>
#include <stdexcept>
#include <string>
#include <string_view>

namespace skelarm::cli {

/// Bad command-line usage; the message is one line without the "skelarm: " prefix.
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// An output could not be written (exit code 3).
struct OutputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// Parses option values; every message starts with `context` (the robot file) when it is set,
/// then the option name: "reach.toml: --q: expected 2 values (one per joint), got 3 (\"1,2,3\")".
class ValueParser {
 public:
  explicit ValueParser(std::string context) : context_(std::move(context)) {}

  /// "a,b,c" → finite numbers; exactly `n` of them, `what_n` saying why ("one per joint").
  Eigen::VectorXd list(std::string_view option, const std::string& text, std::size_t n,
                       std::string_view what_n) const;
  /// One finite number >= `min`.
  double number_at_least(std::string_view option, const std::string& text, double min) const;
  /// One integer >= `min`.
  int integer_at_least(std::string_view option, const std::string& text, int min) const;

  /// Throws UsageError("<context>: <option>: <message>").
  [[noreturn]] void fail(std::string_view option, const std::string& message) const;

 private:
  std::string context_;
};

}  // namespace skelarm::cli
