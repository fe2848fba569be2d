// Reading an input file the careful way: only a regular file, and at most a bounded number of
// bytes, so that a FIFO cannot hang a command and /dev/zero cannot fill the memory.
#pragma once

#include <cstddef>
#include <optional>
#include <string>

namespace ars::io {

/// The most any input file (description, URDF, scenario, job, campaign) may hold: 64 MiB.
inline constexpr std::size_t kMaxInputBytes = std::size_t{64} << 20;

/// The bytes of the regular file at `path`, or nullopt with `found` saying what is there
/// instead, for "expected a readable X, found <found>": "none", "a directory", "a FIFO",
/// "a character device", "a file of N bytes (more than the M an input may have)", "a file it
/// cannot open (Permission denied)". Never blocks on a FIFO or a device.
std::optional<std::string> read_regular_file(const std::string& path, std::string& found,
                                             std::size_t max_bytes = kMaxInputBytes);

}  // namespace ars::io
