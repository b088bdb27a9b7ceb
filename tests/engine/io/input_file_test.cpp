#include "engine/io/input_file.hpp"

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>

#include "engine/io/input_error.hpp"
#include "scenario_test_support.hpp"

namespace fs = std::filesystem;
using Catch::Contains;
using skelarm::io::InputError;
using skelarm::io::read_input_text;

TEST_CASE("input files: a regular file within the limit is read whole", "[io][input]") {
  skelarm::test::TempDir dir("input-file");
  const fs::path file = dir.path() / "s.toml";
  std::ofstream(file) << "[task]\ntype = \"reaching\"\n";
  CHECK(read_input_text(file, 1000, "scenario") == "[task]\ntype = \"reaching\"\n");
  const fs::path link = dir.path() / "link.toml";
  fs::create_symlink(file, link);
  CHECK(read_input_text(link, 1000, "scenario") == "[task]\ntype = \"reaching\"\n");
}

TEST_CASE("input files: anything but a bounded regular file is refused before reading",
          "[io][input]") {
  skelarm::test::TempDir dir("input-refuse");
  const fs::path big = dir.path() / "big.toml";
  std::ofstream(big) << std::string(2000, '#');
  CHECK_THROWS_WITH(
      read_input_text(big, 1000, "scenario"),
      Contains("big.toml: the scenario is 2000 bytes, more than the limit of 1000 bytes"));
  CHECK_THROWS_WITH(
      read_input_text("/dev/zero", 1000, "scenario"),
      Contains("/dev/zero: the scenario is a character device; skelarm reads regular files only"));
  CHECK_THROWS_WITH(read_input_text(dir.path(), 1000, "scenario"), Contains("is a folder"));
  const fs::path fifo = dir.path() / "pipe.toml";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  CHECK_THROWS_WITH(read_input_text(fifo, 1000, "scenario"), Contains("is a FIFO"));
  CHECK_THROWS_WITH(read_input_text(dir.path() / "missing.toml", 1000, "scenario"),
                    Contains("cannot open the scenario: No such file or directory"));
  CHECK_THROWS_WITH(read_input_text(dir.path() / "bad\xff.toml", 1000, "scenario"),
                    Contains("the file name is not valid UTF-8"));
  CHECK_THROWS_AS(read_input_text(big, 10, "scenario"), InputError);
}

TEST_CASE("input files: UTF-8 validation", "[io][input]") {
  using skelarm::io::is_valid_utf8;
  CHECK(is_valid_utf8("plain ascii"));
  CHECK(is_valid_utf8("r\xc3\xa9sum\xc3\xa9 \xe2\x82\xac \xf0\x9f\x98\x80"));
  CHECK_FALSE(is_valid_utf8("\xff"));
  CHECK_FALSE(is_valid_utf8("\xc0\xaf"));          // overlong '/'
  CHECK_FALSE(is_valid_utf8("\xe0\x80\xaf"));      // overlong '/'
  CHECK_FALSE(is_valid_utf8("\xed\xa0\x80"));      // surrogate U+D800
  CHECK_FALSE(is_valid_utf8("\xf4\x90\x80\x80"));  // above U+10FFFF
  CHECK_FALSE(is_valid_utf8("\xe2\x82"));          // truncated
}
