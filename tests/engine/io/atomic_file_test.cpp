// Tests of engine/io/atomic_file.cpp: the content, no temporary left behind on success or
// failure, an existing file replaced only when the new one is complete, the permissions.

#include "engine/io/atomic_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <catch2/catch.hpp>
#include <chrono>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <thread>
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
  SECTION("the target is a folder: refused, nothing written") {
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

TEST_CASE("a FIFO is written through, never replaced by a regular file", "[io][atomic]") {
  TempDir dir("atomic");
  const fs::path fifo = dir.path() / "pipe.csv";
  REQUIRE(::mkfifo(fifo.c_str(), 0600) == 0);
  SECTION("a reader gets the bytes") {
    std::string got;
    std::thread reader([&] {
      std::ifstream in(fifo, std::ios::binary);
      got.assign(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
    });
    // The reader may not have opened its end yet: the write is refused until it has.
    bool written = false;
    for (int attempt = 0; attempt < 500 && !written; ++attempt) {
      try {
        write_file_atomically(fifo, std::string_view("a,b\n1,2\n"), "the export");
        written = true;
      } catch (const std::runtime_error&) {
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
    }
    reader.join();
    CHECK(written);
    CHECK(got == "a,b\n1,2\n");
  }
  SECTION("without a reader: an error at once, not a wait") {
    try {
      write_file_atomically(fifo, std::string_view("x"), "the export");
      FAIL("no error");
    } catch (const std::runtime_error& e) {
      CHECK(std::string(e.what()).find("no process has this FIFO open for reading") !=
            std::string::npos);
    }
  }
  CHECK(fs::is_fifo(fs::symlink_status(fifo)));
  CHECK(entries(dir.path()) == std::vector<std::string>{"pipe.csv"});
}

TEST_CASE("a character device is written through: /dev/null stays a device", "[io][atomic]") {
  write_file_atomically("/dev/null", std::string_view("discarded"), "the export");
  CHECK(fs::is_character_file(fs::symlink_status("/dev/null")));
}

TEST_CASE("a symbolic link is followed inside its folder and refused out of it", "[io][atomic]") {
  TempDir dir("atomic");
  fs::create_directories(dir.path() / "out/data");
  fs::create_directories(dir.path() / "elsewhere");
  skelarm::test::write_text(dir.path() / "out/data/kept.csv", "old");
  skelarm::test::write_text(dir.path() / "elsewhere/secret.txt", "secret");
  SECTION("a link to a file below its folder: that file is replaced, the link stays") {
    fs::create_symlink("data/kept.csv", dir.path() / "out/latest.csv");
    write_file_atomically(dir.path() / "out/latest.csv", std::string_view("new"), "the export");
    CHECK(fs::is_symlink(fs::symlink_status(dir.path() / "out/latest.csv")));
    CHECK(read_text(dir.path() / "out/data/kept.csv") == "new");
    CHECK(entries(dir.path() / "out/data") == std::vector<std::string>{"kept.csv"});
  }
  SECTION("a dangling link below its folder: the file it names is created") {
    fs::create_symlink("data/new.csv", dir.path() / "out/next.csv");
    write_file_atomically(dir.path() / "out/next.csv", std::string_view("made"), "the export");
    CHECK(fs::is_symlink(fs::symlink_status(dir.path() / "out/next.csv")));
    CHECK(read_text(dir.path() / "out/data/new.csv") == "made");
  }
  SECTION("a link out of its folder, relative or absolute: refused, nothing changed") {
    fs::create_symlink("../elsewhere/secret.txt", dir.path() / "out/up.csv");
    fs::create_symlink(dir.path() / "elsewhere/secret.txt", dir.path() / "out/abs.csv");
    for (const char* name : {"up.csv", "abs.csv"}) {
      INFO(name);
      try {
        write_file_atomically(dir.path() / "out" / name, std::string_view("owned"), "the export");
        FAIL("no error");
      } catch (const std::runtime_error& e) {
        CHECK(std::string(e.what()).find("outside the link's own folder") != std::string::npos);
      }
      CHECK(fs::is_symlink(fs::symlink_status(dir.path() / "out" / name)));
    }
    CHECK(read_text(dir.path() / "elsewhere/secret.txt") == "secret");
    CHECK(entries(dir.path() / "elsewhere") == std::vector<std::string>{"secret.txt"});
  }
  SECTION("a loop of links: an error") {
    fs::create_symlink("b", dir.path() / "out/a");
    fs::create_symlink("a", dir.path() / "out/b");
    CHECK_THROWS(write_file_atomically(dir.path() / "out/a", std::string_view("x"), "text"));
    CHECK(fs::is_symlink(fs::symlink_status(dir.path() / "out/a")));
  }
}
