#include "symbolic/dynamics_derivatives.hpp"

#include "symbolic/derivatives.hpp"

#include <unordered_map>

namespace ars::gen::sym {

DynamicsGraph dynamics_graph(SymbolicModel& sm, int num_params, int gravity_index) {
  Graph& g = sm.graph;
  DynamicsGraph m;
  for (int i = 0; i < sm.nq; ++i) m.q.push_back(g.variable(Input::kXi, i));
  for (int i = 0; i < sm.dof; ++i) {
    m.v.push_back(g.variable(Input::kXiDot, i));
    m.a.push_back(g.variable(Input::kXiDdot, i));
  }
  for (int j = 0; j < num_params; ++j) m.theta.push_back(g.variable(Input::kTheta, j));
  m.gravity_index = gravity_index;
  m.payload_index = sm.payload_index;
  m.payload_fold = sm.payload_fold;
  m.tau = sm.inverse_dynamics;
  m.bias = sm.bias;
  m.mass_matrix = sm.mass_matrix;
  if (sm.base == BaseKind::kEulerZyx) m.christoffel = sm.coriolis_matrix;
  return m;
}

namespace {

// The columns d outputs / d x_k for each leaf x_k, side by side (column-major).
std::vector<Id> jacobian(Graph& g, const std::vector<Id>& outputs, const std::vector<Id>& leaves) {
  std::vector<Id> J;
  J.reserve(outputs.size() * leaves.size());
  for (Id x : leaves) {
    const std::vector<Id> col = forward_derivative(g, outputs, {{x, g.one()}});
    J.insert(J.end(), col.begin(), col.end());
  }
  return J;
}

}  // namespace

InverseDynamicsDerivatives inverse_dynamics_derivatives(Graph& g, const DynamicsGraph& m) {
  if (m.christoffel.empty()) return {jacobian(g, m.tau, m.q), jacobian(g, m.tau, m.v)};
  // d tau/dv = d(C(q, v) v)/dv = 2 C: h_i = sum_jk Gamma_ijk v_j v_k with Gamma symmetric in
  // j, k, so dh_i/dv_l = 2 sum_k Gamma_ilk v_k = 2 C_il. The C matrix shares D = dp/dq and B_dot
  // with d tau/dq's graph, which forward mode along each v_l does not.
  std::vector<Id> dtau_dv(m.christoffel.size());
  for (size_t i = 0; i < dtau_dv.size(); ++i)
    dtau_dv[i] = g.add(m.christoffel[i], m.christoffel[i]);
  return {jacobian(g, m.tau, m.q), dtau_dv};
}

ForwardDynamicsDerivatives forward_dynamics_derivatives(Graph& g, const DynamicsGraph& m,
                                                        const InverseDynamicsDerivatives& id) {
  const int nv = static_cast<int>(m.v.size()), nq = static_cast<int>(m.q.size());
  const StructuredFactor f = factorise(g, m.mass_matrix, nv);
  ForwardDynamicsDerivatives out;
  std::vector<Id> r(static_cast<size_t>(nv));
  for (int i = 0; i < nv; ++i) r[i] = g.sub(g.variable(Input::kUBar, i), m.bias[i]);
  out.xi_ddot = solve(g, f, r);
  out.pivots = {m.mass_matrix[0]};
  out.pivots.insert(out.pivots.end(), f.pivots.begin(), f.pivots.end());

  // d tau/dx at a = xi_ddot, then each column through the same factors.
  std::unordered_map<Id, Id> at_solution;
  for (int i = 0; i < nv; ++i) at_solution[m.a[i]] = out.xi_ddot[i];
  out.dtau_dq_at = substitute(g, id.dtau_dq, at_solution);
  out.dtau_dv_at = substitute(g, id.dtau_dv, at_solution);
  auto columns = [&](const std::vector<Id>& at, int cols) {
    std::vector<Id> result;
    for (int c = 0; c < cols; ++c) {
      std::vector<Id> rhs(at.begin() + nv * c, at.begin() + nv * (c + 1));
      for (Id& x : rhs) x = g.neg(x);
      const std::vector<Id> col = solve(g, f, rhs);
      result.insert(result.end(), col.begin(), col.end());
    }
    return result;
  };
  out.da_dq = columns(out.dtau_dq_at, nq);
  out.da_dv = columns(out.dtau_dv_at, nv);
  // B^-1 is symmetric: its lower triangle from the unit columns' solves, the upper mirrored.
  // Rows i >= c of column c need only the back substitution's rows i >= c (and no base rows
  // for a joint column), so the other rows' operations are never emitted.
  out.B_inv.assign(static_cast<size_t>(nv * nv), g.zero());
  for (int c = 0; c < nv; ++c) {
    std::vector<Id> e(static_cast<size_t>(nv), g.zero());
    e[c] = g.one();
    const std::vector<Id> col = solve(g, f, e);
    for (int i = c; i < nv; ++i)
      out.B_inv[static_cast<size_t>(i + nv * c)] = out.B_inv[static_cast<size_t>(c + nv * i)] =
          col[static_cast<size_t>(i)];
  }
  return out;
}

std::vector<Id> regressor(Graph& g, const DynamicsGraph& m) {
  const size_t nv = m.tau.size();
  std::vector<Id> Y;
  for (size_t j = 0; j < m.theta.size(); ++j) {
    if (static_cast<int>(j) == m.gravity_index || static_cast<int>(j) == m.payload_index) {
      Y.insert(Y.end(), nv, g.zero());
      continue;
    }
    const std::vector<Id> col = forward_derivative(g, m.tau, {{m.theta[j], g.one()}});
    Y.insert(Y.end(), col.begin(), col.end());
  }
  // tau reads the payload mass mp only through the last link's parameters phi_k(mp), so
  // d tau/d mp = sum_k (d phi_k/d mp) d tau/d phi_k: those columns' combination.
  if (m.payload_index >= 0)
    for (size_t i = 0; i < nv; ++i) {
      Id sum = g.zero();
      for (const auto& [k, c] : m.payload_fold) {
        const Id y = Y[i + nv * static_cast<size_t>(k)];
        sum = g.add(sum, c == 1.0 ? y : g.mul(g.constant(c), y));
      }
      Y[i + nv * static_cast<size_t>(m.payload_index)] = sum;
    }
  return Y;
}

}  // namespace ars::gen::sym
