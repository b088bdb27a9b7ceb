#include "report/escape.hpp"

namespace skelarm::report {

namespace {

constexpr std::string_view kReplacement = "\xEF\xBF\xBD";  // U+FFFD

/// Length of the valid UTF-8 sequence at s[i] encoding a character XML 1.0 allows, or 0.
std::size_t xml_char_length(std::string_view s, std::size_t i) {
  const auto byte = [&](std::size_t k) { return static_cast<unsigned char>(s[k]); };
  const unsigned char c = byte(i);
  std::size_t len = 0;
  char32_t cp = 0;
  if (c < 0x80) {
    len = 1;
    cp = c;
  } else if ((c & 0xE0) == 0xC0) {
    len = 2;
    cp = c & 0x1F;
  } else if ((c & 0xF0) == 0xE0) {
    len = 3;
    cp = c & 0x0F;
  } else if ((c & 0xF8) == 0xF0) {
    len = 4;
    cp = c & 0x07;
  } else {
    return 0;
  }
  if (i + len > s.size()) return 0;
  for (std::size_t k = 1; k < len; ++k) {
    if ((byte(i + k) & 0xC0) != 0x80) return 0;
    cp = (cp << 6) | (byte(i + k) & 0x3F);
  }
  static constexpr char32_t kMinForLength[] = {0, 0, 0x80, 0x800, 0x10000};
  if (cp < kMinForLength[len] || cp > 0x10FFFF) return 0;  // overlong or out of range
  // XML 1.0 Char: #x9 | #xA | #xD | [#x20-#xD7FF] | [#xE000-#xFFFD] | [#x10000-#x10FFFF]
  const bool allowed = cp == 0x9 || cp == 0xA || cp == 0xD || (cp >= 0x20 && cp <= 0xD7FF) ||
                       (cp >= 0xE000 && cp <= 0xFFFD) || cp >= 0x10000;
  return allowed ? len : 0;
}

/// The reference for one ASCII character under `markup`, or empty when it stays as it is.
std::string_view reference(char c, Markup markup) {
  const bool xml = markup != Markup::html;
  const bool attribute = markup == Markup::xml_attribute;
  switch (c) {
    case '&':
      return "&amp;";
    case '<':
      return "&lt;";
    case '>':
      return "&gt;";
    case '"':
      return "&quot;";
    case '\'':
      return xml ? "&apos;" : "&#39;";
    case '\t':
      return attribute ? "&#9;" : "";
    case '\n':
      return attribute ? "&#10;" : "";
    case '\r':
      return xml ? "&#13;" : "";
    default:
      return "";
  }
}

}  // namespace

std::string escape(std::string_view text, Markup markup) {
  const bool xml = markup != Markup::html;
  std::string out;
  out.reserve(text.size() + text.size() / 8);
  for (std::size_t i = 0; i < text.size();) {
    const std::size_t len = xml ? xml_char_length(text, i) : 1;
    if (len == 0) {
      out += kReplacement;
      ++i;
    } else if (len > 1) {
      out.append(text.substr(i, len));
      i += len;
    } else {
      const std::string_view ref = reference(text[i], markup);
      if (ref.empty())
        out += text[i];
      else
        out += ref;
      ++i;
    }
  }
  return out;
}

}  // namespace skelarm::report
