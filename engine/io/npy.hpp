#pragma once
/// @file NPY format version 1.0 (the members of a .npz archive): float64 arrays in C order and
/// 0-d unicode strings, encoded byte for byte as numpy 1.24 writes them, and decoded with every
/// field and size checked (the decoder never reads out of bounds, whatever the input).

#include <cstddef>
#include <cstdint>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "engine/io/input_error.hpp"

namespace skelarm::io {

/// A StateLog file (or one of its members) is malformed: what() is
/// "<file>: <member>: <detail>", e.g. "run.sklog.npz: q.npy: Fortran-order data is not
/// supported", or "<file>: <detail>" when the problem is the archive as a whole. An InputError
/// (no line/column), so a caller that handles bad input handles bad logs too.
class LogFormatError : public InputError {
 public:
  LogFormatError(std::string file, std::string member, std::string detail);

  /// The archive member ("q.npy", "__meta__.npy"); empty for archive-level problems.
  const std::string& member() const noexcept { return member_; }
  /// The problem, without the file and member prefix.
  const std::string& detail() const noexcept { return detail_; }

 private:
  std::string member_;
  std::string detail_;
};

/// The parsed header of an NPY member.
struct NpyHeader {
  std::string descr;               ///< dtype string as written, e.g. "<f8", "<U1419"
  bool fortran_order{false};       ///< always false for what this reader accepts
  std::vector<std::size_t> shape;  ///< () for a 0-d array
  std::size_t data_offset{0};      ///< byte offset of the data (magic + header)

  bool operator==(const NpyHeader&) const = default;
};

/// A decoded float64 array: `data` holds the product of `shape` values in C (row-major) order.
struct NpyArray {
  std::vector<std::size_t> shape;
  std::vector<double> data;

  bool operator==(const NpyArray&) const = default;
};

/// Python's repr of a shape tuple: "()", "(1001,)", "(1001, 2)" (for messages and headers).
std::string shape_to_string(std::span<const std::size_t> shape);

/// NPY 1.0 bytes of a float64 ('<f8') C-order array of the given shape (any rank; () is 0-d).
/// Throws std::invalid_argument when data.size() is not the product of the shape.
std::vector<std::uint8_t> encode_npy(std::span<const double> data,
                                     std::span<const std::size_t> shape);
/// The bytes encode_npy writes before the data of `count` doubles of `shape` (magic, version
/// and padded header dict): followed by the doubles' little-endian bytes, an NPY member
/// without copying the data. Throws std::invalid_argument as encode_npy.
std::vector<std::uint8_t> npy_float64_header(std::span<const std::size_t> shape, std::size_t count);
/// NPY 1.0 bytes of a 0-d unicode string ('<U<n>', n UTF-32LE code points) holding `utf8`.
/// Throws std::invalid_argument when `utf8` is not valid UTF-8.
std::vector<std::uint8_t> encode_npy_string(std::string_view utf8);

/// Parse and check the magic, version (1.0 only) and header dict; does not look at the data.
/// `file` and `member` name the bytes in the LogFormatError thrown on any defect.
NpyHeader decode_npy_header(std::span<const std::uint8_t> bytes, const std::string& file,
                            const std::string& member);
/// The size in bytes of the data after `h` for the two kinds of member this reader decodes: a
/// '<f8' C-order array (the product of the shape × 8) and a 0-d '<U<n>' string (n × 4).
/// nullopt for any other header (the decoders refuse those from the header alone) and for a
/// size that does not fit size_t. Lets a reader check a member's size before reading its data.
std::optional<std::size_t> npy_data_bytes(const NpyHeader& h);

/// Throws the LogFormatError decode_npy / decode_npy_string give when a member of
/// `member_bytes` bytes (header included) does not hold exactly the data `h` describes
/// ("truncated data: …", "N unexpected bytes after the data (…)"). `h` must be of a kind
/// npy_data_bytes sizes.
void check_npy_data_size(const NpyHeader& h, std::size_t member_bytes, const std::string& file,
                         const std::string& member);

/// Decode a little-endian float64 C-order array of any rank. Throws LogFormatError on a wrong
/// magic, version, dtype, byte order or Fortran order, a malformed header, or a data size that
/// differs from the shape (truncated or trailing bytes).
NpyArray decode_npy(std::span<const std::uint8_t> bytes, const std::string& file,
                    const std::string& member);
/// Decode a 0-d unicode string to UTF-8 (trailing NUL code points dropped, as numpy does).
/// Throws LogFormatError as decode_npy does, and for a code point that is not a Unicode scalar.
std::string decode_npy_string(std::span<const std::uint8_t> bytes, const std::string& file,
                              const std::string& member);

/// UTF-8 → Unicode scalar values. Throws std::invalid_argument at the first invalid sequence.
std::u32string utf8_to_utf32(std::string_view utf8);
/// Unicode scalar values → UTF-8. Throws std::invalid_argument for a surrogate or a value
/// above U+10FFFF.
std::string utf32_to_utf8(std::u32string_view text);

}  // namespace skelarm::io
