// Forward dynamics on the graph: xi_ddot = B^-1 (u_bar - h) as straight-line expressions that
// use B's structure, so that structural zeros of B fold through the factorisation too.
#pragma once

#include "symbolic/graph.hpp"

#include <vector>

namespace ars::gen::sym {

// B (dof x dof, column-major) with B11 = m I3 factorised through its Schur complement:
// with B = [m I3, B12; B21, B22], S = B22 - B21 B12 / m = L D L^T (unit L, no square roots),
// S's rows and columns taken in `order` (P S P^T = L D L^T with (P S P^T)_ab = S_(order a,
// order b)); identity by default.
struct StructuredFactor {
  int dof = 0;
  std::vector<int> order;  // dof - 3: the factorisation's a-th index is S's order[a]
  bool latency = false;    // an order was given: the latency-shortened recurrences
  std::vector<Id> B;       // dof x dof, the factorised matrix
  Id inv_m = -1;           // 1 / m
  std::vector<Id> B12m;    // 3 x (dof - 3), B12 / m
  std::vector<Id> L;       // (dof - 3)^2, unit lower triangle, column-major
  std::vector<Id> inv_d;   // dof - 3, 1 / D
  std::vector<Id> pivots;  // dof - 3, D (> 0 iff B > 0, given m > 0)
};
StructuredFactor factorise(Graph& g, const std::vector<Id>& B, int dof,
                           std::vector<int> order = {});

// x = B^-1 r: the rotational and joint rows solve S x2 = r2 - B21 r1 / m, then m x1 = r1 - B12 x2.
// Zero entries of r fold, so B^-1's columns (r a unit vector) cost only what they need.
std::vector<Id> solve(Graph& g, const StructuredFactor& f, const std::vector<Id>& r);

struct ForwardDynamics {
  std::vector<Id> xi_ddot;  // dof
  std::vector<Id>
      pivots;  // dof - 3: the LDL^T pivots of the Schur complement (> 0 iff B > 0, given m > 0)
};

// B and h (dof) are nodes of g; u_bar becomes the graph input Input::kUBar.
ForwardDynamics forward_dynamics(Graph& g, const std::vector<Id>& B, const std::vector<Id>& h,
                                 int dof);

// The quaternion base (nu = (v_W, omega_B, q_dot)) solved in the body frame. B and C nu are
// equivariant under a rotation of the world: with T = diag(R_WB, I3, I_n),
// B(q_WB, q) = T B_b(q) T^T and C nu(q_WB, v_W, ...) = T C nu(1, R_WB^T v_W, ...), where B_b and
// the body-frame C nu are the same expressions at the identity attitude (R_WB's terms fold
// away). And g = grav B e_z gives B^-1 g = grav e_z. So
//   nu_dot = T B_b^-1 (T^T u_bar - C nu(1, R_WB^T v_W, omega_B, q, q_dot)) - grav e_z,
// exact for a unit q_WB (which every quaternion kernel assumes). The Schur complement is
// factorised tip first (the last joint first, the body's rotation last), in the order in which
// the composite inertias and the force sweep make its entries available. `coriolis` is C nu (dof),
// `R` R_WB (3 x 3, column-major), `gravity` the parameter grav.
ForwardDynamics forward_dynamics_body_frame(Graph& g, const std::vector<Id>& B,
                                            const std::vector<Id>& coriolis,
                                            const std::vector<Id>& R, Id gravity, int dof);

}  // namespace ars::gen::sym
