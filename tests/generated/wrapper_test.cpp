// NAME.hpp, the Eigen wrapper emitted from the kernel descriptor table: it compiles against its
// model's fixed sizes and forwards to the same C entry points as the table.
#include "reference.hpp"
#include "support/random_states.hpp"

#include <catch2/catch.hpp>

namespace m = ars::models::reference;

TEST_CASE("generated: the Eigen wrapper forwards to the kernels of the table", "[generated][abi]") {
  const ars_kernels* t = ars_reference_kernels();
  STATIC_REQUIRE(m::kNv == ARS_REFERENCE_NV);
  STATIC_REQUIRE(m::kParams == ARS_REFERENCE_NUM_PARAMS);
  Eigen::Matrix<double, m::kParams, 1> theta;
  m::default_parameters(theta);
  std::vector<double> theta_t(static_cast<size_t>(t->num_params));
  t->default_parameters(theta_t.data());
  for (int i = 0; i < m::kParams; ++i) CHECK(theta(i) == theta_t[static_cast<size_t>(i)]);

  ars::test::Rng rng(5);
  const Eigen::Matrix<double, m::kNq, 1> xi = rng.uniform(m::kNq, -0.5, 0.5);
  const Eigen::Matrix<double, m::kNv, 1> xi_dot = rng.uniform(m::kNv, -0.5, 0.5);
  const Eigen::Matrix<double, m::kNv, 1> u_bar = rng.uniform(m::kNv, -0.5, 0.5);
  Eigen::Matrix<double, m::kNv, m::kNv> B;
  Eigen::MatrixXd B_t(t->nv, t->nv);
  m::mass_matrix(theta, xi, B);
  t->mass_matrix(theta.data(), xi.data(), B_t.data());
  CHECK(B == B_t);
  CHECK(B.isApprox(B.transpose()));
  Eigen::Matrix<double, m::kNv, 1> a;
  Eigen::VectorXd a_t(t->nv);
  CHECK(m::forward_dynamics(theta, xi, xi_dot, u_bar, a) == 0);
  CHECK(t->forward_dynamics(theta.data(), xi.data(), xi_dot.data(), u_bar.data(), a_t.data()) == 0);
  CHECK(a == a_t);
  // B a + h = u_bar: the wrapper's solve is the dynamics.
  Eigen::Matrix<double, m::kNv, 1> h;
  m::bias(theta, xi, xi_dot, h);
  CHECK((B * a + h - u_bar).norm() < 1e-9 * (1 + u_bar.norm()));
}
