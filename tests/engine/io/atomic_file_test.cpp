// Tests of engine/io/atomic_file.cpp: the content, no temporary left behind on success or
// failure, an existing file replaced only when the new one is complete, the permissions.

#include "engine/io/atomic_file.hpp"

#include <sys/stat.h>

#include <catch2/catch.hpp>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

#include "scenario_test_support.hpp"

namespace {

namespace fs = std::filesystem;
using skelarm::io::write_file_atomically;
using skelarm::test::read_text;
using skelarm::test::TempDir;

/// The names in `dir`, sorted.
std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> out;
  for (const auto& e : fs::directory_iterator(dir))
    out.push_back(e.path().filename().string());
  std::sort(out.begin(), out.end());
  return out;
}

/// Sets the process umask for a scope.
class Umask {
 public:
  explicit Umask(mode_t mask) : old_(::umask(mask)) {}
  ~Umask() { ::umask(old_); }
  Umask(const Umask&) = delete;
  Umask& operator=(const Umask&) = delete;

 private:
  mode_t old_;
};

}  // namespace

TEST_CASE("write_file_atomically writes the bytes and leaves no temporary", "[io][atomic]") {
  TempDir dir("atomic");
  const fs::path file = dir.path() / "out.txt";
  write_file_atomically(file, std::string_view("hello\nworld"), "text");
  CHECK(read_text(file) == "hello\nworld");
  CHECK(entries(dir.path()) == std::vector<std::string>{"out.txt"});

  const std::vector<std::uint8_t> bytes = {0, 1, 2, 255, 0};
  write_file_atomically(dir.path() / "b.bin", bytes, "bytes");
  CHECK(read_text(dir.path() / "b.bin") == std::string("\0\1\2\xff\0", 5));

  write_file_atomically(dir.path() / "empty", std::string_view(), "nothing");
  CHECK(fs::file_size(dir.path() / "empty") == 0);
  CHECK(entries(dir.path()) == std::vector<std::string>{"b.bin", "empty", "out.txt"});
}

TEST_CASE("write_file_atomically replaces an existing file", "[io][atomic]") {
  TempDir dir("atomic");
  const fs::path file = dir.path() / "out.txt";
  write_file_atomically(file, std::string_view("a much longer first version"), "text");
  write_file_atomically(file, std::string_view("second"), "text");
  CHECK(read_text(file) == "second");
  CHECK(entries(dir.path()) == std::vector<std::string>{"out.txt"});
}

TEST_CASE("a failed write leaves the target as it was and no temporary", "[io][atomic]") {
  TempDir dir("atomic");
  SECTION("the target is a folder: the rename fails after the temporary was written") {
    const fs::path target = dir.path() / "folder";
    fs::create_directory(target);
    skelarm::test::write_text(target / "inside.txt", "kept");
    try {
      write_file_atomically(target, std::string_view("new"), "the thing");
      FAIL("no error");
    } catch (const fs::filesystem_error& e) {
      CHECK(e.path1() == target);
      CHECK(std::string(e.what()).find("cannot write the thing") != std::string::npos);
    }
    CHECK(fs::is_directory(target));
    CHECK(read_text(target / "inside.txt") == "kept");
    CHECK(entries(dir.path()) == std::vector<std::string>{"folder"});
  }
  SECTION("the folder does not exist: the temporary cannot be made") {
    const fs::path target = dir.path() / "missing" / "out.txt";
    try {
      write_file_atomically(target, std::string_view("new"), "text");
      FAIL("no error");
    } catch (const fs::filesystem_error& e) {
      CHECK(e.path1() == target);
      CHECK(e.code() == std::errc::no_such_file_or_directory);
    }
    CHECK(entries(dir.path()).empty());
  }
  SECTION("a path without a file name") {
    CHECK_THROWS_AS(write_file_atomically(dir.path() / "", std::string_view("x"), "text"),
                    fs::filesystem_error);
    CHECK(entries(dir.path()).empty());
  }
}

TEST_CASE("write_file_atomically creates files rw for everyone, less the umask", "[io][atomic]") {
  TempDir dir("atomic");
  const Umask mask(022);
  const fs::path file = dir.path() / "out.txt";
  write_file_atomically(file, std::string_view("x"), "text");
  const fs::perms p = fs::status(file).permissions() & fs::perms::all;
  CHECK(p == (fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
              fs::perms::others_read));
  {
    const Umask strict(077);
    write_file_atomically(file, std::string_view("y"), "text");  // replaced: the new file's mode
  }
  CHECK((fs::status(file).permissions() & fs::perms::all) ==
        (fs::perms::owner_read | fs::perms::owner_write));
}
