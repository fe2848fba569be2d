// The gain-tuning nonlinear program and its Ipopt solve:
//
//   minimise    J(gains)                         (sim/tune/objective.hpp, or any BatchCost)
//   over        x_i = log(gain_i),  log(lower_i) <= x_i <= log(upper_i)
//   subject to  the forms of (38) that depend on a varied gain, each <= 1 - margin
//               (sim/tune/stability_bound.hpp)
//
// Ipopt (C++ TNLP interface) with the limited-memory (L-BFGS) Hessian approximation; the
// objective's gradient by finite differences in log(gain) (central or forward), every stencil
// point of one gradient evaluated in one batch so that the simulations run in parallel; the
// constraints' Jacobian analytic. A stencil point whose run diverges falls back to the one-sided
// difference on the other side; a trial point whose run diverges is an evaluation error (Ipopt
// then shortens its step). Working in log(gain) makes every variable's scale a relative change,
// so gains of 3 and of 12500 are treated alike.
#pragma once

#include "sim/tune/inner_stability.hpp"
#include "sim/tune/job.hpp"
#include "sim/tune/objective.hpp"
#include "sim/tune/stability_bound.hpp"

#include <array>
#include <cmath>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace ars::tune {

/// Thrown when the variable bounds contradict the stability bound (38); the message names the
/// form that cannot be met and by how much.
class InfeasibleError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The problem Ipopt solves.
struct TuningProblem {
  std::vector<GainVariable> variables;  ///< what varies, with bounds
  GainSet start;                     ///< fixed gains, and the starting values (clipped to bounds)
  StabilityConstraints constraints;  ///< (38) with its margin
  /// The inner loop's sampled stability, rho <= 1 per case (a constraint when a K_r or alpha_r
  /// entry varies and it has cases).
  InnerStability inner;
  BatchCost cost;  ///< J for a batch of candidates (NaN: failed)
  /// When set, replaces `cost`: per candidate J followed by one value per time-domain
  /// specification (`spec_names`), each a constraint value <= 1 whose derivative comes from the
  /// same finite-difference stencil as J's (sim/tune/specs.hpp).
  std::function<std::vector<std::vector<double>>(const std::vector<GainSet>&)> evaluate;
  std::vector<std::string> spec_names;
  GradientOptions gradient;
  IpoptOptions ipopt;
  /// Seconds since the solve started, against which ipopt.max_wall_time is checked; empty: the
  /// steady clock (a test injects one).
  std::function<double()> clock;
};

/// One Ipopt iteration, as intermediate_callback saw it.
struct IterationRecord {
  int iteration = 0;
  double cost = 0;  ///< J at the iterate (unscaled)
  double inf_pr = 0, inf_du = 0, mu = 0, alpha_pr = 0;
  GainSet gains;                                              ///< the iterate
  std::array<double, StabilityConstraints::kCount> slacks{};  ///< 1 - value of each form
  double inner_rho = 0;       ///< the largest rho of the inner loop's cases (0 without cases)
  std::vector<double> specs;  ///< each specification's value (<= 1) at the iterate, when known
  double wall = 0;            ///< s since the solve started
  long cost_evaluations = 0;  ///< candidates evaluated so far (each = one batch entry)
};

/// The outcome of a solve.
struct TuningResult {
  GainSet gains;           ///< the final iterate
  double cost = 0;         ///< J at it
  double start_cost = 0;   ///< J at the starting point
  std::string status;      ///< Ipopt's return status, in words
  bool converged = false;  ///< Solve_Succeeded or Solved_To_Acceptable_Level
  int iterations = 0;
  std::vector<IterationRecord> history;
  std::array<double, StabilityConstraints::kCount> slacks{};
  double inner_rho = 0;       ///< the largest rho of the inner loop's cases at the result
  std::vector<double> specs;  ///< each specification's value (KS envelope, <= 1) at the result
  std::vector<double> start_specs;  ///< ... at the starting point
  /// When no evaluated point met every specification: one line naming the one the result
  /// breaks most, with its value (the job then ends with exit 4).
  std::string unmet;
  double wall = 0;  ///< s
  /// Where ipopt.max_wall_time stopped the solve: empty (it did not), "between iterations"
  /// (intermediate_callback), "inside a line search" (a trial point refused), "at a gradient"
  /// (a stencil refused) or "before the first iteration". Past it every evaluation Ipopt asks
  /// for is refused as an evaluation error, so that no simulation runs after the deadline.
  std::string wall_stop;
  long cost_evaluations = 0;
  // What Ipopt reported at its final point (empty / NaN when it reported none).
  double kkt_error = std::nan("");  ///< Ipopt's scaled NLP error (its KKT measure) at the end
  double kkt_error_unscaled = std::nan("");
  std::vector<double> final_x;                    ///< log(gain) per variable
  std::vector<double> z_lower, z_upper;           ///< bound multipliers per variable
  std::vector<double> g, g_upper, lambda;         ///< constraint values, upper bounds, multipliers
  std::vector<std::string> constraint_names;      ///< one per constraint row
  long trial_points = 0, trial_diverged = 0;      ///< Ipopt's trial points (eval_f), failures
  long stencil_points = 0, stencil_diverged = 0;  ///< finite-difference points, failures
};

/// Empty when some point within the bounds satisfies every form of (38) with the margin;
/// otherwise one line naming the form that cannot be met, e.g.
/// "stability form 38b: [k1(k1+k2)+alpha1] (1/u)|B12 A^+| < 1 cannot be met with margin 0.1:
///  at the smallest gains the bounds allow (k1 = 20, alpha1 = 5, k2 = 40) ...".
/// Every form increases with k1, alpha1 and k2, so the smallest gains are the best case.
std::string infeasibility(const TuningProblem& problem);

/// True when the gains hold every form of (38) with the margin and, when the inner loop is a
/// constraint (inner_constrained), rho <= 1 for every case.
bool feasible(const TuningProblem& problem, const runtime::Gains& gains);
/// The same with the specifications' values at the gains (each must be <= 1).
bool feasible(const TuningProblem& problem, const runtime::Gains& gains,
              const std::vector<double>& specs);
/// d row.rho / d log(v) at g for a K_r or alpha_r variable v (a single entry, or a scale of
/// several: the sum over its entries of d rho / d gain_j times gain_j).
double inner_log_derivative(const GainVariable& v, const SpectralRadius& row, const GainSet& g);
/// Whether the inner loop's condition is a constraint of the problem.
bool inner_constrained(const TuningProblem& problem);

/// Which constraint indices (forms of (38)) depend on a varied gain.
std::vector<int> active_forms(const std::vector<GainVariable>& variables);

/// Solves the problem with Ipopt. Its iteration log goes to stdout (ipopt.print_level); one
/// progress line per iteration goes to `progress` (may be null). Throws InfeasibleError when
/// infeasibility() is not empty, or when Ipopt reports the problem infeasible (naming the most
/// violated form), std::runtime_error when Ipopt fails to start.
TuningResult solve(const TuningProblem& problem, std::FILE* progress);

/// The gains at log-gains x (x.size() == variables.size()), the other gains from `base`.
GainSet gains_at(const std::vector<GainVariable>& variables, const GainSet& base, const double* x);

}  // namespace ars::tune
