// Bad tuning jobs in a test: the one-line message parse_job throws for a job's text.
#pragma once

#include "sim/tune/job.hpp"

#include <string>

namespace ars::test {

/// The message parse_job(text, file) throws (JobError), or "(no error)" when it parses.
inline std::string error_of(const std::string& text, const std::string& file = "j.yaml") {
  try {
    tune::parse_job(text, file);
  } catch (const tune::JobError& e) {
    return e.what();
  }
  return "(no error)";
}

}  // namespace ars::test
