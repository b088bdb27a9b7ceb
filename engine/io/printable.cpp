#include "engine/io/printable.hpp"

#include <cstdio>

#include "engine/io/input_file.hpp"

namespace skelarm::io {

namespace {

std::string hex_escape(const char* format, unsigned value) {
  char buf[16];
  std::snprintf(buf, sizeof buf, format, value);
  return buf;
}

/// Length of the valid UTF-8 sequence at the start of `rest`, 0 when it is not one.
std::size_t valid_sequence(std::string_view rest) {
  for (std::size_t n = 1; n <= 4 && n <= rest.size(); ++n)
    if (is_valid_utf8(rest.substr(0, n))) return n;
  return 0;
}

}  // namespace

std::string printable(std::string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size();) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c < 0x80) {
      const bool control = (c < 0x20 && c != '\n' && c != '\t') || c == 0x7F;
      out += control ? hex_escape("\\x%02x", c) : std::string(1, static_cast<char>(c));
      ++i;
      continue;
    }
    const std::size_t n = valid_sequence(text.substr(i));
    if (n == 0) {
      out += hex_escape("\\x%02x", c);
      ++i;
    } else if (n == 2 && c == 0xC2 && static_cast<unsigned char>(text[i + 1]) < 0xA0) {
      out += hex_escape("\\u%04x", static_cast<unsigned char>(text[i + 1]));  // C1 control
      i += 2;
    } else {
      out.append(text.substr(i, n));
      i += n;
    }
  }
  return out;
}

}  // namespace skelarm::io
