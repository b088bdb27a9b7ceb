#pragma once
/// @file Writing a file atomically: a temporary file beside it, renamed over it.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

namespace skelarm::io {

/// Write `bytes` to a new hidden temporary file beside `path` (".<name>.tmp-<pid>-<n>") and
/// rename it over `path`: `path` is either the complete new file or untouched, and on failure
/// the temporary file is removed. No fsync: the guarantee is against failed and interrupted
/// writes, not power loss (an fsync per file would triple the time of a short run). Throws
/// std::filesystem::filesystem_error("cannot write <what>", path, the OS error).
void write_file_atomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes,
                           std::string_view what);

/// As above, for text.
void write_file_atomically(const std::filesystem::path& path, std::string_view text,
                           std::string_view what);

}  // namespace skelarm::io
