#include "engine/io/log_export.hpp"

#include <algorithm>
#include <cmath>
#include <ostream>
#include <string>
#include <string_view>

#include "engine/base/text.hpp"

namespace skelarm::io {
namespace {

std::string column_name(const ChannelInfo& c, int j) {
  if (c.width == 0) return c.name;
  const auto k = static_cast<std::size_t>(j);
  return c.name + "." + (k < c.columns.size() ? c.columns[k] : std::to_string(j + 1));
}

// Whether a spreadsheet would take a text cell starting like `s` for a formula (the OWASP
// CSV-injection list: = + - @ tab carriage return).
bool starts_formula(const std::string& s) {
  return !s.empty() && std::string_view("=+-@\t\r").find(s.front()) != std::string_view::npos;
}

// A text cell (names come from files): a would-be formula is prefixed with ' and quoted, as
// OWASP advises, then quoting per RFC 4180. Number cells never pass through here: -0.5 stays a
// number.
std::string csv_field(const std::string& text) {
  std::string s;
  if (starts_formula(text)) s = '\'';
  s += text;
  if (!starts_formula(text) && s.find_first_of(",\"\n\r") == std::string::npos) return s;
  std::string q = "\"";
  for (char c : s)
    q += c == '"' ? std::string("\"\"") : std::string(1, c);
  return q + "\"";
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (unsigned char c : s) {
    switch (c) {
      case '"':
        out += "\\\"";
        break;
      case '\\':
        out += "\\\\";
        break;
      case '\n':
        out += "\\n";
        break;
      case '\r':
        out += "\\r";
        break;
      case '\t':
        out += "\\t";
        break;
      default:
        if (c < 0x20) {
          static const char* hex = "0123456789abcdef";
          out += "\\u00";
          out += hex[c >> 4];
          out += hex[c & 15];
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  return out + "\"";
}

struct JsonNumbers {
  std::size_t non_finite{0};
  std::string operator()(double v) {
    if (std::isfinite(v)) return format_number(v);
    ++non_finite;
    return "null";
  }
};

}  // namespace

void export_csv(const StateLog& log, std::ostream& out) {
  out << "time";
  for (const ChannelInfo& c : log.channels())
    for (int j = 0; j < std::max(c.width, 1); ++j)
      out << ',' << csv_field(column_name(c, j));
  out << '\n';
  for (std::size_t k = 0; k < log.frames(); ++k) {
    out << format_number(log.time()[k]);
    for (int c = 0; c < static_cast<int>(log.channels().size()); ++c)
      for (double v : log.at(c, k))
        out << ',' << format_number(v);
    out << '\n';
  }
}

void export_json(const StateLog& log, std::ostream& out) {
  JsonNumbers num;
  out << "{\n  \"schema_version\": 1,\n  \"producer\": " << json_string(log.producer)
      << ",\n  \"created_at\": " << json_string(log.created_at)
      << ",\n  \"frames\": " << log.frames() << ",\n  \"time\": [";
  for (std::size_t k = 0; k < log.frames(); ++k)
    out << (k ? ", " : "") << num(log.time()[k]);
  out << "],\n  \"channels\": {";
  for (int c = 0; c < static_cast<int>(log.channels().size()); ++c) {
    const ChannelInfo& info = log.info(c);
    out << (c ? "," : "") << "\n    " << json_string(info.name)
        << ": {\"unit\": " << json_string(info.unit) << ", \"label\": " << json_string(info.label)
        << ", \"columns\": [";
    for (int j = 0; j < std::max(info.width, 1); ++j)
      out << (j ? ", " : "") << json_string(column_name(info, j));
    out << "], \"data\": [";
    for (std::size_t k = 0; k < log.frames(); ++k) {
      out << (k ? ", " : "");
      const auto row = log.at(c, k);
      if (info.width == 0) {
        out << num(row[0]);
        continue;
      }
      out << '[';
      for (Eigen::Index j = 0; j < row.size(); ++j)
        out << (j ? ", " : "") << num(row[j]);
      out << ']';
    }
    out << "]}";
  }
  out << "\n  },\n  \"non_finite\": " << num.non_finite << "\n}\n";
}

}  // namespace skelarm::io
