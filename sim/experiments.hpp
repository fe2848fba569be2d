// The paper's experiments as jobs: one run written to a folder (log, summary, plots), and a
// campaign of one scenario over many seeds (sim/campaign/). The list of experiments that
// `ars reproduce` runs, and its report, are in sim/reproduce.hpp.
#pragma once

#include "sim/campaign/campaign.hpp"
#include "sim/metrics.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include <csignal>
#include <functional>
#include <string>
#include <vector>

namespace ars::sim {

/// What one written run produced.
struct RunResult {
  Scenario scenario;
  Outcome outcome;
  Summary summary;
  double wall_seconds = 0;
  std::string dir;                        ///< where log.csv, summary.json and the plots are
  std::string plot_message;               ///< which plots were written, or why not
  std::vector<std::string> plots_failed;  ///< the plots asked for that gnuplot did not write
};

/// Runs `scenario` and writes dir/log.csv as the run goes (dir/log.csv.partial, renamed at the
/// end: sim/log_file.hpp), dir/summary.json and (when `plots`) the PNG plots, each atomically,
/// and removes the outputs (run_output_files) of a previous run in dir that this one did not
/// write. `progress(t, duration)` as in Simulation::run. Refuses (ScenarioError, with the
/// numbers) a run whose log would not fit the free space of dir's file system, before it
/// starts. While it runs, summary.json says the run has not finished (what a killed run
/// leaves, beside log.csv.partial). `stop`: Simulation::set_stop_flag (may be null); an
/// interrupted run writes its log up to there and a summary that says so. A log that cannot be
/// written (a full disk) stops the run at once: LogWriteError, log.csv.partial kept up to its
/// last whole row.
RunResult run_and_write(const Scenario& scenario, const std::string& dir, bool plots,
                        const std::function<void(double, double)>& progress = {},
                        const volatile std::sig_atomic_t* stop = nullptr);

/// `scenario` over seeds 1..`seeds` (noise and model error drawn anew from each) on `jobs`
/// threads per rank (0: one per core) into `dir` (runs.csv, summary.json, journal.tsv, plots):
/// the shorthand `ars campaign SCENARIO --seeds N` and `ars reproduce` use
/// (campaign::seeds_campaign states its criterion). `progress(done, total)` as runs finish.
campaign::Result run_campaign(const Scenario& scenario, int seeds, int jobs, const std::string& dir,
                              const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace ars::sim
