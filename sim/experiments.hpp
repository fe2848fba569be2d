// The paper's experiments as jobs: one run written to a folder (log, summary, plots), a
// campaign of one scenario over many seeds (sim/campaign/), and the reproduction of all four
// of the paper's experiments with a report page that sets the paper's claims beside the
// measured figures.
#pragma once

#include "sim/campaign/campaign.hpp"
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

/// `scenario` over seeds 1..`seeds` (noise and model error drawn anew from each) on `jobs`
/// threads per rank (0: one per core) into `dir` (runs.csv, summary.json, journal.tsv, plots):
/// the shorthand `ars campaign SCENARIO --seeds N` and `ars reproduce` use
/// (campaign::seeds_campaign states its criterion). `progress(done, total)` as runs finish.
campaign::Result run_campaign(const Scenario& scenario, int seeds, int jobs, const std::string& dir,
                              const std::function<void(std::size_t, std::size_t)>& progress = {});

/// Everything `ars reproduce` ran.
struct Reproduction {
  std::vector<RunResult> runs;           ///< fig2, fig3, fig3_no_integral, fig4, fig5
  campaign::Result campaign;               ///< fig5 over seeds
  campaign::Result campaign_paper_law;     ///< fig5 without the joint position anchor, same seeds
  campaign::Result campaign_stiff_joints;  ///< fig5_stiff_joints over the same seeds (diagnosis)
};

/// The report page (Markdown, with the plots) of a reproduction written under `dir`.
std::string report_markdown(const Reproduction& r);

}  // namespace ars::sim
