#include "engine/io/output_folder.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <unistd.h>

#include <array>
#include <atomic>
#include <cctype>
#include <cerrno>
#include <chrono>
#include <cstdio>
#include <fstream>
#include <string_view>
#include <system_error>
#include <thread>

namespace skelarm::io {
namespace fs = std::filesystem;

namespace {

constexpr std::array<std::string_view, 9> kRunProducts{
    "run.sklog.npz", "scenario.toml", "metrics.json", "report.html", "junit.xml",
    "path.png",      "plots",         "frames",       "summary.md"};
constexpr std::array<std::string_view, 4> kBatchProducts{"index.html", "summary.json", "junit.xml",
                                                         "summary.md"};

bool contains(const auto& names, std::string_view name) {
  for (std::string_view n : names)
    if (n == name) return true;
  return false;
}

/// A folder of an earlier version: only product names (and, for a batch, run folders), and at
/// least the product that every such folder had.
bool is_legacy_folder(const fs::path& folder, FolderKind kind) {
  bool has_key_product = false;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(folder, ec)) {
    const std::string name = e.path().filename().string();
    if (kind == FolderKind::run) {
      if (!contains(kRunProducts, name)) return false;
      has_key_product |= name == "run.sklog.npz" || name == "metrics.json";
    } else if (contains(kBatchProducts, name)) {
      has_key_product |= name == "index.html" || name == "summary.json";
    } else if (!e.is_directory() || !is_skelarm_folder(e.path(), FolderKind::run)) {
      return false;
    }
  }
  return !ec && has_key_product;
}

void write_marker(const fs::path& folder, FolderKind kind) {
  std::ofstream out(folder / marker_name(kind));
  out << "This folder was written by skelarm; skelarm replaces it on the next run into it.\n";
  if (!out) {
    throw fs::filesystem_error("cannot write the folder marker", folder / marker_name(kind),
                               std::make_error_code(std::errc::io_error));
  }
}

bool process_alive(long pid) {
  return ::kill(static_cast<pid_t>(pid), 0) == 0 || errno == EPERM;
}

/// An exclusive flock on a folder, released on destruction.
class FolderLock {
 public:
  FolderLock(const fs::path& folder, double timeout_s) {
    fd_ = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
    if (fd_ < 0) {
      throw fs::filesystem_error("cannot open the output's parent folder", folder,
                                 std::error_code(errno, std::generic_category()));
    }
    const auto deadline =
        std::chrono::steady_clock::now() + std::chrono::duration<double>(timeout_s);
    while (::flock(fd_, LOCK_EX | LOCK_NB) != 0) {
      if (errno != EWOULDBLOCK && errno != EINTR) break;
      if (std::chrono::steady_clock::now() > deadline) {
        ::close(fd_);
        throw std::runtime_error("output folder " + folder.string() +
                                 " is busy: another skelarm process is committing into it");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(5));
    }
  }
  ~FolderLock() { ::close(fd_); }
  FolderLock(const FolderLock&) = delete;
  FolderLock& operator=(const FolderLock&) = delete;

 private:
  int fd_{-1};
};

fs::path parent_of(const fs::path& p) {
  return p.parent_path();
}

std::string staging_name(const fs::path& destination) {
  static std::atomic<unsigned> counter{0};
  return "." + destination.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
         std::to_string(counter++);
}

/// Exchange two existing paths atomically (Linux renameat2); false when the file system cannot.
bool exchange_paths(const fs::path& a, const fs::path& b) {
  if (::renameat2(AT_FDCWD, a.c_str(), AT_FDCWD, b.c_str(), RENAME_EXCHANGE) == 0) return true;
  if (errno == EINVAL || errno == ENOSYS) return false;
  throw fs::filesystem_error("cannot exchange the staged folder with", b, a,
                             std::error_code(errno, std::generic_category()));
}

void rename_no_replace(const fs::path& from, const fs::path& to) {
  if (::renameat2(AT_FDCWD, from.c_str(), AT_FDCWD, to.c_str(), RENAME_NOREPLACE) == 0) return;
  if (errno == EINVAL || errno == ENOSYS) {
    fs::rename(from, to);  // no RENAME_NOREPLACE here: the parent lock still serialises skelarm
    return;
  }
  throw fs::filesystem_error("cannot move the staged folder to", to, from,
                             std::error_code(errno, std::generic_category()));
}

}  // namespace

OutputRefused::OutputRefused(const fs::path& path, const std::string& reason)
    : std::runtime_error(path.string() + ": " + reason), path_(path) {}

std::string_view marker_name(FolderKind kind) {
  return kind == FolderKind::run ? ".skelarm-run" : ".skelarm-batch";
}

fs::path normalise_output_path(const fs::path& given, bool allow_current) {
  if (given.empty()) throw OutputRefused(given, "an empty output path");
  fs::path p = fs::absolute(given).lexically_normal();
  if (!p.has_filename()) p = p.parent_path();  // "dir/" → "dir"
  if (p == p.root_path()) throw OutputRefused(p, "refusing to write over the file-system root");
  const fs::path cwd = fs::current_path().lexically_normal();
  const fs::path rel = cwd.lexically_relative(p);
  if (!allow_current && !rel.empty() && *rel.begin() != "..") {
    throw OutputRefused(p,
                        "is the current directory or a folder above it; give a new folder "
                        "(e.g. --out out/run1)");
  }
  return p;
}

bool is_skelarm_folder(const fs::path& folder, FolderKind kind) {
  std::error_code ec;
  if (!fs::is_directory(fs::symlink_status(folder, ec))) return false;
  if (fs::is_regular_file(fs::symlink_status(folder / marker_name(kind), ec))) return true;
  return is_legacy_folder(folder, kind);
}

void check_replaceable(const fs::path& destination, FolderKind kind) {
  std::error_code ec;
  const fs::file_status st = fs::symlink_status(destination, ec);
  if (!fs::exists(st)) return;
  const char* what = kind == FolderKind::run ? "run" : "batch";
  if (!fs::is_directory(st)) {
    throw OutputRefused(destination, std::string("exists and is not a folder; skelarm writes a ") +
                                         what + " folder there only when nothing is there");
  }
  if (fs::is_empty(destination, ec) && !ec) return;  // nothing there to lose
  if (!is_skelarm_folder(destination, kind)) {
    throw OutputRefused(destination, std::string("exists and was not written by skelarm as a ") +
                                         what + " folder (it has no " +
                                         std::string(marker_name(kind)) +
                                         " marker); it is left untouched: choose another --out");
  }
}

std::string safe_component(std::string_view name, std::string_view fallback) {
  std::string out;
  for (char c : name) {
    const auto u = static_cast<unsigned char>(c);
    const bool ok = std::isalnum(u) || c == '.' || c == '_' || c == '-' || c == '+';
    out += (ok && u < 0x80) ? c : '_';
  }
  const auto first = out.find_first_not_of('.');
  out = first == std::string::npos ? std::string() : out.substr(first);
  if (out.empty()) return std::string(fallback);
  return out;
}

namespace {

/// The process id in a staging folder's name ".<name>.tmp-<pid>-<n>" for `name`; 0 when `entry`
/// is not such a name.
long staging_pid(std::string_view entry, std::string_view name) {
  const auto digits = [&](std::size_t from) {
    std::size_t to = from;
    while (to < entry.size() && entry[to] >= '0' && entry[to] <= '9')
      ++to;
    return to;
  };
  const std::string prefix = "." + std::string(name) + ".tmp-";
  if (entry.substr(0, prefix.size()) != prefix) return 0;
  const std::size_t pid_end = digits(prefix.size());
  if (pid_end == prefix.size() || pid_end > prefix.size() + 18 || pid_end >= entry.size() ||
      entry[pid_end] != '-')
    return 0;
  const std::size_t end = digits(pid_end + 1);
  if (end == pid_end + 1 || end != entry.size()) return 0;
  return std::stol(std::string(entry.substr(prefix.size(), pid_end - prefix.size())));
}

}  // namespace

int remove_stale_staging(const fs::path& destination) {
  const std::string own = destination.filename().string();
  int removed = 0;
  std::error_code ec;
  for (const fs::directory_entry& e : fs::directory_iterator(parent_of(destination), ec)) {
    const std::string name = e.path().filename().string();
    const long pid = staging_pid(name, own);
    if (pid == 0 || process_alive(pid)) continue;
    const bool ours = fs::exists(e.path() / marker_name(FolderKind::run)) ||
                      fs::exists(e.path() / marker_name(FolderKind::batch));
    if (ours && fs::remove_all(e.path(), ec) > 0) ++removed;
  }
  return removed;
}

fs::path claim_folder(const fs::path& folder, FolderKind kind) {
  const fs::path path = normalise_output_path(folder);
  check_replaceable(path, kind);
  fs::create_directories(path);
  if (!fs::exists(path / marker_name(kind))) write_marker(path, kind);
  return path;
}

StagedFolder::StagedFolder(fs::path destination, FolderKind kind, CommitMode mode)
    : destination_(normalise_output_path(destination, mode == CommitMode::merge)), kind_(kind) {
  check_replaceable(destination_, kind_);
  for (fs::path p = parent_of(destination_); !fs::exists(p); p = parent_of(p))
    created_parents_.push_back(p);
  try {
    fs::create_directories(parent_of(destination_));
    remove_stale_staging(destination_);
    staging_ = parent_of(destination_) / staging_name(destination_);
    fs::create_directory(staging_);
    write_marker(staging_, kind_);
  } catch (...) {
    remove_staging();
    throw;
  }
}

StagedFolder::~StagedFolder() {
  if (!committed_) remove_staging();
}

void StagedFolder::remove_staging() noexcept {
  std::error_code ec;
  if (!staging_.empty()) fs::remove_all(staging_, ec);
  for (const fs::path& p : created_parents_)
    fs::remove(p, ec);  // only if still empty
}

void StagedFolder::commit(double lock_timeout_s) {
  FolderLock lock(parent_of(destination_), lock_timeout_s);
  check_replaceable(destination_, kind_);  // again: another program may have put something there
  if (!fs::exists(fs::symlink_status(destination_))) {
    rename_no_replace(staging_, destination_);
  } else if (!exchange_paths(staging_, destination_)) {
    const fs::path old = staging_.string() + "-old";
    fs::rename(destination_, old);
    fs::rename(staging_, destination_);
    std::error_code ec;
    fs::remove_all(old, ec);
  } else {
    std::error_code ec;
    fs::remove_all(staging_, ec);  // now the previous folder
  }
  committed_ = true;
}

void StagedFolder::commit_into(double lock_timeout_s) {
  FolderLock lock(parent_of(destination_), lock_timeout_s);
  check_replaceable(destination_, kind_);
  fs::create_directory(destination_);
  for (const fs::directory_entry& e : fs::directory_iterator(staging_)) {
    const fs::path target = destination_ / e.path().filename();
    std::error_code ec;
    if (fs::is_directory(fs::symlink_status(target, ec)) && e.is_directory() &&
        exchange_paths(e.path(), target)) {
      fs::remove_all(e.path(), ec);
      continue;
    }
    fs::remove_all(target, ec);
    fs::rename(e.path(), target);
  }
  committed_ = true;
  std::error_code ec;
  fs::remove_all(staging_, ec);
}

}  // namespace skelarm::io
