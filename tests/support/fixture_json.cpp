#include "support/fixture_json.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

namespace skelarm::test {

namespace {

// Recursive descent over the text; `pos` is the next unread byte.
class Parser {
 public:
  Parser(std::string_view text, const std::string& source) : text_(text), source_(source) {}

  FixtureJson document() {
    FixtureJson v = value();
    skip_space();
    if (pos_ < text_.size()) fail("expected the end of the document");
    return v;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    std::size_t line = 1, column = 1;
    for (std::size_t i = 0; i < pos_ && i < text_.size(); ++i) {
      if (text_[i] == '\n') {
        ++line;
        column = 1;
      } else {
        ++column;
      }
    }
    std::string got = pos_ < text_.size() ? "'" + std::string(1, text_[pos_]) + "'" : "the end";
    throw std::runtime_error(source_ + ":" + std::to_string(line) + ":" + std::to_string(column) +
                             ": " + what + ", got " + got);
  }

  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }

  bool take(char c) {
    skip_space();
    if (pos_ < text_.size() && text_[pos_] == c) {
      ++pos_;
      return true;
    }
    return false;
  }

  void expect(char c, const char* what) {
    if (!take(c)) fail(std::string("expected ") + what);
  }

  bool take_word(std::string_view word) {
    if (text_.substr(pos_, word.size()) != word) return false;
    pos_ += word.size();
    return true;
  }

  FixtureJson value() {
    skip_space();
    if (pos_ >= text_.size()) fail("expected a value");
    const char c = text_[pos_];
    if (c == '{') return FixtureJson(object());
    if (c == '[') return FixtureJson(array());
    if (c == '"') return FixtureJson(string());
    if (take_word("true")) return FixtureJson(true);
    if (take_word("false")) return FixtureJson(false);
    if (take_word("null")) return FixtureJson(nullptr);
    if (c == '-' || (c >= '0' && c <= '9')) return FixtureJson(number());
    fail("expected a value (object, array, string, number, true, false or null)");
  }

  FixtureJson::Object object() {
    FixtureJson::Object members;
    expect('{', "'{'");
    if (take('}')) return members;
    do {
      skip_space();
      if (pos_ >= text_.size() || text_[pos_] != '"') fail("expected a member name in quotes");
      std::string key = string();
      expect(':', "':' after a member name");
      members.emplace_back(std::move(key), value());
    } while (take(','));
    expect('}', "',' or '}' in an object");
    return members;
  }

  FixtureJson::Array array() {
    FixtureJson::Array elements;
    expect('[', "'['");
    if (take(']')) return elements;
    do {
      elements.push_back(value());
    } while (take(','));
    expect(']', "',' or ']' in an array");
    return elements;
  }

  // JSON's number grammar, checked before from_chars converts it (correctly rounded).
  double number() {
    const std::size_t start = pos_;
    auto digits = [&] {
      const std::size_t from = pos_;
      while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9')
        ++pos_;
      return pos_ > from;
    };
    if (pos_ < text_.size() && text_[pos_] == '-') ++pos_;
    if (pos_ < text_.size() && text_[pos_] == '0') {
      ++pos_;
    } else if (!digits()) {
      fail("expected a digit");
    }
    if (pos_ < text_.size() && text_[pos_] == '.') {
      ++pos_;
      if (!digits()) fail("expected a digit after the decimal point");
    }
    if (pos_ < text_.size() && (text_[pos_] == 'e' || text_[pos_] == 'E')) {
      ++pos_;
      if (pos_ < text_.size() && (text_[pos_] == '+' || text_[pos_] == '-')) ++pos_;
      if (!digits()) fail("expected a digit in the exponent");
    }
    double v = 0;
    const auto [end, ec] = std::from_chars(text_.data() + start, text_.data() + pos_, v);
    if (ec != std::errc() || end != text_.data() + pos_) {
      pos_ = start;
      fail("expected a number that fits a double");
    }
    return v;
  }

  unsigned hex4() {
    unsigned code = 0;
    for (int i = 0; i < 4; ++i, ++pos_) {
      if (pos_ >= text_.size()) fail("expected 4 hex digits after \\u");
      const char h = text_[pos_];
      code <<= 4;
      if (h >= '0' && h <= '9')
        code |= static_cast<unsigned>(h - '0');
      else if (h >= 'a' && h <= 'f')
        code |= static_cast<unsigned>(h - 'a' + 10);
      else if (h >= 'A' && h <= 'F')
        code |= static_cast<unsigned>(h - 'A' + 10);
      else
        fail("expected 4 hex digits after \\u");
    }
    return code;
  }

  static void append_utf8(std::string& out, unsigned code) {
    if (code < 0x80) {
      out += static_cast<char>(code);
    } else if (code < 0x800) {
      out += static_cast<char>(0xC0 | (code >> 6));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else if (code < 0x10000) {
      out += static_cast<char>(0xE0 | (code >> 12));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    } else {
      out += static_cast<char>(0xF0 | (code >> 18));
      out += static_cast<char>(0x80 | ((code >> 12) & 0x3F));
      out += static_cast<char>(0x80 | ((code >> 6) & 0x3F));
      out += static_cast<char>(0x80 | (code & 0x3F));
    }
  }

  // \uXXXX, joining a UTF-16 surrogate pair into one code point.
  unsigned unicode_escape() {
    const unsigned high = hex4();
    if (high < 0xD800 || high > 0xDFFF) return high;
    if (high > 0xDBFF || !take_word("\\u")) fail("expected a low surrogate \\uDC00..\\uDFFF");
    const unsigned low = hex4();
    if (low < 0xDC00 || low > 0xDFFF) fail("expected a low surrogate \\uDC00..\\uDFFF");
    return 0x10000 + ((high - 0xD800) << 10) + (low - 0xDC00);
  }

  char simple_escape(char e) {
    switch (e) {
      case '"':
        return '"';
      case '\\':
        return '\\';
      case '/':
        return '/';
      case 'b':
        return '\b';
      case 'f':
        return '\f';
      case 'n':
        return '\n';
      case 'r':
        return '\r';
      case 't':
        return '\t';
      default:
        fail("expected an escape (\\\" \\\\ \\/ \\b \\f \\n \\r \\t \\u)");
    }
  }

  std::string string() {
    std::string out;
    ++pos_;  // the opening quote
    while (true) {
      if (pos_ >= text_.size()) fail("expected a closing quote");
      const char c = text_[pos_];
      if (c == '"') {
        ++pos_;
        return out;
      }
      if (static_cast<unsigned char>(c) < 0x20) fail("expected no control character in a string");
      ++pos_;
      if (c != '\\') {
        out += c;
        continue;
      }
      if (pos_ >= text_.size()) fail("expected an escape");
      const char e = text_[pos_];
      if (e == 'u') {
        ++pos_;
        append_utf8(out, unicode_escape());
      } else {
        out += simple_escape(e);
        ++pos_;
      }
    }
  }

  std::string_view text_;
  const std::string& source_;
  std::size_t pos_{0};
};

[[noreturn]] void wrong_kind(const FixtureJson& j, const std::string& wanted) {
  throw std::runtime_error("fixture json: expected " + wanted + ", got " + j.kind());
}

}  // namespace

const char* FixtureJson::kind() const {
  static constexpr const char* kNames[] = {"null", "bool", "number", "string", "array", "object"};
  return kNames[value_.index()];
}

const FixtureJson& FixtureJson::at(std::string_view key) const {
  for (const auto& [k, v] : items())
    if (k == key) return v;
  throw std::runtime_error("fixture json: no member '" + std::string(key) + "'");
}

const FixtureJson& FixtureJson::at(std::size_t i) const {
  const Array& a = elements();
  if (i >= a.size())
    throw std::runtime_error("fixture json: index " + std::to_string(i) + " past an array of " +
                             std::to_string(a.size()));
  return a[i];
}

bool FixtureJson::contains(std::string_view key) const {
  if (!is_object()) return false;
  for (const auto& member : std::get<Object>(value_))
    if (member.first == key) return true;
  return false;
}

std::size_t FixtureJson::size() const {
  if (is_array()) return std::get<Array>(value_).size();
  if (is_object()) return std::get<Object>(value_).size();
  return 0;
}

const FixtureJson::Array& FixtureJson::elements() const {
  if (!is_array()) wrong_kind(*this, "an array");
  return std::get<Array>(value_);
}

const FixtureJson::Object& FixtureJson::items() const {
  if (!is_object()) wrong_kind(*this, "an object");
  return std::get<Object>(value_);
}

template <>
bool FixtureJson::get<bool>() const {
  if (!std::holds_alternative<bool>(value_)) wrong_kind(*this, "a bool");
  return std::get<bool>(value_);
}

template <>
double FixtureJson::get<double>() const {
  if (!is_number()) wrong_kind(*this, "a number");
  return std::get<double>(value_);
}

template <>
std::size_t FixtureJson::get<std::size_t>() const {
  const double v = get<double>();
  if (!(v >= 0) || v != std::floor(v) || v > 9007199254740992.0)
    throw std::runtime_error("fixture json: expected a count, got " + std::to_string(v));
  return static_cast<std::size_t>(v);
}

template <>
int FixtureJson::get<int>() const {
  const double v = get<double>();
  if (v != std::floor(v) || std::abs(v) > 2147483647.0)
    throw std::runtime_error("fixture json: expected an int, got " + std::to_string(v));
  return static_cast<int>(v);
}

template <>
std::string FixtureJson::get<std::string>() const {
  if (!is_string()) wrong_kind(*this, "a string");
  return std::get<std::string>(value_);
}

template <>
std::vector<double> FixtureJson::get<std::vector<double>>() const {
  std::vector<double> out;
  out.reserve(size());
  for (const FixtureJson& e : elements())
    out.push_back(e.get<double>());
  return out;
}

FixtureJson parse_fixture_json(std::string_view text, const std::string& source) {
  return Parser(text, source).document();
}

}  // namespace skelarm::test
