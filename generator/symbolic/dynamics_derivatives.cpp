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
  m.tau = sm.inverse_dynamics;
  m.bias = sm.bias;
  m.mass_matrix = sm.mass_matrix;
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
  return {jacobian(g, m.tau, m.q), jacobian(g, m.tau, m.v)};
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
  auto columns = [&](const std::vector<Id>& dtau, int cols) {
    const std::vector<Id> at = substitute(g, dtau, at_solution);
    std::vector<Id> result;
    for (int c = 0; c < cols; ++c) {
      std::vector<Id> rhs(at.begin() + nv * c, at.begin() + nv * (c + 1));
      for (Id& x : rhs) x = g.neg(x);
      const std::vector<Id> col = solve(g, f, rhs);
      result.insert(result.end(), col.begin(), col.end());
    }
    return result;
  };
  out.da_dq = columns(id.dtau_dq, nq);
  out.da_dv = columns(id.dtau_dv, nv);
  for (int c = 0; c < nv; ++c) {
    std::vector<Id> e(static_cast<size_t>(nv), g.zero());
    e[c] = g.one();
    const std::vector<Id> col = solve(g, f, e);
    out.B_inv.insert(out.B_inv.end(), col.begin(), col.end());
  }
  return out;
}

std::vector<Id> regressor(Graph& g, const DynamicsGraph& m) {
  const size_t nv = m.tau.size();
  std::vector<Id> Y;
  for (size_t j = 0; j < m.theta.size(); ++j) {
    if (static_cast<int>(j) == m.gravity_index) {
      Y.insert(Y.end(), nv, g.zero());
      continue;
    }
    const std::vector<Id> col = forward_derivative(g, m.tau, {{m.theta[j], g.one()}});
    Y.insert(Y.end(), col.begin(), col.end());
  }
  return Y;
}

}  // namespace ars::gen::sym
