// Running a campaign into a folder: every run over the threads and MPI ranks (engine.hpp),
// each finished run appended to DIR/journal.tsv (flushed and fsync'ed) so that an interrupted
// campaign resumes where it stopped, and, once every run is in, DIR/runs.csv, DIR/summary.json
// and the plots, written by rank 0 in run order and identical for any number of ranks and
// threads and across resumes.
#pragma once

#include "sim/campaign/run.hpp"
#include "sim/campaign/spec.hpp"

#include <functional>
#include <string>
#include <vector>

namespace ars::campaign {

struct Options {
  std::string out;      ///< the output folder
  int threads = 0;      ///< per rank; 0: one per core
  bool resume = false;  ///< keep the runs of DIR/journal.tsv, run only the missing ones
  /// Called on rank 0 as runs finish: (runs done, runs in the campaign).
  std::function<void(std::size_t, std::size_t)> progress;
  /// With `resume`, called on rank 0 before any run with the runs the journal does not have.
  std::function<void(const std::vector<std::size_t>&)> missing;
};

/// What a campaign produced (on rank 0; the other ranks get an empty result).
struct Result {
  std::string name;
  std::vector<std::string> metrics;  ///< the names of RunRecord::values
  std::vector<RunRecord> runs;       ///< in run order (all of them when complete)
  std::size_t passed = 0;
  double share = 0;       ///< passed / runs
  bool complete = false;  ///< every run is in; false: `missing` names the others
  std::vector<std::size_t> missing;
  std::size_t resumed = 0;  ///< runs taken from the journal
  int threads = 1, ranks = 1;
  double wall_seconds = 0;  ///< the whole of run(), on rank 0
  /// Where rank 0's time went (stdout only, never in the outputs): the simulations of its own
  /// threads (summed over them), opening the journal, appending to it, the final outputs.
  double simulation_seconds = 0, setup_seconds = 0, journal_seconds = 0, output_seconds = 0;
  std::size_t local_runs = 0;  ///< runs made by rank 0's threads
  std::string plot_message;
  /// A run's metric by name (NaN when unknown).
  double value(std::size_t run, const std::string& metric) const;
};

/// Runs `campaign` into options.out. Collective under MPI (every rank calls it). Throws
/// CampaignError for a journal that belongs to another campaign or is unreadable.
Result run(const Campaign& campaign, const Options& options);

/// The outputs' texts, from the complete result (exposed for tests).
std::string runs_csv(const Campaign& campaign, const Result& result);
std::string summary_json(const Campaign& campaign, const Result& result);

/// The 95% Wilson score interval of k successes in n trials.
std::pair<double, double> wilson_interval(std::size_t k, std::size_t n);
/// The q-quantile (0..1) of sorted finite values, linear between order statistics
/// (Hyndman and Fan's type 7, as numpy's default); NaN when empty.
double quantile(const std::vector<double>& sorted, double q);

}  // namespace ars::campaign
