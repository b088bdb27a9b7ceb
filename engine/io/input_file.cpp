#include "engine/io/input_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include "engine/io/input_error.hpp"

namespace skelarm::io {

namespace {

/// A file descriptor closed on destruction.
struct FileHandle {
  int fd{-1};
  ~FileHandle() {
    if (fd >= 0) ::close(fd);
  }
};

[[noreturn]] void refuse(const std::filesystem::path& path, const std::string& reason) {
  throw InputError(path.string(), 0, 0, "", reason);
}

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a folder";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "not a regular file";
}

/// Length of the UTF-8 sequence led by `lead`, 0 when it cannot lead one.
int sequence_length(unsigned char lead) {
  if (lead < 0x80) return 1;
  if (lead >= 0xC2 && lead <= 0xDF) return 2;
  if (lead >= 0xE0 && lead <= 0xEF) return 3;
  if (lead >= 0xF0 && lead <= 0xF4) return 4;
  return 0;
}

}  // namespace

bool is_valid_utf8(std::string_view text) {
  for (std::size_t i = 0; i < text.size();) {
    const auto lead = static_cast<unsigned char>(text[i]);
    const int n = sequence_length(lead);
    if (n == 0 || i + static_cast<std::size_t>(n) > text.size()) return false;
    for (int k = 1; k < n; ++k)
      if ((static_cast<unsigned char>(text[i + static_cast<std::size_t>(k)]) & 0xC0) != 0x80)
        return false;
    if (n >= 3) {
      const auto second = static_cast<unsigned char>(text[i + 1]);
      if (lead == 0xE0 && second < 0xA0) return false;   // overlong
      if (lead == 0xED && second >= 0xA0) return false;  // UTF-16 surrogate
      if (lead == 0xF0 && second < 0x90) return false;   // overlong
      if (lead == 0xF4 && second >= 0x90) return false;  // above U+10FFFF
    }
    i += static_cast<std::size_t>(n);
  }
  return true;
}

std::vector<std::uint8_t> read_input_file(const std::filesystem::path& path,
                                          std::uintmax_t max_bytes, std::string_view what) {
  if (!is_valid_utf8(path.native())) refuse(path, "the file name is not valid UTF-8");
  // O_NONBLOCK: opening a FIFO must not wait for a writer; it is refused right after.
  FileHandle file{::open(path.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK)};
  if (file.fd < 0)
    refuse(path, "cannot open the " + std::string(what) + ": " + std::strerror(errno));
  struct stat st {};
  if (::fstat(file.fd, &st) != 0) refuse(path, std::string("cannot stat: ") + std::strerror(errno));
  if (!S_ISREG(st.st_mode)) {
    refuse(path, "the " + std::string(what) + " is " + kind_of(st.st_mode) +
                     "; skelarm reads regular files only");
  }
  const auto size = static_cast<std::uintmax_t>(st.st_size);
  if (size > max_bytes) {
    refuse(path, "the " + std::string(what) + " is " + std::to_string(size) +
                     " bytes, more than the limit of " + std::to_string(max_bytes) + " bytes");
  }
  std::vector<std::uint8_t> bytes(static_cast<std::size_t>(size));
  std::size_t got = 0;
  while (got < bytes.size()) {
    const ssize_t n = ::read(file.fd, bytes.data() + got, bytes.size() - got);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) refuse(path, std::string("cannot read: ") + std::strerror(errno));
    if (n == 0) break;  // shrank while reading: take what is there
    got += static_cast<std::size_t>(n);
  }
  bytes.resize(got);
  return bytes;
}

std::string read_input_text(const std::filesystem::path& path, std::uintmax_t max_bytes,
                            std::string_view what) {
  const std::vector<std::uint8_t> bytes = read_input_file(path, max_bytes, what);
  return std::string(bytes.begin(), bytes.end());
}

}  // namespace skelarm::io
