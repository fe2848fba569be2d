// The closed loop's physics: the error dynamics (32), an equilibrium that stays put, a constant
// disturbance force rejected by the integral terms, determinism, divergence reporting.
#include "helpers.hpp"
#include "sim/output.hpp"
#include "sim/simulation.hpp"

#include "reference.h"

#include <catch2/catch.hpp>

#include <cmath>

using namespace ars::sim;
using ars::sim::testing::hover;
using ars::sim::testing::moving;

TEST_CASE("the error dynamics (32) hold at the controller's rate on the nominal model",
          "[closed_loop]") {
  // (32): delta2_dot = -k2 delta2 - k1 delta1 - alpha2 sigma2 + eps2 - B11^-1 eps1, with
  //   eps1 = u R_WB e3 - c1 - g1 - B11 delta1_dot   (eq. (7); the arm's and the attitude's
  //          reaction on the translation, measured here from the run),
  //   eps2 = a2_dot = -(1/k1) B11^-1 d/dt (c1 + g1)   (eq. (13)),
  //   delta1_dot includes -d/dt bv* (the paper assumes it zero; it is kept here exactly).
  // It holds when the realised F = d/dt (u R_WB e3) equals F*: that needs the inner loop to
  // track the desired roll and pitch rates and the thrust to integrate u_dot*. Derivatives are
  // central differences over the control period (O(dt^2)); the residual is compared with the
  // size of the right-hand side's terms. The references are sampled at the control rate here:
  // held at 25 Hz they jump every 40 ms and a central difference across a jump is meaningless.
  Scenario scenario = moving(8);
  scenario.camera_rate = scenario.control_rate;
  Simulation sim(scenario);
  const double dt = sim.dt();
  const auto& gains = sim.controller().gains().outer;
  struct Sample {
    Eigen::Vector3d d1, d2, s2, c1g1, f;
    double m;
  };
  std::vector<Sample> samples;
  double u_prev = sim.controller().state().u;
  Eigen::Matrix3d R;
  while (true) {
    const Eigen::VectorXd xi = sim.plant().xi();
    if (!sim.step()) break;
    const auto& st = sim.controller().state();
    ars_reference_body_rotation(xi.data(), R.data());
    // f at the sample: the thrust held over the previous period along the current body z.
    samples.push_back({st.delta1, st.delta2, st.sigma2, st.c1_g1, u_prev * R.col(2), st.B11});
    u_prev = st.u;
  }
  REQUIRE_FALSE(sim.outcome().diverged);
  double worst_z = 0, worst_xy = 0, scale = 0;
  for (size_t k = 2000; k + 1 < samples.size(); ++k) {  // after the first 2 s
    const Sample &a = samples[k - 1], &s = samples[k], &b = samples[k + 1];
    const Eigen::Vector3d d2_dot = (b.d2 - a.d2) / (2 * dt);
    const Eigen::Vector3d d1_dot = (b.d1 - a.d1) / (2 * dt);
    const Eigen::Vector3d eps1 = s.f - s.c1g1 - s.m * d1_dot;
    const Eigen::Vector3d eps2 = -(b.c1g1 - a.c1g1) / (2 * dt) / (gains.k1 * s.m);
    const Eigen::Vector3d terms = -gains.k2 * s.d2 - gains.k1 * s.d1 - gains.alpha2 * s.s2;
    const Eigen::Vector3d residual = d2_dot - (terms + eps2 - eps1 / s.m);
    worst_z = std::max(worst_z, std::abs(residual.z()));
    worst_xy = std::max(worst_xy, residual.head<2>().norm());
    scale = std::max(scale, terms.norm());
  }
  INFO("max |terms| " << scale << ", worst residual z " << worst_z << ", xy " << worst_xy);
  REQUIRE(scale > 1e-3);  // the test is not vacuous: the errors move
  // Vertically F = F* up to the Euler step of u and O(dt^2) differences.
  CHECK(worst_z < 1e-3 * scale);
  // Horizontally F - F* = u R (wy - wy*, -(wx - wx*), 0): the inner loop's rate-tracking
  // error, which the paper's time-scale separation assumes small (measured 1.1%; bound 3%).
  CHECK(worst_xy < 0.03 * scale);
}

TEST_CASE("the controller's camera mounting is the model's, the one the visual servo sees",
          "[closed_loop][camera]") {
  // One source for R_BS: the kernels' camera_pose at xi = 0 (the description's camera:).
  const Simulation sim(testing::hover(0.01));
  const ars_kernels* k = ars_reference_kernels();
  const Eigen::VectorXd xi0 = Eigen::VectorXd::Zero(k->dof);
  Eigen::Vector3d p_BS;
  Eigen::Matrix3d R_BS;
  k->camera_pose(xi0.data(), p_BS.data(), R_BS.data());
  CHECK(sim.controller().options().R_BS == R_BS);
  // The reference model's camera looks down: sRu = diag(-1, 1, -1), exactly (the generator
  // snaps the rotation's round-off).
  CHECK(R_BS == Eigen::Vector3d(-1, 1, -1).asDiagonal().toDenseMatrix());
}

TEST_CASE("an equilibrium with zero error stays put", "[closed_loop]") {
  Simulation sim(hover(5));
  const Eigen::VectorXd xi0 = sim.plant().xi();
  sim.run();
  REQUIRE_FALSE(sim.outcome().diverged);
  // Hover thrust m g exactly, zero torques up to the gravity torque of the arm's offset CoM,
  // which the model cancels exactly: round-off only.
  CHECK((sim.plant().xi() - xi0).norm() < 1e-9);
  CHECK(sim.plant().xi_dot().norm() < 1e-9);
  CHECK(sim.controller().state().u == Approx(2.04 * 9.81).epsilon(1e-12));
}

namespace {
// Hover under a constant horizontal force on the plant (a steady wind), the controller not told.
Eigen::Vector3d hover_with_wind(bool integral, double seconds) {
  Scenario s = hover(seconds);
  s.integral = integral;
  Simulation sim(s);
  Eigen::VectorXd u_bar(11);
  // Drive the parts by hand so that the force can be added to the plant's input.
  Plant& plant = sim.plant();
  ars::runtime::BacksteppingController controller = sim.controller();
  Sensors sensors(ars_reference_kernels(), {}, 1);
  ars::runtime::Measurement m(5);
  ars::runtime::Reference r(5);
  sensors.sample(plant.xi(), plant.xi_dot(), m);
  controller.reset(m);
  const long steps = std::lround(seconds * 1000);
  for (long k = 0; k < steps; ++k) {
    sensors.sample(plant.xi(), plant.xi_dot(), m);
    u_bar = controller.step(m, r);
    u_bar.head<3>() += Eigen::Vector3d(1.0, -0.5, 0.3);  // N, in W
    REQUIRE(plant.step(u_bar, 1e-3));
  }
  return plant.xi_dot().head<3>();
}
}  // namespace

TEST_CASE("a constant disturbance force is rejected by the integral terms", "[closed_loop]") {
  // A force d adds d/m to delta1_dot and delta2_dot. With alpha1 = alpha2 = 0 the loop's rest
  // point solves k1 (delta2 - delta1) + d/m = 0 and -k2 delta2 - k1 delta1 + d/m = 0:
  // delta1 = (d/m)(k1 + k2) / (k1 (k1 + k2) ... ) != 0, a lasting offset. With the integrals
  // the rest point is delta1 = delta2 = 0 (sigma1, sigma2 absorb d), reached exponentially
  // (slowest pole of s^4 + 13 s^3 + 49 s^2 + 65 s + 25: -0.65 1/s).
  const Eigen::Vector3d with = hover_with_wind(true, 20);
  const Eigen::Vector3d without = hover_with_wind(false, 20);
  INFO("with integral " << with.transpose() << "; without " << without.transpose());
  CHECK(with.norm() < 2e-4);  // e^(-0.65 * 20) ~ 2e-6 of an O(0.1) m/s initial error, + margin
  CHECK(without.norm() > 0.05);
}

TEST_CASE("equal seeds give byte-identical logs, different seeds differ",
          "[closed_loop][determinism]") {
  Scenario s = moving(1.0);
  s.noise.attitude = 2 * 3.141592653589793 / 180;  // the paper's noisy run
  s.noise.angular_velocity = 5 * 3.141592653589793 / 180;
  s.noise.velocity = 0.05;
  s.noise.joint_angle = 1e-3;
  s.noise.joint_rate = 1e-2;
  s.model_error = 0.3;
  auto text = [](const Scenario& sc) {
    Simulation sim(sc);
    sim.run();
    return csv_text(sim);
  };
  const std::string a = text(s), b = text(s);
  CHECK(a.size() > 100000);
  CHECK(a == b);
  s.seed = 2;
  CHECK(text(s) != a);
}

TEST_CASE("divergence stops the run with the time, the cause and the state, keeping the log",
          "[closed_loop][divergence]") {
  SECTION("a tilt beyond the limit") {
    Scenario s = hover(5);
    s.references.v_W[0] = {4.0, 0, 0, 0};  // a 4 m/s step: the UAV pitches hard
    s.limits.max_tilt = 0.2;
    Simulation sim(s);
    const Outcome o = sim.run();
    REQUIRE(o.diverged);
    CHECK_THAT(o.message, Catch::StartsWith("diverged at t = "));
    CHECK_THAT(o.message, Catch::Contains("beyond the limit") && Catch::Contains("xi = ("));
    CHECK(o.end_time > 0);
    CHECK(o.end_time < 5);
    CHECK(sim.log().rows() == static_cast<size_t>(std::lround(o.end_time * 1000)) + 1);
    CHECK_THAT(csv_text(sim), Catch::Contains("# " + o.message));
  }
  SECTION("an unstable gain set") {
    Scenario s = hover(10);
    s.references.v_W[2] = {0.5, 0, 0, 0};
    s.gains.inner.K_r.head<3>().setConstant(1e5);  // K dt = 100: the discrete loop explodes
    Simulation sim(s);
    const Outcome o = sim.run();
    REQUIRE(o.diverged);
    CHECK_THAT(o.message, Catch::StartsWith("diverged at t = "));
    CHECK(sim.log().rows() > 0);
  }
}
