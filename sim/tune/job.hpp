// A gain-tuning job: which gains vary within which bounds, the scenarios and seeds the tuning
// trains on, the held-out seeds it is judged on, the stability margin and the optimiser's
// options, read from a strict YAML file (every key known, every value typed; errors are one line,
// "file:line: key: expected ..., found ...").
#pragma once

#include "io/error.hpp"
#include "runtime/gains.hpp"
#include "sim/scenario.hpp"
#include "sim/tune/gain_set.hpp"
#include "sim/tune/objective.hpp"
#include "sim/tune/validation.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ars::tune {

/// The one error type of job files; its message is a single line.
class JobError : public io::InputError {
 public:
  using io::InputError::InputError;
};

/// One gain the optimiser varies: an outer gain, one entry of an inner diagonal, or one of the
/// visual servo's options (servo_parameters(), sim/tune/gain_set.hpp).
struct GainVariable {
  enum class Kind { k1, alpha1, k2, alpha2, K_r, alpha_r, servo };
  Kind kind = Kind::k1;
  /// entry of K_r / alpha_r (0-based), or of servo_parameters(); unused for outer gains
  int index = 0;
  /// A scale of K_r / alpha_r entries index..last together ("K_r[3:7]"): the variable is a
  /// factor s, each entry j = s ref[j - index] with ref the starting values (the warm start's,
  /// else the scenario's; set by the job reader). -1: a single entry.
  int last = -1;
  std::vector<double> ref;
  double lower = 0;  ///< > 0 (the optimiser works on log(gain))
  double upper = 0;  ///< >= lower

  /// "k1", "K_r[3]", "lambda_max", ...
  std::string name() const;
  /// The gain's value in `g`.
  double get(const GainSet& g) const;
  /// Sets the gain's value in `g`.
  void set(GainSet& g, double value) const;
  /// Whether it is a scale of several entries (last >= 0).
  bool group() const { return last >= 0; }
  /// Whether it sets K_r or alpha_r entry j.
  bool covers(Kind k, int j) const {
    return kind == k && (group() ? j >= index && j <= last : j == index);
  }
  /// Parses "k1", "alpha1", "k2", "alpha2", "K_r[i]", "alpha_r[i]", the scales "K_r[i:j]",
  /// "alpha_r[i:j]" (i < j) and the names of servo_parameters(); nullopt when malformed.
  static std::optional<GainVariable> parse(const std::string& name);
};

/// Ipopt's options that a job may set (the rest are fixed by the tuner: limited-memory Hessian,
/// finite-difference gradients, and the tolerances below).
struct IpoptOptions {
  int max_iter = 40;
  double tol = 1e-4;             ///< Ipopt's tol (scaled NLP error)
  double acceptable_tol = 1e-3;  ///< Ipopt's acceptable_tol
  int acceptable_iter = 3;       ///< Ipopt's acceptable_iter
  /// Ipopt's acceptable_obj_change_tol: with acceptable_iter iterations changing the objective
  /// by less than this fraction, the solve ends as Solved_To_Acceptable_Level (the plateau a
  /// finite-difference gradient reaches). Default 1e20: off, as in Ipopt.
  double acceptable_obj_change_tol = 1e20;
  int print_level = 5;  ///< Ipopt's iteration log (0 silences it)
  int limited_memory_max_history = 6;
  double max_wall_time = 480;  ///< s; past it no point is evaluated (tnlp.cpp)
  /// The tuner's own plateau stop (0: off): Ipopt is stopped between iterations when the best
  /// cost that holds (38) with the margin improved by less than plateau_tol (relative) over the
  /// last plateau_iter iterations.
  int plateau_iter = 0;
  double plateau_tol = 1e-3;
  /// Ipopt's mu_init (the barrier parameter's start) and bound_push = bound_frac (how far the
  /// start is pushed inside its bounds): small values keep a warm start (`initial:`) where it is.
  double mu_init = 0.1;
  double bound_push = 1e-2;
};

/// How the objective's gradient is approximated.
struct GradientOptions {
  bool central = true;  ///< central differences (2 runs per variable) or forward (1)
  double step = 1e-3;   ///< step in log(gain), i.e. a relative change of the gain
  int threads = 2;      ///< simulations run in parallel (std::thread)
  /// After the solve: the gradient at the result by forward and by central differences (the
  /// finer reference), side by side in the report (2n + 1 more evaluations of J).
  bool check = false;
};

/// Everything a tuning run needs.
struct Job {
  std::string file;  ///< where it was read from
  std::string name, description;
  std::vector<sim::Scenario> scenarios;     ///< the training and evaluation scenarios
  std::vector<std::string> scenario_files;  ///< their paths as resolved
  std::vector<std::uint64_t> training_seeds;
  std::vector<std::uint64_t> held_out_seeds;
  double training_duration = 0;  ///< s; 0 = the scenarios' own duration
  double cost_transient = -1;    ///< s; < 0 = each scenario's metrics.transient
  CostOptions cost;              ///< aggregation over draws, scenario weights, effort term
  std::vector<GainVariable> variables;
  GainSet start;  ///< the baseline and default starting point (the first scenario's gains, servo's)
  /// Ipopt's starting point when the job gives `initial:` (a gains file, e.g. an earlier run's
  /// gains.yaml): the baseline's gains with the varied ones from that file. The baseline
  /// (report, held-out and validation comparisons) stays `start`.
  std::optional<GainSet> initial;
  std::string initial_file;

  // Stability bound (38).
  double margin = 0.1;  ///< each form must hold as value <= 1 - margin
  int workspace_samples = 4096;
  std::uint64_t workspace_seed = 1;
  std::vector<Eigen::Vector3d> attitudes{Eigen::Vector3d::Zero()};
  std::vector<double> payload_masses;  ///< empty: 0 and each scenario's grasped total

  // The inner loop's discrete-time stability (sim/tune/inner_stability.hpp), a constraint when
  // a K_r or alpha_r entry varies.
  bool inner_enabled = true;
  double inner_margin = 0.1;  ///< gain margin mu: rho is evaluated with (1 + mu) M
  int inner_cases = 4;        ///< worst cases kept per probe gain set
  /// Cutting-plane rounds: at most this many solves; after each, the worst cases are searched
  /// again at its result, and when one breaks rho <= 1 they join the constraint and Ipopt starts
  /// again from that result.
  int inner_rounds = 3;
  /// Extra probe gain sets for the search, drawn log-uniformly within the varied gains' bounds
  /// (seed `stability.seed`): the worst cases of gains the optimiser may reach, found before it
  /// gets there.
  int inner_probes = 0;
  /// s of ipopt.max_wall_time kept for the rounds after the first (the first solve gets the
  /// rest; each later round what is left).
  double inner_reserve = 0;

  /// The Monte Carlo check after tuning (none when the job has no `validation:`).
  ValidationOptions validation;

  IpoptOptions ipopt;
  GradientOptions gradient;
};

/// Reads a job file; scenario paths are relative to the job file's folder.
/// Throws JobError (one line: file:line: key: expected ..., found ...); a scenario's own errors
/// come through as that scenario file's ScenarioError message.
Job load_job(const std::string& path);
/// Parses job text; `file` names it in messages and anchors relative paths.
Job parse_job(const std::string& text, const std::string& file);

}  // namespace ars::tune
