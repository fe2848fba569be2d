// The inverse dynamics, derivative, step and regressor kernels of every generated model,
// against what they did not produce: B xi_ddot + h from the mass-matrix and bias kernels,
// MuJoCo's mj_inverse, sixth-order central differences of the inverse dynamics, forward
// dynamics and step kernels, an RK4 written here on the forward dynamics kernel, tau at
// random parameters, and the singular values of the stacked regressor.
//
// Tolerances, max-abs relative to max(1, the expected entries' largest): identities between
// kernels by different expressions, rounding: 1e-12; MuJoCo: 1e-10 (its recursions in
// another order, seen ~1e-13); finite differences (finite_difference.hpp, ~1e-13 |f|, more
// near gimbal lock where B^-1 grows as 1/cos(pitch), hence the smaller step in xi): 1e-8.
#include "model_kernels.hpp"
#include "reference_quat.h"
#include "seven_joint_arm.h"
#include "z1_quad_quat.h"

#include "description/parameters.hpp"
#include "support/finite_difference.hpp"
#include "support/random_states.hpp"
#ifdef ARS_WITH_MUJOCO
#include "support/mujoco_oracle.hpp"
#endif

#include <Eigen/Dense>
#include <catch2/catch.hpp>

namespace ars::test {
namespace {

using Eigen::MatrixXd;
using Eigen::VectorXd;

constexpr double kDifferenceTol = 1e-8;
constexpr double kConfigurationStep = 1.5e-3;

// The reference model, Z1 (a URDF arm, 6 joints) and a 7-joint arm from one whole-system URDF.
const std::vector<KernelApi>& derivative_models() {
  static const std::vector<KernelApi> models = [] {
    std::vector<KernelApi> m = generated_models();
    m.push_back({"seven_joint_arm", ARS_SOURCE_DIR "/tests/generator/data/seven_joint_arm.yaml",
                 ARS_BINARY_DIR "/tests/models/seven_joint_arm/seven_joint_arm.json",
                 &ars_seven_joint_arm_kernels});
    return m;
  }();
  return models;
}

double rel_error(const MatrixXd& a, const MatrixXd& b) {
  return (a - b).cwiseAbs().maxCoeff() / std::max(1.0, b.cwiseAbs().maxCoeff());
}

// Random states away from the singular pitch, a random acceleration, other parameters.
struct Point {
  std::vector<double> theta;
  VectorXd xi, xi_dot, xi_ddot;
};
std::vector<Point> points(const Kernels& k, std::uint64_t seed, int count = 6) {
  Rng rng(seed);
  std::vector<Point> out;
  for (int i = 0; i < count; ++i) {
    Point p;
    p.theta = gen::default_parameters(perturbed_model(k.model(), rng, 0.15));
    p.xi = random_configuration(k.model(), rng);
    p.xi_dot = random_velocity(k.model(), rng);
    p.xi_ddot = rng.uniform(k.dof(), -3.0, 3.0);
    out.push_back(p);
  }
  return out;
}

VectorXd inverse_dynamics(const ars_kernels& t, const std::vector<double>& theta,
                          const VectorXd& xi, const VectorXd& xi_dot, const VectorXd& xi_ddot) {
  VectorXd tau(t.nv);
  t.inverse_dynamics(theta.data(), xi.data(), xi_dot.data(), xi_ddot.data(), tau.data());
  return tau;
}
VectorXd forward_dynamics(const ars_kernels& t, const std::vector<double>& theta,
                          const VectorXd& xi, const VectorXd& xi_dot, const VectorXd& u) {
  VectorXd a(t.nv);
  REQUIRE(t.forward_dynamics(theta.data(), xi.data(), xi_dot.data(), u.data(), a.data()) == 0);
  return a;
}
// (xi_next; xi_dot_next) of the step kernel.
VectorXd step(const ars_kernels& t, const std::vector<double>& theta, const VectorXd& x,
              const VectorXd& u, double dt) {
  const int N = t.nv;
  VectorXd next(2 * N);
  REQUIRE(t.step(theta.data(), x.data(), x.data() + N, u.data(), &dt, next.data(),
                 next.data() + N) == 0);
  return next;
}

}  // namespace

TEST_CASE("inverse dynamics: B xi_ddot + C xi_dot + g, and MuJoCo's mj_inverse",
          "[generated][derivatives]") {
  for (const KernelApi& api : derivative_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const ars_kernels& t = k.table();
      for (const Point& p : points(k, 0xd0001)) {
        const VectorXd tau = inverse_dynamics(t, p.theta, p.xi, p.xi_dot, p.xi_ddot);
        const VectorXd expected =
            k.mass_matrix(p.theta, p.xi) * p.xi_ddot + k.bias(p.theta, p.xi, p.xi_dot);
        CHECK(rel_error(tau, expected) < 1e-12);
#ifdef ARS_WITH_MUJOCO
        MujocoOracle mj(k.model(), p.theta);
        CHECK(rel_error(tau, mj.inverse_dynamics(p.xi, p.xi_dot, p.xi_ddot)) < 1e-10);
#endif
      }
    }
  }
}

TEST_CASE("inverse dynamics derivatives: central differences of the kernel",
          "[generated][derivatives]") {
  for (const KernelApi& api : derivative_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const ars_kernels& t = k.table();
      const int N = k.dof();
      for (const Point& p : points(k, 0xd0002, 4)) {
        MatrixXd dq(N, N), dv(N, N);
        t.inverse_dynamics_derivatives(p.theta.data(), p.xi.data(), p.xi_dot.data(),
                                       p.xi_ddot.data(), dq.data(), dv.data());
        const MatrixXd dq_num = jacobian(
            [&](const VectorXd& x) { return inverse_dynamics(t, p.theta, x, p.xi_dot, p.xi_ddot); },
            p.xi, kConfigurationStep);
        const MatrixXd dv_num = jacobian(
            [&](const VectorXd& x) { return inverse_dynamics(t, p.theta, p.xi, x, p.xi_ddot); },
            p.xi_dot);
        CHECK(rel_error(dq, dq_num) < kDifferenceTol);
        CHECK(rel_error(dv, dv_num) < kDifferenceTol);
      }
    }
  }
}

TEST_CASE("forward dynamics derivatives: central differences, B^-1 B = I, the singular B",
          "[generated][derivatives]") {
  for (const KernelApi& api : derivative_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const ars_kernels& t = k.table();
      const int N = k.dof();
      for (const Point& p : points(k, 0xd0003, 4)) {
        // u_bar of a moderate acceleration (forward dynamics of a random u_bar on a light wrist
        // reaches 1e5 rad/s^2).
        const VectorXd u = inverse_dynamics(t, p.theta, p.xi, p.xi_dot, p.xi_ddot);
        VectorXd a(N);
        MatrixXd da_dq(N, N), da_dv(N, N), B_inv(N, N);
        REQUIRE(t.forward_dynamics_derivatives(p.theta.data(), p.xi.data(), p.xi_dot.data(),
                                               u.data(), a.data(), da_dq.data(), da_dv.data(),
                                               B_inv.data()) == 0);
        CHECK(rel_error(a, forward_dynamics(t, p.theta, p.xi, p.xi_dot, u)) < 1e-12);
        CHECK(rel_error(a, p.xi_ddot) < 1e-9);
        const MatrixXd dq_num = jacobian(
            [&](const VectorXd& x) { return forward_dynamics(t, p.theta, x, p.xi_dot, u); }, p.xi,
            kConfigurationStep);
        const MatrixXd dv_num = jacobian(
            [&](const VectorXd& x) { return forward_dynamics(t, p.theta, p.xi, x, u); }, p.xi_dot);
        const MatrixXd du_num = jacobian(
            [&](const VectorXd& x) { return forward_dynamics(t, p.theta, p.xi, p.xi_dot, x); }, u);
        CHECK(rel_error(da_dq, dq_num) < kDifferenceTol);
        CHECK(rel_error(da_dv, dv_num) < kDifferenceTol);
        CHECK(rel_error(B_inv, du_num) < kDifferenceTol);
        CHECK(rel_error(B_inv * k.mass_matrix(p.theta, p.xi), MatrixXd::Identity(N, N)) < 1e-10);
      }
      // Where B is singular the derivatives return forward dynamics' status. At exactly
      // pitch = +-pi/2 (gimbal lock) rounding decides whether the last pivot comes out zero or
      // tiny and positive (forward dynamics then returns 1 or 2, or, on the 7-joint arm at
      // +pi/2, 0): whatever it says, the derivatives say the same, and on two of the three
      // models it is a failure. With the masses negated B is negative definite: 1, always.
      const std::vector<double> theta = k.default_parameters();
      const VectorXd v = VectorXd::Zero(N), u = VectorXd::Zero(N);
      VectorXd a(N);
      MatrixXd m1(N, N), m2(N, N), m3(N, N);
      auto derivatives_status = [&](const std::vector<double>& th, const VectorXd& xi) {
        return t.forward_dynamics_derivatives(th.data(), xi.data(), v.data(), u.data(), a.data(),
                                              m1.data(), m2.data(), m3.data());
      };
      int failures = 0;
      for (const NamedConfiguration& c : special_configurations(k.model())) {
        if (!c.singular) continue;
        INFO(c.name);
        const int fd = t.forward_dynamics(theta.data(), c.xi.data(), v.data(), u.data(), a.data());
        CHECK(derivatives_status(theta, c.xi) == fd);
        failures += fd != 0;
      }
      CHECK(failures >= 1);
      std::vector<double> negated = theta;
      for (int b = 0; b < t.params.num_bodies; ++b)
        negated[static_cast<size_t>(ars_body_parameter(&t.params, b, ARS_BODY_M))] *= -1;
      const VectorXd xi0 = VectorXd::Zero(k.model().nq());
      CHECK(t.forward_dynamics(negated.data(), xi0.data(), v.data(), u.data(), a.data()) == 1);
      CHECK(derivatives_status(negated, xi0) == 1);
    }
  }
}

TEST_CASE("step: RK4 on the forward dynamics kernel, its Jacobians: central differences",
          "[generated][derivatives]") {
  for (const KernelApi& api : derivative_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const ars_kernels& t = k.table();
      const int N = k.dof();
      const double dt = 1e-3;
      for (const Point& p : points(k, 0xd0004, 3)) {
        const VectorXd u = inverse_dynamics(t, p.theta, p.xi, p.xi_dot, p.xi_ddot);
        VectorXd x(2 * N);
        x << p.xi, p.xi_dot;
        // Classical RK4, written here on the forward dynamics kernel.
        auto f = [&](const VectorXd& s) {
          VectorXd d(2 * N);
          d << s.tail(N), forward_dynamics(t, p.theta, s.head(N), s.tail(N), u);
          return d;
        };
        const VectorXd k1 = f(x), k2 = f(x + dt / 2 * k1), k3 = f(x + dt / 2 * k2),
                       k4 = f(x + dt * k3);
        const VectorXd expected = x + dt / 6 * (k1 + 2 * k2 + 2 * k3 + k4);
        CHECK(rel_error(step(t, p.theta, x, u, dt), expected) < 1e-14);

        VectorXd next(2 * N);
        MatrixXd A(2 * N, 2 * N), B_u(2 * N, N);
        REQUIRE(t.step_derivatives(p.theta.data(), p.xi.data(), p.xi_dot.data(), u.data(), &dt,
                                   next.data(), next.data() + N, A.data(), B_u.data()) == 0);
        CHECK(rel_error(next, step(t, p.theta, x, u, dt)) < 1e-15);
        // The step's state differences: A - I is of order dt, so the check is on it.
        const MatrixXd A_num = jacobian(
            [&](const VectorXd& s) { return step(t, p.theta, s, u, dt); }, x, kConfigurationStep);
        const MatrixXd B_num =
            jacobian([&](const VectorXd& v) { return step(t, p.theta, x, v, dt); }, u);
        // A - I and B_u are of order dt: the errors are relative to them, not to 1.
        const MatrixXd I = MatrixXd::Identity(2 * N, 2 * N);
        CHECK((A - A_num).cwiseAbs().maxCoeff() <
              kDifferenceTol * (A_num - I).cwiseAbs().maxCoeff());
        CHECK((B_u - B_num).cwiseAbs().maxCoeff() < kDifferenceTol * B_num.cwiseAbs().maxCoeff());
      }
    }
  }
}

TEST_CASE(
    "regressor: Y theta = tau at random parameters, base parameters: Y_b theta_b = Y theta, rank",
    "[generated][derivatives]") {
  for (const KernelApi& api : derivative_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const ars_kernels& t = k.table();
      const int N = k.dof(), P = t.num_params, r = t.num_base_params;
      MatrixXd stacked(0, P);
      for (const Point& p : points(k, 0xd0005, 3 * P / N + 6)) {
        MatrixXd Y(N, P), Yb(N, r);
        VectorXd theta_b(r);
        t.regressor(p.theta.data(), p.xi.data(), p.xi_dot.data(), p.xi_ddot.data(), Y.data());
        t.base_regressor(p.theta.data(), p.xi.data(), p.xi_dot.data(), p.xi_ddot.data(), Yb.data());
        t.base_parameters(p.theta.data(), theta_b.data());
        const VectorXd theta = Eigen::Map<const VectorXd>(p.theta.data(), P);
        const VectorXd tau = inverse_dynamics(t, p.theta, p.xi, p.xi_dot, p.xi_ddot);
        CHECK(rel_error(Y * theta, tau) < 1e-12);
        CHECK(rel_error(Yb * theta_b, tau) < 1e-10);
        stacked.conservativeResize(stacked.rows() + N, Eigen::NoChange);
        stacked.bottomRows(N) = Y;
      }
      const VectorXd sv = Eigen::JacobiSVD<MatrixXd>(stacked).singularValues();
      int rank = 0;
      for (Eigen::Index i = 0; i < sv.size(); ++i) rank += sv[i] > 1e-9 * sv[0];
      CHECK(rank == r);
    }
  }
}

}  // namespace ars::test

namespace ars::test {

TEST_CASE(
    "quaternion base: inverse dynamics, its derivatives, the forward-dynamics derivatives "
    "and the regressors against the base's other kernels and central differences",
    "[generated][derivatives][quaternion]") {
  // xi = (p_W, q_WB, q), xi_dot = nu = (v_W, omega_B, q_dot). The kernels take any quaternion
  // (they never normalise it), so d/d xi is the partial derivative in its four components and
  // the differences step each component on its own; the states are drawn with unit q_WB.
  for (const ars_kernels* t : {ars_reference_quat_kernels(), ars_z1_quad_quat_kernels()}) {
    DYNAMIC_SECTION(t->name) {
      REQUIRE(t->base_kind == ARS_BASE_QUATERNION);
      CHECK(t->step == nullptr);  // the step integrates xi with xi_dot: Euler base only
      CHECK(t->step_derivatives == nullptr);
      const int nq = t->nq, nv = t->nv, P = t->num_params, r = t->num_base_params;
      std::vector<double> theta(static_cast<size_t>(P));
      t->default_parameters(theta.data());
      theta[static_cast<size_t>(t->params.payload_mass)] = 0.15;
      Rng rng(0xd0006);
      auto tau_of = [&](const VectorXd& xi, const VectorXd& nu, const VectorXd& nu_dot) {
        VectorXd tau(nv);
        t->inverse_dynamics(theta.data(), xi.data(), nu.data(), nu_dot.data(), tau.data());
        return tau;
      };
      auto fd_of = [&](const VectorXd& xi, const VectorXd& nu, const VectorXd& u) {
        VectorXd a(nv);
        REQUIRE(t->forward_dynamics(theta.data(), xi.data(), nu.data(), u.data(), a.data()) == 0);
        return a;
      };
      for (int trial = 0; trial < 4; ++trial) {
        VectorXd xi = rng.uniform(nq, -1.0, 1.0);
        xi.segment<4>(3).normalize();
        const VectorXd nu = rng.uniform(nv, -2.0, 2.0), nu_dot = rng.uniform(nv, -3.0, 3.0);
        MatrixXd B(nv, nv);
        VectorXd h(nv);
        t->mass_matrix(theta.data(), xi.data(), B.data());
        t->bias(theta.data(), xi.data(), nu.data(), h.data());
        const VectorXd tau = tau_of(xi, nu, nu_dot);
        CHECK(rel_error(tau, B * nu_dot + h) < 1e-12);
        MatrixXd dq(nv, nq), dv(nv, nv);
        t->inverse_dynamics_derivatives(theta.data(), xi.data(), nu.data(), nu_dot.data(),
                                        dq.data(), dv.data());
        CHECK(rel_error(dq, jacobian([&](const VectorXd& x) { return tau_of(x, nu, nu_dot); }, xi,
                                     kConfigurationStep)) < kDifferenceTol);
        CHECK(rel_error(dv, jacobian([&](const VectorXd& v) { return tau_of(xi, v, nu_dot); },
                                     nu)) < kDifferenceTol);
        VectorXd a(nv);
        MatrixXd da_dq(nv, nq), da_dv(nv, nv), B_inv(nv, nv);
        REQUIRE(t->forward_dynamics_derivatives(theta.data(), xi.data(), nu.data(), tau.data(),
                                                a.data(), da_dq.data(), da_dv.data(),
                                                B_inv.data()) == 0);
        CHECK(rel_error(a, nu_dot) < 1e-9);
        // Forward dynamics is B^-1 (u_bar - h) and tau = B nu_dot + h only on unit quaternions
        // (off the sphere the two graphs differ), so d xi_ddot / d xi = -B^-1 d tau / d xi is the
        // derivative along the sphere: checked along the position and joint axes and the three
        // tangents q (x) (0, e_k) / 2 (a rotation about the body's axis k), not radially.
        std::vector<VectorXd> directions;
        for (int i = 0; i < nq; ++i)
          if (i < 3 || i >= 7) directions.push_back(VectorXd::Unit(nq, i));
        const double w = xi[3], x = xi[4], y = xi[5], z = xi[6];
        for (const Eigen::Vector3d& e :
             {Eigen::Vector3d::UnitX().eval(), Eigen::Vector3d::UnitY().eval(),
              Eigen::Vector3d::UnitZ().eval()}) {
          VectorXd d = VectorXd::Zero(nq);
          d.segment<4>(3) << -x * e[0] - y * e[1] - z * e[2], w * e[0] + y * e[2] - z * e[1],
              w * e[1] + z * e[0] - x * e[2], w * e[2] + x * e[1] - y * e[0];
          directions.push_back(0.5 * d);
        }
        for (const VectorXd& d : directions) {
          const VectorXd expected = directional_derivative(
              [&](const VectorXd& xs) { return fd_of(xs, nu, tau); }, xi, d, kConfigurationStep);
          CHECK(rel_error(da_dq * d, expected) < kDifferenceTol);
        }
        CHECK(rel_error(da_dv, jacobian([&](const VectorXd& v) { return fd_of(xi, v, tau); }, nu)) <
              kDifferenceTol);
        CHECK(rel_error(B_inv * B, MatrixXd::Identity(nv, nv)) < 1e-10);
        MatrixXd Y(nv, P), Yb(nv, r);
        VectorXd theta_b(r);
        t->regressor(theta.data(), xi.data(), nu.data(), nu_dot.data(), Y.data());
        t->base_regressor(theta.data(), xi.data(), nu.data(), nu_dot.data(), Yb.data());
        t->base_parameters(theta.data(), theta_b.data());
        CHECK(rel_error(Y * Eigen::Map<const VectorXd>(theta.data(), P), tau) < 1e-12);
        CHECK(rel_error(Yb * theta_b, tau) < 1e-10);
      }
    }
  }
}

}  // namespace ars::test
