#pragma once
/// @file Strict, located reading of a TOML document — the layer every skelarm::io loader is
/// built from. Internal to skelarm::io (no toml++ in this header: the tree stays in the .cpp).
///
/// A TableReader wraps one TOML table with its key path and file name. Each accessor both
/// reads a key and marks it consumed; finish() then reports the first key that nobody read as
/// an unknown key, listing the keys that were asked for. Every error is an io::InputError
/// located at the offending value (or key, or table) and phrased "expected X, got Y".
///
/// Typical use, for a section of a scenario file:
///
///     auto root = TableReader::load(path);
///     if (auto sim = root.optional_table("simulator")) {
///       s.dt = sim->number_or("dt", 0.002, NumberRule::positive());
///       s.enforce_limits = sim->boolean_or("enforce_limits", true);
///       sim->finish();
///     }
///     root.finish();

#include <Eigen/Core>
#include <cstdint>
#include <filesystem>
#include <initializer_list>
#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "engine/base/text.hpp"
#include "engine/io/input_error.hpp"

namespace skelarm::io::detail {

/// A range check on a number, with the phrase used in messages ("a number > 0").
struct NumberRule {
  enum class Bound { none, open, closed };
  double lo{0.0};
  double hi{0.0};
  Bound lo_bound{Bound::none};
  Bound hi_bound{Bound::none};

  /// Any finite number.
  static NumberRule any() { return {}; }
  /// > 0.
  static NumberRule positive() { return {0.0, 0.0, Bound::open, Bound::none}; }
  /// >= 0.
  static NumberRule non_negative() { return {0.0, 0.0, Bound::closed, Bound::none}; }
  /// >= lo.
  static NumberRule at_least(double lo) { return {lo, 0.0, Bound::closed, Bound::none}; }
  /// In the closed interval [lo, hi].
  static NumberRule between(double lo, double hi) { return {lo, hi, Bound::closed, Bound::closed}; }

  /// True when `v` is finite and within the bounds.
  bool accepts(double v) const;
  /// "a number", "a number > 0", "an integer >= 1", "a number in [0, 1]", …
  std::string describe(bool integer = false) const;
};

/// The TOML type of a value, as far as the loaders care (integers and floats are both numbers).
enum class ValueKind { number, string, boolean, array, table, date_time };

class TableReader;
struct Document;

/// One value of the document with its location: typed conversions that throw InputError.
class ValueReader {
 public:
  ValueKind kind() const;
  /// Whether the value is a TOML integer (a number written without a fraction or exponent).
  bool is_integer() const;
  /// Dotted key path of this value ("skeleton.link[0].com").
  const std::string& key_path() const;
  const std::string& file() const;
  /// "file:line:column: key.path" — the prefix of a message (or warning) about this value.
  std::string where() const;
  /// This value's place in its file, for a check made after loading.
  SourceLocation location() const;
  /// What the value is, as messages say after "got": "-1", "a string \"abc\"", "a table", …
  std::string describe() const;

  /// A finite number (a TOML integer or float) satisfying `rule`.
  double number(const NumberRule& rule = {}) const;
  /// A TOML integer satisfying `rule`.
  std::int64_t integer(const NumberRule& rule = {}) const;
  bool boolean() const;
  std::string string() const;
  /// A string that is one of `choices`.
  std::string string_one_of(std::initializer_list<std::string_view> choices) const;
  /// An array of exactly `n` numbers, each satisfying `rule`. `shape` names the elements in
  /// messages, e.g. "[x, y]" → "expected 2 numbers [x, y], got an array of 3 values".
  std::vector<double> numbers(std::size_t n, const NumberRule& rule = {},
                              std::string_view shape = {}) const;
  /// An array of any number (>= min_count) of numbers satisfying `rule`.
  std::vector<double> number_list(const NumberRule& rule = {}, std::size_t min_count = 0) const;
  /// An array of exactly `n` integers, each satisfying `rule` (messages as numbers()).
  std::vector<std::int64_t> integers(std::size_t n, const NumberRule& rule = {},
                                     std::string_view shape = {}) const;
  /// [x, y].
  Eigen::Vector2d vec2(const NumberRule& rule = {}) const;
  /// A scalar (repeated n times) or an array of exactly n numbers ("kp = 200" or "kp = [200,
  /// 150]").
  std::vector<double> number_or_list(std::size_t n, const NumberRule& rule = {}) const;
  /// A scalar (kept as one value) or an array of exactly n numbers: "kp = 200" → {200},
  /// "kp = [200, 150]" → {200, 150}. `shape` names the array in messages ("(one per joint)").
  std::vector<double> scalar_or_numbers(std::size_t n, const NumberRule& rule = {},
                                        std::string_view shape = {}) const;
  /// The elements of an array (any types; check each).
  std::vector<ValueReader> elements() const;
  /// This value as a table (inline or not); finish() it when done.
  TableReader table() const;

  /// Throws InputError located at this value: "<where>: <message>".
  [[noreturn]] void fail(const std::string& message) const;
  /// Throws "expected <expected>, got <describe()>" located at this value.
  [[noreturn]] void fail_expected(const std::string& expected) const;

 private:
  friend class TableReader;
  ValueReader(std::shared_ptr<const Document> doc, const void* node, std::string key_path);
  std::shared_ptr<const Document> doc_;
  const void* node_;  // const toml::node* inside *doc_
  std::string key_path_;
};

/// One table of the document; see the file comment.
class TableReader {
 public:
  /// Parse TOML text; `source_name` is the file name used in messages. A syntax error throws
  /// InputError with toml++'s line, column and description.
  static TableReader parse(std::string_view toml_text, const std::string& source_name);
  /// Read and parse a file; an unreadable file throws InputError naming it.
  static TableReader load(const std::filesystem::path& file);

  TableReader(TableReader&&) noexcept;
  TableReader& operator=(TableReader&&) noexcept;
  TableReader(const TableReader&) = delete;
  TableReader& operator=(const TableReader&) = delete;
  /// Asserts (in debug builds) that finish() or ignore_rest() was called, unless unwinding.
  ~TableReader();

  const std::string& file() const;
  /// Dotted key path of this table; empty for the document root.
  const std::string& key_path() const;
  /// Key path of a child key ("skeleton" + "link" → "skeleton.link"; quoted when not bare).
  std::string child_path(std::string_view key) const;
  /// "file:line:column: key.path" of the table, or of `key` when given and present.
  std::string where(std::string_view key = {}) const;

  /// Whether `key` is present. Registers it as a known key but does not consume it.
  bool has(std::string_view key);
  /// The keys present, in source order.
  std::vector<std::string> keys() const;

  /// The value of `key`, consumed; nullopt when absent.
  std::optional<ValueReader> optional_value(std::string_view key);
  /// The value of a required key; when absent throws "missing required key; expected <expected>".
  ValueReader value(std::string_view key, const std::string& expected);

  double number(std::string_view key, const NumberRule& rule = {});
  std::optional<double> optional_number(std::string_view key, const NumberRule& rule = {});
  double number_or(std::string_view key, double fallback, const NumberRule& rule = {});

  std::int64_t integer(std::string_view key, const NumberRule& rule = {});
  std::int64_t integer_or(std::string_view key, std::int64_t fallback, const NumberRule& rule = {});

  bool boolean(std::string_view key);
  bool boolean_or(std::string_view key, bool fallback);

  std::string string(std::string_view key);
  std::string string_or(std::string_view key, std::string fallback);
  /// A required string from `choices`.
  std::string string_one_of(std::string_view key, std::initializer_list<std::string_view> choices);
  /// A string from `choices`, `fallback` when absent.
  std::string string_one_of_or(std::string_view key, std::string fallback,
                               std::initializer_list<std::string_view> choices);

  std::vector<double> numbers(std::string_view key, std::size_t n, const NumberRule& rule = {},
                              std::string_view shape = {});
  std::optional<std::vector<double>> optional_numbers(std::string_view key, std::size_t n,
                                                      const NumberRule& rule = {},
                                                      std::string_view shape = {});
  Eigen::Vector2d vec2(std::string_view key, const NumberRule& rule = {});
  std::optional<Eigen::Vector2d> optional_vec2(std::string_view key, const NumberRule& rule = {});
  std::vector<double> number_or_list(std::string_view key, std::size_t n,
                                     const NumberRule& rule = {});
  std::optional<std::vector<double>> optional_number_or_list(std::string_view key, std::size_t n,
                                                             const NumberRule& rule = {});

  /// A required sub-table ([section] or inline); finish() it when done.
  TableReader table(std::string_view key);
  std::optional<TableReader> optional_table(std::string_view key);
  /// An array of tables ([[key]]) with at least `min_count` entries; absent = empty when
  /// min_count is 0, else "missing required key". Each entry must be finish()ed.
  std::vector<TableReader> array_of_tables(std::string_view key, std::size_t min_count = 0);

  /// The keys present that nobody consumed so far, in source order (what finish() would
  /// report, first one first) — for callers that explain some of them better.
  std::vector<std::string> unconsumed_keys() const;

  /// Consume `key` without reading it (someone else's business).
  void ignore(std::string_view key);
  /// Consume every key not read so far and mark the table finished.
  void ignore_rest();
  /// Throws InputError at the first (in source order) key that was not consumed:
  /// "<path>: unknown key; expected one of: a, b, c" ("unknown section" when it is a
  /// [table] or [[array of tables]] header).
  void finish();

  /// Throws InputError located at the table: "<where()>: <message>".
  [[noreturn]] void fail(const std::string& message) const;
  /// Throws InputError located at `key` (its value when present, else the table), with the
  /// key's path.
  [[noreturn]] void fail(std::string_view key, const std::string& message) const;

 private:
  struct Impl;
  explicit TableReader(std::unique_ptr<Impl> impl);
  friend class ValueReader;
  std::unique_ptr<Impl> impl_;
};

}  // namespace skelarm::io::detail
