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
  /// s: a run whose rotors' demand is outside [0, max_thrust] for longer than this fails
  /// (default 0: any saturation is a failure).
  double max_rotor_saturation = 0;
  bool enabled() const { return !seeds.empty(); }
};

/// Why a run fails the validation (a run may have several causes).
struct FailureCauses {
  bool diverged = false;          ///< the simulator's divergence limits
  bool joint_position = false;    ///< a joint beyond its position limits (a stop)
  bool joint_velocity = false;    ///< a joint faster than its velocity limit
  bool joint_effort = false;      ///< a commanded joint torque at or beyond its effort limit
  bool rotor_saturation = false;  ///< rotors saturated longer than max_rotor_saturation
  /// A visual-servo run that does not meet the criterion fig5.positioned (sim/criteria.hpp)
  bool not_positioned = false;
  bool any() const {
    return diverged || joint_position || joint_velocity || joint_effort || rotor_saturation ||
           not_positioned;
  }
  /// "diverged, joint velocity", ... ("" when none).
  std::string text() const;
};

/// The failure causes of a run.
FailureCauses failure_causes(const RunCost& run, double max_rotor_saturation);

/// The statistics of one gain set under one condition.
struct ValidationStats {
  int runs = 0;
  int failures = 0;  ///< runs that diverged or broke a physical limit (failure_causes)
  /// Runs per cause (a run with several causes counts in each).
  int diverged = 0, joint_position = 0, joint_velocity = 0, joint_effort = 0, rotor_saturation = 0,
      not_positioned = 0;
  std::vector<double> costs;  ///< J of the runs that did not diverge, sorted
  std::vector<std::uint64_t> failed_seeds;
  std::vector<std::uint64_t> ranked_seeds;  ///< every seed by J, lowest first (failed runs last)
  std::vector<std::string> failed_causes;   ///< per failed seed, FailureCauses::text()
  double median = 0, p90 = 0, worst = 0;    ///< over `costs` (NaN when empty)
};

struct ValidationRow {
  std::string condition;
  ValidationStats start, tuned;
  std::vector<RunCost> start_runs, tuned_runs;  ///< every run, in the order of `seeds`
  std::vector<std::uint64_t> seeds;
};

/// The time response of one validation run (decimated to 100 Hz): the v_z error and the
/// instantaneous tracking error e(t) = sqrt(mean_c ((y_c - y_c*) / A_c)^2), whose mean square
/// after the transient is J.
struct TimeResponse {
  std::string label;  ///< "best", "median", "worst"
  bool tuned = false;
  std::uint64_t seed = 0;
  double cost = 0;
  std::vector<double> t, vz_error, tracking;
};

struct ValidationResult {
  std::vector<ValidationRow> rows;
  /// The nominal condition's best, median and worst run (by J, a failed run counting as worst)
  /// of the start and of the tuned gains.
  std::vector<TimeResponse> responses;
  double wall = 0;  ///< s
  long simulations = 0;
};

/// Statistics of a set of run costs.
ValidationStats validation_stats(const std::vector<RunCost>& runs,
                                 const std::vector<std::uint64_t>& seeds,
                                 double max_rotor_saturation = 0);

/// Simulates `scenario` and keeps its time response (TimeResponse), J with transient t0.
TimeResponse time_response(const sim::Scenario& scenario, double t0, const std::string& label,
                           bool tuned);

/// Runs every (condition, scenario, seed) at the start and the tuned gains at full duration on
/// `threads` threads (and every MPI rank); one progress line per condition to `progress`.
ValidationResult validate(const std::vector<sim::Scenario>& scenarios,
                          const ValidationOptions& options, const GainSet& start,
                          const GainSet& tuned, double t0, int threads, std::FILE* progress,
                          const VisualCostOptions& visual = {});

}  // namespace ars::tune
