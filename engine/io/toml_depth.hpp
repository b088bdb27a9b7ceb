#pragma once
/// @file A nesting-depth pre-scan of TOML text, run before any recursive parser sees it: toml++
/// and meta_toml's tree walks recurse once per level, so a file nested thousands of levels deep
/// (x = [[[[…]]]], [a.a.a.…] headers, a.a.a.… = 1 keys) would overflow the stack.

#include <string>
#include <string_view>

namespace skelarm::io {

/// The deepest nesting of tables and arrays skelarm reads: the root table is level 0, [a] is
/// level 1, a = [[1]] puts the inner array at level 2, [[a.b]] puts its element table at 3.
inline constexpr int kMaxTomlDepth = 64;

/// Throws InputError(source_name, line, column, "", reason) at the first header, dotted key,
/// array or inline table of `text` that is nested deeper than `max_depth` levels. Columns count
/// code points, as toml++ does. Strings and comments are skipped; nothing else is checked (a
/// syntax error is left to the parser, which sees only text of bounded depth).
void check_toml_depth(std::string_view text, const std::string& source_name,
                      int max_depth = kMaxTomlDepth);

}  // namespace skelarm::io
