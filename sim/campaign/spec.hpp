// A campaign: one scenario over a list of seeds and, optionally, a sweep over the scenario's
// own keys (a grid, or N random draws), with a pass/fail criterion on the runs' metrics. Read
// from a strict YAML campaign file (docs/campaigns.md has the format), or made in code for
// `ars campaign SCENARIO --seeds N`. Every run is fixed by its sweep point and its seed, so a
// campaign is the same list of runs wherever and however often it is run.
#pragma once

#include "io/error.hpp"
#include "sim/scenario.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace ars::campaign {

/// The one error type of campaign files; its message is one line in the one format of
/// io/error.hpp: file:line: key: expected ..., found ...
class CampaignError : public io::InputError {
 public:
  using io::InputError::InputError;
};

/// One condition of the criterion: metric < bound (below) or metric > bound (above).
struct Condition {
  std::string metric;
  bool below = true;
  double bound = 0;
  /// True when `value` satisfies it (false for NaN).
  bool holds(double value) const { return below ? value < bound : value > bound; }
  std::string text() const;
};

/// A run passes when it did not diverge and every condition holds.
struct Criterion {
  std::vector<Condition> conditions;
  std::string text() const;
};

/// A campaign, expanded: its sweep points (each a complete scenario) times its seeds.
struct Campaign {
  std::string file;  ///< the campaign file ("" when made in code)
  std::string name;
  std::string scenario_file;
  std::vector<std::uint64_t> seeds;
  std::string sweep_mode = "none";  ///< none, grid or random
  std::vector<std::string> axes;    ///< the swept keys
  /// Per sweep point, the value of each axis as the scenario read it (YAML flow text).
  std::vector<std::vector<std::string>> point_values;
  std::vector<sim::Scenario> points;  ///< the scenario of each sweep point (seed unset)
  Criterion criterion;
  std::vector<std::string> metrics;  ///< the names of every run's metrics, in order
  bool plots = true;
  std::uint64_t fingerprint = 0;  ///< of everything that fixes the runs (for --resume)

  std::size_t runs() const { return points.size() * seeds.size(); }
  /// Run i: sweep point i / seeds.size(), seed seeds[i % seeds.size()].
  std::size_t point_of(std::size_t run) const { return run / seeds.size(); }
  std::uint64_t seed_of(std::size_t run) const { return seeds[run % seeds.size()]; }
  sim::Scenario scenario_of(std::size_t run) const;
};

/// Reads a campaign file: its scenario, seeds, sweep and criterion, every sweep point's
/// scenario checked by the scenario's own reader. Throws CampaignError (one line).
Campaign load_campaign(const std::string& path);
/// The same from text; `file` names it in messages and anchors its relative paths.
Campaign parse_campaign(const std::string& text, const std::string& file);
/// Whether a YAML file is a campaign file (a top-level `scenario:` key) rather than a scenario.
bool is_campaign_file(const std::string& path);

/// `scenario` over seeds 1..seeds, no sweep; the criterion: for a visual-servo scenario the
/// RMS 3D error over the final window below its tolerance, else the worst channel's RMS
/// error below metrics.tolerance of its amplitude. Throws CampaignError when seeds < 1.
Campaign seeds_campaign(const sim::Scenario& scenario, int seeds);

}  // namespace ars::campaign
