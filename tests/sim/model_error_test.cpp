// Model error: physical, seeded, about the requested size.
#include "sim/model_error.hpp"
#include "sim/rng.hpp"

#include "reference.h"

#include <catch2/catch.hpp>

#include <Eigen/Dense>

using namespace ars::sim;

namespace {
const ars_parameter_layout& layout() { return ars_reference_kernels()->params; }
int at(int body, int field) { return ars_body_parameter(&layout(), body, field); }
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
  const auto factors = perturb_parameters(t, layout(), 0.3, 42);
  REQUIRE(factors.size() == 6);
  for (int b = 0; b < 6; ++b) {
    const double m = t(at(b, ARS_BODY_M));
    CHECK(m == Approx(factors[b].mass * t0(at(b, ARS_BODY_M))));
    const Eigen::Vector3d c = t.segment<3>(at(b, ARS_BODY_MCX)) / m;
    Eigen::Matrix3d I_o;
    const auto I = [&](int field) { return t(at(b, field)); };
    I_o << I(ARS_BODY_IXX), I(ARS_BODY_IXY), I(ARS_BODY_IXZ), I(ARS_BODY_IXY), I(ARS_BODY_IYY),
        I(ARS_BODY_IYZ), I(ARS_BODY_IXZ), I(ARS_BODY_IYZ), I(ARS_BODY_IZZ);
    const Eigen::Matrix3d I_c =
        I_o - m * (c.squaredNorm() * Eigen::Matrix3d::Identity() - c * c.transpose());
    const Eigen::Vector3d ev = Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d>(I_c).eigenvalues();
    CHECK(ev.minCoeff() > 0);
    CHECK(ev(0) + ev(1) >= ev(2) * (1 - 1e-12));  // triangle inequality of principal moments
    for (double f : {factors[b].mass, factors[b].com, factors[b].inertia})
      CHECK(std::abs(std::abs(f - 1) - 0.3) < 1e-15);
  }
  CHECK(t(layout().payload_mass) == t0(layout().payload_mass));  // payload untouched
  CHECK(t(layout().gravity) == t0(layout().gravity));            // gravity untouched
  // The body masses, their centres of mass and inertias are all off by 30% or more in some
  // entry combination; at least the masses are exactly 30% off.
  for (int b = 0; b < 6; ++b)
    CHECK(std::abs(t(at(b, ARS_BODY_M)) / t0(at(b, ARS_BODY_M)) - 1) == Approx(0.3));
}

TEST_CASE("model error is a function of its seed", "[model_error]") {
  Eigen::VectorXd a = theta(), b = theta(), c = theta();
  perturb_parameters(a, layout(), 0.3, 9);
  perturb_parameters(b, layout(), 0.3, 9);
  perturb_parameters(c, layout(), 0.3, 10);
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
