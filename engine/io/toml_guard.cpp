#include "engine/io/toml_guard.hpp"

#include <cstdint>
#include <cstdio>
#include <string>
#include <tuple>
#include <utility>
#include <vector>

#include "engine/io/input_error.hpp"
#include "engine/io/toml_depth.hpp"

namespace skelarm::io {

// Input toml++ 3.3 (Debian 12's) cannot take
//
// toml++ 3.3's is_non_ascii_horizontal_whitespace reaches TOML_UNREACHABLE
// (__builtin_unreachable: undefined behaviour, also in Debian's compiled library) for most code
// points of its lookup blocks 0, 11 and 63 — U+00A1..U+0499, U+2C5E..U+3057 and
// U+FB26..U+FEFF, the whitespace U+3000 and U+FEFF aside (marzer/tomlplusplus#190, #295; fixed
// by #305 after 3.3). The parser asks it about every character outside strings and comments
// ("dt = 0.002°"), about the character after a backslash in a multi-line basic string, and
// about the first one after a line-ending backslash. guard_toml finds those spots with a small
// lexer (strings and comments) before toml++ sees the text: a non-ASCII code point outside
// strings and comments (never valid TOML) and an unsafe one after a backslash (never a valid
// escape) become U+0001, at the same line and column, so that toml++ reports its error there,
// which parse_guarded words for the real character. The one valid document refused is an
// unsafe code point right after a line-ending backslash.
//
// (toml++ 3.3 also states parser preconditions that malformed input breaks, "[&" or "a = [ }",
// as TOML_ASSERT_ASSUME; Debian's library is built by GCC without assertions, where that is a
// no-op and the input is reported as the error it is.)

namespace {

/// 1-based line and column of a source region's start; (1, 1) when toml++ has none.
std::pair<int, int> position(const toml::source_region& region) {
  if (region.begin.line == 0) return {1, 1};
  return {static_cast<int>(region.begin.line), static_cast<int>(region.begin.column)};
}

constexpr char kPlaceholder = '\x01';

/// The code point whose UTF-8 sequence starts at text[i] (a byte >= 0x80) and its length in
/// bytes; {0, 1} for a malformed sequence (toml++ reports those itself).
std::pair<char32_t, std::size_t> decode_utf8(std::string_view text, std::size_t i) {
  const auto lead = static_cast<unsigned char>(text[i]);
  const std::size_t len = lead >= 0xF8   ? 0
                          : lead >= 0xF0 ? 4
                          : lead >= 0xE0 ? 3
                          : lead >= 0xC0 ? 2
                                         : 0;
  if (len == 0 || i + len > text.size()) return {0, 1};
  char32_t cp = lead & (0x7Fu >> len);
  for (std::size_t k = 1; k < len; ++k) {
    const auto b = static_cast<unsigned char>(text[i + k]);
    if ((b & 0xC0) != 0x80) return {0, 1};
    cp = (cp << 6) | (b & 0x3Fu);
  }
  return {cp, len};
}

/// toml++ 3.3's is_non_ascii_horizontal_whitespace(c): {whether c is such whitespace,
/// whether the lookup works for c}.
std::pair<bool, bool> toml_non_ascii_space(char32_t c) {
  if (c < 0xA0 || c > 0xFEFF) return {false, true};
  const std::uint64_t block = (c - 0xA0u) / 0x3FAu;
  if ((std::uint64_t{1} << block) & 0x7FFFFFFFFFFFF75Eull) return {false, true};
  if (c == 0xA0 || c == 0x3000 || c == 0xFEFF) return {true, true};
  if (block == 5) return {c == 0x1680 || c == 0x180E, true};
  if (block == 7)
    return {(c >= 0x2000 && c <= 0x200B) || (c >= 0x205F && c <= 0x2060) || c == 0x202F, true};
  return {false, false};
}

/// A code point guard_toml replaced by kPlaceholder, and what to say when toml++ stops there.
struct Replaced {
  int line{1};
  int column{1};
  std::string message;
};

struct Guarded {
  std::string text;  ///< what toml++ may parse, when changed (else the input itself)
  bool changed{false};
  std::vector<Replaced> replaced;
};

/// The lexer of guard_toml: one pass over the text, one method per lexical state.
class TomlGuard {
 public:
  explicit TomlGuard(std::string_view text) : text_(text) {}

  Guarded run() {
    const std::size_t first = text_.substr(0, 3) == "\xEF\xBB\xBF" ? 3 : 0;  // toml++ skips a BOM
    for (i_ = first; i_ < text_.size(); ++i_) {
      const auto c = static_cast<unsigned char>(text_[i_]);
      ++column_;
      if (c == '\n') {
        ++line_;
        column_ = 0;
        if (in_ == In::comment || in_ == In::basic || in_ == In::literal) in_ = In::code;
        continue;
      }
      std::size_t len = 1;  // of the code point at i_
      char32_t cp = c;
      if (c >= 0x80) {
        std::tie(cp, len) = decode_utf8(text_, i_);
        if (cp == 0) continue;  // malformed: toml++'s own error
      }
      step(c, cp, len);
      i_ += len - 1;
    }
    if (g_.changed) g_.text.append(text_.substr(copied_));
    return std::move(g_);
  }

 private:
  enum class In { code, comment, basic, ml_basic, literal, ml_literal };

  void step(unsigned char c, char32_t cp, std::size_t len) {
    switch (in_) {
      case In::code:
        code(c, len);
        break;
      case In::comment:
        break;
      case In::basic:
        basic(c);
        break;
      case In::literal:
        if (c == '\'') in_ = In::code;
        break;
      case In::ml_literal:
      case In::ml_basic:
        if (trimming_ && trimmed(c, cp, len)) break;
        multi_line(c);
        break;
    }
  }

  /// Outside strings and comments: only ASCII; a comment or a string may start.
  void code(unsigned char c, std::size_t len) {
    if (c >= 0x80) {
      replace(i_, len, column_,
              "unexpected character '" + shown(i_, len) +
                  "'; outside strings and comments TOML allows only ASCII characters");
    } else if (c == '#') {
      in_ = In::comment;
    } else if (c == '"' || c == '\'') {
      const bool multi = run_of(i_, static_cast<char>(c)) >= 3;
      in_ = c == '"' ? (multi ? In::ml_basic : In::basic) : (multi ? In::ml_literal : In::literal);
      if (multi) {
        i_ += 2;
        column_ += 2;
      }
    }
  }

  void basic(unsigned char c) {
    if (c == '\\' && i_ + 1 < text_.size() && text_[i_ + 1] != '\n' &&
        static_cast<unsigned char>(text_[i_ + 1]) < 0x80) {
      ++i_;  // an escaped ASCII character, '"' among them
      ++column_;
    } else if (c == '"') {
      in_ = In::code;
    }
  }

  /// After a line-ending backslash: whether the character is blank space toml++ skips; a code
  /// point its whitespace lookup cannot take is replaced.
  bool trimmed(unsigned char c, char32_t cp, std::size_t len) {
    if (c == ' ' || c == '\t' || c == '\r') return true;
    const auto [space, works] = toml_non_ascii_space(cp);
    if (space) return true;
    if (!works) {
      char code[16];
      std::snprintf(code, sizeof code, "\\u%04X", static_cast<unsigned>(cp));
      replace(i_, len, column_,
              "the TOML library (toml++ 3.3) cannot read '" + shown(i_, len) +
                  "' as the first character after a line-ending backslash; put it on the "
                  "backslash's line or write it as " +
                  code);
    }
    trimming_ = false;
    return false;
  }

  void multi_line(unsigned char c) {
    const char quote = in_ == In::ml_basic ? '"' : '\'';
    if (c == static_cast<unsigned char>(quote)) {
      const std::size_t n = run_of(i_, quote);
      if (n >= 3) in_ = In::code;
      i_ += n - 1;
      column_ += static_cast<int>(n - 1);
    } else if (c == '\\' && in_ == In::ml_basic) {
      multi_line_escape();
    }
  }

  /// A backslash in a multi-line basic string: a line-ending one, or an escape whose
  /// character toml++ cannot look up.
  void multi_line_escape() {
    std::size_t k = i_ + 1;
    while (k < text_.size() && (text_[k] == ' ' || text_[k] == '\t'))
      ++k;
    if (k < text_.size() && (text_[k] == '\n' || text_[k] == '\r')) {
      trimming_ = true;  // the blanks up to the line break are skipped by trimmed()
      return;
    }
    if (i_ + 1 >= text_.size() || text_[i_ + 1] == '\n') return;
    ++column_;
    if (static_cast<unsigned char>(text_[i_ + 1]) < 0x80) {
      ++i_;
      return;
    }
    const auto [next, next_len] = decode_utf8(text_, i_ + 1);
    if (next != 0 && !toml_non_ascii_space(next).second)
      replace(i_ + 1, next_len, column_,
              "Error while parsing string: unknown escape sequence '\\" + shown(i_ + 1, next_len) +
                  "'");
    i_ += next == 0 ? 1 : next_len;
  }

  void replace(std::size_t at, std::size_t len, int col, std::string message) {
    g_.text.append(text_.substr(copied_, at - copied_));
    g_.text += kPlaceholder;
    copied_ = at + len;
    g_.changed = true;
    g_.replaced.push_back({line_, col, std::move(message)});
  }
  std::string shown(std::size_t at, std::size_t len) const {
    return std::string(text_.substr(at, len));
  }
  std::size_t run_of(std::size_t i, char q) const {
    std::size_t n = 0;
    while (i + n < text_.size() && text_[i + n] == q)
      ++n;
    return n;
  }

  std::string_view text_;
  Guarded g_;
  In in_{In::code};
  bool trimming_{false};  // after a line-ending backslash in a multi-line basic string
  int line_{1};
  int column_{0};          // of text_[i_], in code points (as toml++ counts)
  std::size_t copied_{0};  // text_[0, copied_) is in g_.text (once changed)
  std::size_t i_{0};
};

Guarded guard_toml(std::string_view text) {
  return TomlGuard(text).run();
}

/// toml::parse, its error an InputError (told in guard_toml's words where it replaced a
/// character).
toml::table parse_guarded(std::string_view text, const std::string& source_name, const Guarded& g) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    const auto [line, column] = position(e.source());
    for (const Replaced& r : g.replaced)
      if (r.line == line && r.column == column)
        throw InputError(source_name, line, column, "", r.message);
    throw InputError(source_name, line, column, "", std::string(e.description()));
  }
}

}  // namespace

toml::table parse_untrusted_toml(std::string_view text, const std::string& source_name) {
  check_toml_depth(text, source_name);  // before toml++ recurses once per level
  const Guarded g = guard_toml(text);
  return parse_guarded(g.changed ? std::string_view(g.text) : text, source_name, g);
}

}  // namespace skelarm::io
