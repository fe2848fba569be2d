// The tuning objective: the integrated squared tracking error of the translational velocity,
// the yaw rate and the joint rates, each channel normalised by its reference amplitude, from
// closed-loop simulations (ars::sim::Simulation's log and channels), run in parallel.
//
//   J_run = (1 / N_c) sum_c  (1 / (T - t0)) int_t0^T ((y_c - y_c*) / A_c)^2 dt
//
// over the channels c with an amplitude A_c > 0 (y_c the true value, y_c* the reference, as
// logged at the control rate; the integral is the mean over the logged rows with t >= t0), i.e.
// the mean over channels of the squared RMS error as a fraction of the amplitude (the
// rms_fraction of summary.json, squared). A job's objective is the mean of J_run over its
// training runs (scenario x seed). Each run's seed is fixed, so the objective is a deterministic,
// smooth function of the gains (no noise between evaluations), which finite differences need.
#pragma once

#include "runtime/gains.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ars::tune {

/// The tracking cost of one run.
struct RunCost {
  double cost = 0;  ///< J_run (NaN when the run diverged)
  bool diverged = false;
  std::string message;                ///< the divergence message
  std::vector<std::string> channels;  ///< names of the channels with an amplitude
  std::vector<double> channel_costs;  ///< mean ((y - y*) / A)^2 per channel, t >= t0
  double end_time = 0;                ///< s
  double wall = 0;                    ///< s, the simulation's wall time
};

/// J_run of a finished run from its log, with the transient `t0` (s) left out.
RunCost tracking_cost(const sim::Simulation& sim, double t0);

/// Simulates `scenario` and measures it; t0 < 0 takes the scenario's metrics.transient.
RunCost simulate_cost(const sim::Scenario& scenario, double t0 = -1);

/// Simulates every scenario on `threads` threads per rank over every MPI rank (the campaign
/// engine, sim/campaign/engine.hpp); every rank gets all results, in input order, identical
/// for any number of ranks and threads. An exception of any run (a bad scenario) is rethrown
/// (on every rank) after every run has stopped.
std::vector<RunCost> simulate_costs(const std::vector<sim::Scenario>& scenarios, double t0,
                                    int threads);

/// The cost of each of several gain candidates, evaluated together so that a whole
/// finite-difference stencil runs in parallel. A NaN entry means the candidate failed (a run
/// diverged); the optimiser treats it as an evaluation error.
using BatchCost = std::function<std::vector<double>(const std::vector<runtime::Gains>&)>;

/// The mean tracking cost over a fixed set of runs, as a BatchCost.
class TrackingObjective {
 public:
  /// `runs`: the training runs (gains are replaced per candidate); t0 < 0: each run's own
  /// metrics.transient; `threads` >= 1.
  TrackingObjective(std::vector<sim::Scenario> runs, double t0, int threads);

  /// Mean J_run over the runs for each candidate (NaN when any run diverged).
  std::vector<double> operator()(const std::vector<runtime::Gains>& candidates) const;
  /// Every run's cost with `gains`.
  std::vector<RunCost> runs(const runtime::Gains& gains) const;
  /// Number of simulations made so far.
  long simulations() const { return *simulations_; }
  const std::vector<sim::Scenario>& scenarios() const { return runs_; }

 private:
  std::vector<sim::Scenario> runs_;
  double t0_;
  int threads_;
  std::shared_ptr<long> simulations_ = std::make_shared<long>(0);
};

}  // namespace ars::tune
