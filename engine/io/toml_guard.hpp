#pragma once
/// @file Parsing untrusted TOML text with toml++ 3.3 (Debian 12's) safely: nesting depth
/// checked first (toml_depth.hpp), then the characters toml++ 3.3 cannot take replaced where it
/// would reach undefined behaviour, and its errors turned into InputError at file:line:column.

#include <toml++/toml.h>

#include <string>
#include <string_view>

namespace skelarm::io {

/// `text` (named `source_name` in messages) parsed by toml++. Throws InputError for nesting
/// deeper than kMaxTomlDepth, for a non-ASCII character outside strings and comments, for
/// anything else toml++ refuses; never hands toml++ a character its 3.3 release mishandles.
toml::table parse_untrusted_toml(std::string_view text, const std::string& source_name);

}  // namespace skelarm::io
