// Tests of report/sha256.cpp: the FIPS 180-2 test vectors.

#include "report/sha256.hpp"

#include <catch2/catch.hpp>

namespace report = skelarm::report;

TEST_CASE("sha256_hex matches the FIPS 180-2 test vectors", "[metrics]") {
  CHECK(report::sha256_hex("abc") ==
        "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  CHECK(report::sha256_hex("") ==
        "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  CHECK(report::sha256_hex("abcdbcdecdefdefgefghfghighijhijkijkljklmklmnlmnomnopnopq") ==
        "248d6a61d20638b8e5c026930c3e6039a33ce45964ff2167f6ecedd419db06c1");
}
