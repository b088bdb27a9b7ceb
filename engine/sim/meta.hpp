#pragma once
/// @file A small ordered tree of metadata values (the TOML-like tables a StateLog carries),
/// kept in the engine so it stays free of any file-format library.

#include <cstdint>
#include <string>
#include <utility>
#include <variant>
#include <vector>

namespace skelarm {

/// One metadata value: bool, integer, float, string, array or table (keys in insertion order).
struct MetaValue {
  using Array = std::vector<MetaValue>;
  using Table = std::vector<std::pair<std::string, MetaValue>>;
  std::variant<bool, std::int64_t, double, std::string, Array, Table> value{Table{}};

  MetaValue() = default;
  MetaValue(bool b) : value(b) {}
  MetaValue(int i) : value(static_cast<std::int64_t>(i)) {}
  MetaValue(std::int64_t i) : value(i) {}
  MetaValue(double d) : value(d) {}
  MetaValue(const char* s) : value(std::string(s)) {}
  MetaValue(std::string s) : value(std::move(s)) {}
  MetaValue(Array a) : value(std::move(a)) {}
  MetaValue(Table t) : value(std::move(t)) {}

  bool is_table() const { return std::holds_alternative<Table>(value); }
  bool is_array() const { return std::holds_alternative<Array>(value); }
  Table& table() { return std::get<Table>(value); }
  const Table& table() const { return std::get<Table>(value); }
  Array& array() { return std::get<Array>(value); }
  const Array& array() const { return std::get<Array>(value); }

  /// Table lookup; nullptr when this is not a table or the key is absent.
  const MetaValue* find(const std::string& key) const;
  MetaValue* find(const std::string& key);
  /// Table entry, created (as an empty table) when absent. This must be a table.
  MetaValue& operator[](const std::string& key);

  bool operator==(const MetaValue&) const = default;
};

}  // namespace skelarm
