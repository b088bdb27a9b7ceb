#pragma once
/// @file Reading an untrusted input file whole, within bounds: it must be a regular file (a
/// FIFO, device or folder is refused before anything is read, whatever its path looks like) of
/// at most a given size, and its name valid UTF-8.

#include <cstdint>
#include <filesystem>
#include <string>
#include <string_view>
#include <vector>

namespace skelarm::io {

/// Size limits of input files, far above any real scenario or log.
inline constexpr std::uintmax_t kMaxTextInputBytes = std::uintmax_t{16} << 20;  ///< 16 MiB of TOML
inline constexpr std::uintmax_t kMaxLogInputBytes = std::uintmax_t{4} << 30;  ///< 4 GiB .sklog.npz

/// The bytes of `path`. Throws InputError(path, 0, 0, "", reason) when the name is not UTF-8,
/// the file is missing, not a regular file, larger than `max_bytes`, or cannot be read.
/// `what` names the file's role in messages ("scenario", "log").
std::vector<std::uint8_t> read_input_file(const std::filesystem::path& path,
                                          std::uintmax_t max_bytes, std::string_view what);

/// As read_input_file, as text.
std::string read_input_text(const std::filesystem::path& path, std::uintmax_t max_bytes,
                            std::string_view what);

/// Whether `text` is well-formed UTF-8 (no overlong forms, surrogates or code points > U+10FFFF).
bool is_valid_utf8(std::string_view text);

}  // namespace skelarm::io
