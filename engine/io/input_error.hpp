#pragma once
/// @file The one exception type of skelarm::io: bad input, located in its file.

#include <stdexcept>
#include <string>

namespace skelarm::io {

/// Bad input found while reading a file: a TOML syntax error, an unknown key, a value of the
/// wrong type or out of range, a missing required key, or an unreadable file.
///
/// what() is "file:line:column: key.path: message", e.g.
/// "reach.toml:31:6: skeleton.link[1].mass: expected a number >= 0, got -1". The key path is
/// left out when there is none (syntax errors), and line:column when there is no position
/// (a file that cannot be read).
class InputError : public std::runtime_error {
 public:
  /// `line` and `column` are 1-based; 0 means "no position".
  InputError(std::string file, int line, int column, std::string key_path, std::string message);

  /// The file (or source name) as the caller named it.
  const std::string& file() const noexcept { return file_; }
  /// 1-based line, 0 when the error has no position.
  int line() const noexcept { return line_; }
  /// 1-based column, 0 when the error has no position.
  int column() const noexcept { return column_; }
  /// Dotted key path with 0-based array indices ("skeleton.link[1].mass"); may be empty.
  const std::string& key_path() const noexcept { return key_path_; }
  /// What was expected and what was found, without the location prefix.
  const std::string& message() const noexcept { return message_; }

 private:
  std::string file_;
  int line_;
  int column_;
  std::string key_path_;
  std::string message_;
};

/// Where a value was read: file, 1-based line and column (0 = no position) and key path —
/// so that a later check (a threshold's metric, say) can fail at the value's place.
struct SourceLocation {
  std::string file;
  int line{0};
  int column{0};
  std::string key_path;
  bool operator==(const SourceLocation&) const = default;
  /// Throws the InputError "file:line:column: key.path: message" at this place.
  [[noreturn]] void fail(const std::string& message) const;
};

}  // namespace skelarm::io
