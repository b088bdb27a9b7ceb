#include "engine/io/printable.hpp"

#include <catch2/catch.hpp>

using skelarm::io::printable;

TEST_CASE("printable: terminal controls from input become visible escapes", "[io][printable]") {
  CHECK(printable("controller.kp") == "controller.kp");
  CHECK(printable("line one\n\tindented") == "line one\n\tindented");
  CHECK(printable("\x1b[2J\x1b]0;owned\x07") == "\\x1b[2J\\x1b]0;owned\\x07");
  CHECK(printable(std::string("nul\0byte", 8)) == "nul\\x00byte");
  CHECK(printable("del\x7f") == "del\\x7f");
  CHECK(printable("csi\xc2\x9b"
                  "31m") == "csi\\u009b31m");
  CHECK(printable("bad \xff byte") == "bad \\xff byte");
  CHECK(printable("r\xc3\xa9sum\xc3\xa9 \xe2\x86\x92 \xf0\x9f\x98\x80") ==
        "r\xc3\xa9sum\xc3\xa9 \xe2\x86\x92 \xf0\x9f\x98\x80");
  CHECK(printable("\xe2\x82") == "\\xe2\\x82");
}
