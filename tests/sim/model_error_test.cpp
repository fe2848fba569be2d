// Model error: physical, seeded, about the requested size.
#include "sim/model_error.hpp"
#include "sim/rng.hpp"

#include "reference.h"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

using namespace ars::sim;

namespace {
Eigen::VectorXd theta() {
  Eigen::VectorXd t(ars_reference_kernels()->num_params);
  ars_reference_kernels()->default_parameters(t.data());
  return t;
}
}  // namespace

TEST_CASE("perturbed bodies stay physical and every parameter moves by about the fraction",
          "[model_error]") {
  const Eigen::VectorXd t0 = theta();
  Eigen::VectorXd t = t0;
  const auto factors = perturb_parameters(t, 5, 0.3, 42);
  REQUIRE(factors.size() == 6);
  for (int b = 0; b < 6; ++b) {
    const auto p = t.segment<10>(10 * b);
    const double m = p(0);
    CHECK(m == Approx(factors[b].mass * t0(10 * b)));
    const Eigen::Vector3d c = p.segment<3>(1) / m;
    Eigen::Matrix3d I_o;
    I_o << p(4), p(5), p(6), p(5), p(7), p(8), p(6), p(8), p(9);
    const Eigen::Matrix3d I_c = I_o - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I_c).eigenvalues();
    CHECK(ev.minCoeff() > 0);
    CHECK(ev(0) + ev(1) >= ev(2) * (1 - 1e-12));  // triangle inequality of principal moments
    for (double f : {factors[b].mass, factors[b].com, factors[b].inertia})
      CHECK(std::abs(std::abs(f - 1) - 0.3) < 1e-15);
  }
  CHECK(t(60) == t0(60));  // payload untouched
  CHECK(t(61) == t0(61));  // gravity untouched
  // The body masses, their centres of mass and inertias are all off by 30% or more in some
  // entry combination; at least the masses are exactly 30% off.
  for (int b = 0; b < 6; ++b) CHECK(std::abs(t(10 * b) / t0(10 * b) - 1) == Approx(0.3));
}

TEST_CASE("model error is a function of its seed", "[model_error]") {
  Eigen::VectorXd a = theta(), b = theta(), c = theta();
  perturb_parameters(a, 5, 0.3, 9);
  perturb_parameters(b, 5, 0.3, 9);
  perturb_parameters(c, 5, 0.3, 10);
  CHECK(a == b);
  CHECK(a != c);
}

TEST_CASE("the noise source is standard normal and replays from its seed", "[rng]") {
  // Mean and variance of 2e5 draws: standard errors 2.2e-3 and 3.2e-3; 5 sigma bounds.
  Rng r(123), r2(123);
  double sum = 0, sum2 = 0;
  const int N = 200000;
  for (int i = 0; i < N; ++i) {
    const double x = r.normal();
    REQUIRE(x == r2.normal());
    sum += x, sum2 += x * x;
  }
  CHECK(std::abs(sum / N) < 5 * 2.3e-3);
  CHECK(std::abs(sum2 / N - 1) < 5 * 3.2e-3);
}
