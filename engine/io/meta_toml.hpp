#pragma once
/// @file MetaValue trees as TOML text and back (the StateLog's __meta__ member; scenarios
/// embedded as [extra.source_config]). Keys keep their order both ways.

#include <string>
#include <string_view>

#include "engine/sim/meta.hpp"

namespace skelarm::io {

/// TOML text of a table tree, in the tree's key order, laid out as the Python reference
/// implementation writes its logs: the plain keys of a table under its [header], then its
/// sub-tables and arrays of tables as [a.b] / [[a.b]] sections, each after a blank line (a
/// table holding only sub-tables still gets its header). A sub-table that comes before a plain
/// key is written inline ({ k = v }) so the order survives. Tables with no value anywhere
/// inside are omitted (except as array elements). Doubles are
/// written like Python's repr (shortest text that reads back exactly: 0.1, 1e-05, 1e+16),
/// non-finite ones as nan / inf / -inf; integers as integers.
/// Throws std::invalid_argument when `root` is not a table or a key or string is not UTF-8.
std::string meta_to_toml(const MetaValue& root);

/// Parse TOML text into a table tree. Tables keep the order in which their keys first appear
/// in the text; integers stay std::int64_t, floats double; dates and times become their
/// RFC 3339 text. Throws InputError("<source_name>:line:column: <what toml++ says>") on a
/// syntax error.
MetaValue meta_from_toml(std::string_view text, const std::string& source_name);

/// A TOML basic string with the escapes TOML requires (quote, backslash, control characters).
/// Throws std::invalid_argument when `s` is not UTF-8.
std::string toml_string(std::string_view s);

/// The TOML spelling of a double used by meta_to_toml ("0.1", "1.0", "1e-05", "-inf").
std::string toml_double(double v);

}  // namespace skelarm::io
