// The generated dynamics kernels against the numeric oracle (tests/support/numeric_dynamics)
// and against the identities of Lagrangian mechanics, for every generated model.
//
// Tolerances, norm-wise relative (||A - E|| / max(||E||, 1e-14)) unless said otherwise:
// - B vs the Hessian of T: the oracle's Hessian is exact up to rounding (T is quadratic in
//   xi_dot; unit-step second differences have no truncation error), and so are the kernels:
//   1e-12, far tighter than an O(h^2) Hessian (~1e-7) would allow.
// - g vs grad U: sixth-order central differences, ~1e-13 relative (finite_difference.hpp),
//   seen 1.7e-13: 1e-10.
// - C xi_dot vs the Euler–Lagrange residual: the same differences, but of T, so the error is
//   ~1e-13 T absolute (rounding of T over the step), not relative to C xi_dot, which can be
//   a hundred times smaller than T / (1 rad) when its terms cancel. Measured relative to
//   max(||C xi_dot||, T): seen 2e-11 relative to ||C xi_dot|| alone; tolerance 1e-10.
// - B_dot - 2C skew, B_dot = C + C^T: B_dot by a sixth-order difference of the generated B
//   along xi_dot, seen 1e-12 relative: 1e-9.
// - Identities between kernels computed by different expressions (C-matrix xi_dot vs the
//   coriolis kernel, bias vs coriolis + gravity): rounding only: 1e-12.
// - C(xi, 0): every term carries a factor xi_dot, so exactly 0; checked to 1e-14 absolute.
// - Forward dynamics: a backward-stable solve leaves a residual of a few eps times
//   ||B|| ||xi_ddot||: ||B xi_ddot + h - u_bar|| <= 1e-12 (||B|| ||xi_ddot|| + ||h|| + ||u_bar||).
#include "model_kernels.hpp"

#include "description/parameters.hpp"
#include "support/finite_difference.hpp"
#include "support/matchers.hpp"
#include "support/numeric_dynamics.hpp"
#include "support/random_states.hpp"

#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>

namespace ars::test {
namespace {

constexpr double kExactTol = 1e-12;
constexpr double kDifferenceTol = 1e-10;
constexpr double kSkewTol = 1e-9;
constexpr int kRandomStates = 8;

// B_dot = dB/dt along the free motion, by differences of the generated B along xi_dot, with
// the step scaled so that no coordinate moves by more than kStep.
Eigen::MatrixXd mass_matrix_dot(const Kernels& k, const std::vector<double>& theta,
                                const TestState& s) {
  const double h = kStep / std::max(1.0, s.xi_dot.lpNorm<Eigen::Infinity>());
  return directional_derivative([&](const Eigen::VectorXd& x) { return k.mass_matrix(theta, x); },
                                s.xi, s.xi_dot, h);
}

}  // namespace

TEST_CASE("generated: sizes and default parameters match the description", "[generated]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const gen::Model& model = k.model();
      CHECK(api.kernels()->dof == model.dof());
      CHECK(api.kernels()->num_params == gen::num_parameters(model));
      CHECK(api.kernels()->num_points == static_cast<int>(model.part_points_ee.size()));
      // The defaults are printed with %.17g and round-trip: equal up to the last bit or so.
      const std::vector<double> generated = k.default_parameters();
      const std::vector<double> expected = gen::default_parameters(model);
      CHECK_THAT(
          Eigen::Map<const Eigen::VectorXd>(generated.data(), generated.size()).eval(),
          IsApproxRel(Eigen::Map<const Eigen::VectorXd>(expected.data(), expected.size()), 1e-15));
    }
  }
}

TEST_CASE("generated: B is the Hessian of the kinetic energy, symmetric positive definite",
          "[generated][numeric]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<double> theta = k.default_parameters();
      const NumericDynamics oracle(k.model(), theta);
      for (const TestState& s : test_states(k.model(), 0xb0001, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose());
        const Eigen::MatrixXd B = k.mass_matrix(theta, s.xi);
        CHECK_THAT(B, IsApproxRel(oracle.mass_matrix(s.xi), kExactTol));
        CHECK_THAT(B, IsSymmetric(1e-13));
        // At pitch = +-pi/2 the Euler rates are degenerate and B loses rank.
        if (s.singular)
          CHECK_THAT(B, IsPositiveSemidefinite(1e-12));
        else
          CHECK_THAT(B, IsPositiveDefinite());
      }
    }
  }
}

TEST_CASE("generated: g is the gradient of the potential energy", "[generated][numeric]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<double> theta = k.default_parameters();
      const NumericDynamics oracle(k.model(), theta);
      for (const TestState& s : test_states(k.model(), 0xb0002, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose());
        CHECK_THAT(k.gravity(theta, s.xi), IsApproxRel(oracle.gravity(s.xi), kDifferenceTol));
      }
    }
  }
}

TEST_CASE("generated: C xi_dot is the Euler-Lagrange residual of the free motion",
          "[generated][numeric]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<double> theta = k.default_parameters();
      const NumericDynamics oracle(k.model(), theta);
      for (const TestState& s : test_states(k.model(), 0xb0003, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose()
                       << "\nxi_dot = " << s.xi_dot.transpose());
        CHECK_THAT(k.coriolis(theta, s.xi, s.xi_dot),
                   IsApproxRel(oracle.coriolis(s.xi, s.xi_dot), kDifferenceTol,
                               oracle.kinetic_energy(s.xi, s.xi_dot)));
      }
    }
  }
}

TEST_CASE("generated: the kernels read theta (perturbed inertial parameters and payload)",
          "[generated][numeric]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      Rng rng(0xb0004);
      const std::vector<double> theta =
          gen::default_parameters(perturbed_model(k.model(), rng, 0.25));
      const NumericDynamics oracle(k.model(), theta);
      for (const TestState& s : test_states(k.model(), 0xb0005, kRandomStates)) {
        INFO("state: " << s.name);
        CHECK_THAT(k.mass_matrix(theta, s.xi), IsApproxRel(oracle.mass_matrix(s.xi), kExactTol));
        CHECK_THAT(k.gravity(theta, s.xi), IsApproxRel(oracle.gravity(s.xi), kDifferenceTol));
        CHECK_THAT(k.coriolis(theta, s.xi, s.xi_dot),
                   IsApproxRel(oracle.coriolis(s.xi, s.xi_dot), kDifferenceTol,
                               oracle.kinetic_energy(s.xi, s.xi_dot)));
      }
    }
  }
}

TEST_CASE("generated: the payload is a point mass at the ee payload point",
          "[generated][numeric]") {
  // Adding m_p changes B by m_p J_p^T J_p and g by -m_p J_p^T g0 = m_p g J_p^T e_z, with J_p
  // the Jacobian of the payload point's world position (sixth-order differences of the
  // oracle's forward kinematics, ~1e-13): 1e-10 relative.
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const gen::Model& model = k.model();
      std::vector<double> without = k.default_parameters(), with = without;
      const int payload = gen::payload_parameter_index(model);
      const double m_p = 0.3;
      without[payload] = 0.0;
      with[payload] = m_p;
      const double g0 = with[gen::gravity_parameter_index(model)];
      const NumericDynamics kinematics(model, without);
      for (const TestState& s : test_states(model, 0xb0006, kRandomStates)) {
        INFO("state: " << s.name);
        const Eigen::MatrixXd J_p = jacobian(
            [&](const Eigen::VectorXd& x) { return kinematics.payload_point_world(x); }, s.xi);
        const Eigen::MatrixXd dB = k.mass_matrix(with, s.xi) - k.mass_matrix(without, s.xi);
        const Eigen::VectorXd dg = k.gravity(with, s.xi) - k.gravity(without, s.xi);
        CHECK_THAT(dB, IsApproxRel(m_p * J_p.transpose() * J_p, kDifferenceTol));
        CHECK_THAT(
            dg, IsApproxRel(m_p * g0 * J_p.transpose() * Eigen::Vector3d::UnitZ(), kDifferenceTol));
      }
    }
  }
}

TEST_CASE("generated: C(xi, 0) = 0", "[generated]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<double> theta = k.default_parameters();
      const Eigen::VectorXd zero = Eigen::VectorXd::Zero(k.dof());
      for (const TestState& s : test_states(k.model(), 0xb0007, kRandomStates)) {
        INFO("state: " << s.name);
        CHECK(k.coriolis(theta, s.xi, zero).cwiseAbs().maxCoeff() <= 1e-14);
        CHECK(k.coriolis_matrix(theta, s.xi, zero).cwiseAbs().maxCoeff() <= 1e-14);
      }
    }
  }
}

TEST_CASE("generated: the Christoffel C matrix", "[generated][numeric]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<double> theta = k.default_parameters();
      for (const TestState& s : test_states(k.model(), 0xb0008, kRandomStates)) {
        INFO("state: " << s.name << "\nxi = " << s.xi.transpose()
                       << "\nxi_dot = " << s.xi_dot.transpose());
        const Eigen::MatrixXd C = k.coriolis_matrix(theta, s.xi, s.xi_dot);
        const Eigen::MatrixXd B_dot = mass_matrix_dot(k, theta, s);
        // C xi_dot from the matrix equals the coriolis kernel.
        CHECK_THAT(Eigen::MatrixXd(C * s.xi_dot),
                   IsApproxRel(k.coriolis(theta, s.xi, s.xi_dot), kExactTol));
        // B_dot - 2C is skew-symmetric, i.e. B_dot = C + C^T for the Christoffel choice.
        CHECK_THAT(Eigen::MatrixXd(B_dot - 2.0 * C), IsSkewSymmetric(kSkewTol));
        CHECK_THAT(Eigen::MatrixXd(C + C.transpose()), IsApproxRel(B_dot, kSkewTol));
      }
    }
  }
}

TEST_CASE("generated: bias = coriolis + gravity", "[generated]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<double> theta = k.default_parameters();
      for (const TestState& s : test_states(k.model(), 0xb0009, kRandomStates)) {
        INFO("state: " << s.name);
        CHECK_THAT(
            k.bias(theta, s.xi, s.xi_dot),
            IsApproxRel(k.coriolis(theta, s.xi, s.xi_dot) + k.gravity(theta, s.xi), kExactTol));
      }
    }
  }
}

TEST_CASE("generated: forward dynamics solves B xi_ddot + bias = u_bar", "[generated]") {
  for (const KernelApi& api : generated_models()) {
    DYNAMIC_SECTION(api.name) {
      const Kernels k(api);
      const std::vector<double> theta = k.default_parameters();
      Rng rng(0xb000a);
      for (const TestState& s : test_states(k.model(), 0xb000b, kRandomStates)) {
        if (s.singular) continue;  // B is singular there: no unique xi_ddot
        INFO("state: " << s.name);
        const Eigen::VectorXd u_bar = rng.uniform(k.dof(), -20.0, 20.0);
        Eigen::VectorXd xi_ddot;
        REQUIRE(k.forward_dynamics(theta, s.xi, s.xi_dot, u_bar, xi_ddot) == 0);
        const Eigen::MatrixXd B = k.mass_matrix(theta, s.xi);
        const Eigen::VectorXd h = k.bias(theta, s.xi, s.xi_dot);
        const Eigen::VectorXd residual = B * xi_ddot + h - u_bar;
        CHECK(residual.norm() <= 1e-12 * (B.norm() * xi_ddot.norm() + h.norm() + u_bar.norm()));
      }
    }
  }
}

}  // namespace ars::test
