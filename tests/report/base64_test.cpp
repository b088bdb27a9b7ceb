// Tests of report/base64.cpp: the RFC 4648 vectors and a round trip through an independent
// decoder.

#include "report/base64.hpp"

#include <catch2/catch.hpp>
#include <cstdint>
#include <random>
#include <string>
#include <vector>

using skelarm::report::base64_encode;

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
