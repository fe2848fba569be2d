// The `ars identify` command line: the base parameters of a model from a logged run.
#pragma once

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace ars::identify {

struct IdentifyArgs {
  std::string log_path, out_dir, model = "reference", model_library, states = "measured";
  double cutoff = 2, from = -1e300, to = 1e300, edge = 1;
  int decimate = 0;
  bool no_plots = false, quiet = false;
};

/// Adds the subcommand `identify` (LOG.csv --out DIR [--model NAME] ...) to `app`.
CLI::App* add_identify(CLI::App& app, IdentifyArgs& args);

/// Runs it. Exit status: 0 when the estimate is written, 2 for bad input (a log without the
/// needed columns, too little excitation: one line on stderr), 6 when the plot could not be
/// written (the JSON and CSV are).
int identify_command(const IdentifyArgs& args);

}  // namespace ars::identify
