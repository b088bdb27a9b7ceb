#pragma once
/// @file A small read-only JSON reader for test fixtures (the reference implementation's
/// figures), so the engine's tests need no JSON package. Values: null, bool, number, string
/// (with escapes), array, object. Malformed input throws std::runtime_error naming the source,
/// line and column and what was expected.

#include <cstddef>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace skelarm::test {

/// One parsed JSON value. Lookups that do not fit the value (a missing key, an index past the
/// end, get<double>() of a string) throw std::runtime_error saying what was asked and what is
/// there.
class FixtureJson {
 public:
  using Array = std::vector<FixtureJson>;
  using Object = std::vector<std::pair<std::string, FixtureJson>>;  ///< keys in file order

  /// null.
  FixtureJson() = default;
  /// A value of one of the JSON kinds.
  explicit FixtureJson(std::variant<std::nullptr_t, bool, double, std::string, Array, Object> v)
      : value_(std::move(v)) {}

  /// "null", "bool", "number", "string", "array" or "object".
  const char* kind() const;
  bool is_null() const { return std::holds_alternative<std::nullptr_t>(value_); }
  bool is_number() const { return std::holds_alternative<double>(value_); }
  bool is_string() const { return std::holds_alternative<std::string>(value_); }
  bool is_array() const { return std::holds_alternative<Array>(value_); }
  bool is_object() const { return std::holds_alternative<Object>(value_); }

  /// Member `key` of an object; throws naming the key when absent.
  const FixtureJson& at(std::string_view key) const;
  const FixtureJson& operator[](std::string_view key) const { return at(key); }
  /// Element i of an array; throws when out of range.
  const FixtureJson& at(std::size_t i) const;
  const FixtureJson& operator[](std::size_t i) const { return at(i); }
  /// Whether an object has member `key`.
  bool contains(std::string_view key) const;
  /// Elements of an array or members of an object; 0 for anything else.
  std::size_t size() const;

  /// The array's elements (throws for other kinds), for range-for.
  const Array& elements() const;
  Array::const_iterator begin() const { return elements().begin(); }
  Array::const_iterator end() const { return elements().end(); }
  /// The object's members in file order (throws for other kinds).
  const Object& items() const;

  /// The value as T: bool, double, int, std::size_t (an integral number), std::string or
  /// std::vector<double> (an array of numbers).
  template <class T>
  T get() const;
  /// Member `key` as T, or `fallback` when the object has no such member.
  template <class T>
  T value(std::string_view key, T fallback) const {
    return contains(key) ? at(key).get<T>() : fallback;
  }

 private:
  std::variant<std::nullptr_t, bool, double, std::string, Array, Object> value_{nullptr};
};

template <>
bool FixtureJson::get<bool>() const;
template <>
double FixtureJson::get<double>() const;
template <>
int FixtureJson::get<int>() const;
template <>
std::size_t FixtureJson::get<std::size_t>() const;
template <>
std::string FixtureJson::get<std::string>() const;
template <>
std::vector<double> FixtureJson::get<std::vector<double>>() const;

/// Parse one JSON document; `source` names it in error messages ("dynamics.json:3:14: ...").
/// Text after the value other than whitespace is an error.
FixtureJson parse_fixture_json(std::string_view text, const std::string& source = "json");

}  // namespace skelarm::test
