// Tests of render/backends/shared_library.cpp: opening a library by its first loadable
// soname, the error that names every soname tried and the package to install, and symbols.
// Uses the C libraries every Linux process has (libc, libm), so it needs no GL.

#include "render/backends/shared_library.hpp"

#include <catch2/catch.hpp>
#include <cmath>
#include <string>

using Catch::Matchers::Contains;
using Catch::Matchers::StartsWith;
using skelarm::render::detail::LibraryUnavailable;
using skelarm::render::detail::SharedLibrary;

namespace {

constexpr const char* kMissing = "libskelarm-missing.so.0";
constexpr const char* kAlsoMissing = "libskelarm-missing-too.so.1";

}  // namespace

TEST_CASE("a library that cannot be loaded is named with the loader's reason and its package",
          "[render_core][shared_library]") {
  try {
    const SharedLibrary lib({kMissing}, "skelarm-test-package");
    FAIL("opened " << lib.name());
  } catch (const LibraryUnavailable& e) {
    const std::string what = e.what();
    CHECK_THAT(what, StartsWith(std::string("cannot load ") + kMissing + " (" + kMissing + ": "));
    CHECK_THAT(what, Contains("cannot open shared object file"));
    CHECK_THAT(what, Contains("; Debian package skelarm-test-package)"));
  }
  try {
    const SharedLibrary lib({kMissing, kAlsoMissing}, "p");
    FAIL("opened " << lib.name());
  } catch (const LibraryUnavailable& e) {
    const std::string what = e.what();
    CHECK_THAT(what, StartsWith(std::string("cannot load ") + kMissing + " or " + kAlsoMissing +
                                " (" + kMissing + ": "));
    CHECK_THAT(what, Contains(std::string("; ") + kAlsoMissing + ": "));
  }
}

TEST_CASE("the first soname that loads is used", "[render_core][shared_library]") {
  const SharedLibrary lib({kMissing, "libm.so.6", "libc.so.6"}, "libc6");
  CHECK(lib.name() == "libm.so.6");
}

TEST_CASE(
    "a loaded library's functions are called through their pointers, and a missing one "
    "is named",
    "[render_core][shared_library]") {
  const SharedLibrary lib({"libm.so.6"}, "libc6");
  double (*cosine)(double) = nullptr;
  lib.load(cosine, "cos");
  REQUIRE(cosine != nullptr);
  CHECK(cosine(0.5) == std::cos(0.5));
  void (*none)() = nullptr;
  CHECK_THROWS_MATCHES(
      lib.load(none, "skelarm_no_such_function"), LibraryUnavailable,
      Catch::Matchers::Message("libm.so.6: skelarm_no_such_function not exported"));
  CHECK(none == nullptr);
}
