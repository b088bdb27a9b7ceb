// Tests of engine/io/meta_toml.cpp: MetaValue trees as TOML text (layout, escapes, exact
// doubles) and back (key order kept, located syntax errors).

#include <bit>
#include <catch2/catch.hpp>
#include <cmath>
#include <limits>
#include <random>
#include <string>

#include "engine/io/input_error.hpp"
#include "engine/io/meta_toml.hpp"

namespace {

using Catch::Matchers::Contains;
using Catch::Matchers::Equals;
using Catch::Matchers::StartsWith;
using skelarm::MetaValue;
using skelarm::io::meta_from_toml;
using skelarm::io::meta_to_toml;
using skelarm::io::toml_double;
using Table = MetaValue::Table;
using Array = MetaValue::Array;

double read_back(double v) {
  MetaValue root;
  root["x"] = v;
  const MetaValue back = meta_from_toml(meta_to_toml(root), "double.toml");
  const MetaValue* x = back.find("x");
  REQUIRE(x != nullptr);
  REQUIRE(std::holds_alternative<double>(x->value));
  return std::get<double>(x->value);
}

}  // namespace

TEST_CASE("meta_toml: doubles are spelled like Python's repr", "[io][npz][meta]") {
  CHECK(toml_double(0.0) == "0.0");
  CHECK(toml_double(-0.0) == "-0.0");
  CHECK(toml_double(1.0) == "1.0");
  CHECK(toml_double(0.1) == "0.1");
  CHECK(toml_double(-3.141592653589793) == "-3.141592653589793");
  CHECK(toml_double(200.0) == "200.0");
  CHECK(toml_double(0.0001) == "0.0001");
  CHECK(toml_double(0.00001) == "1e-05");
  CHECK(toml_double(1e15) == "1000000000000000.0");
  CHECK(toml_double(1e16) == "1e+16");
  CHECK(toml_double(1.5e300) == "1.5e+300");
  CHECK(toml_double(123456.789) == "123456.789");
  CHECK(toml_double(5e-324) == "5e-324");
  CHECK(toml_double(std::numeric_limits<double>::infinity()) == "inf");
  CHECK(toml_double(-std::numeric_limits<double>::infinity()) == "-inf");
  CHECK(toml_double(std::numeric_limits<double>::quiet_NaN()) == "nan");
}

TEST_CASE("meta_toml: doubles read back bit for bit", "[io][npz][meta]") {
  constexpr int kSamples = 2000;
  std::mt19937_64 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::uniform_int_distribution<int> decade(-310, 308);
  for (int i = 0; i < kSamples; ++i) {
    // Random magnitudes across the whole range, and random bit patterns (finite ones).
    double v = unit(rng) * std::pow(10.0, decade(rng));
    if (i % 2) {
      v = std::bit_cast<double>(rng());
      if (!std::isfinite(v)) continue;
    }
    const double back = read_back(v);
    INFO("value " << toml_double(v));
    CHECK(std::bit_cast<std::uint64_t>(back) == std::bit_cast<std::uint64_t>(v));
  }
  for (const double v : {std::numeric_limits<double>::denorm_min(),
                         std::numeric_limits<double>::min(), std::numeric_limits<double>::max(),
                         -0.0, 0.1 + 0.2, std::numeric_limits<double>::infinity()}) {
    INFO("value " << toml_double(v));
    CHECK(std::bit_cast<std::uint64_t>(read_back(v)) == std::bit_cast<std::uint64_t>(v));
  }
  CHECK(std::isnan(read_back(std::numeric_limits<double>::quiet_NaN())));
}

TEST_CASE("meta_toml: the StateLog layout of the format description", "[io][npz][meta]") {
  MetaValue root;
  root["schema_version"] = 1;
  root["created_at"] = "2026-12-13T15:06:33.252407+00:00";
  root["producer"] = "ComputedTorque";
  root["skeleton"]["base_length"] = 0.0;
  root["skeleton"]["links"] = Array{Table{{"length", 1.0}, {"m", 1.0}, {"qmin", -0.5}},
                                    Table{{"length", 0.8}, {"m", 0.8}, {"qmin", -0.5}}};
  root["channels"]["q"] =
      Table{{"unit", "rad"}, {"label", "joint angle"}, {"columns", Array{"j1", "j2"}}};
  root["channels"]["tip"] = Table{{"unit", "m"}, {"label", "tip"}, {"columns", Array{"x", "y"}}};
  root["extra"]["source_config"]["skeleton"]["base_length"] = 0.0;
  root["extra"]["source_config"]["skeleton"]["link"] =
      Array{Table{{"length", 1.0}, {"com", Array{0.5, 0.0}}}};
  root["extra"]["run"] =
      Table{{"duration", 2.0}, {"grav_vec", Array{0.0, -9.81}}, {"enforce_limits", true}};
  root["extra"]["empty"] = Table{};                  // omitted
  root["extra"]["nested_empty"]["inner"] = Table{};  // omitted too
  const std::string expected = R"(schema_version = 1
created_at = "2026-12-13T15:06:33.252407+00:00"
producer = "ComputedTorque"

[skeleton]
base_length = 0.0

[[skeleton.links]]
length = 1.0
m = 1.0
qmin = -0.5

[[skeleton.links]]
length = 0.8
m = 0.8
qmin = -0.5

[channels]

[channels.q]
unit = "rad"
label = "joint angle"
columns = ["j1", "j2"]

[channels.tip]
unit = "m"
label = "tip"
columns = ["x", "y"]

[extra]

[extra.source_config]

[extra.source_config.skeleton]
base_length = 0.0

[[extra.source_config.skeleton.link]]
length = 1.0
com = [0.5, 0.0]

[extra.run]
duration = 2.0
grav_vec = [0.0, -9.81]
enforce_limits = true
)";
  CHECK_THAT(meta_to_toml(root), Equals(expected));

  // Reading it back gives the same tree minus the empty tables.
  MetaValue without_empty = root;
  auto& extra = without_empty["extra"].table();
  extra.erase(extra.begin() + 2, extra.end());
  CHECK(meta_from_toml(expected, "meta.toml") == without_empty);
}

TEST_CASE("meta_toml: key order survives, even a table before a plain key", "[io][npz][meta]") {
  MetaValue root;
  root["zeta"] = 1;
  root["alpha"] = Table{{"b", 2}, {"a", 1}};  // a table followed by a plain key: written inline
  root["mid"] = "x";
  root["tables"] = Array{Table{{"k", 1}}, Table{}};  // an array of tables before a plain key
  root["last"] = false;
  root["sec"] = Table{{"y", 1}, {"x", Table{{"d", 4}, {"c", 3}}}, {"w", 0}};
  root["arr"] = Array{Table{{"z", 1}, {"sub", Table{{"q", 1}}}}, Table{}};
  const std::string text = meta_to_toml(root);
  CHECK_THAT(text, Contains("alpha = { b = 2, a = 1 }\n"));
  CHECK_THAT(text, Contains("tables = [{ k = 1 }, {}]\n"));
  CHECK_THAT(text, Contains("x = { d = 4, c = 3 }\nw = 0\n"));
  CHECK_THAT(text, Contains("[[arr]]\nz = 1\n\n[arr.sub]\nq = 1\n\n[[arr]]\n"));
  CHECK(meta_from_toml(text, "order.toml") == root);
}

TEST_CASE("meta_toml: strings, keys, integers and mixed arrays", "[io][npz][meta]") {
  MetaValue root;
  root["text"] = "quote \" backslash \\ tab \t newline \n bell \x07 del \x7f end";
  root["unicode"] = "Spitze \xe2\x80\x93 \xc2\xb5m \xf0\x9f\xa6\xbe";  // "Spitze – µm 🦾"
  root["with space.and dot"] = 1;
  root[""] = "empty key";
  root["\xc3\xa9t\xc3\xa9"] = "key with accents";
  root["big"] = std::numeric_limits<std::int64_t>::min();
  root["mixed"] = Array{1, "two", 3.0, Array{}, Array{true, Array{1}}};
  root["nested"]["with.dot"]["x"] = 1;
  const std::string text = meta_to_toml(root);
  CHECK_THAT(
      text,
      Contains(R"(text = "quote \" backslash \\ tab \t newline \n bell \u0007 del \u007F end")"));
  CHECK_THAT(text, Contains("\"with space.and dot\" = 1\n"));
  CHECK_THAT(text, Contains("\"\" = \"empty key\"\n"));
  CHECK_THAT(text, Contains("big = -9223372036854775808\n"));
  CHECK_THAT(text, Contains("mixed = [1, \"two\", 3.0, [], [true, [1]]]\n"));
  CHECK_THAT(text, Contains("\n[nested]\n\n[nested.\"with.dot\"]\nx = 1\n"));
  CHECK(meta_from_toml(text, "strings.toml") == root);
}

TEST_CASE("meta_toml: reading keeps the text's order and types", "[io][npz][meta]") {
  const MetaValue m = meta_from_toml(R"(
z = 1
a.dotted = 2.5
b = { y = 1, x = [1, 2] }
when = 1979-05-27T07:32:00Z

[t.later]
k = "v"

[t]
first = true

[[arr]]
n = 1
)",
                                     "in.toml");
  REQUIRE(m.is_table());
  std::vector<std::string> keys;
  for (const auto& [k, v] : m.table())
    keys.push_back(k);
  CHECK(keys == std::vector<std::string>{"z", "a", "b", "when", "t", "arr"});
  CHECK(std::get<std::int64_t>(m.find("z")->value) == 1);
  CHECK(std::get<double>(m.find("a")->find("dotted")->value) == 2.5);
  CHECK(m.find("b")->table()[0].first == "y");
  CHECK(std::get<std::string>(m.find("when")->value) == "1979-05-27T07:32:00Z");
  // [t.later] came first in the text, so it leads t's keys.
  CHECK(m.find("t")->table()[0].first == "later");
  CHECK(m.find("arr")->array().size() == 1);
}

TEST_CASE("meta_toml: syntax errors are located", "[io][npz][meta]") {
  try {
    (void)meta_from_toml("a = 1\nb = [1,\n", "broken.toml");
    FAIL("accepted broken TOML");
  } catch (const skelarm::io::InputError& e) {
    CHECK(e.file() == "broken.toml");
    CHECK(e.line() == 2);
    CHECK_THAT(e.what(), StartsWith("broken.toml:2:9: "));
  }
  CHECK_THROWS_WITH(meta_from_toml("a = 1\na = 2\n", "dup.toml"), Contains("dup.toml:2:"));
}

TEST_CASE("meta_toml: bad input to the writer", "[io][npz][meta]") {
  CHECK_THROWS_WITH(meta_to_toml(MetaValue(1)), Equals("meta_to_toml: the root must be a table"));
  MetaValue root;
  root["s"]["bad"] = "\xff";
  CHECK_THROWS_WITH(meta_to_toml(root), Contains("meta_to_toml: s.bad: invalid UTF-8 at byte 0"));
}

TEST_CASE("meta_toml: nesting deeper than the limit is refused both ways", "[io][npz][meta]") {
  // 10 000 levels of [extra] metadata, as arrays, inline tables and a dotted header: located
  // errors before toml++ or the conversion recurse.
  const std::string arrays =
      "schema_version = 1\n[extra]\nx = " + std::string(10000, '[') + std::string(10000, ']');
  CHECK_THROWS_WITH(meta_from_toml(arrays, "meta.toml"),
                    StartsWith("meta.toml:3:68: tables and arrays nested more than 64 levels"));
  std::string header = "[extra";
  for (int i = 0; i < 10000; ++i)
    header += ".a";
  CHECK_THROWS_WITH(meta_from_toml(header + "]\nx = 1\n", "meta.toml"),
                    StartsWith("meta.toml:1:1: tables and arrays nested more than 64 levels"));
  // At the limit it reads, and writes back to the same tree.
  const std::string at_limit = "x = " + std::string(64, '[') + std::string(64, ']') + "\n";
  const MetaValue tree = meta_from_toml(at_limit, "meta.toml");
  CHECK(meta_from_toml(meta_to_toml(tree), "again.toml") == tree);

  // The writer refuses what the reader would: one level more.
  MetaValue deep = Array{};
  for (int i = 0; i < 64; ++i)
    deep = Array{deep};
  MetaValue root;
  root["x"] = deep;
  CHECK_THROWS_WITH(meta_to_toml(root),
                    Equals("meta_to_toml: tables and arrays nested more than 64 levels deep"));
  root["x"] = deep.array().front();
  CHECK(meta_from_toml(meta_to_toml(root), "w.toml") == root);
}

TEST_CASE("meta_toml: characters toml++ 3.3 mishandles are refused where they stand",
          "[io][npz][meta][hostile]") {
  // U+0416 (Cyrillic Zhe) and U+00E9 lie in toml++ 3.3's broken whitespace lookup blocks: a
  // log's metadata with one after a key reached its undefined behaviour (a fuzzer found it).
  for (const auto& [text, where] :
       {std::pair{std::string("a\xD0\x96 = 1\n"), std::string("meta:1:2: ")},
        std::pair{std::string("[run]\ndt\xC3\xA9 = 0.002\n"), std::string("meta:2:3: ")}}) {
    INFO(text);
    try {
      meta_from_toml(text, "meta");
      FAIL("accepted");
    } catch (const skelarm::io::InputError& e) {
      CHECK_THAT(e.what(), StartsWith(where));
      CHECK_THAT(e.what(), Contains("outside strings and comments TOML allows only ASCII"));
    }
  }
  // Inside strings and comments they are text like any other.
  const MetaValue ok = meta_from_toml("a = \"\xD0\x96\xC3\xA9\" # \xD0\x96\n", "meta");
  const MetaValue* a = ok.find("a");
  REQUIRE(a != nullptr);
  CHECK(*a == MetaValue("\xD0\x96\xC3\xA9"));
}
