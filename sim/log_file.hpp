// log.csv as the run goes: the rows' text is formatted into a buffer allocated up front and
// written in blocks while the loop runs, so that a run stopped in any way (a signal, a kill, a
// full disk) leaves a valid CSV up to its last written row. During the run the file is
// DIR/log.csv.partial; a run that ends (to its duration, diverged or interrupted by SIGINT or
// SIGTERM) completes it and renames it to DIR/log.csv. A killed run leaves log.csv.partial:
// its header and whole rows, possibly a last line cut short without its newline (not a row).
#pragma once

#include "sim/log_schema.hpp"

#include <cstddef>
#include <memory>
#include <stdexcept>
#include <string>

namespace ars::sim {

/// Writing the log failed (a full disk, a file-size limit): the one-line message names the file,
/// the time and the reason.
struct LogWriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

/// The most characters one value of log.csv takes (%.9g: "-1.23456789e-308") and its comma.
constexpr std::size_t kMaxValueChars = 17;

/// The text of row `r` of `log` as in log.csv (values as %.9g, comma-separated, a newline)
/// into `out`, which has room for columns x kMaxValueChars + 1 characters; returns the number
/// written. No allocation.
std::size_t format_csv_row(const Log& log, std::size_t r, char* out);

/// DIR/log.csv.partial, written as the rows come.
class LogFile {
 public:
  static constexpr const char* kPartialName = "log.csv.partial";
  static constexpr const char* kFinalName = "log.csv";

  /// Creates `dir`/log.csv.partial (replacing one a killed run left) with `header` (comment
  /// lines and the column headers) and a text buffer for `buffer_rows` rows of `log`'s columns.
  /// Throws std::runtime_error naming the file and the reason.
  LogFile(const std::string& dir, const std::string& header, const Log& log,
          std::size_t buffer_rows);
  ~LogFile();
  LogFile(const LogFile&) = delete;
  LogFile& operator=(const LogFile&) = delete;

  /// Writes the rows of `log` not written yet. No heap allocation. Returns false when a write
  /// failed: the file is cut back to its last whole row, error() holds errno, and the rows are
  /// not written again.
  bool write_rows(const Log& log);
  /// The rows in the file.
  std::size_t rows_written() const { return rows_written_; }
  /// errno of the write that failed, or 0.
  int error() const { return error_; }
  /// The partial file's path.
  const std::string& path() const { return partial_; }
  /// Writes the remaining rows and `trailer` (comment lines, may be empty), closes the file and
  /// renames it to dir/log.csv. Throws LogWriteError naming the file and the reason.
  void finish(const Log& log, const std::string& trailer);

 private:
  bool write_all(const char* text, std::size_t size);  // false: error_ set
  std::string partial_, final_;
  int fd_ = -1;
  std::unique_ptr<char[]> buffer_;
  std::size_t capacity_ = 0, row_chars_ = 0;
  std::size_t rows_written_ = 0;
  long long offset_ = 0;  // bytes in the file, all whole lines
  int error_ = 0;
};

}  // namespace ars::sim
