// MetaValue: the ordered metadata tree a StateLog carries.
#include "engine/sim/meta.hpp"

#include <catch2/catch.hpp>
#include <cstdint>
#include <string>

using namespace skelarm;

TEST_CASE("a MetaValue holds each kind, a table by default", "[meta]") {
  CHECK(MetaValue().is_table());
  CHECK(MetaValue().table().empty());
  CHECK(std::get<bool>(MetaValue(true).value));
  CHECK(std::get<std::int64_t>(MetaValue(3).value) == 3);
  CHECK(std::get<double>(MetaValue(0.5).value) == 0.5);
  CHECK(std::get<std::string>(MetaValue("text").value) == "text");
  CHECK(MetaValue(MetaValue::Array{1, 2}).is_array());
  CHECK(MetaValue(MetaValue::Array{1, 2}).array().size() == 2);
}

TEST_CASE("operator[] creates tables in insertion order, find does not", "[meta]") {
  MetaValue root;
  root["run"]["seed"] = 7;
  root["alpha"] = "a";
  REQUIRE(root.table().size() == 2);
  CHECK(root.table()[0].first == "run");  // insertion order, not sorted
  CHECK(root.table()[1].first == "alpha");
  const MetaValue* seed = root.find("run")->find("seed");
  REQUIRE(seed != nullptr);
  CHECK(*seed == MetaValue(7));
  CHECK(root.find("missing") == nullptr);
  CHECK(root.table().size() == 2);             // find created nothing
  CHECK(MetaValue(1.0).find("x") == nullptr);  // not a table
  root["run"]["seed"] = 8;                     // an existing key is reused
  CHECK(root["run"].table().size() == 1);
  CHECK(*root.find("run")->find("seed") == MetaValue(8));
}

TEST_CASE("MetaValues compare by kind and content", "[meta]") {
  CHECK(MetaValue(1) == MetaValue(std::int64_t{1}));
  CHECK_FALSE(MetaValue(1) == MetaValue(1.0));  // integer and float are different kinds
  MetaValue a, b;
  a["x"] = 1;
  b["x"] = 1;
  CHECK(a == b);
  b["y"] = 2;
  CHECK_FALSE(a == b);
}
