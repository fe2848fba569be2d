#include "sim/log_file.hpp"

#include <fmt/format.h>

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <charconv>
#include <cstdio>
#include <cstring>
#include <memory>

namespace ars::sim {

std::size_t format_csv_row(const Log& log, std::size_t r, char* out) {
  const std::size_t columns = log.columns().size();
  char* p = out;
  for (std::size_t c = 0; c < columns; ++c) {
    if (c) *p++ = ',';
    // As printf's %.9g, written in place (no allocation).
    p = std::to_chars(p, p + kMaxValueChars - 1, log.at(r, c), std::chars_format::general, 9).ptr;
  }
  *p++ = '\n';
  return static_cast<std::size_t>(p - out);
}

LogFile::LogFile(const std::string& dir, const std::string& header, const Log& log,
                 std::size_t buffer_rows)
    : partial_(dir + "/" + kPartialName), final_(dir + "/" + kFinalName) {
  row_chars_ = log.columns().size() * kMaxValueChars + 1;
  capacity_ = std::max<std::size_t>(1, buffer_rows) * row_chars_;
  // A killed run's file goes first: a new one is made, never written through a link.
  if (::unlink(partial_.c_str()) != 0 && errno != ENOENT)
    throw std::runtime_error(
        fmt::format("{}: cannot replace the file: {}", partial_, std::strerror(errno)));
  fd_ = ::open(partial_.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd_ < 0)
    throw std::runtime_error(fmt::format("{}: cannot create: {}", partial_, std::strerror(errno)));
  buffer_ = std::make_unique<char[]>(capacity_);
  if (!write_all(header.data(), header.size())) {
    ::close(fd_);
    fd_ = -1;
    ::unlink(partial_.c_str());
    throw LogWriteError(fmt::format("{}: cannot write: {}", partial_, std::strerror(error_)));
  }
}

LogFile::~LogFile() {
  if (fd_ >= 0) ::close(fd_);
}

bool LogFile::write_all(const char* text, std::size_t size) {
  const long long start = offset_;
  std::size_t done = 0;
  while (done < size) {
    const ssize_t n = ::write(fd_, text + done, size - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      error_ = n < 0 ? errno : ENOSPC;
      // Back to the last whole line: what this block wrote goes.
      if (::ftruncate(fd_, static_cast<off_t>(start)) == 0) ::lseek(fd_, start, SEEK_SET);
      return false;
    }
    done += static_cast<std::size_t>(n);
  }
  offset_ = start + static_cast<long long>(size);
  return true;
}

bool LogFile::write_rows(const Log& log) {
  if (error_ || fd_ < 0) return false;
  std::size_t used = 0, r = rows_written_;
  const std::size_t rows = log.rows();
  while (r < rows) {
    used += format_csv_row(log, r++, buffer_.get() + used);
    if (used + row_chars_ > capacity_ || r == rows) {
      if (!write_all(buffer_.get(), used)) return false;
      rows_written_ = r;
      used = 0;
    }
  }
  return true;
}

void LogFile::finish(const Log& log, const std::string& trailer) {
  auto fail = [&](const char* what, int e) {
    throw LogWriteError(fmt::format("{}: cannot {}: {}", partial_, what, std::strerror(e)));
  };
  if (error_) fail("write", error_);
  if (!write_rows(log) || !write_all(trailer.data(), trailer.size())) fail("write", error_);
  if (::close(fd_) != 0) {
    fd_ = -1;
    fail("close", errno);
  }
  fd_ = -1;
  if (std::rename(partial_.c_str(), final_.c_str()) != 0)
    throw LogWriteError(
        fmt::format("{}: cannot rename to {}: {}", partial_, final_, std::strerror(errno)));
}

}  // namespace ars::sim
