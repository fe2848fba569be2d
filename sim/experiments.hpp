// The paper's experiments as jobs: one run written to a folder (log, summary, plots), and a
// campaign of one scenario over many seeds run in parallel. The list of experiments that
// `ars reproduce` runs, and its report, are in sim/reproduce.hpp.
#pragma once

#include "sim/metrics.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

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
  std::string dir;           ///< where log.csv, summary.json and the plots are
  std::string plot_message;  ///< which plots were written, or why not
};

/// Runs `scenario` and writes dir/log.csv, dir/summary.json and (when `plots`) the PNG plots,
/// each atomically. `progress(t, duration)` as in Simulation::run.
RunResult run_and_write(const Scenario& scenario, const std::string& dir, bool plots,
                        const std::function<void(double, double)>& progress = {});

/// One seed of a campaign.
struct CampaignRun {
  std::uint64_t seed = 0;
  bool diverged = false;
  std::string message;
  VisualServoMetrics metrics;
};

/// A scenario over seeds 1..N (noise and model error drawn anew from each), in parallel.
struct CampaignResult {
  std::string scenario;
  std::vector<CampaignRun> runs;  ///< in seed order
  int reached = 0;                ///< runs whose RMS 3D error over the final window < tolerance
  double share = 0;               ///< reached / runs
  int jobs = 1;                   ///< worker threads used
  double wall_seconds = 0;
};

/// Runs a visual-servo `scenario` for seeds 1..`seeds` on `jobs` threads (0: one per core),
/// and writes dir/summary.json, dir/runs.csv and dir/campaign.png. `progress(done, total)`
/// is called as runs finish (from the calling thread's lock; may be empty). Throws
/// ScenarioError when the scenario has no visual servo.
CampaignResult run_campaign(const Scenario& scenario, int seeds, int jobs, const std::string& dir,
                            const std::function<void(int, int)>& progress = {});

}  // namespace ars::sim
