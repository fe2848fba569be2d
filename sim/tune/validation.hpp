// The Monte Carlo check after tuning: the start and the tuned gains on fresh seeds (never used in
// training or held out) at the scenarios' nominal conditions and at stated variations (payload,
// model-error fraction, sensor noise), on the campaign engine (simulate_costs): failures and the
// cost distribution side by side (docs/tuning.md, "Validation").
#pragma once

#include "runtime/gains.hpp"
#include "sim/scenario.hpp"
#include "sim/sensors.hpp"
#include "sim/tune/objective.hpp"

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

namespace ars::tune {

/// One condition of the check: the scenario as it is, or with some of its settings replaced.
struct ValidationCondition {
  std::string name;
  std::optional<double> payload_mass;  ///< kg: the grasped total (each event's mass scaled to it)
  std::optional<double> model_error;   ///< the model-error fraction
  std::optional<sim::SensorNoise> noise;

  /// The scenario with this condition's replacements.
  sim::Scenario apply(const sim::Scenario& s) const;
};

/// The job's `validation:`.
struct ValidationOptions {
  std::vector<std::uint64_t> seeds;             ///< fresh seeds (>= 1 when enabled)
  std::vector<ValidationCondition> conditions;  ///< "nominal" first
  bool enabled() const { return !seeds.empty(); }
};

/// The statistics of one gain set under one condition.
struct ValidationStats {
  int runs = 0, failures = 0;  ///< failures: runs that diverged
  std::vector<double> costs;   ///< J of the runs that did not fail, sorted
  std::vector<std::uint64_t> failed_seeds;
  double median = 0, p90 = 0, worst = 0;  ///< over `costs` (NaN when empty)
};

struct ValidationRow {
  std::string condition;
  ValidationStats start, tuned;
};

struct ValidationResult {
  std::vector<ValidationRow> rows;
  double wall = 0;  ///< s
  long simulations = 0;
};

/// Statistics of a set of run costs.
ValidationStats validation_stats(const std::vector<RunCost>& runs,
                                 const std::vector<std::uint64_t>& seeds);

/// Runs every (condition, scenario, seed) at the start and the tuned gains at full duration on
/// `threads` threads (and every MPI rank); one progress line per condition to `progress`.
ValidationResult validate(const std::vector<sim::Scenario>& scenarios,
                          const ValidationOptions& options, const runtime::Gains& start,
                          const runtime::Gains& tuned, double t0, int threads, std::FILE* progress);

}  // namespace ars::tune
