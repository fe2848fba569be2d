// The run's files: the CSV log (header lines with the scenario and seeds, then one named
// column per signal with unit and frame), summary.json and the PNG plots (gnuplot, after the
// run). Every file is written atomically: to a temporary beside it, then renamed.
#pragma once

#include "sim/metrics.hpp"
#include "sim/simulation.hpp"

#include <string>

namespace ars::sim {

/// Writes `text` to `path` atomically (temporary file in the same folder, then rename).
/// Throws std::runtime_error naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& text);

/// The CSV log's text: '#' lines (scenario, seeds, model error, outcome), the column names,
/// then one row per control step, numbers printed with 9 significant digits.
std::string csv_text(const Simulation& sim);

/// What plot writing did.
struct PlotResult {
  bool written = false;
  std::string message;  ///< which files, or why they were skipped
};

/// Renders the PNG plots of `dir`/log.csv into `dir` with gnuplot (velocity.png,
/// joint_rates.png, thrust.png, attitude.png, and grasp.png when a payload event exists).
/// When gnuplot is missing or fails, returns written = false and says so; never throws.
PlotResult write_plots(const Simulation& sim, const std::string& dir);

}  // namespace ars::sim
