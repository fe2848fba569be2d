// The run's files: the CSV log (header lines with the scenario and seeds, then one named
// column per signal with unit and frame), summary.json and the PNG plots (gnuplot, after the
// run). Every file is written atomically: to a temporary beside it, then renamed.
#pragma once

#include "sim/metrics.hpp"
#include "sim/simulation.hpp"

#include <string>
#include <vector>

namespace ars::sim {

/// Writes `text` to `path` atomically (temporary file in the same folder, then rename).
/// Throws std::runtime_error naming the path on failure.
void write_file_atomically(const std::string& path, const std::string& text);

/// The CSV log's text: '#' lines (scenario, seeds, model error), the column names, one row
/// per control step (numbers with 9 significant digits, sim/log_file.hpp), then, for a run that
/// diverged or was interrupted, a '#' line with the outcome's message. log.csv as a run writes
/// it (sim/log_file.hpp) is csv_header, the rows, csv_trailer.
std::string csv_text(const Simulation& sim);
std::string csv_header(const Simulation& sim);
std::string csv_trailer(const Simulation& sim);

/// What plot writing did.
struct PlotResult {
  bool written = false;
  std::string message;              ///< which files, or why they were skipped
  std::vector<std::string> failed;  ///< the plots gnuplot did not write
};

/// Renders the PNG plots of `dir`/log.csv into `dir` with gnuplot (velocity.png,
/// joint_rates.png, thrust.png, attitude.png, and grasp.png when a payload event exists).
/// A visual-servo run adds the paper's Figs. 4 and 5 in its terms: visual_error.png (each
/// e_i and ||e|| with lambda), error_3d.png (the part-to-target 3D errors and the tolerance),
/// weights.png (W's UAV and arm entries, rho_uav), image.png (s_o and s_r in pixels),
/// paths_3d.png (UAV and end effector in W, the target's points) and joints.png (the joints
/// against their limits); the first, third and fourth only once the servo has run.
/// When gnuplot is missing, returns written = false and says so; when it fails, names the plots
/// it did not write in `failed` (the ones it did are in place). Never throws.
PlotResult write_plots(const Simulation& sim, const std::string& dir);

/// Every file name a run writes into its folder (log.csv, summary.json, plots.gp, every plot):
/// the outputs a run owns. A run removes those of a previous run as it starts.
const std::vector<std::string>& run_output_files();

}  // namespace ars::sim
