// `ars campaign`: a campaign file, or a scenario over seeds 1..N, into a folder.
#pragma once

#include "sim/campaign/campaign.hpp"

#include <string>

namespace ars::campaign {

/// The command line after `ars`: argv[0] is "campaign". Returns the exit status.
int campaign_command(int argc, char** argv);

/// The one-paragraph report of a finished campaign on stdout (rank 0).
void print_result(const Campaign& campaign, const Result& result, const std::string& dir);

}  // namespace ars::campaign
