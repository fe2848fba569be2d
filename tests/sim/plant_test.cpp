// The plant's integrator: energy conservation of the passive system and RK4's fourth order.
#include "sim/plant.hpp"

#include "reference.h"

#include <catch2/catch.hpp>

#include <cmath>

using ars::sim::Plant;

namespace {
const ars_kernels* K() { return ars_reference_kernels(); }
Eigen::VectorXd theta() {
  Eigen::VectorXd t(K()->num_params);
  K()->default_parameters(t.data());
  return t;
}
double energy(const Plant& p) {
  double TU[2];
  K()->energy(p.theta().data(), p.xi().data(), p.xi_dot().data(), TU);
  return TU[0] + TU[1];
}
Plant tumbling() {
  Plant p(K(), theta());
  Eigen::VectorXd xi(11), v(11);
  xi << 0, 0, 2, 0.2, -0.3, 0.5, 0.1, -0.8, 1.0, -0.6, 0.3;
  v << 0.3, -0.2, 0.1, 0.5, -0.4, 0.8, 1.0, -1.5, 2.0, 1.2, -2.0;
  p.set_state(xi, v);
  return p;
}
}  // namespace

TEST_CASE("the passive plant conserves energy under RK4 at 1 kHz", "[plant]") {
  // u_bar = 0: free fall with the arm swinging; T + U is conserved by the physics, and RK4's
  // global error is O(h^4): 1e-12-ish per unit time at h = 1e-3 s for these rates.
  Plant p = tumbling();
  const double E0 = energy(p);
  const Eigen::VectorXd zero = Eigen::VectorXd::Zero(11);
  for (int k = 0; k < 2000; ++k) REQUIRE(p.step(zero, 1e-3));
  CHECK(std::abs(energy(p) - E0) < 1e-7 * std::abs(E0));
  CHECK((p.xi() - tumbling().xi()).norm() > 1);  // it did move
}

TEST_CASE("RK4's error falls 16-fold when the step halves", "[plant]") {
  // Against a reference with 64 substeps: errors at 1 and 2 substeps of a 10 ms period, 100
  // periods. Ratio 2^4 = 16 for a fourth-order method; accepted in [10, 24].
  Eigen::VectorXd u = Eigen::VectorXd::Zero(11);
  u(2) = 20;
  u(6) = 0.05;
  auto run = [&](int substeps) {
    Plant p = tumbling();
    for (int k = 0; k < 100; ++k) REQUIRE(p.step(u, 1e-2, substeps));
    return Eigen::VectorXd(p.xi());
  };
  const Eigen::VectorXd ref = run(64);
  const double e1 = (run(1) - ref).norm(), e2 = (run(2) - ref).norm();
  INFO("errors " << e1 << " " << e2);
  CHECK(e1 / e2 > 10);
  CHECK(e1 / e2 < 24);
}

TEST_CASE("a failing forward dynamics is reported, not integrated", "[plant]") {
  Eigen::VectorXd t = theta();
  t(0) = -100;  // a negative body mass: B is not positive definite
  Plant p(K(), t);
  Eigen::VectorXd xi = Eigen::VectorXd::Zero(11);
  p.set_state(xi, xi);
  CHECK_FALSE(p.step(xi, 1e-3));
  CHECK(std::string(p.reason()) == "the mass matrix B is not positive definite");
}
