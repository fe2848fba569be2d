// `ars campaign`: a campaign file, or a scenario over seeds 1..N, into a folder.
#pragma once

#include "sim/campaign/campaign.hpp"

#include <CLI/CLI.hpp>

#include <string>
#include <vector>

namespace ars::campaign {

struct CampaignArgs {
  std::string file, out_dir;
  int seeds = 0, jobs = 0;  ///< 0: the campaign file's seeds (or 20) / one thread per core
  bool quiet = false, resume = false;
  std::vector<std::string> library_dirs;  ///< --library-dir: the folders model_library may name
};

/// Adds the subcommand `campaign` to `app` (io/cli.hpp parses it).
CLI::App* add_campaign(CLI::App& app, CampaignArgs& args);

/// Runs the campaign; collective under MPI. Returns the exit status: 0 when every run is in
/// and the outputs are written, 2 for bad input (one line on stderr, before any run and
/// before any output folder), 5 when runs are missing (named on stderr).
int campaign_command(const CampaignArgs& args);

/// The report of a finished campaign on stdout (rank 0).
void print_result(const Campaign& campaign, const Result& result, const std::string& dir);

}  // namespace ars::campaign
