// One run of a campaign: the simulation, its metrics as one flat named list (the columns of
// runs.csv), its pass/fail under the campaign's criterion, and its record: the text a run
// leaves in the journal and sends between MPI ranks, from which every output is written.
// Numbers travel with 17 significant digits, so a record read back is the run bit for bit.
#pragma once

#include "sim/campaign/spec.hpp"
#include "sim/metrics.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace ars::campaign {

/// A finished run.
struct RunRecord {
  std::uint64_t seed = 0;
  bool diverged = false;
  bool passed = false;
  std::string message;         ///< why it diverged ("" otherwise)
  std::vector<double> values;  ///< Campaign::metrics, in order
};

/// The flat metrics of a run: names and values in one list, from its summary and outcome.
/// Visual-servo runs: the servo's positioning, ranges and smoothness; velocity runs: RMS error
/// per channel (absolute and as a fraction of the amplitude), the worst fraction, and per
/// payload event the thrust change and each channel's worst error, recovery time and offset.
std::vector<std::pair<std::string, double>> run_metrics(const sim::Summary& summary,
                                                        const sim::Outcome& outcome);

/// The metric names of a scenario's runs (from a one-step probe run; no outputs).
std::vector<std::string> metric_names(const sim::Scenario& scenario);

/// Simulates run `run` of `campaign` and judges it.
RunRecord run_one(const Campaign& campaign, std::size_t run);

/// The record's text (one line, no newline) and back; parse throws CampaignError.
std::string to_text(const RunRecord& r);
RunRecord from_text(const std::string& text, std::size_t metrics);

}  // namespace ars::campaign
