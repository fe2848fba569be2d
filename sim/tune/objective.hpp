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
#include "sim/tune/specs.hpp"
#include "sim/tune/gain_set.hpp"
#include "sim/tune/visual_cost.hpp"

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace ars::tune {

/// A run against the physical limits (sim/metrics.hpp, LimitsMetrics; measured whether or not
/// the plant applies them).
struct RunLimits {
  int joints_beyond_position = 0;  ///< joints that left [lower, upper]
  int joints_beyond_velocity = 0;  ///< joints faster than their velocity limit
  int joints_at_effort = 0;        ///< joints whose commanded torque reached the effort limit
  double rotors_saturated_s = 0;   ///< s: time any rotor's demand is outside [0, max_thrust]
  double peak_rate_ratio = 0;      ///< max over joints of max |q_dot| / velocity limit
};

/// The tracking cost of one run.
struct RunCost {
  double cost = 0;  ///< J_run (NaN when the run diverged)
  bool diverged = false;
  std::string message;                ///< the divergence message
  std::vector<std::string> channels;  ///< names of the channels with an amplitude
  std::vector<double> channel_costs;  ///< mean ((y - y*) / A)^2 per channel, t >= t0
  double end_time = 0;                ///< s
  double wall = 0;                    ///< s, the simulation's wall time
  /// The control effort, 1/s^2: mean over the rows t >= t0 of (du/dt / U)^2 plus the mean over
  /// joints of (d tau_j/dt / tau_max_j)^2 (U the run's mean thrust, tau_max_j the joint's effort
  /// limit, 1 N m where the description gives none; rates as differences of the logged rows).
  double effort = 0;
  RunLimits limits;               ///< the run against the physical limits
  std::vector<SpecSample> specs;  ///< per time-domain specification (sim/tune/specs.hpp)
  /// A visual-servo run's cost (sim/tune/visual_cost.hpp; present = false without a servo). For
  /// such a run `cost` is visual.cost: the servo tracks no reference channel.
  VisualRunCost visual;
};

/// J_run of a finished run from its log, with the transient `t0` (s) left out.
RunCost tracking_cost(const sim::Simulation& sim, double t0);

/// The run's limits block (sim/metrics.hpp) as RunLimits.
RunLimits run_limits(const sim::Simulation& sim);

/// Simulates `scenario` and measures it (the cost, the limits and the specifications' samples);
/// t0 < 0 takes the scenario's metrics.transient. A visual-servo scenario's cost is its visual
/// cost (`visual`).
RunCost simulate_cost(const sim::Scenario& scenario, double t0 = -1,
                      const VisualCostOptions& visual = {}, const std::vector<Spec>& specs = {});

/// Simulates every scenario on `threads` threads per rank over every MPI rank (the campaign
/// engine, sim/campaign/engine.hpp); every rank gets all results, in input order, identical
/// for any number of ranks and threads. An exception of any run (a bad scenario) is rethrown
/// (on every rank) after every run has stopped.
std::vector<RunCost> simulate_costs(const std::vector<sim::Scenario>& scenarios, double t0,
                                    int threads, const VisualCostOptions& visual = {},
                                    const std::vector<Spec>& specs = {});

/// The cost of each of several gain candidates, evaluated together so that a whole
/// finite-difference stencil runs in parallel. A NaN entry means the candidate failed (a run
/// diverged); the optimiser treats it as an evaluation error.
using BatchCost = std::function<std::vector<double>(const std::vector<GainSet>&)>;

/// How a job's objective combines its runs (the job's `cost:`).
struct CostOptions {
  enum class Aggregate { mean, worst, cvar };
  Aggregate aggregate = Aggregate::mean;  ///< over one scenario's runs (its draws)
  double cvar_tail = 0.25;                ///< CVaR: the tail fraction beta in (0, 1]
  std::vector<double> weights;            ///< per scenario (empty: equal); normalised to sum 1
  /// Each scenario's aggregate divided by its value at the start gains (so that a scenario
  /// whose cost is large in absolute terms does not swamp the others).
  bool normalise = false;
  double effort = 0;  ///< s^2: weight of RunCost::effort, added to each run's J
  /// Time-domain specifications (the job's `specs:`): constraints KS <= 1 over every training
  /// run (sim/tune/specs.hpp).
  std::vector<Spec> specs;
  VisualCostOptions visual;  ///< the cost of the visual-servo scenarios' runs
  /// "mean", "worst", "cvar".
  static const char* name(Aggregate a);
};

/// The conditional value at risk of `costs` at tail fraction beta in (0, 1]: the mean of the
/// worst beta share of the samples, the boundary sample counted in part. With the costs sorted
/// down, c_1 >= c_2 >= ..., and k = beta N:
///   CVaR = (c_1 + ... + c_floor(k) + (k - floor(k)) c_(floor(k)+1)) / k,
/// which is min over t of t + sum max(0, c_i - t) / (beta N) (Rockafellar and Uryasev). beta = 1
/// gives the mean, beta <= 1/N the largest.
double cvar(std::vector<double> costs, double beta);
/// mean, max or CVaR of `costs` (NaN when one is NaN).
double aggregate(const std::vector<double>& costs, const CostOptions& options);

/// The tracking cost over a fixed set of runs, as a BatchCost: per scenario the aggregate
/// (mean, worst or CVaR) of J_run (+ effort x E_run) over its runs (its model-error and noise
/// draws: each run's seed is fixed, so every candidate sees the same draws, common random
/// numbers), then the weighted mean over the scenarios, each optionally normalised by its value
/// at the start gains.
class TrackingObjective {
 public:
  /// `runs`: the training runs (gains are replaced per candidate); t0 < 0: each run's own
  /// metrics.transient; `threads` >= 1. `groups`: the scenario index of each run (empty: one
  /// group); `options`: the aggregation (default: the mean over every run).
  TrackingObjective(std::vector<sim::Scenario> runs, double t0, int threads,
                    std::vector<int> groups = {}, CostOptions options = {});

  /// The objective for each candidate (NaN when any run diverged).
  std::vector<double> operator()(const std::vector<GainSet>& candidates) const;
  /// For each candidate: the objective, then each specification's KS envelope over every run
  /// (NaN when any run diverged).
  std::vector<std::vector<double>> evaluate(const std::vector<GainSet>& candidates) const;
  /// Specification k's samples over the runs of one candidate, one per run (NaN for a run
  /// without it); the envelope and the maximum below reduce them.
  std::vector<SpecSample> spec_samples(const std::vector<RunCost>& runs, size_t k) const;
  /// Each specification's envelope and hard maximum over the runs of one candidate.
  std::vector<double> spec_envelopes(const std::vector<RunCost>& runs) const;
  std::vector<double> spec_maxima(const std::vector<RunCost>& runs) const;
  const CostOptions& options() const { return options_; }
  /// The objective from every run's cost of one candidate (in the order of the runs).
  double combine(const std::vector<RunCost>& runs) const;
  /// Sets each scenario's normalisation (options.normalise) from the runs at `start`; returns
  /// the per-scenario aggregates there.
  std::vector<double> normalise_at(const GainSet& start);
  int group_count() const { return groups_count_; }
  /// Every run's cost with `gains`.
  std::vector<RunCost> runs(const GainSet& gains) const;
  /// Number of simulations made so far.
  long simulations() const { return *simulations_; }
  const std::vector<sim::Scenario>& scenarios() const { return runs_; }

 private:
  std::vector<sim::Scenario> runs_;
  double t0_;
  int threads_;
  std::vector<int> groups_;
  int groups_count_ = 1;
  CostOptions options_;
  std::vector<double> scales_;  ///< per scenario (1 unless normalised)
  std::shared_ptr<long> simulations_ = std::make_shared<long>(0);
};

}  // namespace ars::tune
