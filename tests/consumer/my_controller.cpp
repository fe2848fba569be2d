// A controller program of a project that uses an installed ars: the kernels of its own arm
// (my_arm.yaml, generated at build time by the installed ars-gen) and the paper's controller
// (ars::runtime). It checks the generated model against physical laws, then flies a velocity
// step in closed loop on a plant integrated with the same kernels (RK4, 1 kHz), and exits
// non-zero with a line naming what failed.
#include "my_arm.h"
#include "runtime/backstepping.hpp"

#include <Eigen/Cholesky>
#include <Eigen/Core>
#include <Eigen/Eigenvalues>

#include <cmath>
#include <cstdio>

namespace {

int failures = 0;

void check(bool ok, const char* what, double value) {
  std::printf("  %-62s %12.4g  %s\n", what, value, ok ? "ok" : "FAILED");
  if (!ok) ++failures;
}

}  // namespace

int main() {
  const ars_kernels* k = ars_my_arm_kernels();
  const int dof = k->dof, n = k->num_joints;
  std::printf("my_controller: model %s, %d joints, %d parameters\n", k->name, n, k->num_params);
  Eigen::VectorXd theta(k->num_params);
  k->default_parameters(theta.data());

  // The model at a bent posture: B symmetric positive definite; u_bar = g(xi) holds the
  // system still (xi_ddot = 0); the gravity force on the body is the total weight.
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(dof), xi_dot = Eigen::VectorXd::Zero(dof);
  xi(2) = 2;
  const double posture[] = {0.2, 1.0, -1.2, 0.3, 0.2, 0.1};
  for (int j = 0; j < n && j < 6; ++j) xi(6 + j) = posture[j];
  Eigen::MatrixXd B(dof, dof);
  Eigen::VectorXd g(dof), xi_ddot(dof);
  k->mass_matrix(theta.data(), xi.data(), B.data());
  k->gravity(theta.data(), xi.data(), g.data());
  const ars::runtime::Model model(k, theta);
  check((B - B.transpose()).norm() <= 1e-12 * B.norm(), "B symmetric: |B - B^T| / |B|",
        (B - B.transpose()).norm() / B.norm());
  check(B.llt().info() == Eigen::Success, "B positive definite: smallest eigenvalue",
        B.selfadjointView<Eigen::Lower>().eigenvalues().minCoeff());
  check(std::abs(g(2) - model.total_mass() * 9.81) <= 1e-9 * g(2), "g_z = m_total g: g_z [N]",
        g(2));
  const int rc =
      k->forward_dynamics(theta.data(), xi.data(), xi_dot.data(), g.data(), xi_ddot.data());
  check(rc == 0 && xi_ddot.norm() <= 1e-9, "u_bar = g(xi) holds it: |xi_ddot|", xi_ddot.norm());

  // Closed loop: hover, then a 0.5 m/s step along x; the controller reads the state only
  // through its measurements.
  ars::runtime::Gains gains;
  gains.inner.K_r = Eigen::VectorXd::Constant(3 + n, 1000);
  gains.inner.K_r.head(3).setConstant(10);
  gains.inner.alpha_r = Eigen::VectorXd::Constant(3 + n, 2500);
  gains.inner.alpha_r.head(3).setConstant(5);
  ars::runtime::ControllerOptions options;
  Eigen::Vector3d p_BS;
  ars::runtime::camera_in_body(k, p_BS, options.R_BS);
  ars::runtime::BacksteppingController controller(model, gains, options);

  auto measure = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& x_dot) {
    ars::runtime::Measurement m(n);
    Eigen::Matrix3d R, T;
    k->body_rotation(x.data(), R.data());
    k->euler_rate_matrix(x.data(), T.data());
    m.phi = x.segment<3>(3);
    m.omega_B = R.transpose() * (T * x_dot.segment<3>(3));
    m.v_W = x_dot.head<3>();
    m.q = x.tail(n);
    m.q_dot = x_dot.tail(n);
    return m;
  };
  auto acceleration = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& x_dot,
                          const Eigen::VectorXd& u_bar) {
    Eigen::VectorXd a(dof);
    if (k->forward_dynamics(theta.data(), x.data(), x_dot.data(), u_bar.data(), a.data()) != 0)
      a.setConstant(NAN);
    return a;
  };

  const double dt = options.dt, duration = 8, step_time = 1;
  ars::runtime::Reference reference(n);
  controller.reset(measure(xi, xi_dot));
  double worst_joint_rate = 0;
  for (int i = 0; i * dt < duration; ++i) {
    reference.v_W.x() = i * dt >= step_time ? 0.5 : 0;
    const Eigen::VectorXd u_bar = controller.step(measure(xi, xi_dot), reference);
    // RK4 with u_bar held over the period.
    const Eigen::VectorXd a1 = acceleration(xi, xi_dot, u_bar);
    const Eigen::VectorXd v2 = xi_dot + dt / 2 * a1;
    const Eigen::VectorXd a2 = acceleration(xi + dt / 2 * xi_dot, v2, u_bar);
    const Eigen::VectorXd v3 = xi_dot + dt / 2 * a2;
    const Eigen::VectorXd a3 = acceleration(xi + dt / 2 * v2, v3, u_bar);
    const Eigen::VectorXd v4 = xi_dot + dt * a3;
    const Eigen::VectorXd a4 = acceleration(xi + dt * v3, v4, u_bar);
    xi += dt / 6 * (xi_dot + 2 * v2 + 2 * v3 + v4);
    xi_dot += dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4);
    if (!xi.allFinite() || !xi_dot.allFinite()) break;
    if (i * dt > step_time)
      worst_joint_rate = std::max(worst_joint_rate, xi_dot.tail(n).cwiseAbs().maxCoeff());
  }
  check(xi.allFinite() && xi_dot.allFinite(), "closed loop finite: |xi|", xi.norm());
  check(std::abs(xi_dot(0) - 0.5) <= 0.01, "v_x after the 0.5 m/s step [m/s]", xi_dot(0));
  check(xi_dot.segment<2>(1).norm() <= 0.01, "|(v_y, v_z)| [m/s]", xi_dot.segment<2>(1).norm());
  check(worst_joint_rate <= 0.5, "joints held: worst |q_dot| after the step [rad/s]",
        worst_joint_rate);
  if (failures)
    std::printf("my_controller: %d checks FAILED\n", failures);
  else
    std::printf("my_controller: every check passed\n");
  return failures ? 1 : 0;
}
