// The single-precision instantiation (ars-gen --float, ars_add_model(... FLOAT)) against the
// double kernels of the same model, z1_quad (generated at build time from unitree_z1.urdf).
// The float kernels are the same straight-line code, so they must agree to what single
// precision allows: a hundred float epsilons of each output's scale for the kernels, more
// for forward dynamics, whose solve amplifies rounding by B's condition number (near gimbal
// lock beyond float's reach: the kernel must then refuse). A wrong literal, a wrong trig
// function or a kernel wired to the wrong graph is off by orders of magnitude more.
#include "model_kernels.hpp"
#include "support/random_states.hpp"

#include "z1_quad_float.h"

#include <Eigen/SVD>
#include <catch2/catch.hpp>

#include <limits>
#include <vector>

using ars::test::Kernels;

namespace {

std::vector<float> to_float(const double* x, int n) {
  std::vector<float> f(static_cast<size_t>(n));
  for (int i = 0; i < n; ++i) f[static_cast<size_t>(i)] = static_cast<float>(x[i]);
  return f;
}

// max |a - b| over max(|b|_inf, floor): the error relative to the output's own scale.
double relative_error(const std::vector<float>& a, const double* b, int n, double floor = 1e-12) {
  double err = 0, scale = floor;
  for (int i = 0; i < n; ++i) {
    err = std::max(err, std::abs(static_cast<double>(a[static_cast<size_t>(i)]) - b[i]));
    scale = std::max(scale, std::abs(b[i]));
  }
  return err / scale;
}

}  // namespace

TEST_CASE("float kernels agree with the double kernels to single precision", "[generated][float]") {
  const Kernels k(ars::test::generated_model("z1_quad"));
  constexpr int N = ARS_Z1_QUAD_DOF, P = ARS_Z1_QUAD_NUM_PARAMS, M = ARS_Z1_QUAD_NUM_POINTS,
                n = ARS_Z1_QUAD_NUM_JOINTS;
  const double eps = std::numeric_limits<float>::epsilon();  // 1.2e-7

  // default_parameters_f is default_parameters rounded to float, entry by entry.
  const std::vector<double> theta = k.default_parameters();
  std::vector<float> theta_f(P);
  ars_z1_quad_default_parameters_f(theta_f.data());
  for (int i = 0; i < P; ++i)
    CHECK(theta_f[static_cast<size_t>(i)] == static_cast<float>(theta[i]));

  double worst_kernel = 0, worst_fd = 0;
  int solved = 0, refused = 0;
  for (const ars::test::TestState& s : ars::test::test_states(k.model(), 41, 20)) {
    if (s.singular) continue;  // forward dynamics is undefined there
    INFO(s.name);
    // The same inputs in both precisions: the double kernels see the float-rounded values.
    const std::vector<float> xi_f = to_float(s.xi.data(), N),
                             xi_dot_f = to_float(s.xi_dot.data(), N);
    Eigen::VectorXd xi(N), xi_dot(N);
    for (int i = 0; i < N; ++i)
      xi[i] = xi_f[static_cast<size_t>(i)], xi_dot[i] = xi_dot_f[static_cast<size_t>(i)];
    std::vector<double> th(theta.begin(), theta.end());
    for (int i = 0; i < P; ++i) th[static_cast<size_t>(i)] = theta_f[static_cast<size_t>(i)];

    auto check = [&](const char* what, const std::vector<float>& f, const Eigen::MatrixXd& d) {
      const double e = relative_error(f, d.data(), static_cast<int>(d.size()));
      INFO(what << ": relative error " << e);
      CHECK(e < 100 * eps);
      worst_kernel = std::max(worst_kernel, e);
    };
    std::vector<float> B(N * N), c(N), C(N * N), g(N), h(N);
    ars_z1_quad_mass_matrix_f(theta_f.data(), xi_f.data(), B.data());
    ars_z1_quad_coriolis_f(theta_f.data(), xi_f.data(), xi_dot_f.data(), c.data());
    ars_z1_quad_coriolis_matrix_f(theta_f.data(), xi_f.data(), xi_dot_f.data(), C.data());
    ars_z1_quad_gravity_f(theta_f.data(), xi_f.data(), g.data());
    ars_z1_quad_bias_f(theta_f.data(), xi_f.data(), xi_dot_f.data(), h.data());
    check("B", B, k.mass_matrix(th, xi));
    check("C xi_dot", c, k.coriolis(th, xi, xi_dot));
    check("C", C, k.coriolis_matrix(th, xi, xi_dot));
    check("g", g, k.gravity(th, xi));
    check("C xi_dot + g", h, k.bias(th, xi, xi_dot));

    std::vector<float> p(3), R(9), pS(3 * M), J(3 * M * n);
    ars_z1_quad_ee_pose_f(xi_f.data(), p.data(), R.data());
    const Eigen::Matrix4d X = k.ee_pose(xi);
    check("p_WE", p, X.topRightCorner<3, 1>());
    check("R_WE", R, X.topLeftCorner<3, 3>());
    if (M > 0) {
      ars_z1_quad_part_points_camera_f(xi_f.data(), pS.data());
      ars_z1_quad_part_jacobian_camera_f(xi_f.data(), J.data());
      Eigen::MatrixXd pS_d(3, M), J_d(3 * M, n);
      k.table().part_points_camera(xi.data(), pS_d.data());
      k.table().part_jacobian_camera(xi.data(), J_d.data());
      check("p_S", pS, pS_d);
      check("dp_S/dq", J, J_d);
    }

    // Forward dynamics at a hover-like input: gravity compensated plus a random excess.
    ars::test::Rng rng(7);
    const Eigen::VectorXd u_bar = k.gravity(th, xi) + rng.uniform(N, -1.0, 1.0);
    const std::vector<float> u_f = to_float(u_bar.data(), N);
    Eigen::VectorXd u(N);
    for (int i = 0; i < N; ++i) u[i] = u_f[static_cast<size_t>(i)];
    Eigen::VectorXd a_d;
    REQUIRE(k.forward_dynamics(th, xi, xi_dot, u, a_d) == 0);
    // The solve's rounding grows with B's condition number: bound the error by it.
    const Eigen::MatrixXd Bd = k.mass_matrix(th, xi);
    const Eigen::VectorXd sv = Eigen::JacobiSVD<Eigen::MatrixXd>(Bd).singularValues();
    const double cond = sv(0) / sv(sv.size() - 1);
    std::vector<float> a_f(N);
    const int status = ars_z1_quad_forward_dynamics_f(theta_f.data(), xi_f.data(), xi_dot_f.data(),
                                                      u_f.data(), a_f.data());
    INFO("cond(B) " << cond << ", float status " << status);
    if (status != 0) {
      // Near gimbal lock B's condition number is beyond what float resolves; the kernel must
      // then say that B is not positive definite (1), not return numbers. Only there.
      CHECK(status == 1);
      CHECK(cond * eps > 1e-2);
      ++refused;
      continue;
    }
    const double e = relative_error(a_f, a_d.data(), N);
    INFO("forward dynamics: relative error " << e);
    CHECK(e < eps * cond);
    worst_fd = std::max(worst_fd, e / cond);
    ++solved;
  }
  CHECK(solved >= 20);  // every random state and the well-conditioned special ones
  // Recorded for the README: the largest errors seen, in float epsilons.
  WARN("float kernels: worst relative error " << worst_kernel / eps << " eps; forward dynamics "
                                              << worst_fd / eps << " eps x cond(B) in " << solved
                                              << " states, B reported not positive "
                                              << "definite in float in " << refused);
}

TEST_CASE("float inverse dynamics, its derivatives and the regressors agree with the double ones",
          "[generated][float][derivatives]") {
  const Kernels k(ars::test::generated_model("z1_quad"));
  const ars_kernels& t = k.table();
  constexpr int N = ARS_Z1_QUAD_DOF, P = ARS_Z1_QUAD_NUM_PARAMS, r = ARS_Z1_QUAD_NUM_BASE_PARAMS;
  const double eps = std::numeric_limits<float>::epsilon();
  ars::test::Rng rng(14);
  std::vector<float> theta_f(P);
  ars_z1_quad_default_parameters_f(theta_f.data());
  std::vector<double> th(theta_f.begin(), theta_f.end());
  std::vector<float> theta_b_f(r);
  std::vector<double> theta_b(r);
  ars_z1_quad_base_parameters_f(theta_f.data(), theta_b_f.data());
  t.base_parameters(th.data(), theta_b.data());
  CHECK(relative_error(theta_b_f, theta_b.data(), r) < 100 * eps);
  for (int trial = 0; trial < 6; ++trial) {
    const Eigen::VectorXd x0 = ars::test::random_configuration(k.model(), rng),
                          v0 = ars::test::random_velocity(k.model(), rng),
                          a0 = rng.uniform(N, -3.0, 3.0);
    const std::vector<float> xi_f = to_float(x0.data(), N), xi_dot_f = to_float(v0.data(), N),
                             xi_ddot_f = to_float(a0.data(), N);
    const std::vector<double> xi(xi_f.begin(), xi_f.end()),
        xi_dot(xi_dot_f.begin(), xi_dot_f.end()), xi_ddot(xi_ddot_f.begin(), xi_ddot_f.end());
    std::vector<float> tau_f(N), dq_f(N * N), dv_f(N * N), Y_f(N * P), Yb_f(N * r);
    std::vector<double> tau(N), dq(N * N), dv(N * N), Y(N * P), Yb(N * r);
    ars_z1_quad_inverse_dynamics_f(theta_f.data(), xi_f.data(), xi_dot_f.data(), xi_ddot_f.data(),
                                   tau_f.data());
    t.inverse_dynamics(th.data(), xi.data(), xi_dot.data(), xi_ddot.data(), tau.data());
    ars_z1_quad_inverse_dynamics_derivatives_f(theta_f.data(), xi_f.data(), xi_dot_f.data(),
                                               xi_ddot_f.data(), dq_f.data(), dv_f.data());
    t.inverse_dynamics_derivatives(th.data(), xi.data(), xi_dot.data(), xi_ddot.data(), dq.data(),
                                   dv.data());
    ars_z1_quad_regressor_f(theta_f.data(), xi_f.data(), xi_dot_f.data(), xi_ddot_f.data(),
                            Y_f.data());
    t.regressor(th.data(), xi.data(), xi_dot.data(), xi_ddot.data(), Y.data());
    ars_z1_quad_base_regressor_f(theta_f.data(), xi_f.data(), xi_dot_f.data(), xi_ddot_f.data(),
                                 Yb_f.data());
    t.base_regressor(th.data(), xi.data(), xi_dot.data(), xi_ddot.data(), Yb.data());
    CHECK(relative_error(tau_f, tau.data(), N) < 100 * eps);
    CHECK(relative_error(dq_f, dq.data(), N * N) < 100 * eps);
    CHECK(relative_error(dv_f, dv.data(), N * N) < 100 * eps);
    CHECK(relative_error(Y_f, Y.data(), N * P) < 100 * eps);
    CHECK(relative_error(Yb_f, Yb.data(), N * r) < 100 * eps);
  }
}
