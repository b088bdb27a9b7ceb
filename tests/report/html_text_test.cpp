// Tests of report/base64.cpp and report/html_text.cpp: RFC 4648 vectors, escaping for HTML,
// <script> and URLs, readable numbers, dotted paths.

#include <catch2/catch.hpp>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "report/base64.hpp"
#include "report/html_text.hpp"

using skelarm::report::base64_encode;
using skelarm::report::find_path;
using skelarm::report::format_readable;
using skelarm::report::html_escape;
using skelarm::report::script_json;
using skelarm::report::url_path_escape;
using Json = nlohmann::ordered_json;

namespace {

// Decoder written from the RFC's table for the round-trip property (not a copy of the encoder:
// it maps characters back by search).
std::vector<std::uint8_t> decode(const std::string& text) {
  const std::string alphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::vector<std::uint8_t> out;
  std::uint32_t acc = 0;
  int bits = 0;
  for (const char c : text) {
    if (c == '=') break;
    acc = (acc << 6) | static_cast<std::uint32_t>(alphabet.find(c));
    bits += 6;
    if (bits >= 8) {
      bits -= 8;
      out.push_back(static_cast<std::uint8_t>((acc >> bits) & 0xFF));
    }
  }
  return out;
}

}  // namespace

TEST_CASE("base64 matches the RFC 4648 test vectors", "[html][base64]") {
  // RFC 4648 §10.
  CHECK(base64_encode(std::string_view("")) == "");
  CHECK(base64_encode(std::string_view("f")) == "Zg==");
  CHECK(base64_encode(std::string_view("fo")) == "Zm8=");
  CHECK(base64_encode(std::string_view("foo")) == "Zm9v");
  CHECK(base64_encode(std::string_view("foob")) == "Zm9vYg==");
  CHECK(base64_encode(std::string_view("fooba")) == "Zm9vYmE=");
  CHECK(base64_encode(std::string_view("foobar")) == "Zm9vYmFy");
  // The last two alphabet characters and high bytes.
  const std::vector<std::uint8_t> high = {0xFB, 0xFF, 0xBF, 0x00, 0x10, 0x83};
  CHECK(base64_encode(high) == "+/+/ABCD");
}

TEST_CASE("base64 round-trips random bytes of every length remainder", "[html][base64]") {
  std::mt19937_64 rng(20240601);
  std::uniform_int_distribution<int> byte(0, 255);
  for (std::size_t n = 0; n < 70; ++n) {
    std::vector<std::uint8_t> bytes(n);
    for (auto& b : bytes)
      b = static_cast<std::uint8_t>(byte(rng));
    const std::string text = base64_encode(bytes);
    INFO("length " << n);
    CHECK(text.size() == (n + 2) / 3 * 4);
    CHECK(decode(text) == bytes);
  }
}

TEST_CASE("html_escape replaces the five markup characters", "[html][escape]") {
  CHECK(html_escape("<script>alert(1)</script>") == "&lt;script&gt;alert(1)&lt;/script&gt;");
  CHECK(html_escape("a & b \"c\" 'd'") == "a &amp; b &quot;c&quot; &#39;d&#39;");
  CHECK(html_escape("&amp;") == "&amp;amp;");  // escaping twice shows the text, not the char
  CHECK(html_escape("µ·τ ünïcode") == "µ·τ ünïcode");
}

TEST_CASE("script_json cannot close a script element", "[html][escape]") {
  const Json value = {{"name", "</script><script>alert(1)</script><!--"}, {"t", {0.1, 2.5}}};
  const std::string text = script_json(value);
  CHECK(text.find('<') == std::string::npos);
  CHECK(text.find('>') == std::string::npos);
  CHECK(text.find('&') == std::string::npos);
  // Still JSON that means the same.
  CHECK(Json::parse(text) == value);
  // Invalid UTF-8 does not throw.
  CHECK_NOTHROW(script_json(Json("bad \xff byte")));
}

TEST_CASE("url_path_escape keeps a relative path a path", "[html][escape]") {
  CHECK(url_path_escape("reach/report.html") == "reach/report.html");
  CHECK(url_path_escape("a b/#1?x.html") == "a%20b/%231%3Fx.html");
  CHECK(url_path_escape("javascript:alert(1)") == "javascript%3Aalert%281%29");
  CHECK(url_path_escape("\"><") == "%22%3E%3C");
  CHECK(url_path_escape("µ") == "%C2%B5");
}

TEST_CASE("format_readable gives three significant digits", "[html][format]") {
  CHECK(format_readable(0.0) == "0");
  CHECK(format_readable(1.85e-5) == "1.85e-5");
  CHECK(format_readable(7.3012e-05) == "7.3e-5");
  CHECK(format_readable(0.0731234) == "0.0731");
  CHECK(format_readable(0.001) == "0.001");
  CHECK(format_readable(1.58) == "1.58");
  CHECK(format_readable(2.0) == "2");
  CHECK(format_readable(-0.093) == "-0.093");
  CHECK(format_readable(1580.4) == "1580");
  CHECK(format_readable(123456.0) == "1.23e5");
  CHECK(format_readable(3.1e-13) == "3.1e-13");
  CHECK(format_readable(0.12345, 5) == "0.12345");
  CHECK(format_readable(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(format_readable(std::numeric_limits<double>::quiet_NaN()) == "nan");
}

TEST_CASE("find_path walks dotted keys", "[html][format]") {
  const Json doc = Json::parse(R"({"a": {"b": {"c": 3}, "n": null}, "x": [1]})");
  REQUIRE(find_path(doc, "a.b.c") != nullptr);
  CHECK(*find_path(doc, "a.b.c") == 3);
  CHECK(find_path(doc, "a.n")->is_null());
  CHECK(find_path(doc, "a.b.d") == nullptr);
  CHECK(find_path(doc, "a.b.c.d") == nullptr);  // a number has no keys
  CHECK(find_path(doc, "x.0") == nullptr);      // arrays are not indexed by paths
}
