// The one error format (io/error.hpp).
#include "io/error.hpp"

#include <fmt/format.h>

namespace ars::io {

std::string located(const std::string& file, int line, const std::string& key,
                    const std::string& what) {
  return fmt::format("{}{}: {}{}", file, line > 0 ? fmt::format(":{}", line) : "",
                     key.empty() ? "" : key + ": ", what);
}

}  // namespace ars::io
