// Start-up of the skelarm binary (issue 12, item 1): commands that draw nothing never load the
// GL libraries (libEGL, libOSMesa and what they pull in: libGLdispatch, libglapi, the Mesa
// driver, libLLVM), and commands that read no log never load libzip (logs are written with
// zlib alone); the commands that need them load them when they draw or read. Read from the dynamic
// loader's own trace of every object it maps (LD_DEBUG=files on stderr).

#include <catch2/catch.hpp>
#include <filesystem>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "cli_run.hpp"
#include "support/skip.hpp"

namespace {

using skelarm::test::run_skelarm;
using skelarm::test::scenario_path;

const std::string kTrace = "LD_DEBUG=files";

// Names of the objects in a LD_DEBUG=files trace ("   123:\tfile=libc.so.6 [0];  needed by …").
std::set<std::string> mapped_objects(const std::string& trace) {
  std::set<std::string> names;
  std::istringstream lines(trace);
  for (std::string line; std::getline(lines, line);) {
    const auto at = line.find("file=");
    if (at == std::string::npos) continue;
    const auto end = line.find_first_of(" ;", at);
    names.insert(line.substr(at + 5, end - at - 5));
  }
  return names;
}

// The GL-side objects among `names`.
std::set<std::string> gl_objects(const std::set<std::string>& names) {
  std::set<std::string> gl;
  for (const std::string& name : names) {
    for (const char* prefix : {"libEGL", "libOSMesa", "libGL", "libglapi", "libLLVM", "libgallium"})
      if (name.rfind(prefix, 0) == 0) gl.insert(name);
    if (name.find("_dri.so") != std::string::npos) gl.insert(name);
  }
  return gl;
}

}  // namespace

TEST_CASE("commands that draw nothing start without any GL library", "[cli][startup]") {
  const std::string out = skelarm::test::fresh_dir("startup_no_render").string();
  const std::string reach = scenario_path("reach.toml");
  for (const std::vector<std::string>& args :
       {std::vector<std::string>{"--version"},
        {"run", reach, "--no-render", "--out", out},
        {"inspect", reach, "--q=0.3,0.5", "--dq=0.1,0.2", "--tau=1,1"},
        {"ik", reach, "--target=0.55,1.21"}}) {
    INFO("skelarm " << args.front());
    const auto r = run_skelarm(args, {}, {kTrace});
    CHECK(r.exit_code == 0);
    const auto objects = mapped_objects(r.err);
    // The trace is there: the C library is always mapped.
    CHECK(objects.count("libc.so.6") == 1);
    CHECK(gl_objects(objects).empty());
  }
}

TEST_CASE("the binary starts with libc, libm and libnlopt only", "[cli][startup]") {
  const auto r = run_skelarm({"--version"}, {}, {kTrace});
  REQUIRE(r.exit_code == 0);
  const auto objects = mapped_objects(r.err);
  CHECK(objects.count("libc.so.6") == 1);
  // toml++ is compiled in (engine/io/toml_library.cpp) in every build.
  CHECK(objects.count("libtomlplusplus.so.3") == 0);
#if defined(SKELARM_STATIC_RUNTIME)
  // libstdc++, libgcc_s, libpng, zlib, FreeType and Brotli are linked statically.
  CHECK(objects == std::set<std::string>{"libc.so.6", "libm.so.6", "libnlopt.so.0"});
#endif
}

TEST_CASE("a command that draws loads the GL backend when it draws", "[cli][startup]") {
  const std::string out = skelarm::test::fresh_dir("startup_render").string();
  const auto r = run_skelarm(
      {"run", scenario_path("reach.toml"), "--fps", "1", "--size", "160x120", "--out", out}, {},
      {kTrace});
  if (r.exit_code != 0 && r.err.find("no off-screen GL context") != std::string::npos) {
    SKELARM_SKIP("no GL backend can make a context here: " << r.err.substr(0, 400));
    return;
  }
  CHECK(r.exit_code == 0);
  const auto gl = gl_objects(mapped_objects(r.err));
  CHECK((gl.count("libEGL.so.1") == 1 || gl.count("libOSMesa.so.8") == 1));
  // Loaded at run time by the backend, not as a dependency of the binary.
  const bool dlopened =
      r.err.find("file=libEGL.so.1 [0];  dynamically loaded by") != std::string::npos ||
      r.err.find("file=libOSMesa.so.8 [0];  dynamically loaded by") != std::string::npos;
  CHECK(dlopened);
}

TEST_CASE("libzip (and its libcrypto) is loaded only by commands that read a log",
          "[cli][startup]") {
  const std::string reach = scenario_path("reach.toml");
  for (const std::vector<std::string>& args : {std::vector<std::string>{"--version"},
                                               {"inspect", reach, "--q=0.3,0.5"},
                                               {"ik", reach, "--target=0.55,1.21"}}) {
    INFO("skelarm " << args.front());
    const auto r = run_skelarm(args, {}, {kTrace});
    CHECK(r.exit_code == 0);
    const auto objects = mapped_objects(r.err);
    CHECK(objects.count("libc.so.6") == 1);
    CHECK(objects.count("libzip.so.4") == 0);
    CHECK(objects.count("libcrypto.so.3") == 0);
  }
  // Writing a log needs zlib alone (engine/io/npz_writer.cpp); reading one opens libzip.
  const std::string out = skelarm::test::fresh_dir("startup_log").string();
  const auto r = run_skelarm({"run", reach, "--no-render", "--out", out}, {}, {kTrace});
  CHECK(r.exit_code == 0);
  CHECK(std::filesystem::exists(std::filesystem::path(out) / "run.sklog.npz"));
  CHECK(mapped_objects(r.err).count("libzip.so.4") == 0);
  CHECK(mapped_objects(r.err).count("libcrypto.so.3") == 0);
  const std::string tracking_out = skelarm::test::fresh_dir("startup_log_read").string();
  const auto read = run_skelarm(
      {"run", scenario_path("demo_tracking.toml"), "--no-render", "--out", tracking_out}, {},
      {kTrace});
  CHECK(read.exit_code == 0);
  CHECK_THAT(read.err, Catch::Matchers::Contains("file=libzip.so.4 [0];  dynamically loaded by"));
}
