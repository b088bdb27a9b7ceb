// Tests of engine/io/toml_depth.cpp: the nesting-depth pre-scan that runs before toml++ and
// meta_toml recurse. Each kind of nesting at the limit passes and one level more is refused at
// the place it starts; strings and comments do not count.

#include <catch2/catch.hpp>
#include <string>

#include "engine/io/input_error.hpp"
#include "engine/io/toml_depth.hpp"

namespace {

using Catch::Matchers::Equals;
using skelarm::io::check_toml_depth;
using skelarm::io::InputError;
using skelarm::io::kMaxTomlDepth;

/// "line:column" of the depth error `text` gives with a limit of `max`, "" when it passes.
std::string refused_at(const std::string& text, int max = kMaxTomlDepth) {
  try {
    check_toml_depth(text, "deep.toml", max);
  } catch (const InputError& e) {
    return std::to_string(e.line()) + ":" + std::to_string(e.column());
  }
  return "";
}

/// `n` dotted segments: a.a.a…
std::string dotted(int n) {
  std::string s = "a";
  for (int i = 1; i < n; ++i)
    s += ".a";
  return s;
}

}  // namespace

TEST_CASE("toml_depth: arrays and inline tables are counted up to the limit", "[io][toml_depth]") {
  const std::string arrays = "x = " + std::string(64, '[') + std::string(64, ']') + "\n";
  CHECK(refused_at(arrays).empty());
  CHECK(refused_at("x = " + std::string(65, '[') + std::string(65, ']') + "\n") == "1:69");
  std::string tables = "x = ";
  for (int i = 0; i < 64; ++i)
    tables += "{ y = ";
  tables += "1" + std::string(64, '}') + "\n";
  CHECK(refused_at(tables).empty());
  CHECK(refused_at("x = { y = [ { z = [ [ 1 ] ] } ] }\n", 4) == "1:21");
  CHECK(refused_at("x = { y = [ { z = [ 1 ] } ] }\n", 4).empty());
}

TEST_CASE("toml_depth: headers and dotted keys add their tables", "[io][toml_depth]") {
  CHECK(refused_at("[" + dotted(64) + "]\nx = 1\n").empty());
  CHECK(refused_at("[" + dotted(65) + "]\nx = 1\n") == "1:1");
  // [[a.b]]: the array b and its element table.
  CHECK(refused_at("[[" + dotted(63) + "]]\n").empty());
  CHECK(refused_at("[[" + dotted(64) + "]]\n") == "1:1");
  CHECK(refused_at(dotted(65) + " = 1\n").empty());  // 64 tables and the value
  CHECK(refused_at(dotted(66) + " = 1\n") == "1:1");
  // Under a header of depth 2, a key of two tables and an array: 5 levels.
  const std::string mixed = "a = 1\n[t.u]\nk.l.m = [1]\n";
  CHECK(refused_at(mixed, 5).empty());
  CHECK(refused_at(mixed, 4) == "3:9");
  CHECK(refused_at("[t.u]\n  \"k\".'l'.m = 1\n", 3) == "2:3");
  // A header resets the depth of the ones before it.
  CHECK(refused_at("[" + dotted(60) + "]\n[b]\nx = " + std::string(63, '[') + std::string(63, ']') +
                   "\n")
            .empty());
}

TEST_CASE("toml_depth: strings, quoted keys and comments do not nest", "[io][toml_depth]") {
  const std::string brackets(200, '[');
  CHECK(refused_at("s = \"" + brackets + "\\\"" + brackets + "\"\n", 1).empty());
  CHECK(refused_at("s = '" + brackets + "\\'\n", 1).empty());
  CHECK(refused_at("s = \"\"\"\n" + brackets + "\"\"\"\n", 1).empty());
  CHECK(refused_at("s = '''" + brackets + "\n" + brackets + "'''\n", 1).empty());
  CHECK(refused_at("s = \"\"\"a\"\"\"\"\"\nt = [[1]]\n", 1) == "2:6");
  CHECK(refused_at("# " + brackets + "\nx = 1 # " + brackets + "\n", 1).empty());
  CHECK(refused_at("[\"a.b.c.d\"]\n'e.f.g' = 1\n", 1).empty());
  CHECK(refused_at("x = [ # [[[[\n 1, [2],\n]\n", 2).empty());
  CHECK(refused_at("x = [ # [[[[\n 1, [[2]],\n]\n", 2) == "2:6");
}

TEST_CASE("toml_depth: columns count code points, lines count from 1", "[io][toml_depth]") {
  CHECK(refused_at("# \xc3\xa4\xc3\xb6\nname = \"\xe2\x80\x93\"\nx = [1]\n", 1).empty());
  CHECK(refused_at("\"\xc3\xa4\" = [[1]]\n", 1) == "1:8");
}

TEST_CASE("toml_depth: 10 000 levels are refused without recursion", "[io][toml_depth]") {
  const std::string deep = "x = " + std::string(10000, '[') + std::string(10000, ']') + "\n";
  CHECK_THROWS_WITH(check_toml_depth(deep, "deep.toml"),
                    Equals("deep.toml:1:69: tables and arrays nested more than 64 levels deep; "
                           "skelarm reads at most 64 levels"));
  CHECK(refused_at("[" + dotted(10000) + "]\n") == "1:1");
  CHECK(refused_at(dotted(10000) + " = 1\n") == "1:1");
  std::string inline_tables = "x = ";
  for (int i = 0; i < 10000; ++i)
    inline_tables += "{a=";
  CHECK(refused_at(inline_tables + "\n") == "1:" + std::to_string(5 + 3 * 64));
}
