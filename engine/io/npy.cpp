#include "engine/io/npy.hpp"

#include <array>
#include <bit>
#include <cstring>
#include <limits>
#include <optional>
#include <stdexcept>

namespace skelarm::io {
namespace {

constexpr std::array<std::uint8_t, 6> kMagic{0x93, 'N', 'U', 'M', 'P', 'Y'};
/// Magic (6) + version (2) + header length (2): the fixed prefix of NPY 1.0.
constexpr std::size_t kPrefixSize = 10;
/// numpy aligns the data to 64 bytes (numpy.lib.format.ARRAY_ALIGN).
constexpr std::size_t kAlign = 64;
/// numpy reserves room for the first axis to grow to this many digits
/// (numpy.lib.format.GROWTH_AXIS_MAX_DIGITS), so headers of arrays of any length look alike.
constexpr std::size_t kGrowthAxisDigits = 21;
constexpr char kFloat64[] = "<f8";

/// Thrown inside the header parser; turned into a LogFormatError by the caller.
struct HeaderDefect {
  std::string what;
};

/// A strict reader of the Python dict literal numpy writes as the header:
/// {'descr': '<f8', 'fortran_order': False, 'shape': (1001, 2), }
/// It accepts the same literal with other spacing, key order, quotes and trailing commas.
class HeaderParser {
 public:
  explicit HeaderParser(std::string_view text) : text_(text) {}

  NpyHeader parse() {
    NpyHeader h;
    bool have_descr = false, have_order = false, have_shape = false;
    skip_space();
    expect('{', "the header must be a dict starting with '{'");
    skip_space();
    while (!peek('}')) {
      const std::string key = string_literal("a quoted key");
      skip_space();
      expect(':', "expected ':' after '" + key + "'");
      skip_space();
      auto once = [&](bool& seen) {
        if (seen) fail("duplicate key '" + key + "'");
        seen = true;
      };
      if (key == "descr") {
        once(have_descr);
        if (peek('[')) fail("structured dtypes are not supported ('descr' is a list)");
        h.descr = string_literal("a quoted dtype string for 'descr'");
      } else if (key == "fortran_order") {
        once(have_order);
        h.fortran_order = boolean("True or False for 'fortran_order'");
      } else if (key == "shape") {
        once(have_shape);
        h.shape = tuple();
      } else {
        fail("unexpected key '" + key + "' (expected 'descr', 'fortran_order', 'shape')");
      }
      skip_space();
      if (peek(',')) {
        ++pos_;
        skip_space();
      } else if (!peek('}')) {
        fail("expected ',' or '}' after the value of '" + key + "'");
      }
    }
    ++pos_;  // '}'
    skip_space();
    if (pos_ != text_.size()) fail("unexpected text after the header dict");
    if (!have_descr) fail("the header has no 'descr'");
    if (!have_order) fail("the header has no 'fortran_order'");
    if (!have_shape) fail("the header has no 'shape'");
    return h;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw HeaderDefect{"malformed header: " + what};
  }
  bool peek(char c) const { return pos_ < text_.size() && text_[pos_] == c; }
  void expect(char c, const std::string& what) {
    if (!peek(c)) fail(what);
    ++pos_;
  }
  void skip_space() {
    while (pos_ < text_.size() && (text_[pos_] == ' ' || text_[pos_] == '\t' ||
                                   text_[pos_] == '\n' || text_[pos_] == '\r'))
      ++pos_;
  }
  std::string string_literal(const std::string& what) {
    if (!peek('\'') && !peek('"')) fail("expected " + what);
    const char quote = text_[pos_++];
    const std::size_t start = pos_;
    while (pos_ < text_.size() && text_[pos_] != quote) {
      if (text_[pos_] == '\\') fail("escapes in header strings are not supported");
      ++pos_;
    }
    if (pos_ >= text_.size()) fail("unterminated string");
    return std::string(text_.substr(start, pos_++ - start));
  }
  bool boolean(const std::string& what) {
    for (const std::string_view word : {std::string_view("True"), std::string_view("False")}) {
      if (text_.substr(pos_, word.size()) == word) {
        pos_ += word.size();
        return word == "True";
      }
    }
    fail("expected " + what);
  }
  std::size_t integer() {
    if (pos_ >= text_.size() || text_[pos_] < '0' || text_[pos_] > '9')
      fail("expected a non-negative integer in 'shape'");
    std::size_t v = 0;
    while (pos_ < text_.size() && text_[pos_] >= '0' && text_[pos_] <= '9') {
      const auto digit = static_cast<std::size_t>(text_[pos_] - '0');
      if (v > (std::numeric_limits<std::size_t>::max() - digit) / 10)
        fail("a dimension in 'shape' is too large");
      v = v * 10 + digit;
      ++pos_;
    }
    return v;
  }
  /// A Python tuple of integers: "()", "(5,)", "(5, 2)"; "(5)" is an int, not a tuple.
  std::vector<std::size_t> tuple() {
    expect('(', "'shape' must be a tuple such as (1001, 2)");
    std::vector<std::size_t> dims;
    bool trailing_comma = false;
    skip_space();
    while (!peek(')')) {
      if (dims.size() >= 64) fail("'shape' has too many dimensions");
      dims.push_back(integer());
      skip_space();
      trailing_comma = false;
      if (peek(',')) {
        ++pos_;
        trailing_comma = true;
        skip_space();
      } else if (!peek(')')) {
        fail("expected ',' or ')' in 'shape'");
      }
    }
    ++pos_;  // ')'
    if (dims.size() == 1 && !trailing_comma) fail("'shape' must be a tuple, e.g. (5,) not (5)");
    return dims;
  }

  std::string_view text_;
  std::size_t pos_{0};
};

/// Whether `d` is a unicode string dtype ('<U<n>', or with another byte order mark) with n of
/// at most 10 digits.
bool is_unicode_dtype(const std::string& d) {
  const bool digits = d.size() > 2 && d.find_first_not_of("0123456789", 2) == std::string::npos;
  return d.size() > 2 && d.size() <= 12 && d[1] == 'U' && digits;
}

/// Product of the dimensions, or nullopt when it overflows size_t.
std::optional<std::size_t> element_count(std::span<const std::size_t> shape) {
  std::size_t n = 1;
  for (const std::size_t d : shape) {
    if (d == 0) return 0;
  }
  for (const std::size_t d : shape) {
    if (n > std::numeric_limits<std::size_t>::max() / d) return std::nullopt;
    n *= d;
  }
  return n;
}

std::vector<std::uint8_t> encode_with_header(const std::string& descr,
                                             std::span<const std::size_t> shape,
                                             std::size_t data_bytes) {
  std::string dict = "{'descr': '" + descr +
                     "', 'fortran_order': False, 'shape': " + shape_to_string(shape) + ", }";
  if (!shape.empty()) {
    const std::size_t digits = std::to_string(shape.front()).size();
    if (digits < kGrowthAxisDigits) dict.append(kGrowthAxisDigits - digits, ' ');
  }
  // numpy pads with 1..64 spaces (a full 64 when already aligned) before the final '\n'.
  const std::size_t unpadded = kPrefixSize + dict.size() + 1;
  dict.append(kAlign - unpadded % kAlign, ' ');
  dict.push_back('\n');
  if (dict.size() > std::numeric_limits<std::uint16_t>::max())
    throw std::invalid_argument("encode_npy: header of " + std::to_string(dict.size()) +
                                " bytes does not fit NPY 1.0");
  std::vector<std::uint8_t> out;
  out.reserve(kPrefixSize + dict.size() + data_bytes);
  for (const std::uint8_t b : kMagic)
    out.push_back(b);
  out.push_back(1);
  out.push_back(0);
  out.push_back(static_cast<std::uint8_t>(dict.size() & 0xffu));
  out.push_back(static_cast<std::uint8_t>(dict.size() >> 8));
  for (const char c : dict)
    out.push_back(static_cast<std::uint8_t>(c));
  return out;
}

void append_le(std::vector<std::uint8_t>& out, std::uint64_t bits, int bytes) {
  for (int b = 0; b < bytes; ++b)
    out.push_back(static_cast<std::uint8_t>(bits >> (8 * b)));
}

std::uint64_t read_le(const std::uint8_t* p, int bytes) {
  std::uint64_t v = 0;
  for (int b = 0; b < bytes; ++b)
    v |= static_cast<std::uint64_t>(p[b]) << (8 * b);
  return v;
}

}  // namespace

LogFormatError::LogFormatError(std::string file, std::string member, std::string detail)
    : InputError(std::move(file), 0, 0, "", member.empty() ? detail : member + ": " + detail),
      member_(std::move(member)),
      detail_(std::move(detail)) {}

std::string shape_to_string(std::span<const std::size_t> shape) {
  std::string s = "(";
  for (std::size_t i = 0; i < shape.size(); ++i) {
    if (i > 0) s += ", ";
    s += std::to_string(shape[i]);
  }
  if (shape.size() == 1) s += ',';
  return s + ')';
}

std::vector<std::uint8_t> npy_float64_header(std::span<const std::size_t> shape,
                                             std::size_t count) {
  const auto needed = element_count(shape);
  if (!needed || *needed != count)
    throw std::invalid_argument("encode_npy: shape " + shape_to_string(shape) + " needs " +
                                (needed ? std::to_string(*needed) : std::string("too many")) +
                                " values, got " + std::to_string(count));
  return encode_with_header(kFloat64, shape, count * 8);
}

std::vector<std::uint8_t> encode_npy(std::span<const double> data,
                                     std::span<const std::size_t> shape) {
  std::vector<std::uint8_t> out = npy_float64_header(shape, data.size());
  for (const double v : data)
    append_le(out, std::bit_cast<std::uint64_t>(v), 8);
  return out;
}

std::vector<std::uint8_t> encode_npy_string(std::string_view utf8) {
  std::u32string text = utf8_to_utf32(utf8);
  // numpy stores the empty string as one NUL code point ('<U1').
  if (text.empty()) text.push_back(U'\0');
  std::vector<std::uint8_t> out =
      encode_with_header("<U" + std::to_string(text.size()), {}, text.size() * 4);
  for (const char32_t c : text)
    append_le(out, c, 4);
  return out;
}

std::optional<std::size_t> npy_data_bytes(const NpyHeader& h) {
  if (h.fortran_order) return std::nullopt;
  if (h.descr == kFloat64) {
    const auto count = element_count(h.shape);
    if (!count || *count > std::numeric_limits<std::size_t>::max() / 8) return std::nullopt;
    return *count * 8;
  }
  if (is_unicode_dtype(h.descr) && h.descr[0] == '<' && h.shape.empty())
    return std::stoull(h.descr.substr(2)) * 4;  // at most 10 digits: no overflow
  return std::nullopt;
}

void check_npy_data_size(const NpyHeader& h, std::size_t member_bytes, const std::string& file,
                         const std::string& member) {
  const bool string = h.descr != kFloat64;
  const std::string what = string ? "dtype '" + h.descr + "'" : "shape " + shape_to_string(h.shape);
  const std::optional<std::size_t> need = npy_data_bytes(h);
  if (!need) throw LogFormatError(file, member, what + " is too large for any file");
  const std::size_t have = member_bytes - h.data_offset;
  if (have < *need)
    throw LogFormatError(file, member,
                         "truncated data: " + what + " needs " + std::to_string(*need) +
                             " bytes, the member has " + std::to_string(have));
  if (have > *need)
    throw LogFormatError(file, member,
                         std::to_string(have - *need) + " unexpected bytes after the data (" +
                             what + " needs " + std::to_string(*need) + ")");
}

NpyHeader decode_npy_header(std::span<const std::uint8_t> bytes, const std::string& file,
                            const std::string& member) {
  if (bytes.size() < kMagic.size() || !std::equal(kMagic.begin(), kMagic.end(), bytes.begin()))
    throw LogFormatError(file, member, "not an NPY array (wrong magic; expected \\x93NUMPY)");
  if (bytes.size() < kPrefixSize) throw LogFormatError(file, member, "truncated NPY header");
  if (bytes[6] != 1 || bytes[7] != 0)
    throw LogFormatError(file, member,
                         "unsupported NPY format version " + std::to_string(bytes[6]) + "." +
                             std::to_string(bytes[7]) + " (expected 1.0)");
  const std::size_t header_len = read_le(bytes.data() + 8, 2);
  if (bytes.size() - kPrefixSize < header_len)
    throw LogFormatError(file, member,
                         "truncated NPY header: " + std::to_string(header_len) +
                             " bytes announced, " + std::to_string(bytes.size() - kPrefixSize) +
                             " present");
  std::string_view text(reinterpret_cast<const char*>(bytes.data() + kPrefixSize), header_len);
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u >= 0x80 || (u < 0x20 && c != '\n' && c != '\r' && c != '\t'))
      throw LogFormatError(file, member, "malformed header: it is not printable ASCII");
  }
  NpyHeader h;
  try {
    h = HeaderParser(text).parse();
  } catch (const HeaderDefect& d) {
    throw LogFormatError(file, member, d.what);
  }
  h.data_offset = kPrefixSize + header_len;
  return h;
}

NpyArray decode_npy(std::span<const std::uint8_t> bytes, const std::string& file,
                    const std::string& member) {
  NpyHeader h = decode_npy_header(bytes, file, member);
  if (h.descr != kFloat64) {
    if (h.descr == ">f8")
      throw LogFormatError(file, member,
                           "big-endian data ('>f8') is not supported; expected little-endian "
                           "float64 ('<f8')");
    throw LogFormatError(file, member, "dtype '" + h.descr + "' is not float64 ('<f8')");
  }
  if (h.fortran_order)
    throw LogFormatError(file, member,
                         "Fortran-order data is not supported (fortran_order must be False)");
  check_npy_data_size(h, bytes.size(), file, member);
  NpyArray a;
  a.shape = std::move(h.shape);
  const std::size_t n = (bytes.size() - h.data_offset) / 8;
  a.data.resize(n);
  const std::uint8_t* p = bytes.data() + h.data_offset;
  if constexpr (std::endian::native == std::endian::little) {
    if (n > 0) std::memcpy(a.data.data(), p, n * 8);
  } else {
    for (std::size_t i = 0; i < n; ++i)
      a.data[i] = std::bit_cast<double>(read_le(p + 8 * i, 8));
  }
  return a;
}

std::string decode_npy_string(std::span<const std::uint8_t> bytes, const std::string& file,
                              const std::string& member) {
  const NpyHeader h = decode_npy_header(bytes, file, member);
  const std::string& d = h.descr;
  if (!is_unicode_dtype(d)) {
    throw LogFormatError(file, member, "dtype '" + d + "' is not a unicode string ('<U…')");
  }
  if (d[0] != '<')
    throw LogFormatError(file, member,
                         "dtype '" + d + "' is not little-endian UTF-32; expected '<U…'");
  if (!h.shape.empty())
    throw LogFormatError(file, member,
                         "expected a 0-d string, got shape " + shape_to_string(h.shape));
  if (h.fortran_order)
    throw LogFormatError(file, member,
                         "Fortran-order data is not supported (fortran_order must be False)");
  check_npy_data_size(h, bytes.size(), file, member);
  const std::size_t chars = *npy_data_bytes(h) / 4;
  std::u32string text(chars, U'\0');
  for (std::size_t i = 0; i < chars; ++i)
    text[i] = static_cast<char32_t>(read_le(bytes.data() + h.data_offset + 4 * i, 4));
  while (!text.empty() && text.back() == U'\0')
    text.pop_back();
  try {
    return utf32_to_utf8(text);
  } catch (const std::invalid_argument& e) {
    throw LogFormatError(file, member, e.what());
  }
}

std::u32string utf8_to_utf32(std::string_view s) {
  std::u32string out;
  out.reserve(s.size());
  std::size_t i = 0;
  auto bad = [&](const char* why) {
    throw std::invalid_argument("invalid UTF-8 at byte " + std::to_string(i) + ": " + why);
  };
  while (i < s.size()) {
    const auto b0 = static_cast<unsigned char>(s[i]);
    std::size_t len = 0;
    char32_t cp = 0, min = 0;
    if (b0 < 0x80) {
      out.push_back(b0);
      ++i;
      continue;
    } else if ((b0 & 0xe0) == 0xc0) {
      len = 2, cp = b0 & 0x1fu, min = 0x80;
    } else if ((b0 & 0xf0) == 0xe0) {
      len = 3, cp = b0 & 0x0fu, min = 0x800;
    } else if ((b0 & 0xf8) == 0xf0) {
      len = 4, cp = b0 & 0x07u, min = 0x10000;
    } else {
      bad("not a leading byte");
    }
    if (s.size() - i < len) bad("truncated sequence");
    for (std::size_t k = 1; k < len; ++k) {
      const auto b = static_cast<unsigned char>(s[i + k]);
      if ((b & 0xc0) != 0x80) bad("expected a continuation byte");
      cp = (cp << 6) | (b & 0x3fu);
    }
    if (cp < min) bad("overlong encoding");
    if (cp > 0x10ffff || (cp >= 0xd800 && cp <= 0xdfff)) bad("not a Unicode scalar value");
    out.push_back(cp);
    i += len;
  }
  return out;
}

std::string utf32_to_utf8(std::u32string_view text) {
  std::string out;
  out.reserve(text.size());
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char32_t c = text[i];
    if (c > 0x10ffff || (c >= 0xd800 && c <= 0xdfff))
      throw std::invalid_argument("code point " + std::to_string(static_cast<std::uint32_t>(c)) +
                                  " at index " + std::to_string(i) +
                                  " is not a Unicode scalar value");
    if (c < 0x80) {
      out.push_back(static_cast<char>(c));
    } else if (c < 0x800) {
      out.push_back(static_cast<char>(0xc0 | (c >> 6)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3f)));
    } else if (c < 0x10000) {
      out.push_back(static_cast<char>(0xe0 | (c >> 12)));
      out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3f)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3f)));
    } else {
      out.push_back(static_cast<char>(0xf0 | (c >> 18)));
      out.push_back(static_cast<char>(0x80 | ((c >> 12) & 0x3f)));
      out.push_back(static_cast<char>(0x80 | ((c >> 6) & 0x3f)));
      out.push_back(static_cast<char>(0x80 | (c & 0x3f)));
    }
  }
  return out;
}

}  // namespace skelarm::io
