#include "symbolic/forward_dynamics.hpp"

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

namespace ars::gen::sym {

StructuredFactor factorise(Graph& g, const std::vector<Id>& B, int N, std::vector<int> order) {
  const int K = N - 3;
  // An explicit order (the forward dynamics kernels) also selects the latency-shortened
  // pivots and back substitution below; without one (the derivative kernels), S's order and
  // the plain recurrences.
  const bool latency = !order.empty();
  if (order.empty())
    for (int i = 0; i < K; ++i) order.push_back(i);
  if (static_cast<int>(order.size()) != K)
    throw std::logic_error("factorise: the order is not a permutation of the Schur complement");
  auto b = [&](int i, int j) { return B[static_cast<size_t>(i + N * j)]; };
  // The structure this relies on: B11 = m I3 exactly.
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      if ((i == j && b(i, j) != b(0, 0)) || (i != j && !g.is_constant(b(i, j), 0.0)))
        throw std::logic_error("forward_dynamics: B11 is not m*I3");
  StructuredFactor f;
  f.dof = N;
  f.order = order;
  f.latency = latency;
  f.B = B;
  f.inv_m = g.div(g.one(), b(0, 0));

  // Schur complement S = B22 - B21 (B12 / m).
  f.B12m.resize(static_cast<size_t>(3 * K));
  for (int j = 0; j < K; ++j)
    for (int k = 0; k < 3; ++k) f.B12m[k + 3 * j] = g.mul(f.inv_m, b(k, 3 + j));
  std::vector<Id> S(static_cast<size_t>(K * K), g.zero());  // lower triangle used
  for (int i = 0; i < K; ++i)
    for (int j = 0; j <= i; ++j) {
      Id s = b(3 + i, 3 + j);
      for (int k = 0; k < 3; ++k) s = g.sub(s, g.mul(b(3 + i, k), f.B12m[k + 3 * j]));
      S[i + K * j] = s;
    }
  // In the factorisation's order: P S P^T, lower triangle.
  std::vector<Id> Sp(static_cast<size_t>(K * K), g.zero());
  for (int a = 0; a < K; ++a)
    for (int c = 0; c <= a; ++c) {
      const int i = std::max(order[a], order[c]), j = std::min(order[a], order[c]);
      Sp[a + K * c] = S[i + K * j];
    }
  S = Sp;

  // S = L D L^T, column by column; Ld(i, j) = L_ij d_j.
  f.L.assign(static_cast<size_t>(K * K), g.zero());
  std::vector<Id> Ld(static_cast<size_t>(K * K), g.zero());
  f.inv_d.resize(static_cast<size_t>(K));
  for (int j = 0; j < K; ++j) {
    Id dj = S[j + K * j];
    // The last term as (Ld_jk Ld_jk) (1 / d_k), not L_jk Ld_jk: the square does not wait for
    // the previous pivot's division, after which d_j is two operations away instead of three.
    for (int k = 0; k < j; ++k)
      dj =
          g.sub(dj, !latency || k + 1 < j ? g.mul(f.L[j + K * k], Ld[j + K * k])
                                          : g.mul(g.mul(Ld[j + K * k], Ld[j + K * k]), f.inv_d[k]));
    f.inv_d[j] = g.div(g.one(), dj);
    f.pivots.push_back(dj);
    for (int i = j + 1; i < K; ++i) {
      Id s = S[i + K * j];
      for (int k = 0; k < j; ++k) s = g.sub(s, g.mul(f.L[i + K * k], Ld[j + K * k]));
      Ld[i + K * j] = s;
      f.L[i + K * j] = g.mul(s, f.inv_d[j]);
    }
  }
  return f;
}

std::vector<Id> solve(Graph& g, const StructuredFactor& f, const std::vector<Id>& r) {
  const int N = f.dof, K = N - 3;
  auto b = [&](int i, int j) { return f.B[static_cast<size_t>(i + N * j)]; };
  // Reduced right-hand side r2 - B21 r1 / m, then L y = r2, D z = y, L^T x2 = z.
  std::vector<Id> x2(static_cast<size_t>(K));
  for (int a = 0; a < K; ++a) {
    const int i = f.order[a];
    Id s = r[3 + i];
    for (int k = 0; k < 3; ++k) s = g.sub(s, g.mul(f.B12m[k + 3 * i], r[k]));
    x2[a] = s;
  }
  for (int i = 0; i < K; ++i) {
    Id s = x2[i];
    for (int k = 0; k < i; ++k) s = g.sub(s, g.mul(f.L[i + K * k], x2[k]));
    x2[i] = s;
  }
  for (int i = 0; i < K; ++i) x2[i] = g.mul(x2[i], f.inv_d[i]);
  for (int i = K - 1; i >= 0; --i) {
    Id s = x2[i];
    // The latest unknown, x2[i + 1], subtracted last: one multiply-subtract after it.
    if (f.latency)
      for (int k = K - 1; k > i; --k) s = g.sub(s, g.mul(f.L[k + K * i], x2[k]));
    else
      for (int k = i + 1; k < K; ++k) s = g.sub(s, g.mul(f.L[k + K * i], x2[k]));
    x2[i] = s;
  }
  // Back to S's order, then m x1 = r1 - B12 x2.
  {
    std::vector<Id> y(x2);
    for (int a = 0; a < K; ++a) x2[f.order[a]] = y[a];
  }
  std::vector<Id> x(static_cast<size_t>(N));
  for (int k = 0; k < 3; ++k) {
    Id s = r[k];
    for (int i = 0; i < K; ++i) s = g.sub(s, g.mul(b(k, 3 + i), x2[i]));
    x[k] = g.mul(s, f.inv_m);
  }
  for (int i = 0; i < K; ++i) x[3 + i] = x2[i];
  return x;
}

ForwardDynamics forward_dynamics(Graph& g, const std::vector<Id>& B, const std::vector<Id>& h,
                                 int N) {
  std::vector<int> order;
  for (int i = 0; i < N - 3; ++i) order.push_back(i);
  const StructuredFactor f = factorise(g, B, N, order);
  std::vector<Id> r(static_cast<size_t>(N));
  for (int i = 0; i < N; ++i) r[i] = g.sub(g.variable(Input::kUBar, i), h[i]);
  return {solve(g, f, r), f.pivots};
}

ForwardDynamics forward_dynamics_body_frame(Graph& g, const std::vector<Id>& B,
                                            const std::vector<Id>& coriolis,
                                            const std::vector<Id>& R, Id gravity, int N) {
  auto r_wb = [&](int i, int j) { return R[static_cast<size_t>(i + 3 * j)]; };
  // The identity attitude q_WB = (1, 0, 0, 0), and v_B = R_WB^T v_W in place of v_W.
  std::unordered_map<Id, Id> identity = {{g.variable(Input::kXi, 3), g.one()}};
  for (int k = 4; k < 7; ++k) identity[g.variable(Input::kXi, k)] = g.zero();
  auto to_body = [&](auto&& vector_of) {
    std::vector<Id> body(3);
    for (int i = 0; i < 3; ++i) {
      Id s = g.mul(r_wb(0, i), vector_of(0));
      for (int k = 1; k < 3; ++k) s = g.add(s, g.mul(r_wb(k, i), vector_of(k)));
      body[static_cast<size_t>(i)] = s;
    }
    return body;
  };
  const std::vector<Id> v_B = to_body([&](int k) { return g.variable(Input::kXiDot, k); });
  std::unordered_map<Id, Id> body_velocity = identity;
  for (int k = 0; k < 3; ++k) body_velocity[g.variable(Input::kXiDot, k)] = v_B[k];
  const std::vector<Id> B_b = substitute(g, B, identity);
  const std::vector<Id> c_b = substitute(g, coriolis, body_velocity);

  // T^T u_bar - C nu in the body frame, solved with B_b, rotated back, gravity added.
  const std::vector<Id> u_B = to_body([&](int k) { return g.variable(Input::kUBar, k); });
  std::vector<Id> r(static_cast<size_t>(N));
  for (int i = 0; i < N; ++i) r[i] = g.sub(i < 3 ? u_B[i] : g.variable(Input::kUBar, i), c_b[i]);
  // S factorised tip first: its entries of the outer joints, and the joints' rows of r, are
  // ready first (the composite inertias and the force sweep run from the tip to the root), so
  // the factorisation's sequential pivots overlap with the rest of B_b and C nu.
  std::vector<int> tip_first;
  for (int i = N - 4; i >= 0; --i) tip_first.push_back(i);
  const StructuredFactor f = factorise(g, B_b, N, tip_first);
  std::vector<Id> x = solve(g, f, r);
  std::vector<Id> a(x);
  for (int i = 0; i < 3; ++i) {
    Id s = g.mul(r_wb(i, 0), x[0]);
    for (int k = 1; k < 3; ++k) s = g.add(s, g.mul(r_wb(i, k), x[k]));
    a[i] = s;
  }
  a[2] = g.sub(a[2], gravity);
  return {a, f.pivots};
}

}  // namespace ars::gen::sym
