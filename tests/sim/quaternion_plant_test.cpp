// The plant on the quaternion base (generated/reference_quat): energy conserved by the
// plant's own integrator (RK4, renormalised quaternion) through a full flip, where the Euler
// plant meets pitch = 90 deg; the renormalisation's size; the state kept on the unit sphere.
#include "reference.h"
#include "reference_quat.h"
#include "sim/plant.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <cmath>

namespace {

using Eigen::VectorXd;

struct Flip {
  double energy_error = 0;    // max |E(t) - E(0)| / T(0)
  double min_up = 1;          // min of the body z axis's world z component (R_WB(2, 2))
  double max_pitch_rate = 0;  // |omega_B y| seen (sanity)
  bool ok = true;
  double drift = 0;
  double t_end = 0;
};

// Free flight (u_bar = 0, gravity on) from hover attitude with a pitch rate of one turn per
// second: the whole system tumbles head over heels. 2 s at dt.
Flip free_flip(const ars_kernels* k, bool quaternion, double dt) {
  VectorXd theta(k->num_params);
  k->default_parameters(theta.data());
  ars::sim::Plant plant(k, theta);
  VectorXd xi = VectorXd::Zero(k->nq), v = VectorXd::Zero(k->nv);
  const double rate = 2 * M_PI;
  if (quaternion) {
    xi[3] = 1;
    v[4] = rate;  // omega_B about the body's y axis
  } else {
    v[4] = rate;  // pitch rate (= omega_B y at zero roll and pitch)
  }
  for (int j = 0; j < k->num_joints; ++j) v[6 + j] = 0.5 * std::sin(1.0 + j);
  plant.set_state(xi, v);
  auto energy = [&] {
    Eigen::Vector2d TU;
    k->energy(theta.data(), plant.xi().data(), plant.xi_dot().data(), TU.data());
    return TU;
  };
  const Eigen::Vector2d E0 = energy();
  const VectorXd u = VectorXd::Zero(k->nv);
  Flip f;
  const long steps = std::lround(2.0 / dt);
  for (long k_step = 0; k_step < steps; ++k_step) {
    if (!plant.step(u, dt)) {
      f.ok = false;
      break;
    }
    const Eigen::Vector2d E = energy();
    if (!std::isfinite(E.sum())) {
      f.ok = false;
      break;
    }
    f.energy_error = std::max(f.energy_error, std::abs(E.sum() - E0.sum()) / E0[0]);
    Eigen::Matrix3d R;
    k->body_rotation(plant.xi().data(), R.data());
    f.min_up = std::min(f.min_up, R(2, 2));
    f.t_end = static_cast<double>(k_step + 1) * dt;
  }
  f.drift = plant.quaternion_drift();
  return f;
}

}  // namespace

TEST_CASE("quaternion plant: energy is conserved through a full flip", "[plant][quaternion]") {
  const Flip f = free_flip(ars_reference_quat_kernels(), true, 1e-3);
  REQUIRE(f.ok);
  CHECK(f.t_end == Approx(2.0));
  // It did flip: the body's z axis pointed down (pitch through +-90 deg and beyond).
  CHECK(f.min_up < -0.9);
  // RK4 at 1 kHz on a motion of about 1 turn/s: relative energy error far below 1e-6.
  CHECK(f.energy_error < 1e-8);
  // The renormalisation removes only what RK4 adds off the unit sphere, per step.
  CHECK(f.drift < 1e-10);
  CHECK(f.drift > 0);  // (not vacuous: RK4 does leave the sphere a little)
}

TEST_CASE("quaternion plant: the error is RK4's (halving the step divides it by about 16)",
          "[plant][quaternion]") {
  const Flip coarse = free_flip(ars_reference_quat_kernels(), true, 4e-3);
  const Flip fine = free_flip(ars_reference_quat_kernels(), true, 2e-3);
  REQUIRE(coarse.ok);
  REQUIRE(fine.ok);
  const double ratio = coarse.energy_error / fine.energy_error;
  INFO("energy error at 4 ms " << coarse.energy_error << ", at 2 ms " << fine.energy_error);
  CHECK(ratio > 8);
  CHECK(ratio < 40);
}

TEST_CASE("quaternion plant: the Euler plant cannot follow the same flip", "[plant][quaternion]") {
  // The same initial state on the Euler-angle model: at pitch = 90 deg B is singular, so the
  // plant either fails or loses its energy there.
  const Flip euler = free_flip(ars_reference_kernels(), false, 1e-3);
  const Flip quat = free_flip(ars_reference_quat_kernels(), true, 1e-3);
  INFO("Euler plant: ok " << euler.ok << " until t = " << euler.t_end << " s, energy error "
                          << euler.energy_error);
  CHECK((!euler.ok || euler.energy_error > 1e3 * quat.energy_error));
}

TEST_CASE("quaternion plant: set_state normalises the quaternion, a zero one is an error",
          "[plant][quaternion]") {
  const ars_kernels* k = ars_reference_quat_kernels();
  VectorXd theta(k->num_params);
  k->default_parameters(theta.data());
  ars::sim::Plant plant(k, theta);
  VectorXd xi = VectorXd::Zero(k->nq), v = VectorXd::Zero(k->nv);
  xi.segment<4>(3) << 2, 0, 0, 0;
  plant.set_state(xi, v);
  CHECK(plant.xi()[3] == 1.0);
  xi.segment<4>(3).setZero();
  CHECK_THROWS_WITH(plant.set_state(xi, v), Catch::Contains("quaternion"));
}
