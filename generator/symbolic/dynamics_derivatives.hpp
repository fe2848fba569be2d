// First-order derivatives of the dynamics and the regressor, on the expression graph.
//
// Everything here works on a DynamicsGraph: the configuration, velocity and acceleration
// leaves of a model and its inverse dynamics and mass matrix as nodes of one graph. The
// functions do not know the coordinates (Euler angles, a quaternion, ...): a model with
// another configuration graph builds its own DynamicsGraph and applies them unchanged.
//
// - d tau/dq: forward mode along each coordinate (structural zeros, such as the base position's
//   columns, cost nothing); d tau/dv = 2 C (the Christoffel matrix) where v is the rate of q,
//   else forward mode along each velocity too.
// - Forward dynamics derivatives: differentiating B(q) a(q, v, u) + h(q, v) = u gives
//   d a/dx = -B^-1 (d tau/dx) evaluated at a = the forward dynamics' xi_ddot, so they reuse
//   the inverse-dynamics derivative graph and one factorisation of B; d a/du = B^-1.
// - The regressor Y = d tau/d theta: tau is linear in every parameter but gravity, which
//   multiplies the potential's terms; Y's gravity column is therefore zero and gravity is read
//   from theta, so that Y(theta_grav) theta = tau exactly (docs/derivation.md).
#pragma once

#include "symbolic/forward_dynamics.hpp"
#include "symbolic/graph.hpp"
#include "symbolic/lagrangian.hpp"

#include <vector>

namespace ars::gen::sym {

struct DynamicsGraph {
  std::vector<Id> q;       // nq configuration leaves
  std::vector<Id> v;       // nv velocity leaves
  std::vector<Id> a;       // nv acceleration leaves (Input::kXiDdot)
  std::vector<Id> theta;   // the parameter leaves, in the manifest's order
  int gravity_index = -1;  // theta's gravity entry
  // theta's payload mass and how it enters (SymbolicModel::payload_fold); -1: read as any
  // other parameter
  int payload_index = -1;
  std::vector<std::pair<int, double>> payload_fold;
  std::vector<Id> tau;          // nv, inverse dynamics tau(theta, q, v, a)
  std::vector<Id> bias;         // nv, tau at a = 0
  std::vector<Id> mass_matrix;  // nv x nv, column-major
  // nv x nv, the Christoffel C(q, v) when v is the rate of q (Lagrange's equations; so the
  // Euler base), else empty (the quaternion base's quasi-velocities, whose C is not symmetric in
  // that sense)
  std::vector<Id> christoffel;
};

// The DynamicsGraph of the model derive() builds: q = xi (nq), v = xi_dot (nv). With the
// quaternion base v is nu = (v_W, omega_B, q_dot), and d tau/dq holds the partial derivatives
// in the quaternion's four components (not on its tangent space).
DynamicsGraph dynamics_graph(SymbolicModel& sm, int num_params, int gravity_index);

struct InverseDynamicsDerivatives {
  std::vector<Id> dtau_dq;  // nv x nq, column-major
  std::vector<Id> dtau_dv;  // nv x nv
};
InverseDynamicsDerivatives inverse_dynamics_derivatives(Graph& g, const DynamicsGraph& m);

struct ForwardDynamicsDerivatives {
  std::vector<Id> xi_ddot;  // nv, B^-1 (u_bar - h)
  std::vector<Id> da_dq;    // nv x nq
  std::vector<Id> da_dv;    // nv x nv
  std::vector<Id> B_inv;    // nv x nv, d xi_ddot / d u_bar
  std::vector<Id> pivots;   // m and the Schur complement's pivots (all > 0 iff B > 0)
  // d tau/dq and d tau/dv at a = xi_ddot (nv x nq, nv x nv): da_dq = -B_inv dtau_dq_at, as
  // the emitted kernel computes it (a dense product in loops, emit/kernels.cpp), where da_dq
  // above solves each column with the factors on the graph.
  std::vector<Id> dtau_dq_at, dtau_dv_at;
};
ForwardDynamicsDerivatives forward_dynamics_derivatives(Graph& g, const DynamicsGraph& m,
                                                        const InverseDynamicsDerivatives& id);

// nv x num_params, column-major: column j = d tau / d theta_j, the gravity column zero. The
// payload mass's column is the chain rule over the last link's columns it adds to (about 10
// multiply-adds a row, where its own forward derivative costs more).
std::vector<Id> regressor(Graph& g, const DynamicsGraph& m);

}  // namespace ars::gen::sym
