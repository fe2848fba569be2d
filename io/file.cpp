// Bounded reads of regular files (io/file.hpp).
#include "io/file.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

namespace ars::io {
namespace {

std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISSOCK(mode)) return "a socket";
  return "a special file";
}

// Closes the descriptor on every way out.
struct Fd {
  int fd;
  ~Fd() {
    if (fd >= 0) ::close(fd);
  }
};

}  // namespace

std::optional<std::string> read_regular_file(const std::string& path, std::string& found,
                                             std::size_t max_bytes) {
  // O_NONBLOCK: opening a FIFO without a writer returns at once instead of waiting for one.
  Fd f{::open(path.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY)};
  if (f.fd < 0) {
    const int err = errno;
    found = err == ENOENT || err == ENOTDIR
                ? "none"
                : fmt::format("a file it cannot open ({})", std::strerror(err));
    return std::nullopt;
  }
  struct stat st {};
  if (::fstat(f.fd, &st) != 0) {
    found = fmt::format("a file it cannot inspect ({})", std::strerror(errno));
    return std::nullopt;
  }
  if (!S_ISREG(st.st_mode)) {
    found = kind_of(st.st_mode);
    return std::nullopt;
  }
  auto too_big = [&](unsigned long long size) {
    found = fmt::format("a file of {} bytes (more than the {} an input may have)", size, max_bytes);
  };
  if (static_cast<unsigned long long>(st.st_size) > max_bytes) {
    too_big(static_cast<unsigned long long>(st.st_size));
    return std::nullopt;
  }
  std::string bytes;
  bytes.resize(static_cast<std::size_t>(st.st_size) + 1);
  std::size_t n = 0;
  while (true) {
    if (n == bytes.size()) {
      if (bytes.size() > max_bytes) {  // it grew while being read
        too_big(bytes.size());
        return std::nullopt;
      }
      bytes.resize(std::min(max_bytes + 1, 2 * bytes.size()));
    }
    const ssize_t got = ::read(f.fd, bytes.data() + n, bytes.size() - n);
    if (got < 0) {
      if (errno == EINTR) continue;
      found = fmt::format("a file it cannot read ({})", std::strerror(errno));
      return std::nullopt;
    }
    if (got == 0) break;
    n += static_cast<std::size_t>(got);
  }
  if (n > max_bytes) {
    too_big(n);
    return std::nullopt;
  }
  bytes.resize(n);
  return bytes;
}

}  // namespace ars::io
