#pragma once
// Running the built skelarm executable from tests: arguments, stdout, stderr, exit code.

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace skelarm::test {

struct RunResult {
  int exit_code{-1};
  std::string out;
  std::string err;
};

/// A folder of this test process under the system temp folder, created on first use and
/// removed when the process exits.
inline std::filesystem::path scratch_dir() {
  struct Dir {
    std::filesystem::path path;
    ~Dir() {
      std::error_code ec;
      std::filesystem::remove_all(path, ec);
    }
  };
  static const Dir dir{[] {
    const auto p = std::filesystem::temp_directory_path() /
                   ("skelarm_cli_test_" + std::to_string(static_cast<long>(::getpid())));
    std::filesystem::create_directories(p);
    return p;
  }()};
  return dir.path;
}

inline std::string shell_quote(const std::string& s) {
  std::string out = "'";
  for (char c : s) {
    if (c == '\'')
      out += "'\\''";
    else
      out += c;
  }
  return out + "'";
}

inline std::string read_text(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Writes `text` to scratch_dir()/name and returns the path.
inline std::filesystem::path write_scratch_file(const std::string& name, const std::string& text) {
  const auto path = scratch_dir() / name;
  std::ofstream(path, std::ios::binary) << text;
  return path;
}

/// An empty folder scratch_dir()/name (emptied when it exists).
inline std::filesystem::path fresh_dir(const std::string& name) {
  const std::filesystem::path d = scratch_dir() / name;
  std::filesystem::remove_all(d);
  std::filesystem::create_directories(d);
  return d;
}

/// The path of scenarios/NAME in the source tree.
inline std::string scenario_path(const std::string& name) {
  return (std::filesystem::path(SKELARM_SOURCE_DIR) / "scenarios" / name).string();
}

/// Runs SKELARM_BINARY with `args` (no shell interpretation of them), in folder `cwd` when given,
/// with the environment assignments `env` ("NAME=value", shell-quoted here) added.
inline RunResult run_skelarm(const std::vector<std::string>& args,
                             const std::filesystem::path& cwd = {},
                             const std::vector<std::string>& env = {}) {
  static std::atomic<int> counter{0};
  const int id = counter++;
  const auto out = scratch_dir() / ("stdout_" + std::to_string(id));
  const auto err = scratch_dir() / ("stderr_" + std::to_string(id));
  std::string cmd = cwd.empty() ? std::string() : "cd " + shell_quote(cwd.string()) + " && ";
  if (!env.empty()) {
    cmd += "env";
    for (const std::string& e : env)
      cmd.append(" ").append(shell_quote(e));
    cmd += " ";
  }
  cmd += shell_quote(SKELARM_BINARY);
  for (const std::string& a : args)
    cmd.append(" ").append(shell_quote(a));
  cmd.append(" >").append(shell_quote(out.string()));
  cmd.append(" 2>").append(shell_quote(err.string())).append(" </dev/null");
  const int status = std::system(cmd.c_str());
  RunResult r;
  r.exit_code = (status != -1 && WIFEXITED(status)) ? WEXITSTATUS(status) : -1;
  r.out = read_text(out);
  r.err = read_text(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

}  // namespace skelarm::test
