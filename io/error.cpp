// The one error format (io/error.hpp).
#include "io/error.hpp"

#include <fmt/format.h>

namespace ars::io {

std::string located(const std::string& file, int line, const std::string& key,
                    const std::string& what) {
  return one_line(fmt::format("{}{}: {}{}", file, line > 0 ? fmt::format(":{}", line) : "",
                              key.empty() ? "" : key + ": ", what));
}

std::string one_line(const std::string& text) {
  std::string out;
  for (const char ch : text) {
    const unsigned char c = static_cast<unsigned char>(ch);
    if (c == '\n')
      out += "\\n";
    else if (c == '\t')
      out += "\\t";
    else if (c == '\r')
      out += "\\r";
    else if (c < 0x20 || c == 0x7f)
      out += fmt::format("\\x{:02x}", c);
    else
      out += ch;
  }
  return out;
}

std::string excerpt(const std::string& text, std::size_t max) {
  const std::string s = one_line(text);
  if (s.size() <= max) return s;
  // Cut before a UTF-8 continuation byte's sequence start, not inside it.
  std::size_t cut = max;
  while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xc0) == 0x80) --cut;
  return s.substr(0, cut) + "...";
}

}  // namespace ars::io
