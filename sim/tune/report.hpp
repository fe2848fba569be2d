// A tuning job's outputs, every file written atomically (a temporary beside it, then renamed):
//   DIR/gains.yaml            the tuned gains, in the schema of a scenario's controller.gains
//   DIR/<scenario>_tuned.yaml a copy of each scenario with those gains (`ars sim` reads it as is)
//   DIR/history.csv           one row per Ipopt iteration
//   DIR/report.md             the bound, the gains, the costs and slacks, the timing
//   DIR/*.png                 cost.png, slack.png, convergence.png, gains.png (gnuplot)
#pragma once

#include "sim/tune/tuner.hpp"

#include <string>

namespace ars::tune {

/// The gains as a YAML map with every key of controller.gains (k1, alpha1, k2, alpha2, K_r,
/// alpha_r), numbers printed so that they round-trip.
std::string gains_yaml_map(const runtime::Gains& g);

/// `scenario_text` (a scenario file's content) with its controller.gains replaced by `g`,
/// comments and everything else kept; `header` is prepended as '#' lines. Throws
/// std::runtime_error when the result does not read back with exactly these gains.
std::string tuned_scenario_text(const std::string& scenario_text, const std::string& file,
                                const runtime::Gains& g, const std::string& header);

/// The report's table of the constraint rows active at Ipopt's final point (within 1e-3 of the
/// bound or a multiplier above 1e-6): every row of (38) and the specifications, the inner loop's
/// eight with the largest multipliers and one line counting the rest (their value range, cases
/// and largest multiplier).
std::string active_constraints_table(const TuningResult& t);

/// history.csv's text.
std::string history_csv(const JobResult& r);

/// report.md's text; `plots` says which PNGs exist (or why not).
std::string report_markdown(const JobResult& r, const std::string& plots);

/// Writes every output into `dir` (created). Returns the list of files written, one line.
std::string write_outputs(const JobResult& r, const std::string& dir);

}  // namespace ars::tune
