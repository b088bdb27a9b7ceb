#pragma once
/// @file Writing a single-file output: atomically replaced when it is a regular file (a temporary
/// file beside it, renamed over it), written through when it is a FIFO or device.

#include <cstdint>
#include <filesystem>
#include <span>
#include <string_view>

namespace skelarm::io {

/// Write `bytes` to `path`, as every single-file output of skelarm is written:
/// - absent or a regular file: a new hidden temporary file beside it (".<name>.tmp-<pid>-<n>")
///   renamed over it, so `path` is either the complete new file or untouched, and on failure the
///   temporary file is removed. No fsync: the guarantee is against failed and interrupted
///   writes, not power loss (an fsync per file would triple the time of a short run);
/// - a FIFO or character device (/dev/null, a named pipe): written through, never replaced;
///   a FIFO that no process reads is an error, not a wait;
/// - a symbolic link: followed when the file it leads to lies in the link's own folder or below
///   (that file is then written by these rules and the link stays); refused otherwise;
/// - a directory, block device or socket: refused.
/// Throws std::filesystem::filesystem_error("cannot write <what>", path, the OS error), or
/// std::runtime_error naming `path` and the reason for a refused link, device or FIFO.
void write_file_atomically(const std::filesystem::path& path, std::span<const std::uint8_t> bytes,
                           std::string_view what);

/// As above, for text.
void write_file_atomically(const std::filesystem::path& path, std::string_view text,
                           std::string_view what);

}  // namespace skelarm::io
