// The help a newcomer reads: `skelarm help [COMMAND]`, "did you mean" for a mistyped option or
// command, option lists without CLI11's internal type tags, examples that name files that
// exist, and which flags take degrees and which radians.

#include <catch2/catch.hpp>
#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "cli_run.hpp"

namespace fs = std::filesystem;
namespace test = skelarm::test;
using Catch::Contains;

namespace {

const std::vector<std::string> kCommands{"inspect", "run",   "rerun",  "export-config",
                                         "export",  "batch", "render", "report",
                                         "sweep",   "merge", "ik",     "help"};

}  // namespace

TEST_CASE("help: skelarm help and skelarm help COMMAND", "[cli][help]") {
  const auto top = test::run_skelarm({"help"});
  CHECK(top.exit_code == 0);
  CHECK(top.out == test::run_skelarm({"--help"}).out);
  for (const std::string& c : kCommands) {
    INFO(c);
    const auto one = test::run_skelarm({"help", c});
    CHECK(one.exit_code == 0);
    if (c != "help") CHECK(one.out == test::run_skelarm({c, "--help"}).out);
  }
  const auto bad = test::run_skelarm({"help", "rnu"});
  CHECK(bad.exit_code == 2);
  CHECK_THAT(bad.err, Contains("there is no command 'rnu' (did you mean 'run'?)"));
}

TEST_CASE("help: a mistyped option or command gets a did-you-mean", "[cli][help]") {
  const auto option = test::run_skelarm({"run", test::scenario_path("reach.toml"), "--fsp", "10"});
  CHECK(option.exit_code == 2);
  CHECK_THAT(option.err, Contains("--fsp") && Contains("(did you mean '--fps'?)") &&
                             Contains("(see 'skelarm run --help')"));
  const auto with_value = test::run_skelarm({"batch", "x.toml", "--job=2"});
  CHECK(with_value.exit_code == 2);
  CHECK_THAT(with_value.err, Contains("(did you mean '--jobs'?)"));
  const auto command = test::run_skelarm({"rnu", "x.toml"});
  CHECK(command.exit_code == 2);
  CHECK_THAT(command.err, Contains("(did you mean 'run'?)"));
  const auto far = test::run_skelarm({"run", test::scenario_path("reach.toml"), "--colour=red"});
  CHECK(far.exit_code == 2);
  CHECK_THAT(far.err, !Contains("did you mean"));  // nothing is near: no guess
}

TEST_CASE("help: option lists show no internal type tags", "[cli][help]") {
  const std::regex tag(R"(\b[A-Z]+:[A-Z]+\b)");  // e.g. N:POSITIVE, N:N
  for (const std::string& c : kCommands) {
    INFO(c);
    const auto r = test::run_skelarm({c, "--help"});
    REQUIRE(r.exit_code == 0);
    std::smatch m;
    CHECK_FALSE(std::regex_search(r.out, m, tag));
  }
}

TEST_CASE("help: batch does not list --video, and still says why it refuses it", "[cli][help]") {
  const auto help = test::run_skelarm({"batch", "--help"});
  CHECK_THAT(help.out, !Contains("--video"));
  const fs::path never = test::scratch_dir() / "help_batch_video";
  const auto r = test::run_skelarm(
      {"batch", test::scenario_path("reach.toml"), "--video", "x.mp4", "--out", never.string()});
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains("batch does not take it"));
  CHECK(!fs::exists(never));
}

TEST_CASE("help: every file an example names exists in the source tree", "[cli][help]") {
  const std::regex file(R"((scenarios/[A-Za-z0-9_/.-]+\.toml))");
  int named = 0;
  for (const std::string& c : kCommands) {
    const std::string text =
        test::run_skelarm({c, "--help"}).out + test::run_skelarm({"--help"}).out;
    for (std::sregex_iterator it(text.begin(), text.end(), file), end; it != end; ++it) {
      INFO(c << ": " << (*it)[1]);
      CHECK(fs::exists(fs::path(SKELARM_SOURCE_DIR) / (*it)[1].str()));
      ++named;
    }
  }
  CHECK(named >= 10);
  for (const char* c : {"inspect", "ik"})  // their examples once named a bare reach.toml
    CHECK_THAT(test::run_skelarm({c, "--help"}).out, !Contains(" reach.toml"));
}

TEST_CASE("help: the top-level help says which flags take degrees and which radians",
          "[cli][help]") {
  const std::string top = test::run_skelarm({"--help"}).out;
  CHECK_THAT(top,
             Contains("degrees") && Contains("--pose") && Contains("radians") && Contains("--q0"));
  CHECK_THAT(top, !Contains("radians on the command line"));
  CHECK_THAT(test::run_skelarm({"run", "--help"}).out, Contains("--pose") && Contains("degrees"));
}

TEST_CASE("help: the work limits' defaults are the caps the loader enforces", "[cli][help]") {
  // The caps as the README's reliability table gives them (1 GiB of log memory, not 4).
  const auto help = test::run_skelarm({"run", "--help"});
  REQUIRE(help.exit_code == 0);
  const std::regex log_cap(R"(--max-log-gib N\s+refuse a run whose log would need more memory, )"
                           R"(GiB \(default 1\))");
  CHECK(std::regex_search(help.out, log_cap));
  CHECK_THAT(help.out, Contains("simulator.dt (default 100000000)") &&
                           Contains("animation frames (default 100000)") &&
                           Contains("above this (default 1000)"));
}
