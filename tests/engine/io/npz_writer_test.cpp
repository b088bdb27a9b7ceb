// Tests of engine/io/npz_writer.cpp: the zip archives skelarm writes, read back with libzip
// (io::read_npz), their layout checked against the zip specification (APPNOTE 4.3, 4.5), the
// choice of stored or deflated per member, threads, zip64 records and cancelling.

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <bit>
#include <catch2/catch.hpp>
#include <cstdint>
#include <fstream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "engine/io/npy.hpp"
#include "engine/io/npz_writer.hpp"
#include "engine/io/statelog_file.hpp"

namespace {

using Bytes = std::vector<std::uint8_t>;
using Catch::Matchers::Contains;
using skelarm::io::NpzMember;
using skelarm::io::ZipMemberInput;

/// A float64 NPY member of `n` values drawn from all bit patterns (deflate cannot shrink it).
Bytes noise_member(std::size_t n) {
  std::mt19937_64 rng(12);
  std::vector<double> v(n);
  for (double& x : v)
    x = std::bit_cast<double>(rng());
  return skelarm::io::encode_npy(v, std::vector<std::size_t>{n});
}

/// A float64 NPY member of `n` values of a slow ramp (deflate shrinks it to a fraction).
Bytes ramp_member(std::size_t n) {
  std::vector<double> v(n);
  for (std::size_t i = 0; i < n; ++i)
    v[i] = static_cast<double>(i / 64);
  return skelarm::io::encode_npy(v, std::vector<std::size_t>{n});
}

std::vector<ZipMemberInput> inputs(const std::vector<NpzMember>& members) {
  std::vector<ZipMemberInput> out;
  for (const NpzMember& m : members)
    out.push_back({.name = m.name, .body = m.bytes});
  return out;
}

std::uint64_t le(const Bytes& b, std::size_t at, int bytes) {
  std::uint64_t v = 0;
  for (int i = bytes - 1; i >= 0; --i)
    v = v << 8 | b.at(at + static_cast<std::size_t>(i));
  return v;
}

/// A central directory entry as APPNOTE 4.3.12 lays it out (zip64 fields not resolved).
struct CentralEntry {
  std::uint64_t version_needed, flags, method, dos_time, dos_date, packed, size, offset;
  std::uint64_t extra_length, attributes;
  std::string name;
};

/// The central directory of a zip without zip64 end records, from its end record (APPNOTE
/// 4.3.16).
std::vector<CentralEntry> central_directory(const Bytes& zip) {
  const std::size_t end = zip.size() - 22;
  REQUIRE(le(zip, end, 4) == 0x06054b50);
  std::size_t at = le(zip, end + 16, 4);
  std::vector<CentralEntry> entries(le(zip, end + 10, 2));
  for (CentralEntry& e : entries) {
    REQUIRE(le(zip, at, 4) == 0x02014b50);
    e = {.version_needed = le(zip, at + 6, 2),
         .flags = le(zip, at + 8, 2),
         .method = le(zip, at + 10, 2),
         .dos_time = le(zip, at + 12, 2),
         .dos_date = le(zip, at + 14, 2),
         .packed = le(zip, at + 20, 4),
         .size = le(zip, at + 24, 4),
         .offset = le(zip, at + 42, 4),
         .extra_length = le(zip, at + 30, 2),
         .attributes = le(zip, at + 38, 4),
         .name =
             std::string(zip.begin() + static_cast<std::ptrdiff_t>(at + 46),
                         zip.begin() + static_cast<std::ptrdiff_t>(at + 46 + le(zip, at + 28, 2)))};
    at += 46 + le(zip, at + 28, 2) + e.extra_length + le(zip, at + 32, 2);
  }
  return entries;
}

const std::vector<NpzMember>& mixed_members() {
  static const std::vector<NpzMember> members = {
      {"ramp.npy", ramp_member(40000)},
      {"noise.npy", noise_member(30000)},
      {"small_ramp.npy", ramp_member(500)},
      {"small_noise.npy", noise_member(500)},
      {"empty.npy", skelarm::io::encode_npy(std::vector<double>{}, std::vector<std::size_t>{0})},
      {"__meta__.npy", skelarm::io::encode_npy_string("schema_version = 1\n")}};
  return members;
}

}  // namespace

TEST_CASE("npz_writer: libzip reads back every member bit for bit", "[io][npz]") {
  const auto members = mixed_members();
  for (const unsigned threads : {1u, 2u, 4u}) {
    INFO(threads << " threads");
    const Bytes zip = skelarm::io::write_zip(inputs(members), {.threads = threads});
    CHECK(skelarm::io::read_npz(zip, "mixed") == members);
  }
}

TEST_CASE("npz_writer: a member is stored when deflate saves less than 10 %", "[io][npz]") {
  const auto members = mixed_members();
  const Bytes zip = skelarm::io::write_zip(inputs(members));
  const std::vector<CentralEntry> dir = central_directory(zip);
  REQUIRE(dir.size() == members.size());
  const std::vector<std::uint64_t> methods = {8, 0, 8, 0, 8, 8};
  for (std::size_t i = 0; i < dir.size(); ++i) {
    INFO(dir[i].name);
    CHECK(dir[i].name == members[i].name);
    CHECK(dir[i].method == methods[i]);
    CHECK(dir[i].size == members[i].bytes.size());
    if (dir[i].method == 0) CHECK(dir[i].packed == dir[i].size);
    if (dir[i].method == 8 && dir[i].size > 1000) CHECK(dir[i].packed * 10 < dir[i].size * 9);
  }
}

TEST_CASE("npz_writer: members adding up to less than deflate_from_bytes are all stored",
          "[io][npz]") {
  const auto members = mixed_members();
  std::size_t total = 0;
  for (const NpzMember& m : members)
    total += m.bytes.size();
  for (const auto& [from, stored] : {std::pair{total + 1, true}, std::pair{total, false}}) {
    INFO("deflate_from_bytes " << from << " for " << total << " bytes");
    const Bytes zip = skelarm::io::write_zip(inputs(members), {.deflate_from_bytes = from});
    CHECK(skelarm::io::read_npz(zip, "mixed") == members);
    const std::vector<CentralEntry> dir = central_directory(zip);
    REQUIRE(dir.size() == members.size());
    CHECK(dir[0].method == (stored ? 0u : 8u));  // the ramp, which deflates well
    for (const CentralEntry& e : dir)
      if (stored) CHECK((e.method == 0 && e.packed == e.size));
  }
}

TEST_CASE("npz_writer: headers as numpy writes them", "[io][npz]") {
  const Bytes zip = skelarm::io::write_zip(inputs(mixed_members()));
  std::uint64_t expected_offset = 0;
  for (const CentralEntry& e : central_directory(zip)) {
    INFO(e.name);
    CHECK(e.version_needed == 20);
    CHECK(e.flags == 0);  // ASCII names, sizes in the local header (no data descriptor)
    CHECK(e.dos_time == 0);
    CHECK(e.dos_date == ((0 << 9) | (1 << 5) | 1));  // 1980-01-01
    CHECK(e.attributes == (std::uint64_t{0100644} << 16));
    CHECK(e.extra_length == 0);
    CHECK(e.offset == expected_offset);
    REQUIRE(le(zip, e.offset, 4) == 0x04034b50);
    CHECK(le(zip, e.offset + 18, 4) == e.packed);
    CHECK(le(zip, e.offset + 22, 4) == e.size);
    expected_offset = e.offset + 30 + e.name.size() + e.packed;
  }
}

TEST_CASE("npz_writer: the bytes do not depend on the thread count", "[io][npz]") {
  const auto in = inputs(mixed_members());
  const Bytes one = skelarm::io::write_zip(in, {.threads = 1});
  CHECK(skelarm::io::write_zip(in, {.threads = 2}) == one);
  CHECK(skelarm::io::write_zip(in, {.threads = 6}) == one);
  CHECK(skelarm::io::write_zip(in) == one);
}

TEST_CASE("npz_writer: zip64 records where sizes and offsets need them", "[io][npz]") {
  const auto members = mixed_members();
  // Every size and offset at or above 1 byte: all of them zip64 (the first offset, 0, is not).
  const Bytes zip = skelarm::io::write_zip(inputs(members), {.zip64_from = 1});
  CHECK(skelarm::io::read_npz(zip, "zip64") == members);
  // The end of central directory record defers to the zip64 one (APPNOTE 4.4.1.4).
  const std::size_t end = zip.size() - 22;
  REQUIRE(le(zip, end, 4) == 0x06054b50);
  CHECK(le(zip, end + 10, 2) == 0xFFFF);
  CHECK(le(zip, end + 16, 4) == 0xFFFFFFFF);
  REQUIRE(le(zip, end - 20, 4) == 0x07064b50);
  const std::size_t end64 = le(zip, end - 20 + 8, 8);
  CHECK(le(zip, end64, 4) == 0x06064b50);
  CHECK(le(zip, end64 + 32, 8) == members.size());
  // The first local header: both sizes in its zip64 extra field.
  CHECK(le(zip, 4, 2) == 45);
  CHECK(le(zip, 18, 4) == 0xFFFFFFFF);
  CHECK(le(zip, 28, 2) == 20);
  CHECK(le(zip, 30 + members[0].name.size() + 4, 8) == members[0].bytes.size());
}

TEST_CASE("npz_writer: a cancelled write throws and writes nothing", "[io][npz]") {
  const auto in = inputs(mixed_members());
  static std::atomic<int> calls{0};
  calls = 0;
  const auto cancel_later = [] { return ++calls > 3; };
  for (const unsigned threads : {1u, 2u}) {
    calls = 0;
    CHECK_THROWS_WITH(skelarm::io::write_zip(in, {.threads = threads, .cancelled = cancel_later}),
                      Contains("cancelled"));
  }
  CHECK_NOTHROW(skelarm::io::write_zip(in, {.cancelled = [] { return false; }}));
}

TEST_CASE("npz_writer: threads by size, members and cores", "[io][npz]") {
  const Bytes big(4 * skelarm::io::kZipBytesPerThread);
  const Bytes small(skelarm::io::kZipBytesPerThread / 4);
  const std::vector<ZipMemberInput> smalls(3, {.name = "s.npy", .body = small});
  const std::vector<ZipMemberInput> bigs(3, {.name = "b.npy", .body = big});
  CHECK(skelarm::io::zip_deflate_threads(smalls, 8) == 1);
  CHECK(skelarm::io::zip_deflate_threads(bigs, 8) == 3);
  CHECK(skelarm::io::zip_deflate_threads(bigs, 2) == 2);
  CHECK(skelarm::io::zip_deflate_threads(bigs, 0) == 1);
  CHECK(skelarm::io::zip_deflate_threads({}, 2) == 1);
}

TEST_CASE("npz_writer: a name longer than a zip can hold is refused", "[io][npz]") {
  const std::vector<ZipMemberInput> long_name = {{.name = std::string(70000, 'a') + ".npy"}};
  CHECK_THROWS_AS(skelarm::io::write_zip(long_name), std::invalid_argument);
}

TEST_CASE("npz_writer: without threads to be had, this thread writes the archive", "[io][npz]") {
  const auto in = inputs(mixed_members());
  const Bytes expected = skelarm::io::write_zip(in, {.threads = 1});
  const pid_t child = ::fork();
  REQUIRE(child >= 0);
  if (child == 0) {
    // Address space for the work but not for a thread's 8 MiB stack.
    std::size_t pages = 0;
    std::ifstream("/proc/self/statm") >> pages;
    const rlim_t limit = pages * static_cast<rlim_t>(::sysconf(_SC_PAGESIZE)) + (6u << 20);
    const rlimit as{.rlim_cur = limit, .rlim_max = RLIM_INFINITY};
    if (::setrlimit(RLIMIT_AS, &as) != 0) ::_exit(3);
    try {
      ::_exit(skelarm::io::write_zip(in, {.threads = 4}) == expected ? 0 : 1);
    } catch (...) {
      ::_exit(2);
    }
  }
  int status = 0;
  REQUIRE(::waitpid(child, &status, 0) == child);
  REQUIRE(WIFEXITED(status));
  CHECK(WEXITSTATUS(status) == 0);  // 2: thread creation failed the write
}
