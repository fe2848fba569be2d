// Base parameters: the identifiable linear combinations of theta, found numerically once, at
// generation time, from the regressor's graph.
//
// Y (nv x np) evaluated at S random states and stacked ((S nv) x np) has the rank r of the
// identifiable subspace. Columns are taken in theta's order, and a column is kept (an
// independent parameter) when its component orthogonal to the kept ones exceeds
// tolerance * (the largest column norm); the r kept columns are Y_b, and every dropped column
// is an exact combination Y_dep = Y_b K, so Y theta = Y_b theta_b with
// theta_b = theta_ind + K theta_dep. The rank is cross-checked by QR with column pivoting of
// the stacked matrix at the same tolerance (the numeric rank), and K is rounded to 12
// significant digits (its entries are geometric constants; the rounding keeps the emitted
// files identical across machines whose last bits differ).
#pragma once

#include "symbolic/graph.hpp"

#include <cstdint>
#include <string>
#include <vector>

namespace ars::gen::sym {

struct BaseParameters {
  std::vector<int> independent;  // theta indices whose Y columns are Y_b (r of them)
  std::vector<int> dependent;    // the others
  std::vector<double> K;         // r x dependent.size(), column-major
  int samples = 0;               // states stacked
  double tolerance = 0;          // relative to the largest column norm
  double smallest_kept = 0;      // the smallest relative orthogonal component kept
  double largest_dropped = 0;    // the largest one dropped (the gap justifies the tolerance)
  int numeric_rank = 0;          // QR with column pivoting of the stacked matrix

  // theta_b's entries as combinations of theta's names: "m_base + 0.25*m_link1".
  std::vector<std::string> names(const std::vector<std::string>& theta_names) const;
};

// Y: nv x np nodes of g (column-major); states: S inputs at which to evaluate it.
BaseParameters find_base_parameters(const Graph& g, const std::vector<Id>& Y, int nv,
                                    const std::vector<Inputs>& states, double tolerance = 1e-8);

// The same at `samples` states drawn from a seeded std::mt19937_64 (53-bit uniform doubles,
// the same on every standard library): xi, xi_dot, xi_ddot each uniform in [-1.5, 1.5] (rad,
// m and their rates; away from the Euler angles' singularity at pitch = pi/2), theta as given
// (Y reads only its gravity). With unit_quaternion >= 0, xi[unit_quaternion .. + 3] (a
// quaternion base) is normalised after the draw; for another configuration space that is not
// a box, draw the states and call the overload above.
BaseParameters find_base_parameters(const Graph& g, const std::vector<Id>& Y, int nq, int nv,
                                    const std::vector<double>& theta, int samples,
                                    std::uint64_t seed = 1, double tolerance = 1e-8,
                                    int unit_quaternion = -1);

// theta_b as graph nodes over the parameter leaves theta.
std::vector<Id> base_parameter_map(Graph& g, const BaseParameters& bp,
                                   const std::vector<Id>& theta);

}  // namespace ars::gen::sym
