#include "engine/io/atomic_file.hpp"

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <stdexcept>
#include <string>
#include <system_error>

namespace skelarm::io {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void write_failure(const fs::path& path, int error, std::string_view what) {
  throw fs::filesystem_error("cannot write " + std::string(what), path,
                             std::error_code(error, std::generic_category()));
}

// Writes all of `bytes` to `fd`; returns 0 or the errno of the failed write. SIGPIPE (a FIFO
// whose reader went away) is blocked on this thread meanwhile, so the write fails with EPIPE
// instead of killing the program; a SIGPIPE it raised is dropped before unblocking.
int write_all(int fd, std::span<const std::uint8_t> bytes) {
  sigset_t pipe_set, old_mask;
  sigemptyset(&pipe_set);
  sigaddset(&pipe_set, SIGPIPE);
  pthread_sigmask(SIG_BLOCK, &pipe_set, &old_mask);
  int error = 0;
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error = n < 0 ? errno : EIO;
      break;
    }
    done += static_cast<std::size_t>(n);
  }
  const timespec zero{0, 0};
  while (sigtimedwait(&pipe_set, nullptr, &zero) == SIGPIPE) {
  }
  pthread_sigmask(SIG_SETMASK, &old_mask, nullptr);
  return error;
}

// A FIFO or character device is written through, as a shell redirection would: it cannot be
// replaced by a regular file without breaking whoever reads it. A FIFO nobody reads is an error
// at once (O_NONBLOCK), not a wait without end.
void write_through(const fs::path& path, std::span<const std::uint8_t> bytes,
                   std::string_view what) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_NONBLOCK | O_NOCTTY | O_NOFOLLOW | O_CLOEXEC);
  if (fd < 0) {
    if (errno == ENXIO)
      throw std::runtime_error(path.string() + ": cannot write " + std::string(what) +
                               ": no process has this FIFO open for reading");
    write_failure(path, errno, what);
  }
  const int flags = ::fcntl(fd, F_GETFL);
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags & ~O_NONBLOCK);
  const int error = write_all(fd, bytes);
  const int closed = ::close(fd);
  if (error != 0) write_failure(path, error, what);
  if (closed != 0) write_failure(path, errno, what);
}

// The file a symbolic link at `link` leads to (every link in the chain resolved), when that lies
// in the link's own folder or below it; anything else is refused, so a link planted in an
// output folder cannot redirect a write to a file elsewhere (~/.bashrc, another checkout).
fs::path followed_link(const fs::path& link, std::string_view what) {
  const fs::path folder = fs::weakly_canonical(fs::absolute(link).parent_path());
  fs::path next = fs::absolute(link);
  for (int hops = 0; fs::is_symlink(fs::symlink_status(next)); ++hops) {
    if (hops == 40) write_failure(link, ELOOP, what);
    const fs::path to = fs::read_symlink(next);
    next = to.is_absolute() ? to : next.parent_path() / to;
  }
  const fs::path target = fs::weakly_canonical(next);  // links in its folders resolved too
  const fs::path rel = target.lexically_relative(folder);
  const bool inside = !rel.empty() && *rel.begin() != ".." && rel != ".";
  if (!inside)
    throw std::runtime_error(link.string() + ": cannot write " + std::string(what) +
                             ": it is a symbolic link to " + target.string() +
                             ", outside the link's own folder, which skelarm does not follow "
                             "(give that path itself)");
  return target;
}

void write_replacing(const fs::path& path, std::span<const std::uint8_t> bytes,
                     std::string_view what) {
  static std::atomic<unsigned long> counter{0};
  const fs::path dir = path.has_parent_path() ? path.parent_path() : fs::path(".");
  fs::path tmp;
  int fd = -1;
  for (int attempt = 0; attempt < 100 && fd < 0; ++attempt) {
    tmp = dir / ("." + path.filename().string() + ".tmp-" + std::to_string(::getpid()) + "-" +
                 std::to_string(counter++));
    fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);
    if (fd < 0 && errno != EEXIST) break;
  }
  if (fd < 0) write_failure(path, errno, what);
  const int error = write_all(fd, bytes);
  const int closed = ::close(fd);
  const int failed = error != 0 ? error : closed != 0 ? errno : 0;
  if (failed == 0 && ::rename(tmp.c_str(), path.c_str()) == 0) return;
  const int reason = failed != 0 ? failed : errno;
  ::unlink(tmp.c_str());
  write_failure(path, reason, what);
}

}  // namespace

void write_file_atomically(const fs::path& path, std::span<const std::uint8_t> bytes,
                           std::string_view what) {
  if (!path.has_filename()) write_failure(path, EISDIR, what);
  struct stat st {};
  if (::lstat(path.c_str(), &st) != 0) {
    write_replacing(path, bytes, what);  // absent: created (other errors surface there)
    return;
  }
  if (S_ISLNK(st.st_mode)) {
    write_file_atomically(followed_link(path, what), bytes, what);
    return;
  }
  if (S_ISFIFO(st.st_mode) || S_ISCHR(st.st_mode)) {
    write_through(path, bytes, what);
    return;
  }
  if (S_ISDIR(st.st_mode)) write_failure(path, EISDIR, what);
  if (!S_ISREG(st.st_mode))
    throw std::runtime_error(path.string() + ": cannot write " + std::string(what) +
                             ": it is a block device or socket, which skelarm does not write");
  write_replacing(path, bytes, what);
}

void write_file_atomically(const fs::path& path, std::string_view text, std::string_view what) {
  write_file_atomically(path,
                        std::span<const std::uint8_t>(
                            reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                        what);
}

}  // namespace skelarm::io
