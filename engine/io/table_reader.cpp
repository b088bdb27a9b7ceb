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
#include "engine/io/toml_guard.hpp"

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
  doc->root = parse_untrusted_toml(toml_text, source_name);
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
