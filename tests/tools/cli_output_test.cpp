// Output folders under careless and hostile --out values: every case runs the real binary under
// a 512 MB address space and a 5 s deadline, and checks the exit code, the message, and that
// nothing in the sandbox changed outside the intended output folder.

#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "bounded_run.hpp"
#include "cli_run.hpp"

namespace fs = std::filesystem;
using Catch::Contains;
using Catch::Matches;
using skelarm::test::BoundedResult;
using skelarm::test::run_bounded;

namespace {

/// A sandbox folder with a scenario, a foreign project and a note, as a user's checkout has.
struct Sandbox {
  fs::path root;
  explicit Sandbox(const std::string& name) : root(skelarm::test::fresh_dir("hostile_" + name)) {
    std::ofstream(root / "reach.toml")
        << skelarm::test::read_text(skelarm::test::scenario_path("reach.toml"));
    fs::create_directories(root / "proj/src");
    std::ofstream(root / "proj/src/main.c") << "int main(void) { return 0; }\n";
    std::ofstream(root / "notes.txt") << "keep me\n";
  }
  void write(const std::string& rel, const std::string& text) const {
    fs::create_directories((root / rel).parent_path());
    std::ofstream(root / rel, std::ios::binary) << text;
  }
};

/// A refusal: exit 2, one message naming what, within the bounds, nothing changed.
void check_refused(const BoundedResult& r, const std::string& message_part) {
  INFO("stderr: " << r.err);
  CHECK_FALSE(r.timed_out);
  CHECK(r.exit_code == 2);
  CHECK_THAT(r.err, Contains(message_part));
  CHECK_THAT(r.err, !Contains("internal error") && !Contains("bad_alloc") &&
                        !Contains("vector::reserve") && !Contains("type_error"));
}

}  // namespace

TEST_CASE("output: --out never replaces what skelarm did not write", "[cli][output]") {
  const Sandbox box("out");
  const auto before = skelarm::test::snapshot(box.root);
  for (const std::string& out : {std::string("reach.toml"), std::string("proj"), std::string("."),
                                 std::string(".."), box.root.string(), std::string("./")}) {
    INFO("--out " << out);
    const auto r = run_bounded({"run", "reach.toml", "--out", out, "--no-render"}, box.root);
    check_refused(r, "--out");
  }
  CHECK(skelarm::test::changed_entries(before, skelarm::test::snapshot(box.root)).empty());
}

TEST_CASE("output: --out with a trailing slash works and a rerun replaces its own folder",
          "[cli][output]") {
  const Sandbox box("slash");
  const auto before = skelarm::test::snapshot(box.root);
  for (int k = 0; k < 2; ++k) {
    const auto r = run_bounded({"run", "reach.toml", "--out", "runs/a/", "--no-render"}, box.root);
    INFO(r.err);
    CHECK(r.exit_code == 0);
  }
  CHECK(fs::exists(box.root / "runs/a/run.sklog.npz"));
  CHECK(skelarm::test::changed_entries(before, skelarm::test::snapshot(box.root), "runs").empty());
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(box.root / "runs"))
    names.push_back(e.path().filename());
  CHECK(names == std::vector<std::string>{"a"});  // no temporary left beside it
}

TEST_CASE("output: a name taken from input never leaves the output root", "[cli][output]") {
  const Sandbox box("names");
  REQUIRE(
      run_bounded({"run", "reach.toml", "--out", "src_run", "--no-render"}, box.root).exit_code ==
      0);
  fs::copy_file(box.root / "src_run/run.sklog.npz", box.root / "...sklog.npz");
  fs::create_directories(box.root / "plots");
  std::ofstream(box.root / "plots/mine.png") << "mine";
  const auto before = skelarm::test::snapshot(box.root);
  const auto r = run_bounded({"report", "...sklog.npz", "--out", "products"}, box.root);
  INFO(r.err);
  CHECK(r.exit_code == 0);
  CHECK(skelarm::test::changed_entries(before, skelarm::test::snapshot(box.root), "products")
            .empty());
}

TEST_CASE("output: concurrent runs into one --out each commit a whole folder", "[cli][output]") {
  const Sandbox box("concurrent");
  constexpr int kRuns = 5;
  std::vector<pid_t> children;
  for (int k = 0; k < kRuns; ++k) {
    std::fflush(nullptr);
    const pid_t child = fork();
    if (child == 0) {
      int worst = 0;
      for (int i = 0; i < 4; ++i) {
        const auto r =
            run_bounded({"run", "reach.toml", "--out", "shared", "--no-render", "--quiet"},
                        box.root, {.seconds = 20.0});
        worst = std::max(worst, r.exit_code == 0 ? 0 : 1);
      }
      _exit(worst);
    }
    children.push_back(child);
  }
  for (pid_t c : children) {
    int status = 0;
    waitpid(c, &status, 0);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
  }
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(box.root))
    names.push_back(e.path().filename());
  std::sort(names.begin(), names.end());
  CHECK(names == std::vector<std::string>{"notes.txt", "proj", "reach.toml", "shared"});
  CHECK(fs::exists(box.root / "shared/run.sklog.npz"));
  CHECK(fs::exists(box.root / "shared/.skelarm-run"));
}
