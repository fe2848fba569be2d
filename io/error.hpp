// The one error of bad input files and command lines, and its one format:
//   FILE:LINE: KEY: expected WHAT, found WHAT[; HINT]
// e.g.
//   scenarios/x.yaml:12: references.v_z.period: expected a value >= 0 s, found -3
// (":LINE" is left out where a file has no lines to point at, "KEY: " where no key is at fault).
// Every format's own error type derives from InputError; the commands print the message as is on
// one line of stderr and exit non-zero.
#pragma once

#include <cstddef>
#include <stdexcept>
#include <string>

namespace ars::io {

class InputError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// "FILE:LINE: KEY: WHAT" (":LINE" left out when line is 0, "KEY: " when key is empty), on one
/// line whatever the parts hold (one_line).
std::string located(const std::string& file, int line, const std::string& key,
                    const std::string& what);

/// `text` on one line: newlines, tabs and other control characters written as \n, \t, \xNN.
std::string one_line(const std::string& text);

/// Text quoted from an input for a message: one_line, and at most `max` characters (then
/// "...").
std::string excerpt(const std::string& text, std::size_t max = 80);

}  // namespace ars::io
