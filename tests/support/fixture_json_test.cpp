// The JSON-free fixture reader: every kind of value, escapes, and located errors on bad input.
#include "support/fixture_json.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>
#include <vector>

using skelarm::test::FixtureJson;
using skelarm::test::parse_fixture_json;

TEST_CASE("fixture json reads every kind of value", "[fixture_json]") {
  const FixtureJson j = parse_fixture_json(R"({
    "null": null, "yes": true, "no": false,
    "int": -12, "real": 0.125, "exp": 2.5e-3, "big": 1E+2,
    "text": "plain",
    "list": [1, 2.5, [3]],
    "nested": {"a": {"b": []}, "empty": {}}
  })");
  REQUIRE(j.is_object());
  CHECK(j.size() == 10);
  CHECK(j["null"].is_null());
  CHECK(j["yes"].get<bool>());
  CHECK_FALSE(j["no"].get<bool>());
  CHECK(j["int"].get<int>() == -12);
  CHECK(j["real"].get<double>() == 0.125);
  CHECK(j["exp"].get<double>() == 2.5e-3);
  CHECK(j["big"].get<std::size_t>() == 100);
  CHECK(j["text"].get<std::string>() == "plain");
  CHECK(j["list"].size() == 3);
  CHECK(j["list"][2][0].get<double>() == 3.0);
  CHECK(j["nested"]["a"]["b"].size() == 0);
  CHECK(j["nested"]["empty"].is_object());
  CHECK(j.contains("text"));
  CHECK_FALSE(j.contains("missing"));
  // Members keep their file order.
  std::vector<std::string> keys;
  for (const auto& [key, value] : j.items())
    keys.push_back(key);
  CHECK(keys.front() == "null");
  CHECK(keys.back() == "nested");
}

TEST_CASE("fixture json numbers are the correctly rounded doubles", "[fixture_json]") {
  // The shortest round-trip text of a double parses back to the same bits.
  const FixtureJson j = parse_fixture_json("[0.1, 1.7976931348623157e308, 5e-324, -0.0]");
  CHECK(j[0].get<double>() == 0.1);
  CHECK(j[1].get<double>() == 1.7976931348623157e308);
  CHECK(j[2].get<double>() == 5e-324);
  CHECK(std::signbit(j[3].get<double>()));
  CHECK(j.get<std::vector<double>>().size() == 4);
}

TEST_CASE("fixture json strings decode their escapes", "[fixture_json]") {
  const FixtureJson j =
      parse_fixture_json(R"(["q\"uote\\ \/ \b\f\n\r\t", "\u00e9\u20ac", "\ud83d\ude00"])");
  CHECK(j[0].get<std::string>() == "q\"uote\\ / \b\f\n\r\t");
  CHECK(j[1].get<std::string>() == "\xC3\xA9\xE2\x82\xAC");  // é €
  CHECK(j[2].get<std::string>() == "\xF0\x9F\x98\x80");      // U+1F600 from a surrogate pair
}

TEST_CASE("malformed fixture json is an error naming the place", "[fixture_json][errors]") {
  using Catch::Matchers::Contains;
  auto error_of = [](const std::string& text) {
    try {
      parse_fixture_json(text, "f.json");
    } catch (const std::runtime_error& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  CHECK(error_of("{\"a\": 1,\n  \"b\" 2}") ==
        "f.json:2:7: expected ':' after a member name, got '2'");
  CHECK(error_of("[1, 2") == "f.json:1:6: expected ',' or ']' in an array, got the end");
  CHECK(error_of("[1] x") == "f.json:1:5: expected the end of the document, got 'x'");
  CHECK_THAT(error_of("01"), Contains("expected the end of the document"));
  CHECK_THAT(error_of("-"), Contains("expected a digit"));
  CHECK_THAT(error_of("1."), Contains("expected a digit after the decimal point"));
  CHECK_THAT(error_of("[tru]"), Contains("expected a value"));
  CHECK_THAT(error_of("\"abc"), Contains("expected a closing quote"));
  CHECK_THAT(error_of("\"\\x\""), Contains("expected an escape"));
  CHECK_THAT(error_of("\"\\u12g4\""), Contains("expected 4 hex digits"));
  CHECK_THAT(error_of("\"\\ud83d\""), Contains("expected a low surrogate"));
  CHECK_THAT(error_of("\"a\nb\""), Contains("expected no control character"));
  CHECK_THAT(error_of("1e999"), Contains("expected a number that fits a double"));
  CHECK_THAT(error_of(""), Contains("expected a value"));
}

TEST_CASE("fixture json lookups that do not fit say what was asked", "[fixture_json][errors]") {
  const FixtureJson j = parse_fixture_json(R"({"a": [1.5], "s": "x"})");
  CHECK_THROWS_WITH(j.at("b"), "fixture json: no member 'b'");
  CHECK_THROWS_WITH(j["a"][1], "fixture json: index 1 past an array of 1");
  CHECK_THROWS_WITH(j["s"].get<double>(), "fixture json: expected a number, got string");
  CHECK_THROWS_WITH(j["a"][0].get<int>(), "fixture json: expected an int, got 1.500000");
  CHECK_THROWS_WITH(j["a"].items(), "fixture json: expected an object, got array");
  CHECK_THROWS_WITH(j["s"].elements(), "fixture json: expected an array, got string");
}
