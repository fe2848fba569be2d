// The controller against the equations it implements: the frame of eq. (17), the Euler
// convention of T, the torque law (27) against its literal B^-1 form, and the inner loop's
// closed-loop dynamics eta_dot = -K_r eta_tilde - alpha_r sigma_r on the nominal model.
#include "runtime/backstepping.hpp"

#include "reference.h"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

#include <random>

using namespace ars::runtime;

namespace {

const ars_kernels* K() { return ars_reference_kernels(); }

Eigen::Matrix3d rotation(const Eigen::VectorXd& xi) {
  Eigen::Matrix3d R;
  K()->body_rotation(xi.data(), R.data());
  return R;
}
Eigen::Matrix3d euler_T(const Eigen::VectorXd& xi) {
  Eigen::Matrix3d T;
  K()->euler_rate_matrix(xi.data(), T.data());
  return T;
}
Eigen::Vector3d unskew(const Eigen::Matrix3d& S) {
  return Eigen::Vector3d(S(2, 1) - S(1, 2), S(0, 2) - S(2, 0), S(1, 0) - S(0, 1)) / 2;
}

// A random state away from the pitch singularity (fixed seed).
struct RandomState {
  Eigen::VectorXd xi, xi_dot;
};
RandomState random_state(std::mt19937& rng) {
  std::uniform_real_distribution<double> U(-1, 1);
  RandomState s{Eigen::VectorXd(11), Eigen::VectorXd(11)};
  for (int i = 0; i < 11; ++i) s.xi(i) = U(rng), s.xi_dot(i) = U(rng);
  s.xi(4) *= 1.2;  // pitch within +-69 deg
  return s;
}

Measurement measure(const RandomState& s) {
  Measurement m(5);
  m.phi = s.xi.segment<3>(3);
  m.omega_B = rotation(s.xi).transpose() * euler_T(s.xi) * s.xi_dot.segment<3>(3);
  m.v_W = s.xi_dot.head<3>();
  m.q = s.xi.tail(5);
  m.q_dot = s.xi_dot.tail(5);
  return m;
}

}  // namespace

TEST_CASE("T is the world-frame Euler-rate matrix: [omega_W]x = R_dot R^T",
          "[backstepping][frames]") {
  // Central differences of R_WB along xi_dot: O(h^2) = 1e-10 with h = 1e-5.
  std::mt19937 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    const RandomState s = random_state(rng);
    const double h = 1e-5;
    const Eigen::Matrix3d R_dot =
        (rotation(s.xi + h * s.xi_dot) - rotation(s.xi - h * s.xi_dot)) / (2 * h);
    const Eigen::Vector3d omega_W = unskew(R_dot * rotation(s.xi).transpose());
    CHECK((euler_T(s.xi) * s.xi_dot.segment<3>(3) - omega_W).norm() < 1e-8);
    // ... and not the body-frame one (which would be R^T omega_W).
    const Eigen::Vector3d omega_B = unskew(rotation(s.xi).transpose() * R_dot);
    CHECK((rotation(s.xi) * omega_B - omega_W).norm() < 1e-8);
  }
}

TEST_CASE("eq. (17): omega in {Rs} is R_SB omega_B = (-wx, wy, -wz) for sRu = diag(-1, 1, -1)",
          "[backstepping][frames]") {
  // The camera frame rotates with the body: omega_S = unskew(R_WS^T R_WS_dot) with
  // R_WS = R_WB R_BS. The paper's "(-wx wy wz)" fails this; (-wx, wy, -wz) passes.
  std::mt19937 rng(17);
  const Eigen::Matrix3d R_BS = ControllerOptions{}.R_BS;
  CHECK(R_BS == Eigen::Matrix3d(Eigen::Vector3d(-1, 1, -1).asDiagonal()));
  for (int trial = 0; trial < 20; ++trial) {
    const RandomState s = random_state(rng);
    const double h = 1e-5;
    const Eigen::Matrix3d R_WS_dot =
        (rotation(s.xi + h * s.xi_dot) - rotation(s.xi - h * s.xi_dot)) * R_BS / (2 * h);
    const Eigen::Vector3d omega_S = unskew((rotation(s.xi) * R_BS).transpose() * R_WS_dot);
    const Eigen::Vector3d w = measure(s).omega_B;
    CHECK((omega_S - Eigen::Vector3d(-w.x(), w.y(), -w.z())).norm() < 1e-8);
    CHECK((omega_S - Eigen::Vector3d(-w.x(), w.y(), w.z())).norm() > 1e-3);  // the typo

    // The controller's eta uses this omega_S.
    BacksteppingController c(Model(K()), Gains::paper_velocity_control());
    c.reset(measure(s));
    c.step(measure(s), Reference(5));
    CHECK((c.state().eta.head<3>() - omega_S).norm() < 1e-8);
  }
}

TEST_CASE("eq. (27) as computed equals its literal form with B^-1, A and G", "[backstepping]") {
  // The controller evaluates (27) through the Schur complement (no B^-1); here it is
  // re-evaluated literally: tau = A^-1 b + A^-1 G (-K_r eta_tilde - alpha_r sigma_r).
  std::mt19937 rng(3);
  for (int trial = 0; trial < 10; ++trial) {
    const RandomState s = random_state(rng);
    const Measurement m = measure(s);
    Reference ref(5);
    ref.v_W << 0.3, -0.2, 0.1;
    ref.omega_z_W = 0.2;
    ref.q_dot << 0.1, -0.2, 0.3, -0.1, 0.2;
    BacksteppingController c(Model(K()), Gains::paper_velocity_control());
    c.reset(m);
    for (int k = 0; k < 5; ++k) c.step(m, ref);  // non-zero integrals
    const Eigen::VectorXd sigma_r = c.state().sigma_r;
    const double u_before = c.state().u;
    c.step(m, ref);
    const ControllerState& st = c.state();

    // The literal evaluation.
    const Eigen::VectorXd& theta = c.model().theta();
    Eigen::VectorXd xi = s.xi, xi_dot = s.xi_dot;
    xi.head<3>().setZero();
    Eigen::MatrixXd B(11, 11);
    Eigen::VectorXd h_bias(11);
    K()->mass_matrix(theta.data(), xi.data(), B.data());
    K()->bias(theta.data(), xi.data(), xi_dot.data(), h_bias.data());
    const Eigen::MatrixXd Bi = B.inverse();
    const Eigen::VectorXd h = Bi * h_bias;
    Eigen::Matrix3d T_dot;
    K()->euler_rate_matrix_dot(xi.data(), xi_dot.data(), T_dot.data());
    const Eigen::Matrix3d T = euler_T(xi), Ti = T.inverse(), R = rotation(xi);
    const Eigen::Matrix3d R_WS = R * ControllerOptions{}.R_BS;
    const Eigen::Vector3d omega_S = R_WS.transpose() * (T * xi_dot.segment<3>(3));
    const double u = st.u;  // the thrust applied with this torque
    const Eigen::Vector3d f = u * R * Eigen::Vector3d::UnitZ();
    Eigen::VectorXd b(8);
    b.head<3>() = h.segment<3>(3) - Ti * T_dot * Ti * R_WS * omega_S - Bi.block(3, 0, 3, 3) * f;
    b.tail(5) = h.tail(5) - Bi.block(6, 0, 5, 3) * f;
    const Eigen::MatrixXd A = Bi.bottomRightCorner(8, 8);
    Eigen::MatrixXd G = Eigen::MatrixXd::Identity(8, 8);
    G.topLeftCorner(3, 3) = Ti * R_WS;
    const Gains g = Gains::paper_velocity_control();
    const Eigen::VectorXd v =
        -g.inner.K_r.cwiseProduct(st.eta_tilde) - g.inner.alpha_r.cwiseProduct(sigma_r);
    const Eigen::VectorXd tau = A.inverse() * b + A.inverse() * G * v;
    // Tolerance: both are O(1e-16 cond(B)) ~ 1e-11 relative; the torques are O(1).
    CHECK((st.tau - tau).norm() < 1e-9 * (1 + tau.norm()));
    CHECK(u == Approx(u_before + 1e-3 * st.u_dot_star).epsilon(1e-15));
  }
}

TEST_CASE("on the nominal model the inner loop gives eta_dot = -K_r eta_tilde - alpha_r sigma_r",
          "[backstepping]") {
  // Apply the controller's u_bar to its own model's forward dynamics and differentiate eta:
  // omega_S_dot = R_SW (T_dot phi_dot + T phi_ddot) (the R_SW_dot term is omega_S x omega_S = 0).
  std::mt19937 rng(5);
  for (int trial = 0; trial < 10; ++trial) {
    const RandomState s = random_state(rng);
    const Measurement m = measure(s);
    Reference ref(5);
    ref.q_dot << 0.1, -0.2, 0.3, -0.1, 0.2;
    ref.v_W << 0.1, 0.2, -0.1;
    BacksteppingController c(Model(K()), Gains::paper_velocity_control());
    c.reset(m);
    for (int k = 0; k < 3; ++k) c.step(m, ref);
    const Eigen::VectorXd sigma_r = c.state().sigma_r;
    const Eigen::VectorXd u_bar = c.step(m, ref);
    const ControllerState& st = c.state();

    Eigen::VectorXd xi = s.xi, xi_ddot(11);
    REQUIRE(K()->forward_dynamics(c.model().theta().data(), xi.data(), s.xi_dot.data(),
                                  u_bar.data(), xi_ddot.data()) == 0);
    Eigen::Matrix3d T_dot;
    K()->euler_rate_matrix_dot(xi.data(), s.xi_dot.data(), T_dot.data());
    const Eigen::Matrix3d R_SW = (rotation(xi) * ControllerOptions{}.R_BS).transpose();
    Eigen::VectorXd eta_dot(8);
    eta_dot.head<3>() =
        R_SW * (T_dot * s.xi_dot.segment<3>(3) + euler_T(xi) * xi_ddot.segment<3>(3));
    eta_dot.tail(5) = xi_ddot.tail(5);
    const Gains g = Gains::paper_velocity_control();
    const Eigen::VectorXd expected =
        -g.inner.K_r.cwiseProduct(st.eta_tilde) - g.inner.alpha_r.cwiseProduct(sigma_r);
    // Exact up to round-off amplified by cond(B) ~ 1e5: 1e-8 relative.
    CHECK((eta_dot - expected).norm() < 1e-8 * (1 + expected.norm()));

    // And the translational part realises u R_WB e3 with the integrated thrust.
    CHECK((u_bar.head<3>() - st.u * rotation(xi) * Eigen::Vector3d::UnitZ()).norm() < 1e-12);
  }
}

TEST_CASE("eq. (15): R_WB^T F* = (u wy*, -u wx*, u_dot*) and the yaw reference is about W's z",
          "[backstepping]") {
  std::mt19937 rng(11);
  const RandomState s = random_state(rng);
  const Measurement m = measure(s);
  Reference ref(5);
  ref.v_W << 0.4, -0.3, 0.2;
  ref.omega_z_W = 0.25;
  BacksteppingController c(Model(K()), Gains::paper_visual_servo());
  c.reset(m);
  const double u = c.state().u;
  c.step(m, ref);
  const ControllerState& st = c.state();
  const Eigen::Matrix3d R = rotation(s.xi);
  const Eigen::Vector3d F_B = R.transpose() * st.F_star;
  CHECK(F_B.x() == Approx(u * st.omega_B_star.y()).epsilon(1e-12));
  CHECK(F_B.y() == Approx(-u * st.omega_B_star.x()).epsilon(1e-12));
  CHECK(F_B.z() == Approx(st.u_dot_star).epsilon(1e-12));
  CHECK((R * st.omega_B_star).z() == Approx(0.25).epsilon(1e-12));
  // eq. (11) and (15) by hand.
  const Gains g = Gains::paper_visual_servo();
  const double mass = c.model().total_mass();
  const Eigen::Vector3d delta1 = m.v_W - ref.v_W;
  const Eigen::Vector3d f = u * R * Eigen::Vector3d::UnitZ();
  const Eigen::Vector3d delta2 = delta1 + (f - st.c1_g1) / (g.outer.k1 * mass);
  CHECK((st.delta2 - delta2).norm() < 1e-12);
  const Eigen::Vector3d F_star =
      g.outer.k1 * mass *
      (-(g.outer.k1 + g.outer.k2) * delta2 - (g.outer.alpha1 / g.outer.k1) * delta1);
  CHECK((st.F_star - F_star).norm() < 1e-10);
}

TEST_CASE("controller options and gains are validated at construction", "[backstepping]") {
  ControllerOptions o;
  o.dt = 0;
  CHECK_THROWS_WITH(BacksteppingController(Model(K()), Gains::paper_velocity_control(), o),
                    "controller.dt: expected a period > 0 s, found 0");
  Gains g = Gains::paper_velocity_control();
  g.inner.K_r.resize(3);
  CHECK_THROWS_WITH(BacksteppingController(Model(K()), g),
                    "inner.K_r: expected 8 entries (3 + 5 joints), found 3");
  Eigen::VectorXd theta = Eigen::VectorXd::Zero(5);
  CHECK_THROWS_WITH(Model(K(), theta), "model 'reference': expected 62 parameters, found 5");
}
