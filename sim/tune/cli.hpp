// The gain-tuning command line, shared by `ars tune` and `ars-tune`.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace ars::tune {

struct TuneArgs {
  std::string job_path, out_dir;
  bool quiet = false;
  std::vector<std::string> library_dirs;  ///< --library-dir: the folders model_library may name
};

/// Adds the subcommand `tune` (JOB.yaml --out DIR [--quiet]) to `app`.
CLI::App* add_tune(CLI::App& app, TuneArgs& args);

/// Runs one job. Returns the exit status: 0 when the tuned gains hold (38) with the margin, 4
/// when the job is infeasible (the message names the form), 3 when the tuned gains do not hold
/// (38) with the margin, 2 for bad input (one line on stderr).
int tune_command(const TuneArgs& args);

/// `ars-tune JOB.yaml --out DIR [--quiet]`: the same as `ars tune`, 2 for a bad command line.
int tune_main(int argc, char** argv);

}  // namespace ars::tune
