// A whole tuning job: the workspace bound (38) from the model, the Ipopt solve on the training
// runs, and the evaluation of the paper's and the tuned gains on the held-out seeds at the
// scenarios' full duration.
#pragma once

#include "sim/tune/job.hpp"
#include "sim/tune/objective.hpp"
#include "sim/tune/stability_bound.hpp"
#include "sim/tune/tnlp.hpp"

#include <cstdio>
#include <string>
#include <vector>

namespace ars::tune {

/// One held-out run with the starting (paper) gains and with the tuned gains.
struct HeldOutRun {
  std::string scenario;  ///< the scenario's name
  std::uint64_t seed = 0;
  RunCost start, tuned;
};

/// Everything a job produced.
struct JobResult {
  Job job;
  WorkspaceBound workspace;
  StabilityConstraints constraints;
  InnerStability inner;  ///< the inner loop's worst cases (none when no inner gain varies)
  TuningResult tuning;
  std::vector<RunCost> training_start, training_tuned;  ///< per training run
  std::vector<HeldOutRun> held_out;
  double held_out_start = 0, held_out_tuned = 0;  ///< mean J over the held-out runs
  double reduction = 0;                           ///< 1 - tuned / start on the held-out runs
  int held_out_diverged_start = 0, held_out_diverged_tuned = 0;  ///< runs that diverged
  bool bound_holds = false;  ///< every form of (38) with the margin, at the tuned gains
  /// The inner loop's rho <= 1 for every case at the tuned gains, and for the cases the last
  /// search at the tuned gains found.
  bool inner_holds = true;
  double wall = 0;         ///< s, the whole job (bound, tuning, held-out evaluation)
  double tuning_wall = 0;  ///< s, the Ipopt solve alone
  double held_out_wall = 0;
  ValidationResult validation;  ///< the Monte Carlo check (empty without `validation:`)
  /// The inner loop's cutting-plane rounds, one line each (what the search at the round's
  /// result found; empty when the inner loop is not a constraint).
  std::vector<std::string> inner_rounds;
  /// Per scenario, the aggregate cost at the start gains each is divided by (cost.normalise).
  std::vector<double> scenario_scales;
  /// The largest rho the last search at the result found (0 without the inner constraint).
  double inner_search_worst = 0;
  /// The specifications over the training runs at the start and the tuned gains: the KS
  /// envelope (the constraint's value) and the hard maximum of the samples (both <= 1 to hold).
  std::vector<double> spec_start, spec_tuned, spec_max_start, spec_max_tuned;
  /// Non-empty when no point met every specification: one line naming it (exit 4).
  std::string spec_unmet;
  /// gradient.check: dJ/dlog(gain) at the result in Ipopt's scaling (J / J at the solve's
  /// start), by forward and by central differences with the job's step (empty without it).
  std::vector<double> gradient_forward, gradient_central;
  double gradient_check_wall = 0;  ///< s
};

/// The worst case of (38) for a job: the model's default parameters, its joint limits from its
/// kernel table, the job's attitudes and payload masses (default 0 and each scenario's total
/// grasped mass), the scenarios' initial configurations included.
WorkspaceBound job_workspace(const Job& job);

/// The inner loop's worst cases for a job (when it varies a K_r or alpha_r entry and
/// inner_stability is enabled; otherwise none): the workspace of (38) without its refinement,
/// the largest model-error fraction and control period of the scenarios, probes at the start
/// gains, at the varied inner gains' upper bounds, and at K_r's lower with alpha_r's upper bounds.
/// With `probes` given, those gain sets are the probes instead (the cutting-plane rounds: the
/// worst cases at a solve's result).
InnerStability job_inner_stability(
    const Job& job, const std::vector<std::pair<std::string, runtime::InnerGains>>& probes = {});

/// The training runs: each scenario at each training seed, with the training duration.
std::vector<sim::Scenario> training_runs(const Job& job);
/// The held-out runs: each scenario at each held-out seed, at its full duration.
std::vector<sim::Scenario> held_out_runs(const Job& job);

/// Runs the job. Ipopt's log goes to stdout, progress lines to `progress` (may be null).
/// Throws InfeasibleError when the bounds contradict (38), JobError/ScenarioError on bad input.
JobResult run_job(const Job& job, std::FILE* progress);

}  // namespace ars::tune
