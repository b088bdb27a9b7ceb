#include "engine/io/input_error.hpp"

namespace skelarm::io {
namespace {

std::string format(const std::string& file, int line, int column, const std::string& key_path,
                   const std::string& message) {
  std::string out = file;
  if (line > 0) {
    out += ':';
    out += std::to_string(line);
    out += ':';
    out += std::to_string(column);
  }
  out += ": ";
  if (!key_path.empty()) out += key_path + ": ";
  return out + message;
}

}  // namespace

InputError::InputError(std::string file, int line, int column, std::string key_path,
                       std::string message)
    : std::runtime_error(format(file, line, column, key_path, message)),
      file_(std::move(file)),
      line_(line),
      column_(column),
      key_path_(std::move(key_path)),
      message_(std::move(message)) {}

void SourceLocation::fail(const std::string& message) const {
  throw InputError(file, line, column, key_path, message);
}

}  // namespace skelarm::io
