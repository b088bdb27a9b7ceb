#pragma once
// Running skelarm on hostile input under limits: an address-space cap, a wall-clock deadline
// (the process is killed past it), its peak memory measured, and a checksum of a sandbox tree
// before and after so a test sees every file that changed outside the intended output.

#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <string>
#include <thread>
#include <vector>

#include "cli_run.hpp"

namespace skelarm::test {

/// Limits of one bounded run.
struct Bounds {
  double seconds{5.0};                          ///< killed (SIGKILL) past this
  std::size_t address_space_bytes{512u << 20};  ///< RLIMIT_AS; 0 = none (sanitizer builds)
};

/// What a bounded run did.
struct BoundedResult {
  int exit_code{-1};  ///< -1 when killed by a signal
  int signal{0};      ///< the signal that ended it, 0 when it exited
  bool timed_out{false};
  double seconds{0.0};
  long peak_rss_kib{0};  ///< ru_maxrss of the process
  std::string out;
  std::string err;
};

/// Whether this build runs under AddressSanitizer (which reserves terabytes of address space,
/// so an RLIMIT_AS cannot apply).
inline bool under_asan() {
#if defined(__SANITIZE_ADDRESS__)
  return true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
  return true;
#else
  return false;
#endif
#else
  return false;
#endif
}

/// Runs SKELARM_BINARY `args` in `cwd` with `bounds`; stdin is /dev/null.
inline BoundedResult run_bounded(const std::vector<std::string>& args,
                                 const std::filesystem::path& cwd, Bounds bounds = {},
                                 const std::function<void(pid_t)>& while_running = {}) {
  const auto out = scratch_dir() / ("bounded_out_" + std::to_string(::getpid()));
  const auto err = scratch_dir() / ("bounded_err_" + std::to_string(::getpid()));
  std::vector<std::string> argv_text{SKELARM_BINARY};
  argv_text.insert(argv_text.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_text)
    argv.push_back(a.data());
  argv.push_back(nullptr);
  const auto start = std::chrono::steady_clock::now();
  std::fflush(nullptr);  // the child must not write our buffered output again
  const pid_t child = ::fork();
  if (child == 0) {
    if (::chdir(cwd.c_str()) != 0) ::_exit(126);
    if (!freopen("/dev/null", "r", stdin) || !freopen(out.c_str(), "w", stdout) ||
        !freopen(err.c_str(), "w", stderr))
      ::_exit(126);
    if (bounds.address_space_bytes != 0 && !under_asan()) {
      const rlimit as{bounds.address_space_bytes, bounds.address_space_bytes};
      ::setrlimit(RLIMIT_AS, &as);
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  if (while_running) while_running(child);
  BoundedResult r;
  int status = 0;
  rusage usage{};
  while (::wait4(child, &status, WNOHANG, &usage) == 0) {
    if (std::chrono::steady_clock::now() - start > std::chrono::duration<double>(bounds.seconds)) {
      r.timed_out = true;
      ::kill(child, SIGKILL);
      ::wait4(child, &status, 0, &usage);
      break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(2));
  }
  r.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  r.peak_rss_kib = usage.ru_maxrss;
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  r.out = read_text(out);
  r.err = read_text(err);
  std::filesystem::remove(out);
  std::filesystem::remove(err);
  return r;
}

/// Every entry below `root` (not following links) with its type, size and content (for files of
/// up to 1 MiB), so two snapshots compare equal exactly when nothing changed.
using TreeSnapshot = std::map<std::string, std::string>;

inline TreeSnapshot snapshot(const std::filesystem::path& root) {
  namespace fs = std::filesystem;
  TreeSnapshot snap;
  for (auto it = fs::recursive_directory_iterator(root); it != fs::recursive_directory_iterator();
       ++it) {
    const fs::file_status st = it->symlink_status();
    const std::string rel = fs::relative(it->path(), root).string();
    std::string what = std::to_string(static_cast<int>(st.type()));
    if (fs::is_symlink(st)) what += " -> " + fs::read_symlink(it->path()).string();
    if (fs::is_regular_file(st) && fs::file_size(it->path()) <= (1u << 20))
      what += " " + read_text(it->path());
    snap[rel] = what;
  }
  return snap;
}

/// The entries that differ between two snapshots, ignoring those below `except` (relative).
inline std::vector<std::string> changed_entries(const TreeSnapshot& before,
                                                const TreeSnapshot& after,
                                                const std::string& except = {}) {
  std::vector<std::string> changed;
  auto ignored = [&](const std::string& rel) {
    return !except.empty() && (rel == except || rel.rfind(except + "/", 0) == 0);
  };
  for (const auto& [rel, what] : before) {
    const auto it = after.find(rel);
    if (!ignored(rel) && (it == after.end() || it->second != what)) changed.push_back(rel);
  }
  for (const auto& [rel, what] : after)
    if (!ignored(rel) && !before.count(rel)) changed.push_back(rel);
  return changed;
}

}  // namespace skelarm::test
