// Tests of report/html_text.cpp: escaping for <script> and URLs, readable numbers, dotted paths.

#include <catch2/catch.hpp>
#include <cstdint>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "report/html_text.hpp"

using skelarm::report::find_path;
using skelarm::report::format_readable;
using skelarm::report::script_json;
using skelarm::report::url_path_escape;
using Json = nlohmann::ordered_json;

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
