// Tests of report/sha256.cpp: the FIPS 180-2 test vectors and lengths around the padding edges.

#include "report/sha256.hpp"

#include <catch2/catch.hpp>
#include <string>
#include <utility>

namespace report = skelarm::report;

TEST_CASE("sha256_hex matches the FIPS 180-2 test vectors", "[metrics]") {
  CHECK(report::sha256_hex("abc") ==
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(report::sha256_hex("") ==
        "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(report::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}

TEST_CASE("sha256_hex pads every length around the block boundaries", "[metrics]") {
  // Digests from Python's hashlib of the bytes (7 i + 3) mod 256, i = 0 … n−1: 55 and 56 bytes
  // put the length into the same or the next block, 63–65 and 119–120 cross block edges.
  const std::pair<std::size_t, const char*> cases[] = {
      {55, "e7313d333c272e639f790978283f9eb392e843d0f29b7016828bb1daa4aac70b"},
      {56, "4324d65f3c103567f5589c710bc08f8523f929a9272e3af36fc968e52abc6c27"},
      {63, "81c80242132f230c3bd41b3e63bbcff16107339549214a99614ff26664625055"},
      {64, "39e3d7b6b5d075d37d053ad89b24b41bef4f3c29760c84447cab3f3be1882241"},
      {65, "aacca6ff74fdbb296d165a45cecfa04e5127bc008770fbbdd48006f2d2fae95e"},
      {119, "9ce7368e4daf32341631b492e80359dc9f594b48453cd0dd5bf0b19279cc177e"},
      {120, "7836b787757e95e58b3ca5aec90b1b004e8deba1e50e9675af9cabf1a13a04b5"},
      {1000, "1e9bc38cbf860b9ec31918b065f9b52476c549a782e0e7990bed8ce3868d2371"}};
  for (const auto& [n, digest] : cases) {
    std::string data(n, '\0');
    for (std::size_t i = 0; i < n; ++i)
      data[i] = static_cast<char>((7 * i + 3) & 0xFF);
    INFO(n << " bytes");
    CHECK(report::sha256_hex(data) == digest);
  }
  // FIPS 180-2, appendix B.3: one million 'a'.
  CHECK(report::sha256_hex(std::string(1000000, 'a')) ==
        "cdc76e5c9914fb9281a1c7e284d73e67f1809a48a497200e046d39ccc7112cd0");
}
