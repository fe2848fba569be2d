// The visual-servo tuning cost: how well and how fast a run puts the carried part on the
// target, from the run's log and the Fig. 5 criterion (sim/criteria.hpp, "fig5.positioned":
// the RMS 3D error over the scenario's final window below its tolerance, the run not diverged).
//
//   J_run = w_rms (rms3d_final / tolerance)^2 + w_time sum_l T_l / T_servo
//
// rms3d_final is the criterion's own figure (sim/metrics.hpp, VisualServoMetrics), tolerance
// the scenario's visual_servo.success.tolerance; T_servo the time from the servo's start to the
// end. T_l is a smooth "time to reach level l" (e.g. 1 cm, 1 mm): with e(t) the largest 3D error
// over the part's points (the err3d_max column, the error time_to_tolerance is measured on),
//
//   T_l = int_{t_servo}^{T} sigma(ln(e(t) / l) / s) dt,    sigma(x) = 1 / (1 + exp(-x)),
//
// the time the error spends above l, counted in full well above it (e > l e^{3s}), not at all
// well below, smoothly in between: a differentiable function of the trajectory, where the exact
// first time after which e stays below l (reported beside it) jumps whenever the error grazes l.
// Success over seeds is the criterion; it is counted (validation), not optimised: the squared
// RMS ratio, averaged over the seeds (or its worst case or CVaR), is what pulls a failing seed
// below the tolerance smoothly.
#pragma once

#include "sim/simulation.hpp"

#include <istream>
#include <string>
#include <vector>

namespace ars::tune {

/// The job's `cost: visual:` (the cost of every run of a visual-servo scenario).
struct VisualCostOptions {
  double rms_weight = 1;                       ///< w_rms
  double time_weight = 0.1;                    ///< w_time
  std::vector<double> levels = {0.01, 0.001};  ///< m: the levels l of T_l (1 cm and 1 mm)
  double softness = 0.1;                       ///< s: the width of sigma in ln(error)
};

/// One visual-servo run measured.
struct VisualRunCost {
  bool present = false;     ///< the run had a servo
  bool positioned = false;  ///< the criterion fig5.positioned is met
  bool diverged = false;
  bool target_lost = false;       ///< some frame saw fewer than all target points
  double rms_final = 0;           ///< m, RMS 3D error over the final window (the criterion's)
  double tolerance = 0;           ///< m, the scenario's
  double servo_time = 0;          ///< s, from the servo's start to the end
  std::vector<double> levels;     ///< m
  std::vector<double> time_to;    ///< s from the servo's start until e stays below (NaN: never)
  std::vector<double> soft_time;  ///< s, T_l
  double cost = 0;                ///< J_run (NaN when the run diverged)
};

/// Measures a finished visual-servo run (present = false for a run without a servo).
VisualRunCost visual_run_cost(const sim::Simulation& sim, const VisualCostOptions& options);

/// sigma(ln(e / l) / s), the share of a row at error e counted as "above l".
double soft_above(double error, double level, double softness);

/// One line of text carrying a VisualRunCost bit for bit (for the campaign engine's records).
std::string visual_text(const VisualRunCost& v);
VisualRunCost visual_from_text(std::istream& in);

}  // namespace ars::tune
