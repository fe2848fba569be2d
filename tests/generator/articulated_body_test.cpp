// The articulated-body recursion (Featherstone's ABA) for the quaternion base, built on the
// generator's graph from the description alone: it never forms B, so it is an oracle for the
// emitted forward dynamics (B_b, C nu and the Schur complement's L D L^T) that shares none of
// its algebra. It is also the estimate by which the generator keeps the structured solve
// (docs/derivation.md, "The quaternion base"): its operation count and longest dependency
// chain are printed beside the structured solve's.
#include "description/loader.hpp"
#include "description/parameters.hpp"
#include "symbolic/forward_dynamics.hpp"
#include "symbolic/lagrangian.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <array>
#include <cstdio>
#include <random>
#include <unordered_set>

using namespace ars::gen;
using sym::Expr;

namespace {

using V3 = std::array<Expr, 3>;
using M3 = std::array<V3, 3>;  // [row][col]

struct Spatial {
  sym::Graph* g;
  Expr k(double v) const { return Expr(g, g->constant(v)); }
  V3 add(const V3& a, const V3& b) const { return {a[0] + b[0], a[1] + b[1], a[2] + b[2]}; }
  V3 cross(const V3& a, const V3& b) const {
    return {a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]};
  }
  V3 mul(const M3& A, const V3& x) const {
    V3 y;
    for (int i = 0; i < 3; ++i) y[i] = A[i][0] * x[0] + A[i][1] * x[1] + A[i][2] * x[2];
    return y;
  }
  V3 mul_t(const M3& A, const V3& x) const {
    V3 y;
    for (int i = 0; i < 3; ++i) y[i] = A[0][i] * x[0] + A[1][i] * x[1] + A[2][i] * x[2];
    return y;
  }
  M3 mul(const M3& A, const M3& B) const {
    M3 C;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j)
        C[i][j] = A[i][0] * B[0][j] + A[i][1] * B[1][j] + A[i][2] * B[2][j];
    return C;
  }
  M3 transpose(const M3& A) const {
    M3 T;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) T[i][j] = A[j][i];
    return T;
  }
  M3 skew(const V3& p) const {
    return {{{k(0), -p[2], p[1]}, {p[2], k(0), -p[0]}, {-p[1], p[0], k(0)}}};
  }
  V3 constant(const Eigen::Vector3d& v) const { return {k(v(0)), k(v(1)), k(v(2))}; }
  M3 constant(const Eigen::Matrix3d& R) const {
    M3 M;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) M[i][j] = k(R(i, j));
    return M;
  }
};

// A spatial inertia or articulated inertia about a frame's origin, (angular, linear) order:
// [[A, Bm], [Bm^T, C]], A and C symmetric.
struct Inertia {
  M3 A, Bm, C;
};

struct Aba {
  std::vector<sym::Id> nu_dot;  // dof
  std::vector<sym::Id> pivots;  // the joints' D, then the base's 6 x 6 L D L^T pivots
};

// ABA on the quaternion base: velocities root to tip, articulated inertias and bias forces tip
// to root, the base's 6 x 6 solve, accelerations root to tip. Frames: each link's own (the
// joint's child frame), spatial vectors at its origin. Gravity as in the generator's body-frame
// solve: the free system falls as a whole, so it is subtracted from the base's world
// acceleration at the end.
Aba articulated_body(sym::Graph& g, const Model& m) {
  const Spatial s{&g};
  auto var = [&](sym::Input in, int i) { return Expr(&g, g.variable(in, i)); };
  const int n = static_cast<int>(m.joints.size());
  // R_WB(q) as the generator writes it (unit q).
  const Expr w = var(sym::Input::kXi, 3), x = var(sym::Input::kXi, 4), y = var(sym::Input::kXi, 5),
             z = var(sym::Input::kXi, 6);
  const Expr one = s.k(1);
  const M3 R_wb = {{{one - 2.0 * (y * y + z * z), 2.0 * (x * y - w * z), 2.0 * (x * z + w * y)},
                    {2.0 * (x * y + w * z), one - 2.0 * (x * x + z * z), 2.0 * (y * z - w * x)},
                    {2.0 * (x * z - w * y), 2.0 * (y * z + w * x), one - 2.0 * (x * x + y * y)}}};
  // Joint transforms: child orientation R = R0 Rot(a, q) in the parent, origin p0.
  std::vector<M3> R(n);
  std::vector<V3> p(n), axis(n);
  for (int i = 0; i < n; ++i) {
    const Joint& j = m.joints[static_cast<size_t>(i)];
    const Expr q = var(sym::Input::kXi, 7 + i), c = cos(q), sn = sin(q);
    const Eigen::Vector3d a = j.axis.normalized();
    M3 rot;
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) {
        // Rodrigues: c I + s [a]x + (1 - c) a a^T
        Expr e = s.k(a(r) * a(col)) * (one - c);
        if (r == col) e = e + c;
        const double sk = (Eigen::Matrix3d() << 0, -a(2), a(1), a(2), 0, -a(0), -a(1), a(0), 0)
                              .finished()(r, col);
        if (sk != 0.0) e = e + s.k(sk) * sn;
        rot[r][col] = e;
      }
    R[i] = s.mul(s.constant(j.X_parent_joint.R), rot);
    p[i] = s.constant(j.X_parent_joint.p);
    axis[i] = s.constant(a);
  }
  // Bodies' inertias from theta; the payload's point mass in the last link.
  auto body = [&](int b) {
    const int o = body_parameter_index(m, b);
    auto t = [&](int i) { return var(sym::Input::kTheta, o + i); };
    Inertia I;
    I.A = {{{t(4), t(5), t(6)}, {t(5), t(7), t(8)}, {t(6), t(8), t(9)}}};
    I.Bm = s.skew({t(1), t(2), t(3)});
    I.C = {{{t(0), s.k(0), s.k(0)}, {s.k(0), t(0), s.k(0)}, {s.k(0), s.k(0), t(0)}}};
    return I;
  };
  std::vector<Inertia> IA;
  for (int b = 0; b <= n; ++b) IA.push_back(body(b));
  {
    const Expr mp = var(sym::Input::kTheta, payload_parameter_index(m));
    const Eigen::Vector3d r = m.X_tip_ee.R * m.payload_point_ee + m.X_tip_ee.p;
    const Eigen::Matrix3d J = r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
    const Eigen::Matrix3d H =
        (Eigen::Matrix3d() << 0, -r(2), r(1), r(2), 0, -r(0), -r(1), r(0), 0).finished();
    Inertia& last = IA.back();
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) {
        last.A[i][j] = last.A[i][j] + s.k(J(i, j)) * mp;
        last.Bm[i][j] = last.Bm[i][j] + s.k(H(i, j)) * mp;
        if (i == j) last.C[i][j] = last.C[i][j] + mp;
      }
  }
  auto apply = [&](const Inertia& I, const V3& wv, const V3& vv) {
    return std::pair{s.add(s.mul(I.A, wv), s.mul(I.Bm, vv)),
                     s.add(s.mul_t(I.Bm, wv), s.mul(I.C, vv))};
  };
  // Velocities and the velocity-product accelerations c = v x (S qd).
  std::vector<V3> vw(n + 1), vv(n + 1), cw(n + 1), cv(n + 1);
  vw[0] = {var(sym::Input::kXiDot, 3), var(sym::Input::kXiDot, 4), var(sym::Input::kXiDot, 5)};
  vv[0] = s.mul_t(
      R_wb, {var(sym::Input::kXiDot, 0), var(sym::Input::kXiDot, 1), var(sym::Input::kXiDot, 2)});
  for (int i = 0; i < n; ++i) {
    const Expr qd = var(sym::Input::kXiDot, 6 + i);
    const V3 sq = {axis[i][0] * qd, axis[i][1] * qd, axis[i][2] * qd};
    vw[i + 1] = s.add(s.mul_t(R[i], vw[i]), sq);
    vv[i + 1] = s.mul_t(R[i], s.add(vv[i], s.cross(vw[i], p[i])));
    cw[i + 1] = s.cross(vw[i + 1], sq);
    cv[i + 1] = s.cross(vv[i + 1], sq);
  }
  // Bias forces v x* (I v).
  std::vector<V3> pn(n + 1), pf(n + 1);
  for (int b = 0; b <= n; ++b) {
    const auto [hn, hf] = apply(IA[b], vw[b], vv[b]);
    pn[b] = s.add(s.cross(vw[b], hn), s.cross(vv[b], hf));
    pf[b] = s.cross(vw[b], hf);
  }
  // Tip to root.
  std::vector<V3> Uw(n + 1), Uv(n + 1);
  std::vector<Expr> inv_d(n + 1), u(n + 1);
  Aba out;
  for (int i = n; i >= 1; --i) {
    const Inertia& I = IA[i];
    const V3& a = axis[i - 1];
    Uw[i] = s.mul(I.A, a);
    Uv[i] = s.mul_t(I.Bm, a);
    const Expr d = a[0] * Uw[i][0] + a[1] * Uw[i][1] + a[2] * Uw[i][2];
    out.pivots.push_back(d.id());
    inv_d[i] = one / d;
    u[i] = var(sym::Input::kUBar, 5 + i) - (a[0] * pn[i][0] + a[1] * pn[i][1] + a[2] * pn[i][2]);
    // I^a = I^A - U U^T / D; its symmetric blocks by their upper triangles.
    Inertia Ia;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        Ia.Bm[r][c] = I.Bm[r][c] - Uw[i][r] * (Uv[i][c] * inv_d[i]);
        if (c < r) continue;
        Ia.A[r][c] = Ia.A[c][r] = I.A[r][c] - Uw[i][r] * (Uw[i][c] * inv_d[i]);
        Ia.C[r][c] = Ia.C[c][r] = I.C[r][c] - Uv[i][r] * (Uv[i][c] * inv_d[i]);
      }
    const auto [icn, icf] = apply(Ia, cw[i], cv[i]);
    const Expr ud = u[i] * inv_d[i];
    V3 an, af;
    for (int r = 0; r < 3; ++r) {
      an[r] = pn[i][r] + icn[r] + Uw[i][r] * ud;
      af[r] = pf[i][r] + icf[r] + Uv[i][r] * ud;
    }
    // To the parent: rotate (R X R^T, symmetric ones by their upper triangles), then shift the
    // reference point by p: A - B [p] + [p] B^T - [p] C [p], B + [p] C, C.
    const M3& Rj = R[i - 1];
    auto rotate = [&](const M3& X, bool symmetric) {
      const M3 RX = s.mul(Rj, X);
      M3 Y;
      for (int r = 0; r < 3; ++r)
        for (int c = symmetric ? r : 0; c < 3; ++c) {
          Y[r][c] = RX[r][0] * Rj[c][0] + RX[r][1] * Rj[c][1] + RX[r][2] * Rj[c][2];
          if (symmetric) Y[c][r] = Y[r][c];
        }
      return Y;
    };
    const M3 A1 = rotate(Ia.A, true), B1 = rotate(Ia.Bm, false), C1 = rotate(Ia.C, true);
    const M3 P = s.skew(p[i - 1]);
    const M3 BP = s.mul(B1, P), PC = s.mul(P, C1);
    Inertia& par = IA[i - 1];
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) {
        par.Bm[r][c] = par.Bm[r][c] + (B1[r][c] + PC[r][c]);
        if (c < r) continue;
        const Expr pcp = PC[r][0] * P[0][c] + PC[r][1] * P[1][c] + PC[r][2] * P[2][c];
        par.A[r][c] = par.A[c][r] = par.A[r][c] + (A1[r][c] - BP[r][c] - BP[c][r] - pcp);
        par.C[r][c] = par.C[c][r] = par.C[r][c] + C1[r][c];
      }
    const V3 fp = s.mul(Rj, af);
    const V3 np = s.add(s.mul(Rj, an), s.cross(p[i - 1], fp));
    pn[i - 1] = s.add(pn[i - 1], np);
    pf[i - 1] = s.add(pf[i - 1], fp);
  }
  // The base: I^A a0 = (u_omega, R_WB^T u_v) - p^A, by L D L^T (the linear rows first).
  const V3 fB = s.mul_t(
      R_wb, {var(sym::Input::kUBar, 0), var(sym::Input::kUBar, 1), var(sym::Input::kUBar, 2)});
  const Inertia& I0 = IA[0];
  auto M6 = [&](int r, int c) -> Expr {
    if (r < 3 && c < 3) return I0.A[r][c];
    if (r < 3) return I0.Bm[r][c - 3];
    if (c < 3) return I0.Bm[c][r - 3];
    return I0.C[r - 3][c - 3];
  };
  std::vector<Expr> rhs(6);
  for (int k = 0; k < 3; ++k) {
    rhs[k] = var(sym::Input::kUBar, 3 + k) - pn[0][k];
    rhs[3 + k] = fB[k] - pf[0][k];
  }
  const int order[6] = {3, 4, 5, 0, 1, 2};
  Expr L[6][6], d6[6], dinv[6];
  for (int j = 0; j < 6; ++j) {
    Expr dj = M6(order[j], order[j]);
    for (int k = 0; k < j; ++k) dj = dj - L[j][k] * L[j][k] * d6[k];
    out.pivots.push_back(dj.id());
    d6[j] = dj;
    dinv[j] = one / dj;
    for (int i = j + 1; i < 6; ++i) {
      Expr sij = M6(order[i], order[j]);
      for (int k = 0; k < j; ++k) sij = sij - L[i][k] * L[j][k] * d6[k];
      L[i][j] = sij * dinv[j];
    }
  }
  std::vector<Expr> yv(6);
  for (int i = 0; i < 6; ++i) {
    yv[i] = rhs[order[i]];
    for (int k = 0; k < i; ++k) yv[i] = yv[i] - L[i][k] * yv[k];
  }
  for (int i = 0; i < 6; ++i) yv[i] = yv[i] * dinv[i];
  for (int i = 5; i >= 0; --i)
    for (int k = i + 1; k < 6; ++k) yv[i] = yv[i] - L[k][i] * yv[k];
  std::vector<Expr> a0(6);
  for (int i = 0; i < 6; ++i) a0[order[i]] = yv[i];
  // Root to tip.
  V3 aw = {a0[0], a0[1], a0[2]}, av = {a0[3], a0[4], a0[5]};
  std::vector<Expr> qdd;
  for (int i = 1; i <= n; ++i) {
    const V3 w1 = s.add(s.mul_t(R[i - 1], aw), cw[i]);
    const V3 v1 = s.add(s.mul_t(R[i - 1], s.add(av, s.cross(aw, p[i - 1]))), cv[i]);
    Expr dotU = Uw[i][0] * w1[0];
    for (int k = 1; k < 3; ++k) dotU = dotU + Uw[i][k] * w1[k];
    for (int k = 0; k < 3; ++k) dotU = dotU + Uv[i][k] * v1[k];
    const Expr qi = (u[i] - dotU) * inv_d[i];
    qdd.push_back(qi);
    const V3& a = axis[i - 1];
    aw = {w1[0] + a[0] * qi, w1[1] + a[1] * qi, w1[2] + a[2] * qi};
    av = v1;
  }
  // The base origin's classical acceleration, to the world, gravity subtracted.
  const V3 acl = s.add({a0[3], a0[4], a0[5]}, s.cross(vw[0], vv[0]));
  V3 aW = s.mul(R_wb, acl);
  aW[2] = aW[2] - var(sym::Input::kTheta, gravity_parameter_index(m));
  for (int k = 0; k < 3; ++k) out.nu_dot.push_back(aW[k].id());
  for (int k = 0; k < 3; ++k) out.nu_dot.push_back(a0[k].id());
  for (const Expr& e : qdd) out.nu_dot.push_back(e.id());
  return out;
}

// Operations reachable from the outputs (each + - * / and negation once, sin/cos apart), and
// the longest chain at 3 cycles an operation and 13 a division (sin/cos as inputs).
struct Cost {
  int ops = 0, muls = 0, chain = 0;
};
Cost cost(const sym::Graph& g, const std::vector<sym::Id>& outs) {
  std::vector<int> depth(g.size(), 0);
  std::vector<char> seen(g.size(), 0);
  Cost c;
  std::vector<sym::Id> stack(outs);
  while (!stack.empty()) {
    const sym::Id i = stack.back();
    stack.pop_back();
    if (seen[static_cast<size_t>(i)]) continue;
    seen[static_cast<size_t>(i)] = 1;
    const sym::Node& nd = g.node(i);
    if (nd.op == sym::Op::kConst || nd.op == sym::Op::kVar) continue;
    if (nd.op != sym::Op::kSin && nd.op != sym::Op::kCos) {
      ++c.ops;
      if (nd.op == sym::Op::kMul) ++c.muls;
    }
    if (nd.a >= 0) stack.push_back(nd.a);
    if (nd.b >= 0) stack.push_back(nd.b);
  }
  for (size_t i = 0; i < g.size(); ++i) {
    if (!seen[i]) continue;
    const sym::Node& nd = g.node(static_cast<sym::Id>(i));
    if (nd.op == sym::Op::kConst || nd.op == sym::Op::kVar || nd.op == sym::Op::kSin ||
        nd.op == sym::Op::kCos)
      continue;
    int d = depth[static_cast<size_t>(nd.a)];
    if (nd.b >= 0) d = std::max(d, depth[static_cast<size_t>(nd.b)]);
    depth[i] = d + (nd.op == sym::Op::kDiv ? 13 : 3);
  }
  for (sym::Id o : outs) c.chain = std::max(c.chain, depth[static_cast<size_t>(o)]);
  return c;
}

}  // namespace

TEST_CASE("articulated-body recursion: the quaternion base's forward dynamics without B",
          "[quaternion][forward_dynamics]") {
  for (const char* path :
       {ARS_SOURCE_DIR "/models/reference_quat.yaml", ARS_SOURCE_DIR "/models/z1_quad_quat.yaml"}) {
    INFO(path);
    const Model m = load_description(path);
    sym::SymbolicModel sm = sym::derive(m);
    sym::Graph& g = sm.graph;
    const sym::ForwardDynamics fd = sym::forward_dynamics_body_frame(
        g, sm.mass_matrix, sm.coriolis, sm.body_rotation,
        g.variable(sym::Input::kTheta, gravity_parameter_index(m)), sm.dof);
    const Aba aba = articulated_body(g, m);
    REQUIRE(aba.nu_dot.size() == fd.xi_ddot.size());

    std::vector<double> theta = default_parameters(m);
    theta[static_cast<size_t>(payload_parameter_index(m))] = 0.15;
    std::mt19937_64 rng(15);
    std::uniform_real_distribution<double> u(-1.5, 1.5);
    std::normal_distribution<double> normal;
    for (int trial = 0; trial < 20; ++trial) {
      std::vector<double> xi(static_cast<size_t>(sm.nq)), nu(static_cast<size_t>(sm.dof)),
          ub(static_cast<size_t>(sm.dof));
      for (double& v : xi) v = u(rng);
      Eigen::Vector4d q(normal(rng), normal(rng), normal(rng), normal(rng));
      q.normalize();
      for (int k = 0; k < 4; ++k) xi[static_cast<size_t>(3 + k)] = q(k);
      for (double& v : nu) v = u(rng);
      for (double& v : ub) v = u(rng);
      const sym::Inputs in{theta.data(), xi.data(), nu.data(), ub.data()};
      const std::vector<double> a = sym::evaluate(g, aba.nu_dot, in);
      const std::vector<double> b = sym::evaluate(g, fd.xi_ddot, in);
      double scale = 1.0;
      for (double v : b) scale = std::max(scale, std::abs(v));
      for (size_t k = 0; k < a.size(); ++k) {
        INFO("trial " << trial << ", nu_dot[" << k << "]: ABA " << a[k] << ", solve " << b[k]);
        CHECK(std::abs(a[k] - b[k]) <= 1e-10 * scale);
      }
      // Both sets of pivots are positive exactly when B is positive definite.
      for (double d : sym::evaluate(g, aba.pivots, in)) CHECK(d > 0.0);
    }
    const Cost ca = cost(g, aba.nu_dot), cs = cost(g, fd.xi_ddot);
    std::printf(
        "%s: articulated-body recursion %d operations (%d multiplications), chain %d "
        "cycles; the structured solve %d (%d), chain %d\n",
        m.name.c_str(), ca.ops, ca.muls, ca.chain, cs.ops, cs.muls, cs.chain);
  }
}
