#pragma once
/// @file Text that echoes input (key names, file names, channel names from a scenario or a log)
/// made safe to print on a terminal: control characters cannot move the cursor, retitle the
/// window or hide text.

#include <string>
#include <string_view>

namespace skelarm::io {

/// `text` with every C0 control but newline and tab, DEL, every C1 control (U+0080–U+009F) and
/// every byte that is not part of valid UTF-8 written as a visible escape ("\x1b", "\u009b",
/// "\xff"); everything else, printable Unicode included, is kept.
std::string printable(std::string_view text);

}  // namespace skelarm::io
