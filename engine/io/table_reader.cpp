#include "engine/io/detail/table_reader.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cassert>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <exception>
#include <set>
#include <tuple>
#include <utility>

#include "engine/io/input_file.hpp"
#include "engine/io/toml_depth.hpp"

namespace skelarm::io::detail {

/// The parsed tree and the name messages use for its file; shared by every reader into it.
struct Document {
  toml::table root;
  std::string file;
};

namespace {

const toml::node& as_node(const void* p) {
  return *static_cast<const toml::node*>(p);
}

std::string format_double(double v) {
  return format_number(v);
}

/// 1-based line and column of a source region's start; (1, 1) when toml++ has none.
std::pair<int, int> position(const toml::source_region& region) {
  if (region.begin.line == 0) return {1, 1};
  return {static_cast<int>(region.begin.line), static_cast<int>(region.begin.column)};
}

std::string quote(std::string_view s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + '"';
}

bool is_bare_key(std::string_view key) {
  if (key.empty()) return false;
  return std::all_of(key.begin(), key.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
           c == '-';
  });
}

std::string join_path(const std::string& parent, std::string_view key) {
  const std::string k = is_bare_key(key) ? std::string(key) : quote(key);
  return parent.empty() ? k : parent + "." + k;
}

std::string count_of(std::size_t n, const char* singular, const char* plural) {
  return std::to_string(n) + " " + (n == 1 ? singular : plural);
}

std::string describe_node(const toml::node& node) {
  switch (node.type()) {
    case toml::node_type::integer:
      return std::to_string(node.as_integer()->get());
    case toml::node_type::floating_point:
      return format_double(node.as_floating_point()->get());
    case toml::node_type::string: {
      std::string s = node.as_string()->get();
      if (s.size() > 40) s = s.substr(0, 37) + "...";
      return "a string " + quote(s);
    }
    case toml::node_type::boolean:
      return std::string("a boolean (") + (node.as_boolean()->get() ? "true" : "false") + ")";
    case toml::node_type::array: {
      const std::size_t n = node.as_array()->size();
      return n == 0 ? "an empty array" : "an array of " + count_of(n, "value", "values");
    }
    case toml::node_type::table:
      return "a table";
    case toml::node_type::date:
      return "a date";
    case toml::node_type::time:
      return "a time";
    case toml::node_type::date_time:
      return "a date-time";
    case toml::node_type::none:
      break;
  }
  return "nothing";
}

/// Whether `node` was written as a [table] or [[array of tables]] header (not inline).
bool is_section(const toml::node& node) {
  if (const toml::table* t = node.as_table()) return !t->is_inline();
  const toml::array* a = node.as_array();
  if (a == nullptr || a->empty()) return false;
  for (const toml::node& e : *a) {
    const toml::table* t = e.as_table();
    if (t == nullptr || t->is_inline()) return false;
  }
  return true;
}

std::string choice_list(std::initializer_list<std::string_view> choices) {
  std::string out;
  for (std::string_view c : choices)
    out += (out.empty() ? "" : ", ") + quote(c);
  return out;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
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

// ---------------------------------------------------------------------------------------------
// NumberRule

bool NumberRule::accepts(double v) const {
  if (!std::isfinite(v)) return false;
  if (lo_bound == Bound::open && !(v > lo)) return false;
  if (lo_bound == Bound::closed && !(v >= lo)) return false;
  if (hi_bound == Bound::open && !(v < hi)) return false;
  if (hi_bound == Bound::closed && !(v <= hi)) return false;
  return true;
}

std::string NumberRule::describe(bool integer) const {
  std::string out = integer ? "an integer" : "a number";
  if (lo_bound == Bound::closed && hi_bound == Bound::closed)
    return out + " in [" + format_double(lo) + ", " + format_double(hi) + "]";
  if (lo_bound != Bound::none)
    out += std::string(lo_bound == Bound::open ? " > " : " >= ") + format_double(lo);
  if (hi_bound != Bound::none)
    out += std::string(lo_bound != Bound::none ? " and" : "") +
           (hi_bound == Bound::open ? " < " : " <= ") + format_double(hi);
  return out;
}

// ---------------------------------------------------------------------------------------------
// ValueReader

ValueReader::ValueReader(std::shared_ptr<const Document> doc, const void* node,
                         std::string key_path)
    : doc_(std::move(doc)), node_(node), key_path_(std::move(key_path)) {}

ValueKind ValueReader::kind() const {
  switch (as_node(node_).type()) {
    case toml::node_type::integer:
    case toml::node_type::floating_point:
      return ValueKind::number;
    case toml::node_type::string:
      return ValueKind::string;
    case toml::node_type::boolean:
      return ValueKind::boolean;
    case toml::node_type::array:
      return ValueKind::array;
    case toml::node_type::table:
      return ValueKind::table;
    default:
      return ValueKind::date_time;
  }
}

const std::string& ValueReader::key_path() const {
  return key_path_;
}
const std::string& ValueReader::file() const {
  return doc_->file;
}

std::string ValueReader::where() const {
  const auto [line, column] = position(as_node(node_).source());
  return doc_->file + ":" + std::to_string(line) + ":" + std::to_string(column) + ": " + key_path_;
}

SourceLocation ValueReader::location() const {
  const auto [line, column] = position(as_node(node_).source());
  return SourceLocation{.file = doc_->file, .line = line, .column = column, .key_path = key_path_};
}

bool ValueReader::is_integer() const {
  return as_node(node_).is_integer();
}

std::string ValueReader::describe() const {
  return describe_node(as_node(node_));
}

void ValueReader::fail(const std::string& message) const {
  location().fail(message);
}

void ValueReader::fail_expected(const std::string& expected) const {
  fail("expected " + expected + ", got " + describe());
}

double ValueReader::number(const NumberRule& rule) const {
  const toml::node& node = as_node(node_);
  if (!node.is_number()) fail_expected(rule.describe());
  // Not node.value<double>(): it refuses integers a double cannot hold exactly (2^53 + 1).
  const double v = node.is_integer() ? static_cast<double>(node.as_integer()->get())
                                     : node.as_floating_point()->get();
  if (!std::isfinite(v)) fail_expected("a finite number");
  if (!rule.accepts(v)) fail_expected(rule.describe());
  return v;
}

std::int64_t ValueReader::integer(const NumberRule& rule) const {
  const toml::node& node = as_node(node_);
  if (!node.is_integer()) fail_expected(rule.describe(true));
  const std::int64_t v = node.as_integer()->get();
  if (!rule.accepts(static_cast<double>(v))) fail_expected(rule.describe(true));
  return v;
}

bool ValueReader::boolean() const {
  const toml::node& node = as_node(node_);
  if (!node.is_boolean()) fail_expected("true or false");
  return node.as_boolean()->get();
}

std::string ValueReader::string() const {
  const toml::node& node = as_node(node_);
  if (!node.is_string()) fail_expected("a string");
  return node.as_string()->get();
}

std::string ValueReader::string_one_of(std::initializer_list<std::string_view> choices) const {
  const toml::node& node = as_node(node_);
  const std::string expected = "one of " + choice_list(choices);
  if (!node.is_string()) fail_expected(expected);
  const std::string& s = node.as_string()->get();
  if (std::find(choices.begin(), choices.end(), s) == choices.end())
    fail("expected " + expected + ", got " + quote(s));
  return s;
}

std::vector<double> ValueReader::numbers(std::size_t n, const NumberRule& rule,
                                         std::string_view shape) const {
  std::string expected = count_of(n, "number", "numbers");
  if (!shape.empty()) expected.append(" ").append(shape);
  const toml::array* arr = as_node(node_).as_array();
  if (arr == nullptr || arr->size() != n) fail_expected(expected);
  std::vector<double> out;
  out.reserve(n);
  for (const ValueReader& e : elements())
    out.push_back(e.number(rule));
  return out;
}

std::vector<double> ValueReader::number_list(const NumberRule& rule, std::size_t min_count) const {
  const toml::array* arr = as_node(node_).as_array();
  const std::string expected =
      min_count == 0 ? "an array of numbers"
                     : "an array of at least " + count_of(min_count, "number", "numbers");
  if (arr == nullptr || arr->size() < min_count) fail_expected(expected);
  std::vector<double> out;
  out.reserve(arr->size());
  for (const ValueReader& e : elements())
    out.push_back(e.number(rule));
  return out;
}

std::vector<std::int64_t> ValueReader::integers(std::size_t n, const NumberRule& rule,
                                                std::string_view shape) const {
  std::string expected = count_of(n, "integer", "integers");
  if (!shape.empty()) expected.append(" ").append(shape);
  const toml::array* arr = as_node(node_).as_array();
  if (arr == nullptr || arr->size() != n) fail_expected(expected);
  std::vector<std::int64_t> out;
  out.reserve(n);
  for (const ValueReader& e : elements())
    out.push_back(e.integer(rule));
  return out;
}

std::vector<double> ValueReader::scalar_or_numbers(std::size_t n, const NumberRule& rule,
                                                   std::string_view shape) const {
  const toml::node& node = as_node(node_);
  if (node.is_number()) return {number(rule)};
  const toml::array* arr = node.as_array();
  if (arr == nullptr || arr->size() != n) {
    std::string expected = rule.describe() + " or an array of " + count_of(n, "number", "numbers");
    if (!shape.empty()) expected.append(" ").append(shape);
    fail_expected(expected);
  }
  std::vector<double> out;
  out.reserve(n);
  for (const ValueReader& e : elements())
    out.push_back(e.number(rule));
  return out;
}

Eigen::Vector2d ValueReader::vec2(const NumberRule& rule) const {
  const std::vector<double> v = numbers(2, rule, "[x, y]");
  return {v[0], v[1]};
}

std::vector<double> ValueReader::number_or_list(std::size_t n, const NumberRule& rule) const {
  const toml::node& node = as_node(node_);
  if (node.is_number()) return std::vector<double>(n, number(rule));
  const toml::array* arr = node.as_array();
  if (arr == nullptr || arr->size() != n)
    fail_expected(rule.describe() + " or an array of " + count_of(n, "number", "numbers"));
  std::vector<double> out;
  out.reserve(n);
  for (const ValueReader& e : elements())
    out.push_back(e.number(rule));
  return out;
}

std::vector<ValueReader> ValueReader::elements() const {
  const toml::array* arr = as_node(node_).as_array();
  if (arr == nullptr) fail_expected("an array");
  std::vector<ValueReader> out;
  out.reserve(arr->size());
  for (std::size_t i = 0; i < arr->size(); ++i)
    out.push_back(ValueReader(doc_, arr->get(i), key_path_ + "[" + std::to_string(i) + "]"));
  return out;
}

// ---------------------------------------------------------------------------------------------
// TableReader

struct TableReader::Impl {
  std::shared_ptr<const Document> doc;
  const toml::table* table{nullptr};
  std::string key_path;
  std::vector<std::string> known;  // keys asked for, in the order they were asked
  std::set<std::string, std::less<>> consumed;
  bool finished{false};

  void know(std::string_view key) {
    if (std::find(known.begin(), known.end(), key) == known.end()) known.emplace_back(key);
  }
};

TableReader ValueReader::table() const {
  const toml::table* t = as_node(node_).as_table();
  if (t == nullptr) fail_expected("a table");
  auto impl = std::make_unique<TableReader::Impl>();
  impl->doc = doc_;
  impl->table = t;
  impl->key_path = key_path_;
  return TableReader(std::move(impl));
}

TableReader::TableReader(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
TableReader::TableReader(TableReader&&) noexcept = default;
TableReader& TableReader::operator=(TableReader&&) noexcept = default;
TableReader::~TableReader() {
  // A reader dropped without finish() would silently accept unknown keys.
  assert(!impl_ || impl_->finished || std::uncaught_exceptions() > 0);
}

TableReader TableReader::parse(std::string_view toml_text, const std::string& source_name) {
  auto doc = std::make_shared<Document>();
  doc->file = source_name;
  check_toml_depth(toml_text, source_name);  // before toml++ recurses once per level
  const Guarded g = guard_toml(toml_text);
  doc->root = parse_guarded(g.changed ? std::string_view(g.text) : toml_text, source_name, g);
  auto impl = std::make_unique<Impl>();
  impl->table = &doc->root;
  impl->doc = std::move(doc);
  return TableReader(std::move(impl));
}

TableReader TableReader::load(const std::filesystem::path& file) {
  const std::string name = file.string();
  std::error_code ec;
  if (std::filesystem::is_directory(file, ec))
    throw InputError(name, 0, 0, "", "cannot read the file: it is a directory");
  // Regular files only (a FIFO or /dev/zero is refused before reading), of bounded size.
  return parse(read_input_text(file, kMaxTextInputBytes, "file"), name);
}

const std::string& TableReader::file() const {
  return impl_->doc->file;
}
const std::string& TableReader::key_path() const {
  return impl_->key_path;
}
std::string TableReader::child_path(std::string_view key) const {
  return join_path(impl_->key_path, key);
}

std::string TableReader::where(std::string_view key) const {
  const toml::node* node = key.empty() ? nullptr : impl_->table->get(key);
  const auto [line, column] = position(node ? node->source() : impl_->table->source());
  const std::string path = node ? child_path(key) : impl_->key_path;
  return file() + ":" + std::to_string(line) + ":" + std::to_string(column) +
         (path.empty() ? "" : ": " + path);
}

bool TableReader::has(std::string_view key) {
  impl_->know(key);
  return impl_->table->contains(key);
}

std::vector<std::string> TableReader::keys() const {
  std::vector<std::pair<std::pair<int, int>, std::string>> found;
  for (auto&& [k, v] : *impl_->table)
    found.push_back({position(k.source()), std::string(k.str())});
  std::sort(found.begin(), found.end());
  std::vector<std::string> out;
  for (auto& f : found)
    out.push_back(std::move(f.second));
  return out;
}

std::optional<ValueReader> TableReader::optional_value(std::string_view key) {
  impl_->know(key);
  const toml::node* node = impl_->table->get(key);
  if (node == nullptr) return std::nullopt;
  impl_->consumed.emplace(key);
  return ValueReader(impl_->doc, node, child_path(key));
}

ValueReader TableReader::value(std::string_view key, const std::string& expected) {
  std::optional<ValueReader> v = optional_value(key);
  if (!v) fail(key, "missing required key; expected " + expected);
  return *std::move(v);
}

double TableReader::number(std::string_view key, const NumberRule& rule) {
  return value(key, rule.describe()).number(rule);
}

std::optional<double> TableReader::optional_number(std::string_view key, const NumberRule& rule) {
  if (auto v = optional_value(key)) return v->number(rule);
  return std::nullopt;
}

double TableReader::number_or(std::string_view key, double fallback, const NumberRule& rule) {
  return optional_number(key, rule).value_or(fallback);
}

std::int64_t TableReader::integer(std::string_view key, const NumberRule& rule) {
  return value(key, rule.describe(true)).integer(rule);
}

std::int64_t TableReader::integer_or(std::string_view key, std::int64_t fallback,
                                     const NumberRule& rule) {
  if (auto v = optional_value(key)) return v->integer(rule);
  return fallback;
}

bool TableReader::boolean(std::string_view key) {
  return value(key, "true or false").boolean();
}

bool TableReader::boolean_or(std::string_view key, bool fallback) {
  if (auto v = optional_value(key)) return v->boolean();
  return fallback;
}

std::string TableReader::string(std::string_view key) {
  return value(key, "a string").string();
}

std::string TableReader::string_or(std::string_view key, std::string fallback) {
  if (auto v = optional_value(key)) return v->string();
  return fallback;
}

std::string TableReader::string_one_of(std::string_view key,
                                       std::initializer_list<std::string_view> choices) {
  return value(key, "one of " + choice_list(choices)).string_one_of(choices);
}

std::string TableReader::string_one_of_or(std::string_view key, std::string fallback,
                                          std::initializer_list<std::string_view> choices) {
  if (auto v = optional_value(key)) return v->string_one_of(choices);
  return fallback;
}

std::vector<double> TableReader::numbers(std::string_view key, std::size_t n,
                                         const NumberRule& rule, std::string_view shape) {
  std::string expected = count_of(n, "number", "numbers");
  if (!shape.empty()) expected.append(" ").append(shape);
  return value(key, expected).numbers(n, rule, shape);
}

std::optional<std::vector<double>> TableReader::optional_numbers(std::string_view key,
                                                                 std::size_t n,
                                                                 const NumberRule& rule,
                                                                 std::string_view shape) {
  if (auto v = optional_value(key)) return v->numbers(n, rule, shape);
  return std::nullopt;
}

Eigen::Vector2d TableReader::vec2(std::string_view key, const NumberRule& rule) {
  return value(key, "2 numbers [x, y]").vec2(rule);
}

std::optional<Eigen::Vector2d> TableReader::optional_vec2(std::string_view key,
                                                          const NumberRule& rule) {
  if (auto v = optional_value(key)) return v->vec2(rule);
  return std::nullopt;
}

std::vector<double> TableReader::number_or_list(std::string_view key, std::size_t n,
                                                const NumberRule& rule) {
  return value(key, rule.describe() + " or an array of " + count_of(n, "number", "numbers"))
      .number_or_list(n, rule);
}

std::optional<std::vector<double>> TableReader::optional_number_or_list(std::string_view key,
                                                                        std::size_t n,
                                                                        const NumberRule& rule) {
  if (auto v = optional_value(key)) return v->number_or_list(n, rule);
  return std::nullopt;
}

TableReader TableReader::table(std::string_view key) {
  return value(key, "a table").table();
}

std::optional<TableReader> TableReader::optional_table(std::string_view key) {
  if (auto v = optional_value(key)) return v->table();
  return std::nullopt;
}

std::vector<TableReader> TableReader::array_of_tables(std::string_view key, std::size_t min_count) {
  const std::string expected = "an array of tables ([[" + child_path(key) + "]])";
  std::optional<ValueReader> v = optional_value(key);
  if (!v) {
    if (min_count == 0) return {};
    fail(key, "missing required key; expected " + expected + " with at least " +
                  count_of(min_count, "entry", "entries"));
  }
  const toml::array* arr = as_node(v->node_).as_array();
  if (arr == nullptr) v->fail_expected(expected);
  if (arr->size() < min_count)
    v->fail_expected("at least " + count_of(min_count, "entry", "entries"));
  std::vector<TableReader> out;
  out.reserve(arr->size());
  for (const ValueReader& e : v->elements())
    out.push_back(e.table());
  return out;
}

std::vector<std::string> TableReader::unconsumed_keys() const {
  std::vector<std::string> out;
  for (const std::string& k : keys())
    if (impl_->consumed.count(k) == 0) out.push_back(k);
  return out;
}

void TableReader::ignore(std::string_view key) {
  impl_->know(key);
  if (impl_->table->contains(key)) impl_->consumed.emplace(key);
}

void TableReader::ignore_rest() {
  for (auto&& [k, v] : *impl_->table)
    impl_->consumed.emplace(k.str());
  impl_->finished = true;
}

void TableReader::finish() {
  const toml::key* first = nullptr;
  for (auto&& [k, v] : *impl_->table) {
    if (impl_->consumed.count(k.str()) != 0) continue;
    if (first == nullptr || position(k.source()) < position(first->source())) first = &k;
  }
  if (first != nullptr) {
    std::string message =
        is_section(*impl_->table->get(first->str())) ? "unknown section" : "unknown key";
    if (impl_->known.empty()) {
      message += "; this table takes no keys";
    } else {
      message += "; expected one of: ";
      for (std::size_t i = 0; i < impl_->known.size(); ++i)
        message += (i ? ", " : "") + impl_->known[i];
    }
    const auto [line, column] = position(first->source());
    throw InputError(file(), line, column, child_path(first->str()), message);
  }
  impl_->finished = true;
}

void TableReader::fail(const std::string& message) const {
  const auto [line, column] = position(impl_->table->source());
  throw InputError(file(), line, column, impl_->key_path, message);
}

void TableReader::fail(std::string_view key, const std::string& message) const {
  const toml::node* node = impl_->table->get(key);
  const auto [line, column] = position(node ? node->source() : impl_->table->source());
  throw InputError(file(), line, column, child_path(key), message);
}

}  // namespace skelarm::io::detail
