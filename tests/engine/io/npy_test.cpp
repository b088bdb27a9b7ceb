// Tests of engine/io/npy.cpp: NPY 1.0 encoding byte for byte as numpy writes it, decoding,
// and rejection of every malformed input with a message naming the file and member.

#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <cstring>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "engine/io/npy.hpp"

namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::Equals;
using skelarm::io::decode_npy;
using skelarm::io::decode_npy_header;
using skelarm::io::decode_npy_string;
using skelarm::io::encode_npy;
using skelarm::io::encode_npy_string;
using skelarm::io::LogFormatError;

using Bytes = std::vector<std::uint8_t>;

std::string header_text(const Bytes& npy) {
  const std::size_t len = npy[8] | (npy[9] << 8);
  return std::string(npy.begin() + 10, npy.begin() + 10 + static_cast<std::ptrdiff_t>(len));
}

/// numpy 1.24's header: the dict, room for the first axis to grow to 21 digits, spaces up to a
/// 64-byte boundary, '\n'.
std::string numpy_header(const std::string& dict, std::size_t first_axis_digits) {
  std::string h = dict + std::string(21 - first_axis_digits, ' ');
  h += std::string(64 - (10 + h.size() + 1) % 64, ' ');
  return h + '\n';
}

/// `npy` with the first `from` in its header replaced by `to`, padded with spaces to the same
/// length so the header length field stays right.
Bytes patch_header(Bytes npy, const std::string& from, std::string to) {
  std::string header = header_text(npy);
  const auto at = header.find(from);
  REQUIRE(at != std::string::npos);
  REQUIRE(to.size() <= from.size());
  to.resize(from.size(), ' ');
  std::copy(to.begin(), to.end(), npy.begin() + 10 + static_cast<std::ptrdiff_t>(at));
  return npy;
}

/// An NPY 1.0 file with a hand-written header (padded to 64 bytes) and `data_bytes` zero bytes.
Bytes with_header(std::string dict, std::size_t data_bytes) {
  dict += std::string(64 - (10 + dict.size() + 1) % 64, ' ') + '\n';
  Bytes b = {0x93,
             'N',
             'U',
             'M',
             'P',
             'Y',
             1,
             0,
             static_cast<std::uint8_t>(dict.size() & 0xff),
             static_cast<std::uint8_t>(dict.size() >> 8)};
  for (const char c : dict)
    b.push_back(static_cast<std::uint8_t>(c));
  b.resize(b.size() + data_bytes, 0);
  return b;
}

std::string decode_error(const Bytes& b) {
  try {
    (void)decode_npy(b, "run.sklog.npz", "q.npy");
  } catch (const LogFormatError& e) {
    CHECK(e.member() == "q.npy");
    CHECK(e.file() == "run.sklog.npz");
    return e.what();
  }
  FAIL("decode_npy accepted a malformed input");
  return {};
}

}  // namespace

TEST_CASE("npy: float64 header is exactly numpy's, data 64-byte aligned", "[io][npz][npy]") {
  const std::vector<double> values(2002, 0.5);
  const Bytes b = encode_npy(values, std::vector<std::size_t>{1001, 2});
  const std::string expected =
      numpy_header("{'descr': '<f8', 'fortran_order': False, 'shape': (1001, 2), }", 4);
  CHECK(expected.size() == 118);
  CHECK_THAT(header_text(b), Equals(expected));
  CHECK(b.size() == 128 + 2002 * 8);
  CHECK(std::memcmp(b.data(), "\x93NUMPY\x01\x00\x76\x00", 10) == 0);

  const Bytes v = encode_npy(std::vector<double>(7, 1.0), std::vector<std::size_t>{7});
  CHECK_THAT(header_text(v),
             Equals(numpy_header("{'descr': '<f8', 'fortran_order': False, 'shape': (7,), }", 1)));
  const Bytes e = encode_npy({}, std::vector<std::size_t>{0, 3});
  CHECK_THAT(
      header_text(e),
      Equals(numpy_header("{'descr': '<f8', 'fortran_order': False, 'shape': (0, 3), }", 1)));
  CHECK(e.size() == 128);
}

TEST_CASE("npy: float64 round trip keeps every bit", "[io][npz][npy]") {
  const std::vector<double> values = {0.0,
                                      -0.0,
                                      1.0,
                                      -2.5,
                                      std::numeric_limits<double>::denorm_min(),
                                      std::numeric_limits<double>::max(),
                                      std::numeric_limits<double>::infinity(),
                                      std::numeric_limits<double>::quiet_NaN()};
  const std::vector<std::size_t> shape{4, 2};
  const Bytes b = encode_npy(values, shape);
  // Little-endian data right after the 128-byte header.
  std::uint64_t first_bits = 0;
  for (int k = 0; k < 8; ++k)
    first_bits |= std::uint64_t{b[128 + 16 + k]} << (8 * k);
  CHECK(first_bits == std::bit_cast<std::uint64_t>(1.0));

  const auto a = decode_npy(b, "f", "m");
  CHECK(a.shape == shape);
  REQUIRE(a.data.size() == values.size());
  for (std::size_t i = 0; i < values.size(); ++i)
    CHECK(std::bit_cast<std::uint64_t>(a.data[i]) == std::bit_cast<std::uint64_t>(values[i]));

  const auto h = decode_npy_header(b, "f", "m");
  CHECK(h.descr == "<f8");
  CHECK_FALSE(h.fortran_order);
  CHECK(h.data_offset == 128);
}

TEST_CASE("npy: encode_npy checks the shape against the data", "[io][npz][npy]") {
  CHECK_THROWS_WITH(encode_npy(std::vector<double>(5), std::vector<std::size_t>{2, 3}),
                    Equals("encode_npy: shape (2, 3) needs 6 values, got 5"));
}

TEST_CASE("npy: unicode strings are UTF-32LE with numpy's header", "[io][npz][npy]") {
  const std::string text = "h\xc3\xa9llo\xe2\x82\xac\xf0\x9f\x98\x80";  // "héllo€😀"
  const Bytes b = encode_npy_string(text);
  CHECK_THAT(header_text(b),
             Equals(numpy_header("{'descr': '<U7', 'fortran_order': False, 'shape': (), }", 21)));
  // Exactly what numpy 1.24 writes for np.array('héllo€😀') after the header.
  const Bytes data(b.begin() + 128, b.end());
  const Bytes numpy_data = {0x68, 0, 0,    0, 0xe9, 0, 0,    0,    0x6c, 0, 0, 0,    0x6c, 0,
                            0,    0, 0x6f, 0, 0,    0, 0xac, 0x20, 0,    0, 0, 0xf6, 1,    0};
  CHECK(data == numpy_data);
  CHECK(decode_npy_string(b, "f", "m") == text);

  // The empty string is one NUL code point ('<U1'), as numpy stores it; it decodes to "".
  const Bytes empty = encode_npy_string("");
  CHECK_THAT(header_text(empty), Contains("'descr': '<U1'"));
  CHECK(decode_npy_string(empty, "f", "m").empty());

  CHECK_THROWS_WITH(encode_npy_string("ab\xff"), Contains("invalid UTF-8 at byte 2"));
}

TEST_CASE("npy: UTF-8 conversion rejects what is not Unicode", "[io][npz][npy]") {
  using skelarm::io::utf32_to_utf8;
  using skelarm::io::utf8_to_utf32;
  CHECK(utf8_to_utf32("a\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80") == U"a\u00e9\u20ac\U0001F600");
  CHECK(utf32_to_utf8(U"a\u00e9\u20ac\U0001F600") == "a\xc3\xa9\xe2\x82\xac\xf0\x9f\x98\x80");
  CHECK_THROWS_WITH(utf8_to_utf32("\xc0\xaf"), Contains("overlong"));
  CHECK_THROWS_WITH(utf8_to_utf32("\xed\xa0\x80"), Contains("not a Unicode scalar value"));
  CHECK_THROWS_WITH(utf8_to_utf32("\xe2\x82"), Contains("truncated sequence"));
  CHECK_THROWS_WITH(utf8_to_utf32("\x80"), Contains("not a leading byte"));
  CHECK_THROWS_WITH(utf32_to_utf8(std::u32string(1, char32_t{0x110000})),
                    Contains("not a Unicode scalar value"));
}

TEST_CASE("npy: headers as other writers spell them are accepted", "[io][npz][npy]") {
  const Bytes b = with_header("{\"shape\":(2,3),\"fortran_order\":False,\"descr\":\"<f8\"}", 48);
  const auto a = decode_npy(b, "f", "m");
  CHECK(a.shape == std::vector<std::size_t>{2, 3});
  const Bytes scalar = with_header("{'descr': '<f8', 'fortran_order': False, 'shape': ()}", 8);
  CHECK(decode_npy(scalar, "f", "m").data.size() == 1);
}

TEST_CASE("npy: malformed arrays are rejected with a message", "[io][npz][npy]") {
  const Bytes good = encode_npy(std::vector<double>(6, 1.0), std::vector<std::size_t>{3, 2});
  const std::string prefix = "run.sklog.npz: q.npy: ";

  SECTION("wrong magic") {
    Bytes b = good;
    b[1] = 'X';
    CHECK_THAT(decode_error(b),
               Equals(prefix + "not an NPY array (wrong magic; expected \\x93NUMPY)"));
    CHECK_THAT(decode_error(Bytes{}), Contains("wrong magic"));
  }
  SECTION("unsupported version") {
    Bytes b = good;
    b[6] = 2;
    CHECK_THAT(decode_error(b),
               Equals(prefix + "unsupported NPY format version 2.0 (expected 1.0)"));
  }
  SECTION("non-float64 dtype") {
    CHECK_THAT(decode_error(patch_header(good, "'<f8'", "'<i4'")),
               Equals(prefix + "dtype '<i4' is not float64 ('<f8')"));
    CHECK_THAT(decode_error(patch_header(good, "'<f8'", "'<U5'")),
               Equals(prefix + "dtype '<U5' is not float64 ('<f8')"));
  }
  SECTION("big-endian") {
    CHECK_THAT(decode_error(patch_header(good, "'<f8'", "'>f8'")),
               Equals(prefix + "big-endian data ('>f8') is not supported; expected little-endian "
                               "float64 ('<f8')"));
  }
  SECTION("Fortran order") {
    CHECK_THAT(
        decode_error(patch_header(good, "False", "True")),
        Equals(prefix + "Fortran-order data is not supported (fortran_order must be False)"));
  }
  SECTION("truncated data") {
    Bytes b = good;
    b.resize(b.size() - 8);
    CHECK_THAT(decode_error(b),
               Equals(prefix + "truncated data: shape (3, 2) needs 48 bytes, the member has 40"));
  }
  SECTION("trailing bytes") {
    Bytes b = good;
    b.push_back(0);
    CHECK_THAT(decode_error(b),
               Equals(prefix + "1 unexpected bytes after the data (shape (3, 2) needs 48)"));
  }
  SECTION("shape and size mismatch") {
    CHECK_THAT(decode_error(patch_header(good, "(3, 2)", "(4, 2)")),
               Contains("truncated data: shape (4, 2) needs 64 bytes, the member has 48"));
    CHECK_THAT(decode_error(patch_header(good, "(3, 2)", "(3,)")),
               Contains("24 unexpected bytes after the data (shape (3,) needs 24)"));
  }
  SECTION("truncated header") {
    Bytes b(good.begin(), good.begin() + 60);
    CHECK_THAT(decode_error(b),
               Equals(prefix + "truncated NPY header: 118 bytes announced, 50 present"));
    CHECK_THAT(decode_error(Bytes(good.begin(), good.begin() + 8)),
               Equals(prefix + "truncated NPY header"));
  }
  SECTION("malformed header dicts") {
    const auto bad = [&](const std::string& dict) { return decode_error(with_header(dict, 48)); };
    CHECK_THAT(bad("['descr', '<f8']"),
               Equals(prefix + "malformed header: the header must be a dict starting with '{'"));
    CHECK_THAT(bad("{'descr': '<f8', 'fortran_order': False}"),
               Equals(prefix + "malformed header: the header has no 'shape'"));
    CHECK_THAT(
        bad("{'descr': '<f8', 'fortran_order': False, 'shape': (6,), 'x': 1}"),
        Equals(prefix + "malformed header: unexpected key 'x' (expected 'descr', 'fortran_order', "
                        "'shape')"));
    CHECK_THAT(bad("{'descr': '<f8', 'descr': '<f8', 'fortran_order': False, 'shape': (6,)}"),
               Equals(prefix + "malformed header: duplicate key 'descr'"));
    CHECK_THAT(bad("{'descr': '<f8', 'fortran_order': False, 'shape': (6)}"),
               Equals(prefix + "malformed header: 'shape' must be a tuple, e.g. (5,) not (5)"));
    CHECK_THAT(bad("{'descr': '<f8', 'fortran_order': False, 'shape': [6]}"),
               Contains("'shape' must be a tuple"));
    CHECK_THAT(bad("{'descr': '<f8', 'fortran_order': false, 'shape': (6,)}"),
               Contains("expected True or False for 'fortran_order'"));
    CHECK_THAT(bad("{'descr': '<f8', 'fortran_order': False, 'shape': (-6,)}"),
               Contains("expected a non-negative integer in 'shape'"));
    CHECK_THAT(bad("{'descr': '<f8', 'fortran_order': False, 'shape': (99999999999999999999,)}"),
               Contains("a dimension in 'shape' is too large"));
    CHECK_THAT(bad("{'descr': '<f8', 'fortran_order': False, 'shape': (6,)} x"),
               Contains("unexpected text after the header dict"));
    CHECK_THAT(bad("{'descr': '<f8, 'fortran_order': False, 'shape': (6,)}"),
               Contains("malformed header"));
    CHECK_THAT(bad("{'descr': [('a', '<f8')], 'fortran_order': False, 'shape': (6,)}"),
               Contains("structured dtypes are not supported"));
    CHECK_THAT(bad("{'descr': '<f8', 'fortran_order': False, 'shape': (6,), 'd\xc3\xa9': 1}"),
               Equals(prefix + "malformed header: it is not printable ASCII"));
  }
  SECTION("a shape too large for memory") {
    CHECK_THAT(
        decode_error(with_header(
            "{'descr': '<f8', 'fortran_order': False, 'shape': (4294967296, 4294967296)}", 0)),
        Contains("is too large for any file"));
  }
}

TEST_CASE("npy: malformed strings are rejected with a message", "[io][npz][npy]") {
  const auto error = [](const Bytes& b) -> std::string {
    try {
      (void)decode_npy_string(b, "run.sklog.npz", "__meta__.npy");
    } catch (const LogFormatError& e) {
      return e.what();
    }
    return "accepted";
  };
  const std::string prefix = "run.sklog.npz: __meta__.npy: ";
  const Bytes good = encode_npy_string("abc");
  CHECK_THAT(error(encode_npy(std::vector<double>(1), std::vector<std::size_t>{1})),
             Equals(prefix + "dtype '<f8' is not a unicode string ('<U…')"));
  CHECK_THAT(error(patch_header(good, "'<U3'", "'>U3'")),
             Equals(prefix + "dtype '>U3' is not little-endian UTF-32; expected '<U…'"));
  CHECK_THAT(error(with_header("{'descr': '<U3', 'fortran_order': False, 'shape': (1,)}", 12)),
             Equals(prefix + "expected a 0-d string, got shape (1,)"));
  Bytes truncated = good;
  truncated.pop_back();
  CHECK_THAT(error(truncated),
             Equals(prefix + "truncated data: dtype '<U3' needs 12 bytes, the member has 11"));
  Bytes surrogate = good;
  surrogate[128] = 0x00;
  surrogate[129] = 0xd8;
  CHECK_THAT(error(surrogate), Contains("code point 55296 at index 0 is not a Unicode scalar"));
  CHECK_THAT(
      error(with_header("{'descr': '<U99999999999', 'fortran_order': False, 'shape': ()}", 0)),
      Contains("is not a unicode string"));
}

TEST_CASE("npy: mutated inputs never crash the decoder", "[io][npz][npy]") {
  // A poor man's fuzzer: flipped, truncated and overwritten bytes must either decode or throw
  // LogFormatError — nothing else (run under ASan/UBSan to catch out-of-bounds reads).
  constexpr int kMutants = 3000;
  std::mt19937_64 rng(20261213);
  const std::vector<Bytes> seeds = {
      encode_npy(std::vector<double>(6, 1.0), std::vector<std::size_t>{3, 2}),
      encode_npy_string("schema_version = 1\n"),
      with_header("{'descr':'<f8','fortran_order':False,'shape':(1,)}", 8)};
  int decoded = 0, rejected = 0;
  for (int i = 0; i < kMutants; ++i) {
    Bytes b = seeds[static_cast<std::size_t>(i) % seeds.size()];
    const int edits = 1 + static_cast<int>(rng() % 4);
    for (int k = 0; k < edits && !b.empty(); ++k) {
      const std::size_t at = rng() % b.size();
      switch (rng() % 3) {
        case 0:
          b[at] = static_cast<std::uint8_t>(rng());
          break;
        case 1:
          b.resize(at);
          break;
        default:
          b[at] = "{}(),:'\"0123456789 \n"[rng() % 20];
      }
    }
    try {
      (void)decode_npy(b, "fuzz", "m");
      ++decoded;
    } catch (const LogFormatError&) {
      ++rejected;
    }
    try {
      (void)decode_npy_string(b, "fuzz", "m");
    } catch (const LogFormatError&) {
    }
  }
  CHECK(decoded + rejected == kMutants);
  CHECK(rejected > 0);
}

TEST_CASE("npy: the data size a header describes, checked before reading the data",
          "[io][npz][npy]") {
  using skelarm::io::check_npy_data_size;
  using skelarm::io::npy_data_bytes;
  using skelarm::io::NpyHeader;
  const NpyHeader f8{.descr = "<f8", .fortran_order = false, .shape = {3, 2}, .data_offset = 128};
  CHECK(npy_data_bytes(f8) == std::optional<std::size_t>(48));
  CHECK(npy_data_bytes({.descr = "<U5", .shape = {}}) == std::optional<std::size_t>(20));
  CHECK(npy_data_bytes({.descr = "<f8", .shape = {}}) == std::optional<std::size_t>(8));
  CHECK(npy_data_bytes({.descr = "<f8", .shape = {0, 7}}) == std::optional<std::size_t>(0));
  // Kinds the decoders refuse from the header alone, and sizes beyond size_t: no size.
  CHECK_FALSE(npy_data_bytes({.descr = "<i8", .shape = {3}}));
  CHECK_FALSE(npy_data_bytes({.descr = ">f8", .shape = {3}}));
  CHECK_FALSE(npy_data_bytes({.descr = "<f8", .fortran_order = true, .shape = {3}}));
  CHECK_FALSE(npy_data_bytes({.descr = "<U5", .shape = {2}}));
  CHECK_FALSE(npy_data_bytes({.descr = "<f8", .shape = {std::size_t{1} << 62, 4}}));
  // A 2 GB array is sized (the caller holds it against its limit).
  CHECK(npy_data_bytes({.descr = "<f8", .shape = {250000000}}) ==
        std::optional<std::size_t>(2000000000));

  CHECK_NOTHROW(check_npy_data_size(f8, 128 + 48, "f", "m"));
  CHECK_THROWS_WITH(check_npy_data_size(f8, 128 + 40, "f", "m"),
                    Equals("f: m: truncated data: shape (3, 2) needs 48 bytes, the member has 40"));
  CHECK_THROWS_WITH(check_npy_data_size(f8, 128 + 2048, "f", "m"),
                    Equals("f: m: 2000 unexpected bytes after the data (shape (3, 2) needs 48)"));
  CHECK_THROWS_WITH(
      check_npy_data_size({.descr = "<U3", .shape = {}, .data_offset = 64}, 64 + 13, "f", "m"),
      Equals("f: m: 1 unexpected bytes after the data (dtype '<U3' needs 12)"));
}
