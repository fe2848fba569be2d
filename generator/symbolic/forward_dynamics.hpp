// Forward dynamics on the graph: xi_ddot = B^-1 (u_bar - h) as straight-line expressions that
// use B's structure, so that structural zeros of B fold through the factorisation too.
#pragma once

#include "symbolic/graph.hpp"

#include <vector>

namespace ars::gen::sym {

struct ForwardDynamics {
  std::vector<Id> xi_ddot;  // dof
  std::vector<Id> pivots;   // dof - 3: the LDL^T pivots of the Schur complement (> 0 iff B > 0, given m > 0)
};

// B (dof x dof, column-major, B11 = m I3) and h (dof) are nodes of g; u_bar becomes the graph
// input Input::kUBar. With B = [m I3, B12; B21, B22]: S = B22 - B21 B12 / m is factorised as
// L D L^T (unit L, no square roots), the rotational and joint accelerations solve
// S x2 = r2 - B21 r1 / m, and m x1 = r1 - B12 x2, where r = u_bar - h.
ForwardDynamics forward_dynamics(Graph& g, const std::vector<Id>& B, const std::vector<Id>& h, int dof);

}  // namespace ars::gen::sym
