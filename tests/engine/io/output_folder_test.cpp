#include "engine/io/output_folder.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <catch2/catch.hpp>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "scenario_test_support.hpp"

namespace fs = std::filesystem;
using skelarm::io::FolderKind;
using skelarm::io::OutputRefused;
using skelarm::io::StagedFolder;
using skelarm::test::TempDir;

namespace {

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

std::string read(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

/// Every name in `folder` (not recursive), sorted.
std::vector<std::string> names_in(const fs::path& folder) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(folder))
    names.push_back(e.path().filename().string());
  std::sort(names.begin(), names.end());
  return names;
}

/// A folder committed by skelarm at `dest`, holding `file` with `text`.
void commit_run(const fs::path& dest, const std::string& file, const std::string& text) {
  StagedFolder staged(dest, FolderKind::run);
  write(staged.path() / file, text);
  staged.commit();
}

/// Runs `body` in the current directory `dir` and restores the previous one.
template <class F>
void in_directory(const fs::path& dir, F body) {
  const fs::path before = fs::current_path();
  fs::current_path(dir);
  try {
    body();
  } catch (...) {
    fs::current_path(before);
    throw;
  }
  fs::current_path(before);
}

}  // namespace

TEST_CASE("output path: normalised before anything is checked", "[io][output]") {
  TempDir dir("out-norm");
  in_directory(dir.path(), [&] {
    const fs::path cwd = fs::current_path();
    CHECK(skelarm::io::normalise_output_path("runs/a/") == cwd / "runs/a");
    CHECK(skelarm::io::normalise_output_path("runs/./b/../a") == cwd / "runs/a");
    for (const char* bad : {".", "./", "..", "../..", "/", ""}) {
      INFO(bad);
      CHECK_THROWS_AS(skelarm::io::normalise_output_path(bad), OutputRefused);
    }
    CHECK_THROWS_WITH(skelarm::io::normalise_output_path(cwd.string()),
                      Catch::Contains("is the current directory or a folder above it"));
  });
}

TEST_CASE("output folder: only what skelarm wrote is replaced", "[io][output]") {
  TempDir dir("out-refuse");
  const fs::path file = dir.path() / "scenario.toml";
  write(file, "[task]\n");
  const fs::path project = dir.path() / "proj";
  write(project / "src/main.c", "int main() {}\n");

  CHECK_THROWS_WITH(StagedFolder(file, FolderKind::run), Catch::Contains("is not a folder"));
  CHECK_THROWS_WITH(
      StagedFolder(project, FolderKind::run),
      Catch::Contains("was not written by skelarm") && Catch::Contains(project.string()));
  CHECK(read(file) == "[task]\n");
  CHECK(read(project / "src/main.c") == "int main() {}\n");
  CHECK(names_in(dir.path()) == std::vector<std::string>{"proj", "scenario.toml"});

  SECTION("a batch folder is not a run folder and the other way round") {
    commit_run(dir.path() / "r", "metrics.json", "{}");
    CHECK_THROWS_AS(StagedFolder(dir.path() / "r", FolderKind::batch), OutputRefused);
  }
  SECTION("a folder of an earlier version (products only, no marker) is replaced") {
    write(dir.path() / "old/metrics.json", "{}");
    write(dir.path() / "old/plots/torque.png", "png");
    commit_run(dir.path() / "old", "metrics.json", "new");
    CHECK(read(dir.path() / "old/metrics.json") == "new");
    CHECK_FALSE(fs::exists(dir.path() / "old/plots"));
  }
  SECTION("an earlier-looking folder with a foreign file is refused") {
    write(dir.path() / "mixed/metrics.json", "{}");
    write(dir.path() / "mixed/notes.txt", "mine");
    CHECK_THROWS_AS(StagedFolder(dir.path() / "mixed", FolderKind::run), OutputRefused);
  }
}

TEST_CASE("output folder: a commit replaces the whole folder and leaves no temporary",
          "[io][output]") {
  TempDir dir("out-commit");
  const fs::path dest = dir.path() / "runs/reach";
  commit_run(dest, "a.txt", "first");
  CHECK(fs::exists(dest / ".skelarm-run"));
  commit_run(dest, "b.txt", "second");
  CHECK(names_in(dest) == std::vector<std::string>{".skelarm-run", "b.txt"});
  CHECK(names_in(dir.path() / "runs") == std::vector<std::string>{"reach"});
}

TEST_CASE("output folder: an abandoned staging removes what it created", "[io][output]") {
  TempDir dir("out-abandon");
  {
    StagedFolder staged(dir.path() / "new/deeper/run", FolderKind::run);
    write(staged.path() / "x.txt", "x");
  }
  CHECK(names_in(dir.path()).empty());

  commit_run(dir.path() / "kept", "a.txt", "a");
  {
    StagedFolder staged(dir.path() / "kept", FolderKind::run);
    write(staged.path() / "b.txt", "b");
  }
  CHECK(names_in(dir.path() / "kept") == std::vector<std::string>{".skelarm-run", "a.txt"});
}

TEST_CASE("output folder: commit_into keeps the other entries", "[io][output]") {
  TempDir dir("out-into");
  const fs::path dest = dir.path() / "run";
  commit_run(dest, "run.sklog.npz", "log");
  write(dest / "plots/old.png", "old");
  StagedFolder staged(dest, FolderKind::run);
  write(staged.path() / "plots/new.png", "new");
  staged.commit_into();
  CHECK(read(dest / "run.sklog.npz") == "log");
  CHECK(names_in(dest / "plots") == std::vector<std::string>{"new.png"});
  CHECK(names_in(dir.path()) == std::vector<std::string>{"run"});
}

TEST_CASE("output folder: stale staging of a killed run is removed, nothing else", "[io][output]") {
  TempDir dir("out-stale");
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  waitpid(dead, nullptr, 0);
  const std::string pid = std::to_string(dead);
  write(dir.path() / (".run.tmp-" + pid + "-0/.skelarm-run"), "");
  write(dir.path() / (".run.tmp-" + pid + "-1/notes.txt"), "no marker: not ours");
  write(dir.path() / (".run.tmp-" + std::to_string(getpid()) + "-99/.skelarm-run"), "alive");
  commit_run(dir.path() / "run", "a.txt", "a");
  std::vector<std::string> expected{".run.tmp-" + pid + "-1",
                                    ".run.tmp-" + std::to_string(getpid()) + "-99", "run"};
  std::sort(expected.begin(), expected.end());
  CHECK(names_in(dir.path()) == expected);
}

TEST_CASE("output folder: only names of the form .<name>.tmp-<pid>-<n> count as staging",
          "[io][output]") {
  TempDir dir("out-stale-names");
  const pid_t dead = fork();
  if (dead == 0) _exit(0);
  waitpid(dead, nullptr, 0);
  const std::string pid = std::to_string(dead);
  // A destination whose name has characters a pattern would treat as special.
  const std::string name = "r.n+1";
  std::vector<std::string> kept;
  for (const std::string& other : std::vector<std::string>{
           ".rXn+1.tmp-" + pid + "-0", ".r.n1.tmp-" + pid + "-0", ".r.n+1.tmp-" + pid + "-",
           ".r.n+1.tmp-" + pid + "-0x", ".r.n+1.tmp--0", ".r.n+1.tmp-" + pid,
           "r.n+1.tmp-" + pid + "-0", ".r.n+1.tmp-99999999999999999999999-0",
           ".r.n+1.tmp-" + pid + "-0.old"}) {
    write(dir.path() / other / ".skelarm-run", "a dead run's marker, but not our name");
    kept.push_back(other);
  }
  write(dir.path() / (".r.n+1.tmp-" + pid + "-12") / ".skelarm-run", "stale: removed");
  commit_run(dir.path() / name, "a.txt", "a");
  kept.push_back(name);
  std::sort(kept.begin(), kept.end());
  CHECK(names_in(dir.path()) == kept);
}

TEST_CASE("output folder: concurrent commits into one destination all land whole", "[io][output]") {
  TempDir dir("out-concurrent");
  const fs::path dest = dir.path() / "shared";
  constexpr int kProcesses = 5;
  constexpr int kCommitsEach = 8;
  std::vector<pid_t> children;
  for (int p = 0; p < kProcesses; ++p) {
    const pid_t child = fork();
    if (child == 0) {
      int code = 0;
      for (int k = 0; k < kCommitsEach; ++k) {
        try {
          commit_run(dest, "who.txt", std::to_string(p) + "/" + std::to_string(k));
        } catch (...) {
          code = 1;
        }
      }
      _exit(code);
    }
    children.push_back(child);
  }
  for (pid_t c : children) {
    int status = 0;
    waitpid(c, &status, 0);
    CHECK(WIFEXITED(status));
    CHECK(WEXITSTATUS(status) == 0);
  }
  CHECK(names_in(dir.path()) == std::vector<std::string>{"shared"});
  CHECK(names_in(dest) == std::vector<std::string>{".skelarm-run", "who.txt"});
  CHECK_THAT(read(dest / "who.txt"), Catch::Matches("[0-4]/7"));
}

TEST_CASE("safe_component: names from input stay one harmless path component", "[io][output]") {
  using skelarm::io::safe_component;
  CHECK(safe_component("reach", "run") == "reach");
  CHECK(safe_component("rose_4dof.v2", "run") == "rose_4dof.v2");
  CHECK(safe_component("..", "run") == "run");
  CHECK(safe_component("...", "run") == "run");
  CHECK(safe_component("", "run") == "run");
  CHECK(safe_component("../../etc", "run") == "_.._etc");
  CHECK(safe_component("a/b\\c", "run") == "a_b_c");
  CHECK(safe_component(".hidden", "run") == "hidden");
  CHECK(safe_component("\x1b]0;title\x07", "run") == "__0_title_");
  CHECK(safe_component("r\xc3\xa9sum\xc3\xa9", "run") == "r__sum__");
}
