#include "symbolic/lagrangian.hpp"

#include "description/parameters.hpp"
#include "symbolic/derivatives.hpp"

#include <cmath>
#include <unordered_map>

namespace ars::gen::sym {

namespace {

// ---------------------------------------------------------------------------------------
// 3-vectors and 3x3 matrices of expressions. Zero and unit entries fold in the graph, so a
// product with a sparse constant matrix costs only its non-trivial entries.
struct Vec3 {
  Expr e[3];
  Expr& operator[](int i) { return e[i]; }
  const Expr& operator[](int i) const { return e[i]; }
};
struct Mat3 {
  Expr e[3][3];  // e[row][col]
};

Vec3 operator+(const Vec3& a, const Vec3& b) { return {{a[0] + b[0], a[1] + b[1], a[2] + b[2]}}; }
Vec3 operator-(const Vec3& a, const Vec3& b) { return {{a[0] - b[0], a[1] - b[1], a[2] - b[2]}}; }
Vec3 operator*(Expr k, const Vec3& a) { return {{k * a[0], k * a[1], k * a[2]}}; }
Expr dot(const Vec3& a, const Vec3& b) { return a[0] * b[0] + a[1] * b[1] + a[2] * b[2]; }
Vec3 cross(const Vec3& a, const Vec3& b) {
  return {{a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]}};
}
Vec3 mul(const Mat3& R, const Vec3& x) {
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = R.e[i][0] * x[0] + R.e[i][1] * x[1] + R.e[i][2] * x[2];
  return y;
}
Vec3 mul_transpose(const Mat3& R, const Vec3& x) {
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = R.e[0][i] * x[0] + R.e[1][i] * x[1] + R.e[2][i] * x[2];
  return y;
}
Mat3 mul(const Mat3& A, const Mat3& B) {
  Mat3 C;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j)
      C.e[i][j] = A.e[i][0] * B.e[0][j] + A.e[i][1] * B.e[1][j] + A.e[i][2] * B.e[2][j];
  return C;
}

double snap(double x) {
  constexpr double kTol = 1e-14;
  if (std::abs(x) < kTol) return 0.0;
  if (std::abs(x - 1.0) < kTol) return 1.0;
  if (std::abs(x + 1.0) < kTol) return -1.0;
  return x;
}

// A symmetric 3x3 matrix of expressions (inertias), stored by its 6 entries.
struct Sym3 {
  Expr xx, xy, xz, yy, yz, zz;
  Expr at(int i, int j) const {
    if (i > j) std::swap(i, j);
    if (i == 0) return j == 0 ? xx : j == 1 ? xy : xz;
    if (i == 1) return j == 1 ? yy : yz;
    return zz;
  }
};
Vec3 mul(const Sym3& S, const Vec3& x) {
  Vec3 y;
  for (int i = 0; i < 3; ++i) y[i] = S.at(i, 0) * x[0] + S.at(i, 1) * x[1] + S.at(i, 2) * x[2];
  return y;
}

// Inertial parameters (m, h = m c, I about the origin) of one body, as graph inputs.
struct BodyParams {
  Expr m;
  Vec3 h;
  Sym3 I;
};

// ---------------------------------------------------------------------------------------
// One joint's transform X_parent_child(q) = (R0 Rot(axis, q), p0), applied without forming
// the product R0 Rot: R0 is a constant (often the identity or a signed permutation) and Rot
// an elementary rotation whenever the axis is a coordinate axis.
class JointTransform {
 public:
  JointTransform(Graph* g, const Joint& j, Expr q) : g_(g) {
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 3; ++c) R0_.e[r][c] = k(snap(j.X_parent_joint.R(r, c)));
      p0_[r] = k(snap(j.X_parent_joint.p(r)));
      axis_[r] = k(snap(j.axis(r)));
    }
    const Expr c = cos(q), s = sin(q);
    // Rot(a, q) = c I + s [a]x + (1 - c) a a^T, folded for the axis's zero entries.
    const double a[3] = {snap(j.axis(0)), snap(j.axis(1)), snap(j.axis(2))};
    const Expr one_minus_c = k(1.0) - c;
    for (int r = 0; r < 3; ++r)
      for (int col = 0; col < 3; ++col) {
        const double aa = a[r] * a[col];
        Expr e = r == col ? (aa == 1.0 ? k(1.0) : c + (aa == 0.0 ? k(0.0) : aa * one_minus_c))
                          : (aa == 0.0 ? k(0.0) : aa * one_minus_c);
        // [a]x entries: (r, col) = -eps_{r col k} a_k
        const int kk = 3 - r - col;
        if (r != col) {
          const double sign = ((col - r + 3) % 3 == 1) ? -1.0 : 1.0;  // [a]x(0,1) = -a_z
          if (a[kk] != 0.0) e = e + (sign * a[kk]) * s;
        }
        Rot_.e[r][col] = e;
      }
  }

  // x expressed in the child frame from x in the parent frame: Rot^T R0^T x.
  Vec3 to_child(const Vec3& x) const { return mul_transpose(Rot_, mul_transpose(R0_, x)); }
  // x expressed in the parent frame from x in the child frame: R0 Rot x.
  Vec3 to_parent(const Vec3& x) const { return mul(R0_, mul(Rot_, x)); }
  // R S R^T of a symmetric matrix given in the child frame.
  Sym3 rotate_to_parent(const Sym3& S) const {
    Mat3 full;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) full.e[i][j] = S.at(i, j);
    const Mat3 R = mul(R0_, Rot_);
    const Mat3 RS = mul(R, full);
    auto entry = [&](int i, int j) {
      return RS.e[i][0] * R.e[j][0] + RS.e[i][1] * R.e[j][1] + RS.e[i][2] * R.e[j][2];
    };
    return {entry(0, 0), entry(0, 1), entry(0, 2), entry(1, 1), entry(1, 2), entry(2, 2)};
  }
  Mat3 rotation() const { return mul(R0_, Rot_); }
  const Vec3& origin() const { return p0_; }  // p0, in the parent frame
  const Vec3& axis() const { return axis_; }  // in the child frame

 private:
  Expr k(double v) const { return Expr(g_, g_->constant(v)); }
  Graph* g_;
  Mat3 R0_, Rot_;
  Vec3 p0_, axis_;
};

// ---------------------------------------------------------------------------------------
class Deriver {
 public:
  Deriver(const Model& model, SymbolicModel& out) : model_(model), out_(out), g_(&out.graph) {
    n_ = static_cast<int>(model.joints.size());
    N_ = 6 + n_;
    quat_ = model.base_kind == BaseKind::kQuaternion;
    J0_ = quat_ ? 7 : 6;
    const int nq = N_ + (quat_ ? 1 : 0);
    out_.n = n_;
    out_.dof = N_;
    out_.nq = nq;
    out_.base = model.base_kind;
    out_.points = static_cast<int>(model.part_points_ee.size());
    for (int i = 0; i < nq; ++i) {
      xi_.push_back(var(Input::kXi, i));
      if (i < N_) xid_.push_back(var(Input::kXiDot, i));
    }
    for (int i = 0; i < n_; ++i) joints_.emplace_back(g_, model.joints[i], xi_[J0_ + i]);
    load_parameters();
    if (quat_) {
      quaternion_rotation();
    } else {
      roll_s_ = sin(xi_[3]), roll_c_ = cos(xi_[3]);
      pitch_s_ = sin(xi_[4]), pitch_c_ = cos(xi_[4]);
      yaw_s_ = sin(xi_[5]), yaw_c_ = cos(xi_[5]);
    }
  }

  void run() {
    lagrangian();
    if (!quat_) gravity();
    coriolis();
    mass_matrix();
    if (quat_) gravity_from_mass_matrix();
    if (quat_) {
      coriolis_matrix_quaternion();
    } else {
      coriolis_matrix();
    }
    kinematics();
  }

 private:
  Expr k(double v) const { return Expr(g_, g_->constant(v)); }
  Expr var(Input in, int i) const { return Expr(g_, g_->variable(in, i)); }
  Vec3 k3(const Eigen::Vector3d& v) const {
    return {{k(snap(v(0))), k(snap(v(1))), k(snap(v(2)))}};
  }
  Mat3 k33(const Eigen::Matrix3d& R) const {
    Mat3 M;
    for (int r = 0; r < 3; ++r)
      for (int c = 0; c < 3; ++c) M.e[r][c] = k(snap(R(r, c)));
    return M;
  }

  // theta -> per-body parameter expressions; the payload point mass folds into the last link:
  // m += mp, h += mp r, I_o += mp (|r|^2 I3 - r r^T).
  void load_parameters() {
    auto block = [&](int b) {
      const int o = body_parameter_index(model_, b);
      auto t = [&](int i) { return var(Input::kTheta, o + i); };
      return BodyParams{t(0), {{t(1), t(2), t(3)}}, {t(4), t(5), t(6), t(7), t(8), t(9)}};
    };
    for (int b = 0; b <= n_; ++b) bodies_.push_back(block(b));
    const Expr mp = var(Input::kTheta, payload_parameter_index(model_));
    const Eigen::Vector3d r =
        (model_.X_tip_ee.R * model_.payload_point_ee + model_.X_tip_ee.p).unaryExpr([](double x) {
          return snap(x);
        });
    const Eigen::Matrix3d S = r.squaredNorm() * Eigen::Matrix3d::Identity() - r * r.transpose();
    BodyParams& last = bodies_.back();
    const int o = body_parameter_index(model_, n_);
    out_.payload_index = payload_parameter_index(model_);
    out_.payload_fold = {{o, 1.0}};
    last.m = last.m + mp;
    for (int i = 0; i < 3; ++i) {
      if (r(i) == 0.0) continue;
      last.h[i] = last.h[i] + r(i) * mp;
      out_.payload_fold.push_back({o + 1 + i, r(i)});
    }
    auto add_I = [&](Expr& e, int f, int i, int j) {
      if (S(i, j) == 0.0) return;
      e = e + S(i, j) * mp;
      out_.payload_fold.push_back({o + f, S(i, j)});
    };
    add_I(last.I.xx, 4, 0, 0), add_I(last.I.xy, 5, 0, 1), add_I(last.I.xz, 6, 0, 2);
    add_I(last.I.yy, 7, 1, 1), add_I(last.I.yz, 8, 1, 2), add_I(last.I.zz, 9, 2, 2);
    gravity_ = var(Input::kTheta, gravity_parameter_index(model_));
  }

  // The quaternion base: R_WB(q) for q = (w, x, y, z) = xi[3..6], in the form that is a
  // rotation for |q| = 1 (1 - 2(y^2 + z^2), ...): no division by |q|, so a non-unit q gives a
  // matrix that is not a rotation and a zero q the identity; keeping |q| = 1 is the caller's
  // part (docs/derivation.md).
  void quaternion_rotation() {
    const Expr w = xi_[3], x = xi_[4], y = xi_[5], z = xi_[6];
    const Expr x2 = 2.0 * x, y2 = 2.0 * y, z2 = 2.0 * z;
    const Expr xx = x * x2, yy = y * y2, zz = z * z2, xy = x * y2, xz = x * z2, yz = y * z2;
    const Expr wx = w * x2, wy = w * y2, wz = w * z2;
    const Expr one = k(1.0);
    R_.e[0][0] = one - (yy + zz), R_.e[0][1] = xy - wz, R_.e[0][2] = xz + wy;
    R_.e[1][0] = xy + wz, R_.e[1][1] = one - (xx + zz), R_.e[1][2] = yz - wx;
    R_.e[2][0] = xz - wy, R_.e[2][1] = yz + wx, R_.e[2][2] = one - (xx + yy);
  }

  // The rate of the quaternion when the body turns with omega_B = u (body frame):
  // q_dot = 1/2 q (x) (0, u) = 1/2 (-v.u, w u + v x u), v = (x, y, z). As forward-mode seeds
  // of q's four inputs, it differentiates any function of R_WB(q) along the motion
  // R_WB_dot = R_WB [u]x (exact on |q| = 1, where the tangent keeps the norm).
  std::unordered_map<Id, Id> quaternion_rate(const Vec3& u) const {
    const Expr w = xi_[3];
    const Vec3 v{{xi_[4], xi_[5], xi_[6]}};
    const Expr half = k(0.5);
    const Vec3 vec = w * u + cross(v, u);
    return {{xi_[3].id(), (half * -dot(v, u)).id()},
            {xi_[4].id(), (half * vec[0]).id()},
            {xi_[5].id(), (half * vec[1]).id()},
            {xi_[6].id(), (half * vec[2]).id()}};
  }

  // The derivative along the motion: p_W with v_W, R_WB with omega_B (quaternion base) or the
  // Euler angles with their rates, the joints with their rates.
  std::unordered_map<Id, Id> along_motion() const {
    std::unordered_map<Id, Id> along;
    if (!quat_) {
      for (int i = 0; i < N_; ++i) along[xi_[i].id()] = xid_[i].id();
      return along;
    }
    for (int i = 0; i < 3; ++i) along[xi_[i].id()] = xid_[i].id();
    along.merge(quaternion_rate({{xid_[3], xid_[4], xid_[5]}}));
    for (int j = 0; j < n_; ++j) along[xi_[J0_ + j].id()] = xid_[6 + j].id();
    return along;
  }

  // R_WB^T e_z, the world's up direction seen in the body.
  Vec3 up_in_body() const {
    if (quat_) return {{R_.e[2][0], R_.e[2][1], R_.e[2][2]}};
    return {{-pitch_s_, roll_s_ * pitch_c_, roll_c_ * pitch_c_}};
  }

  // R_WB x = Rz(yaw) Ry(pitch) Rx(roll) x, as three elementary rotations (Euler base).
  Vec3 body_to_world(const Vec3& x) const {
    if (quat_) return mul(R_, x);
    const Vec3 a{{x[0], roll_c_ * x[1] - roll_s_ * x[2], roll_s_ * x[1] + roll_c_ * x[2]}};
    const Vec3 b{{pitch_c_ * a[0] + pitch_s_ * a[2], a[1], pitch_c_ * a[2] - pitch_s_ * a[0]}};
    return {{yaw_c_ * b[0] - yaw_s_ * b[1], yaw_s_ * b[0] + yaw_c_ * b[1], b[2]}};
  }
  Vec3 world_to_body(const Vec3& x) const {
    if (quat_) return mul_transpose(R_, x);
    const Vec3 a{{yaw_c_ * x[0] + yaw_s_ * x[1], yaw_c_ * x[1] - yaw_s_ * x[0], x[2]}};
    const Vec3 b{{pitch_c_ * a[0] - pitch_s_ * a[2], a[1], pitch_s_ * a[0] + pitch_c_ * a[2]}};
    return {{b[0], roll_c_ * b[1] + roll_s_ * b[2], roll_c_ * b[2] - roll_s_ * b[1]}};
  }
  // E(phi): omega_B = E phi_dot (body-frame angular velocity from the Euler rates). The
  // quaternion base's velocity is omega_B itself: E = I, which folds away.
  Mat3 euler_to_body_rate() const {
    Mat3 E;
    if (quat_) {
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) E.e[r][c] = k(r == c ? 1.0 : 0.0);
      return E;
    }
    E.e[0][0] = k(1), E.e[0][1] = k(0), E.e[0][2] = -pitch_s_;
    E.e[1][0] = k(0), E.e[1][1] = roll_c_, E.e[1][2] = roll_s_ * pitch_c_;
    E.e[2][0] = k(0), E.e[2][1] = -roll_s_, E.e[2][2] = roll_c_ * pitch_c_;
    return E;
  }

  // T_b = 1/2 m |v|^2 + v.(w x h) + 1/2 w.I w, with v, w the body's velocities in its frame.
  Expr body_kinetic(const BodyParams& p, const Vec3& v, const Vec3& w) const {
    const Expr half = k(0.5);
    const Expr wIw =
        p.I.xx * (w[0] * w[0]) + p.I.yy * (w[1] * w[1]) + p.I.zz * (w[2] * w[2]) +
        k(2.0) * (p.I.xy * (w[0] * w[1]) + p.I.xz * (w[0] * w[2]) + p.I.yz * (w[1] * w[2]));
    return half * (p.m * dot(v, v) + wIw) + dot(v, cross(w, p.h));
  }

  // dT_b/dv = m v + w x h and dT_b/dw = I w + h x v: the body's momentum, in closed form,
  // recorded as the adjoints of v and w for the reverse sweep (see coriolis()).
  void record_momentum(const BodyParams& p, const Vec3& v, const Vec3& w) {
    const Vec3 lin = p.m * v + cross(w, p.h);
    const Vec3 ang = mul(p.I, w) + cross(p.h, v);
    for (int i = 0; i < 3; ++i) {
      momentum_seeds_.emplace_back(v[i].id(), lin[i].id());
      momentum_seeds_.emplace_back(w[i].id(), ang[i].id());
    }
    body_velocities_.push_back({p, v, w});
  }

  // ---- L = T - U, link by link --------------------------------------------------------
  void lagrangian() {
    const Vec3 pdot{{xid_[0], xid_[1], xid_[2]}};
    const Vec3 phid{{xid_[3], xid_[4], xid_[5]}};
    // Body: v_B = R_WB^T p_dot, omega_B = E phi_dot; e_z (world up) seen in the body frame.
    Vec3 v = world_to_body(pdot);
    Vec3 w = mul(euler_to_body_rate(), phid);
    base_v_ = v, base_w_ = w;
    Vec3 up = up_in_body();
    Expr height = xi_[2];
    Expr T = body_kinetic(bodies_[0], v, w);
    record_momentum(bodies_[0], v, w);
    Expr U = bodies_[0].m * height + dot(up, bodies_[0].h);
    // Links: velocities in each link's frame from its parent's.
    for (int i = 0; i < n_; ++i) {
      const JointTransform& J = joints_[i];
      v = J.to_child(v + cross(w, J.origin()));
      w = J.to_child(w) + xid_[6 + i] * J.axis();
      height = height + dot(up, J.origin());
      up = J.to_child(up);
      T = T + body_kinetic(bodies_[i + 1], v, w);
      record_momentum(bodies_[i + 1], v, w);
      U = U + bodies_[i + 1].m * height + dot(up, bodies_[i + 1].h);
    }
    kinetic_ = T;
    potential_ = gravity_ * U;
    out_.kinetic = T.id();
    out_.energy = {T.id(), potential_.id()};
  }

  // ---- g = dU/dxi -----------------------------------------------------------------------
  void gravity() {
    std::vector<Id> wrt;
    for (const Expr& x : xi_) wrt.push_back(x.id());
    out_.gravity = sym::gradient(*g_, potential_.id(), wrt);
  }

  // ---- C xi_dot = d/dt (dT/dxi_dot) - dT/dxi at xi_ddot = 0 -----------------------------
  // With T = sum_b T_b(V_b) and each body's twist V_b = (v_b, w_b) = J_b(xi) xi_dot in its own
  // frame, the system's residual is the sum of the bodies' residuals pulled back by J_b:
  //   d/dt dT/dxi_dot - dT/dxi = sum_b J_b^T F_b,
  // where F_b is body b's own Euler-Lagrange residual in its body-frame quasi-velocities
  // (Kirchhoff's equations, with P = dT_b/dv and L = dT_b/dw its momentum):
  //   f = P_dot + w x P,   n = L_dot + w x L + v x P;
  // the cross products are the terms (J_b_dot - d(J_b xi_dot)/dxi)^T (P, L) that the rotating
  // frame adds (docs/derivation.md). So the residual is one reverse sweep over the velocity
  // graph seeded with the wrenches F_b, which runs tip to root as Newton-Euler's force pass.
  //
  // The bodies' angular accelerations alpha_b = w_b_dot come from forward mode on the velocity
  // graph. The accelerations of their origins a_b (in the body frame) follow in closed form:
  // the base's origin moves with p_ddot, a_B = R_WB^T p_ddot (0, or grav * e_z seen from the
  // body for the bias); a revolute joint's axis passes through its child's origin, a point
  // fixed on the parent, so a_child = X^T (a + alpha x r + w x (w x r)) with r the joint's
  // origin in the parent.
  //
  // Differentiating p = dT/dxi_dot along xi_dot instead (forward over reverse) gives the same
  // numbers at about 1.3 times the operations (1195 against 893 for the reference model); it
  // is kept as `residual`, the self-check this form is tested against.
  //
  // With `accelerating`, `along` moves xi_dot with xi_ddot too (an input) and the base's origin
  // accelerates with p_ddot as well: the residual is then inverse dynamics.
  std::vector<Id> kirchhoff_residual(const std::unordered_map<Id, Id>& along, bool lifted,
                                     bool accelerating = false) {
    std::vector<Id> angular;
    for (const BodyVelocity& b : body_velocities_)
      for (int i = 0; i < 3; ++i) angular.push_back(b.w[i].id());
    const std::vector<Id> rates = forward_derivative(*g_, angular, along);
    const Vec3 up = up_in_body();  // R_WB^T e_z
    Vec3 a = lifted ? gravity_ * up : Vec3{{k(0), k(0), k(0)}};
    if (accelerating)
      a = a +
          world_to_body({{var(Input::kXiDdot, 0), var(Input::kXiDdot, 1), var(Input::kXiDdot, 2)}});
    std::vector<std::pair<Id, Id>> seeds;
    for (size_t bi = 0; bi < body_velocities_.size(); ++bi) {
      const BodyVelocity& b = body_velocities_[bi];
      Vec3 alpha;
      for (int i = 0; i < 3; ++i) alpha[i] = Expr(g_, rates[3 * bi + i]);
      if (bi > 0) {
        const BodyVelocity& parent = body_velocities_[bi - 1];
        const JointTransform& J = joints_[bi - 1];
        const Vec3 alpha_p{{Expr(g_, rates[3 * (bi - 1)]), Expr(g_, rates[3 * (bi - 1) + 1]),
                            Expr(g_, rates[3 * (bi - 1) + 2])}};
        const Vec3& r = J.origin();
        a = J.to_child(a + cross(alpha_p, r) + cross(parent.w, cross(parent.w, r)));
      }
      const BodyParams& p = b.params;
      // P_dot = m v_dot + alpha x h and L_dot = I alpha + h x v_dot (h is constant in the body
      // frame); with P = m v + w x h, L = I w + h x v, v_dot = a - w x v and Jacobi's identity
      // for the triple h, v, w, Kirchhoff's wrench reads in the origin's acceleration:
      //   f = m a + alpha x h + w x (w x h),   n = I alpha + w x (I w) + h x a.
      const Vec3 f = p.m * a + cross(alpha, p.h) + cross(b.w, cross(b.w, p.h));
      const Vec3 n = mul(p.I, alpha) + cross(b.w, mul(p.I, b.w)) + cross(p.h, a);
      for (int i = 0; i < 3; ++i) {
        seeds.emplace_back(b.v[i].id(), f[i].id());
        seeds.emplace_back(b.w[i].id(), n[i].id());
      }
    }
    std::vector<Id> wrt;
    for (const Expr& x : xid_) wrt.push_back(x.id());
    return sym::gradient(*g_, seeds, wrt);
  }

  void coriolis() {
    const std::unordered_map<Id, Id> along_xi_dot = along_motion();
    out_.coriolis = kirchhoff_residual(along_xi_dot, false);
    // Gravity for free: g(xi) = dU/dxi = grav * B(xi) e_z (the potential is the work of
    // lifting every mass, and B's z column is the momentum of a unit vertical velocity), so
    // C xi_dot + g is the same residual evaluated with xi_ddot = grav e_z instead of 0 (as
    // Newton-Euler adds gravity as an upward acceleration of the base).
    out_.bias = kirchhoff_residual(along_xi_dot, true);
    // Inverse dynamics B xi_ddot + C xi_dot + g: the same sweep, the bodies' accelerations
    // including xi_ddot (alpha along xi -> xi_dot -> xi_ddot, a_B = R_WB^T (p_ddot + grav e_z)).
    // (With the quaternion base xi_ddot is nu_dot and the same holds: the sweep is the virtual
    // power of the bodies' wrenches along the quasi-velocities.)
    std::unordered_map<Id, Id> along_accelerating = along_xi_dot;
    for (int i = 0; i < N_; ++i) along_accelerating[xid_[i].id()] = var(Input::kXiDdot, i).id();
    out_.inverse_dynamics = kirchhoff_residual(along_accelerating, true, true);

    // p = dT/dxi_dot and dT/dxi from one reverse sweep over T, seeded with the bodies'
    // momenta; the Christoffel matrix needs p, and the self-check `residual` both.
    std::vector<Id> wrt;
    for (const Expr& x : xid_) wrt.push_back(x.id());
    for (const Expr& x : xi_) wrt.push_back(x.id());
    const std::vector<Id> grad = sym::gradient(*g_, momentum_seeds_, wrt);
    const std::vector<Id> p(grad.begin(), grad.begin() + N_);
    const std::vector<Id> p_dot = forward_derivative(*g_, p, along_xi_dot);
    out_.momentum = p;
    out_.residual.resize(N_);
    if (!quat_) {
      for (int i = 0; i < N_; ++i) out_.residual[i] = g_->sub(p_dot[i], grad[N_ + i]);
      return;
    }
    // The quaternion base: Hamel's equations in the quasi-velocities nu = (v_W, omega_B, q_dot)
    // (docs/derivation.md). p_W and the joints are coordinates: p_dot - dT/dx. omega_B is not
    // the rate of any coordinate: its row is L_dot - X T + omega x L, with X_k T the
    // derivative of T as the body turns about its own axis k (R_WB -> R_WB exp([e_k]x eps)),
    // and omega x L from the commutators [X_i, X_j] = eps_ijk X_k of those rotations.
    for (int i = 0; i < 3; ++i) out_.residual[i] = g_->sub(p_dot[i], grad[N_ + i]);
    const std::vector<Id> kin = {out_.kinetic};
    Vec3 XT, L;
    for (int a = 0; a < 3; ++a) {
      const Vec3 e{{k(a == 0), k(a == 1), k(a == 2)}};
      XT[a] = Expr(g_, forward_derivative(*g_, kin, quaternion_rate(e))[0]);
      L[a] = Expr(g_, p[3 + a]);
    }
    const Vec3 w{{xid_[3], xid_[4], xid_[5]}};
    const Vec3 wL = cross(w, L);
    for (int a = 0; a < 3; ++a)
      out_.residual[3 + a] = (Expr(g_, p_dot[3 + a]) - XT[a] + wL[a]).id();
    for (int j = 0; j < n_; ++j) out_.residual[6 + j] = g_->sub(p_dot[6 + j], grad[N_ + J0_ + j]);
  }

  // ---- g for the quaternion base: g = grav * B e_z -----------------------------------------
  // The generalised gravity force in the quasi-velocities is the momentum of a unit upward
  // velocity of the whole system times grav (each body's weight is its inertia acting on a
  // uniform acceleration grav e_z), so it is B's column of v_z scaled.
  void gravity_from_mass_matrix() {
    out_.gravity.resize(N_);
    for (int i = 0; i < N_; ++i)
      out_.gravity[i] = g_->mul(gravity_.id(), out_.mass_matrix[static_cast<size_t>(i + 2 * N_)]);
  }

  // ---- B = d^2T/dxi_dot^2, grouped into composite inertias ------------------------------
  void mass_matrix() {
    // Composite inertia of the subtree of each body, in that body's frame, tip to root.
    std::vector<BodyParams> comp(bodies_);
    for (int i = n_ - 1; i >= 0; --i) {
      const JointTransform& J = joints_[i];
      const BodyParams& c = comp[i + 1];
      BodyParams& P = comp[i];
      const Vec3 h = J.to_parent(c.h);  // child's first moment about the child's origin
      const Sym3 Ic = J.rotate_to_parent(c.I);
      const Vec3& r = J.origin();
      const Expr rh = dot(r, h);
      const Expr rr = dot(r, r);
      P.m = P.m + c.m;
      P.h = P.h + h + c.m * r;
      // I about the parent origin = R I_c R^T + m (|r|^2 I3 - r r^T) - (h r^T + r h^T) + 2 (r.h) I3
      auto shift = [&](int a, int b) {
        Expr e = c.m * ((a == b ? rr : k(0)) - r[a] * r[b]) - (h[a] * r[b] + r[a] * h[b]);
        if (a == b) e = e + k(2.0) * rh;
        return e;
      };
      P.I.xx = P.I.xx + Ic.xx + shift(0, 0);
      P.I.xy = P.I.xy + Ic.xy + shift(0, 1);
      P.I.xz = P.I.xz + Ic.xz + shift(0, 2);
      P.I.yy = P.I.yy + Ic.yy + shift(1, 1);
      P.I.yz = P.I.yz + Ic.yz + shift(1, 2);
      P.I.zz = P.I.zz + Ic.zz + shift(2, 2);
    }

    std::vector<Expr> B(static_cast<size_t>(N_ * N_), k(0));
    auto set = [&](int r, int c, Expr e) {
      B[static_cast<size_t>(r + N_ * c)] = e;
      B[static_cast<size_t>(c + N_ * r)] = e;
    };
    const Mat3 E = euler_to_body_rate();
    // Columns of the arm joints: the momentum (L about the origin, P) of subtree j moving
    // with a unit rate of joint j, carried toward the root; B_kj = axis_k . L in frame k.
    for (int j = 0; j < n_; ++j) {
      const Vec3& a = joints_[j].axis();
      Vec3 L = mul(comp[j + 1].I, a);
      Vec3 P = cross(a, comp[j + 1].h);
      set(6 + j, 6 + j, dot(a, L));
      for (int kk = j - 1; kk >= -1; --kk) {
        const JointTransform& J = joints_[kk + 1];
        P = J.to_parent(P);
        L = J.to_parent(L) + cross(J.origin(), P);
        if (kk >= 0) set(6 + kk, 6 + j, dot(joints_[kk].axis(), L));
      }
      // Base: v_B = R^T p_dot pairs with P, omega_B = E phi_dot with L.
      joint_L0_.push_back(L), joint_P0_.push_back(P);
      const Vec3 Pw = body_to_world(P);
      const Vec3 Lphi = mul_transpose(E, L);
      for (int r = 0; r < 3; ++r) {
        set(r, 6 + j, Pw[r]);
        set(3 + r, 6 + j, Lphi[r]);
      }
    }
    // Base block: B_pp = M I3, B_pphi = -R [H]x E, B_phiphi = E^T J E.
    const BodyParams& all = comp[0];
    composite_ = all;
    // The system's momentum in the body frame, mu_B = M(q) nu restricted to the body rows:
    // the composite body moving with (w_B, v_B), plus each joint's unit-motion momentum.
    system_L_ = mul(all.I, base_w_) + cross(all.h, base_v_);
    system_P_ = all.m * base_v_ + cross(base_w_, all.h);
    for (int j = 0; j < n_; ++j) {
      system_L_ = system_L_ + xid_[6 + j] * joint_L0_[j];
      system_P_ = system_P_ + xid_[6 + j] * joint_P0_[j];
    }
    for (int r = 0; r < 3; ++r) set(r, r, all.m);
    for (int c = 0; c < 3; ++c) {
      const Vec3 Ec{{E.e[0][c], E.e[1][c], E.e[2][c]}};
      const Vec3 col = body_to_world(cross(Ec, all.h));  // -[H]x E_c = E_c x H
      for (int r = 0; r < 3; ++r) set(r, 3 + c, col[r]);
      const Vec3 JEc = mul(all.I, Ec);
      for (int r = 0; r <= c; ++r) {
        const Vec3 Er{{E.e[0][r], E.e[1][r], E.e[2][r]}};
        set(3 + r, 3 + c, dot(Er, JEc));
      }
    }
    out_.mass_matrix.clear();
    for (const Expr& e : B) out_.mass_matrix.push_back(e.id());
  }

  // dp/d(phi_k) for a body angle, without differentiating the whole momentum graph. With the
  // body-frame velocity nu = (w_B, v_B, q_dot) = S(phi) xi_dot, T = 1/2 nu^T M(q) nu and M
  // does not depend on the body's pose, so p = S^T M nu gives
  //   dp/dphi_k = (dS/dphi_k)^T mu + S^T M (dS/dphi_k xi_dot),   mu = M nu,
  // mu being the system's momentum in the body frame (from the reverse sweep) and M's body
  // columns the composite inertia of the whole system and the joints' unit-motion momenta
  // (from the composite-inertia pass).
  std::vector<Id> momentum_derivative_in_angle(int k) {
    const std::unordered_map<Id, Id> along = {{xi_[k].id(), g_->one()}};
    std::vector<Id> col(static_cast<size_t>(N_), g_->zero());
    // (dS/dphi_k)^T mu: R_WB X and E^T Y differentiated for placeholders X, Y, which then
    // become the momentum (held fixed under the derivative).
    const Mat3 E = euler_to_body_rate();
    Vec3 X, Y;
    std::unordered_map<Id, Id> fill;
    for (int i = 0; i < 3; ++i) {
      X[i] = var(Input::kAux, i), Y[i] = var(Input::kAux, 3 + i);
      fill[X[i].id()] = system_P_[i].id(), fill[Y[i].id()] = system_L_[i].id();
    }
    const Vec3 RX = body_to_world(X);
    const Vec3 EY = mul_transpose(E, Y);
    std::vector<Id> pose_part;
    for (int i = 0; i < 3; ++i) pose_part.push_back(RX[i].id());
    for (int i = 0; i < 3; ++i) pose_part.push_back(EY[i].id());
    const std::vector<Id> d_pose = substitute(*g_, forward_derivative(*g_, pose_part, along), fill);
    // dS/dphi_k xi_dot = (d w_B, d v_B) / d phi_k.
    std::vector<Id> nu;
    for (int i = 0; i < 3; ++i) nu.push_back(base_w_[i].id());
    for (int i = 0; i < 3; ++i) nu.push_back(base_v_[i].id());
    const std::vector<Id> d_nu = forward_derivative(*g_, nu, along);
    const Vec3 dw{{Expr(g_, d_nu[0]), Expr(g_, d_nu[1]), Expr(g_, d_nu[2])}};
    const Vec3 dv{{Expr(g_, d_nu[3]), Expr(g_, d_nu[4]), Expr(g_, d_nu[5])}};
    // M (dS/dphi_k xi_dot): the composite body's momentum, and each joint's coupling.
    const Vec3 L = mul(composite_.I, dw) + cross(composite_.h, dv);
    const Vec3 P = composite_.m * dv + cross(dw, composite_.h);
    const Vec3 PwM = body_to_world(P);
    const Vec3 LphiM = mul_transpose(E, L);
    for (int i = 0; i < 3; ++i) {
      col[i] = g_->add(d_pose[i], PwM[i].id());
      col[3 + i] = g_->add(d_pose[3 + i], LphiM[i].id());
    }
    for (int j = 0; j < n_; ++j) col[6 + j] = (dot(joint_L0_[j], dw) + dot(joint_P0_[j], dv)).id();
    return col;
  }

  // ---- Christoffel C = 1/2 (B_dot + D - D^T), D_ij = d p_i / d xi_j ----------------------
  // The assembly both bases share, from B's rate and D (both column-major N x N).
  void christoffel(const std::vector<Id>& B_dot, const std::vector<Id>& D) {
    const Id half = g_->constant(0.5);
    out_.coriolis_matrix.resize(static_cast<size_t>(N_ * N_));
    for (int j = 0; j < N_; ++j)
      for (int i = 0; i < N_; ++i) {
        const size_t ij = static_cast<size_t>(i + N_ * j), ji = static_cast<size_t>(j + N_ * i);
        out_.coriolis_matrix[ij] = g_->mul(half, g_->add(B_dot[ij], g_->sub(D[ij], D[ji])));
      }
  }

  void coriolis_matrix() {
    std::unordered_map<Id, Id> along_xi_dot;
    for (int i = 0; i < N_; ++i) along_xi_dot[xi_[i].id()] = xid_[i].id();
    const std::vector<Id> B_dot = forward_derivative(*g_, out_.mass_matrix, along_xi_dot);
    std::vector<Id> D(static_cast<size_t>(N_ * N_), g_->zero());
    for (int j = 3; j < N_; ++j) {
      const std::vector<Id> col =
          j < 6 ? momentum_derivative_in_angle(j)
                : forward_derivative(*g_, out_.momentum, {{xi_[j].id(), g_->one()}});
      for (int i = 0; i < N_; ++i) D[static_cast<size_t>(i + N_ * j)] = col[i];
    }
    christoffel(B_dot, D);
  }

  // ---- C for the quaternion base ----------------------------------------------------------
  // With p = B nu the quasi-momentum and D_ij = X_j p_i its derivative along configuration
  // direction j (held nu fixed; X_j = d/dp_W, the body's turn about its axis j - 3, or
  // d/dq), Hamel's equations give C nu = D nu - 1/2 D^T nu + (omega x L in the omega rows), and
  //   C = 1/2 (B_dot + D - D^T) - [L]x (omega block)
  // has B_dot - 2C = D^T - D + 2 [L]x (omega block), skew-symmetric (docs/derivation.md).
  void coriolis_matrix_quaternion() {
    const std::vector<Id> B_dot = forward_derivative(*g_, out_.mass_matrix, along_motion());
    std::vector<Id> D(static_cast<size_t>(N_ * N_), g_->zero());
    for (int j = 3; j < N_; ++j) {
      std::unordered_map<Id, Id> direction;
      if (j < 6) {
        direction = quaternion_rate({{k(j == 3), k(j == 4), k(j == 5)}});
      } else {
        direction = {{xi_[J0_ + j - 6].id(), g_->one()}};
      }
      const std::vector<Id> col = forward_derivative(*g_, out_.momentum, direction);
      for (int i = 0; i < N_; ++i) D[static_cast<size_t>(i + N_ * j)] = col[i];
    }
    christoffel(B_dot, D);
    // - [L]x, L = p's omega rows: [L]x = [[0, -L2, L1], [L2, 0, -L0], [-L1, L0, 0]].
    const std::vector<Id>& p = out_.momentum;
    auto sub_at = [&](int r, int c, Id e) {
      Id& x = out_.coriolis_matrix[static_cast<size_t>(3 + r + N_ * (3 + c))];
      x = g_->sub(x, e);
    };
    sub_at(0, 1, g_->neg(p[5])), sub_at(0, 2, p[4]);
    sub_at(1, 0, p[5]), sub_at(1, 2, g_->neg(p[3]));
    sub_at(2, 0, g_->neg(p[4])), sub_at(2, 1, p[3]);
  }

  // ---- Kinematics for the controllers and the visual servo ------------------------------
  void kinematics() {
    // R_WB, column by column.
    Mat3 R_WB;
    for (int c = 0; c < 3; ++c) {
      Vec3 ec{{k(c == 0), k(c == 1), k(c == 2)}};
      const Vec3 col = body_to_world(ec);
      for (int r = 0; r < 3; ++r) R_WB.e[r][c] = col[r];
    }
    push(out_.body_rotation, R_WB);

    // Arm forward kinematics in the body frame, then the end effector.
    Mat3 R_BL = k33(Eigen::Matrix3d::Identity());
    Vec3 p_BL = k3(Eigen::Vector3d::Zero());
    for (int i = 0; i < n_; ++i) {
      p_BL = p_BL + mul(R_BL, joints_[i].origin());
      R_BL = mul(R_BL, joints_[i].rotation());
    }
    const Mat3 R_BE = mul(R_BL, k33(model_.X_tip_ee.R));
    const Vec3 p_BE = p_BL + mul(R_BL, k3(model_.X_tip_ee.p));
    const Vec3 p_WE = Vec3{{xi_[0], xi_[1], xi_[2]}} + body_to_world(p_BE);
    for (int r = 0; r < 3; ++r) out_.ee_position.push_back(p_WE[r].id());
    push(out_.ee_rotation, mul(R_WB, R_BE));

    // The camera frame {Rs} in the world: p_WS = p_WB + R_WB p_BS, R_WS = R_WB R_BS.
    const Mat3 R_BS = k33(model_.X_base_camera.R);
    const Vec3 p_BS = k3(model_.X_base_camera.p);
    const Vec3 p_WS = Vec3{{xi_[0], xi_[1], xi_[2]}} + body_to_world(p_BS);
    for (int r = 0; r < 3; ++r) out_.camera_position.push_back(p_WS[r].id());
    push(out_.camera_rotation, mul(R_WB, R_BS));

    // Part points in the camera frame: p_S = R_BS^T (p_BE + R_BE r - p_BS), and dp_S/dq.
    for (const Eigen::Vector3d& r : model_.part_points_ee) {
      const Vec3 p_S = mul_transpose(R_BS, p_BE + mul(R_BE, k3(r)) - p_BS);
      for (int i = 0; i < 3; ++i) out_.part_points.push_back(p_S[i].id());
    }
    for (int j = 0; j < n_; ++j) {
      const std::vector<Id> col =
          forward_derivative(*g_, out_.part_points, {{xi_[J0_ + j].id(), g_->one()}});
      out_.part_jacobian.insert(out_.part_jacobian.end(), col.begin(), col.end());
    }

    if (quat_) return;  // no Euler angles, no Euler rate matrix
    // T(phi): omega_W = Rz Ry e_x roll_dot + Rz e_y pitch_dot + e_z yaw_dot.
    Mat3 T;
    T.e[0][0] = yaw_c_ * pitch_c_, T.e[0][1] = -yaw_s_, T.e[0][2] = k(0);
    T.e[1][0] = yaw_s_ * pitch_c_, T.e[1][1] = yaw_c_, T.e[1][2] = k(0);
    T.e[2][0] = -pitch_s_, T.e[2][1] = k(0), T.e[2][2] = k(1);
    push(out_.euler_rate, T);
    std::unordered_map<Id, Id> along_xi_dot;
    for (int i = 3; i < 6; ++i) along_xi_dot[xi_[i].id()] = xid_[i].id();
    out_.euler_rate_dot = forward_derivative(*g_, out_.euler_rate, along_xi_dot);
  }

  static void push(std::vector<Id>& out, const Mat3& M) {  // column-major
    for (int c = 0; c < 3; ++c)
      for (int r = 0; r < 3; ++r) out.push_back(M.e[r][c].id());
  }

  const Model& model_;
  SymbolicModel& out_;
  Graph* g_;
  int n_ = 0, N_ = 0;
  bool quat_ = false;  // the quaternion base (else ZYX Euler angles)
  int J0_ = 6;         // xi's index of the first joint
  Mat3 R_;             // R_WB(q), quaternion base only
  std::vector<Expr> xi_, xid_;
  std::vector<JointTransform> joints_;
  std::vector<BodyParams> bodies_;
  Expr gravity_, kinetic_, potential_;
  std::vector<std::pair<Id, Id>> momentum_seeds_;
  struct BodyVelocity {
    BodyParams params;
    Vec3 v, w;  // the body's twist in its own frame
  };
  std::vector<BodyVelocity> body_velocities_;
  Vec3 base_v_, base_w_;                   // v_B, w_B: the body's velocity in its frame
  Vec3 system_L_, system_P_;               // the system's momentum in the body frame
  BodyParams composite_;                   // the whole system as one body, in the body frame
  std::vector<Vec3> joint_L0_, joint_P0_;  // each joint's unit-motion momentum, body frame
  Expr roll_s_, roll_c_, pitch_s_, pitch_c_, yaw_s_, yaw_c_;
};

}  // namespace

SymbolicModel derive(const Model& model) {
  SymbolicModel sm;
  Deriver(model, sm).run();
  return sm;
}

std::vector<Id> kinetic_hessian(SymbolicModel& sm) {
  Graph& g = sm.graph;
  std::vector<Id> H(static_cast<size_t>(sm.dof * sm.dof));
  for (int k = 0; k < sm.dof; ++k) {
    const Id xdk = g.variable(Input::kXiDot, k);
    const std::vector<Id> col = forward_derivative(g, sm.momentum, {{xdk, g.one()}});
    for (int i = 0; i < sm.dof; ++i) H[static_cast<size_t>(i + sm.dof * k)] = col[i];
  }
  return H;
}

}  // namespace ars::gen::sym
