#include "engine/io/atomic_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <string>
#include <system_error>

namespace skelarm::io {
namespace fs = std::filesystem;

namespace {

[[noreturn]] void write_failure(const fs::path& path, int error, std::string_view what) {
  throw fs::filesystem_error("cannot write " + std::string(what), path,
                             std::error_code(error, std::generic_category()));
}

}  // namespace

void write_file_atomically(const fs::path& path, std::span<const std::uint8_t> bytes,
                           std::string_view what) {
  if (!path.has_filename()) write_failure(path, EISDIR, what);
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
  auto fail = [&](int error) {
    if (fd >= 0) ::close(fd);
    ::unlink(tmp.c_str());
    write_failure(path, error, what);
  };
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) fail(n < 0 ? errno : EIO);
    done += static_cast<std::size_t>(n);
  }
  const int closed = ::close(fd);
  fd = -1;
  if (closed != 0) fail(errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail(errno);
}

void write_file_atomically(const fs::path& path, std::string_view text, std::string_view what) {
  write_file_atomically(path,
                        std::span<const std::uint8_t>(
                            reinterpret_cast<const std::uint8_t*>(text.data()), text.size()),
                        what);
}

}  // namespace skelarm::io
