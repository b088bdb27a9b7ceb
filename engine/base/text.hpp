#pragma once
/// @file Number formatting for messages and text output.

#include <charconv>
#include <string>

namespace skelarm {

/// The shortest text that reads back as exactly `v` ("0.1", "57.3", "1e-09", "inf", "nan").
inline std::string format_number(double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace skelarm
