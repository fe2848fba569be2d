// Time-domain specifications of a tuning job (`specs:`), as smooth constraints for Ipopt.
//
// Each specification is a bound on a signal of every training run, written as samples
// x_i <= 1 (one per logged row and signal, normalised so that 1 is the bound):
//
//   recovery        x = ((y_c - y_c*) / (tol A_c))^2  on the rows t >= t_e + within after each
//                   payload event t_e: channel c back within tol of its amplitude within `within`
//                   s (tol and within default to the scenario's metrics.tolerance and
//                   metrics.recovery_limit, the criterion fig3.vz_recovery's definition)
//   overshoot       x = ((y_c - y_c*) / (limit A_c))^2  on the rows t >= t0: the channel's peak
//                   deviation from its reference, e.g. the dip at the grasp, below limit A_c
//   joint_position  x = ((q_j - c_j) / (h_j - margin))^2  (c_j, h_j the centre and half-width of
//                   the joint's limits from the model's kernel table, sim/physical_limits.hpp):
//                   q_j within [lower_j + margin, upper_j - margin] (rad)
//   joint_velocity  x = (q_dot_j / ((1 - margin) v_j))^2  (v_j the joint's velocity limit)
//   rotor_thrust    x = ((f_i - F/2) / ((1/2 - margin) F))^2  (f_i each rotor's demand of the
//                   allocation, F the rotor's max_thrust): f_i within [margin F, (1 - margin) F]
//
// The maximum over the samples of every training run is not smooth (its argmax jumps), so the
// constraint is its Kreisselmeier-Steinhauser envelope
//
//   KS = M + (1/rho) log sum_i exp(rho (x_i - M)),   M = max_i x_i,   M <= KS <= M + log(N)/rho,
//
// a smooth upper bound of the maximum (rho = `sharpness`): KS <= 1 implies every sample holds.
// A run keeps (M_r, S_r = sum exp(rho (x_i - M_r))) per specification, so that runs combine
// exactly: KS = M + (1/rho) log sum_r S_r exp(rho (M_r - M)).
#pragma once

#include "sim/simulation.hpp"

#include <string>
#include <vector>

namespace ars::tune {

/// One time-domain specification.
struct Spec {
  enum class Kind { recovery, overshoot, joint_position, joint_velocity, rotor_thrust };
  Kind kind = Kind::recovery;
  std::string channel;     ///< recovery, overshoot: the channel ("v_z", "qdot_3", ...)
  double tolerance = -1;   ///< recovery: fraction of the amplitude (< 0: the scenario's)
  double within = -1;      ///< recovery: s after the event (< 0: the scenario's recovery_limit)
  double limit = 0;        ///< overshoot: fraction of the amplitude
  double margin = 0;       ///< joint_position (rad), joint_velocity, rotor_thrust (fraction)
  double sharpness = 100;  ///< rho of the KS envelope

  /// "recovery v_z", "joint_velocity", ...
  std::string name() const;
  /// What the bound is, in words with its figures (for the report).
  std::string bound() const;
  static const char* kind_name(Kind k);
};

/// One specification's samples in one run: their maximum and the KS sum.
struct SpecSample {
  double max = -1e300;  ///< M_r (x, normalised so that 1 is the bound)
  double sum = 0;       ///< S_r = sum exp(rho (x_i - M_r)) (0: no samples)
};

/// The samples of every specification in a finished run (NaN max when the run diverged).
std::vector<SpecSample> spec_samples(const std::vector<Spec>& specs, const sim::Simulation& sim,
                                     double t0);

/// The KS envelope of one specification over several runs' samples (NaN when one is NaN; 0 when
/// no run has samples).
double spec_envelope(const std::vector<SpecSample>& runs, double sharpness);
/// The largest sample over several runs (the hard maximum the envelope bounds).
double spec_maximum(const std::vector<SpecSample>& runs);

/// Empty when the specification fits the scenario (its channel exists with an amplitude, a
/// recovery window has a payload event and fits in `duration`); otherwise a clause naming what
/// is missing.
std::string spec_check(const Spec& spec, const sim::Scenario& scenario, double duration);

}  // namespace ars::tune
