// The simulator on the quaternion plant (plant: {base: quaternion}): the flip scenario flies
// through pitch +-90 deg and upside down and the paper's controller takes over again; the same
// closed loop on the twin plant as on the Euler plant away from the singularity; the scenario
// keys' errors.
#include "reference.h"
#include "sim/data_dir.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include "sim/helpers.hpp"

#include <Eigen/Geometry>
#include <catch2/catch.hpp>

#include <cmath>
#include <string>

using namespace ars::sim;
using ars::sim::testing::error_of;

TEST_CASE("flip scenario: once head over heels on the quaternion plant, then hover again",
          "[sim][quaternion][flip]") {
  const Scenario s = load_scenario(ARS_SOURCE_DIR "/scenarios/flip_quaternion.yaml");
  REQUIRE(s.plant_base == "quaternion");
  REQUIRE(s.flip.enabled);
  Simulation sim(s);
  REQUIRE(sim.plant().integrated()->base_kind == ARS_BASE_QUATERNION);
  const Outcome o = sim.run();
  INFO(o.message);
  REQUIRE_FALSE(o.diverged);
  const Log& log = sim.log();
  const LogGroup& q = log.group("q_WB");
  const LogGroup& omega = log.group("omega");
  // Along the run: the body's z axis pointed down (upside down), the quaternion went to -q
  // (a full turn: q -> -q), the turn was about the body's y axis, and q stayed unit.
  double min_up = 1, min_w = 1, max_pitch_view = 0, max_off_axis = 0, max_pitch_rate = 0;
  for (size_t r = 0; r < log.rows(); ++r) {
    const Eigen::Quaterniond qr(log.at(r, q[0]), log.at(r, q[1]), log.at(r, q[2]), log.at(r, q[3]));
    CHECK(std::abs(qr.norm() - 1) < 1e-12);
    min_up = std::min(min_up, qr.toRotationMatrix()(2, 2));
    min_w = std::min(min_w, qr.w());
    max_pitch_view = std::max(max_pitch_view, std::abs(log.at(r, log.column("pitch"))));
    if (log.at(r, 0) >= s.flip.start && log.at(r, 0) < s.flip.start + s.flip.duration) {
      max_off_axis = std::max(max_off_axis, std::hypot(log.at(r, omega[0]), log.at(r, omega[2])));
      max_pitch_rate = std::max(max_pitch_rate, std::abs(log.at(r, omega[1])));
    }
  }
  CHECK(min_up < -0.95);
  CHECK(min_w < -0.95);
  CHECK(max_pitch_view > 1.5);  // the Euler view passed within 4 deg of 90 deg
  // A turn about the body's y axis: the other rates stay small beside it (the arm's coupling).
  INFO("during the doublet: |omega_x, omega_z| up to " << max_off_axis << " rad/s, |omega_y| up to "
                                                       << max_pitch_rate << " rad/s");
  CHECK(max_pitch_rate > 15);
  CHECK(max_off_axis < 0.1 * max_pitch_rate);
  // The renormalisation's correction is RK4's departure from the unit sphere: tiny.
  CHECK(sim.plant().quaternion_drift() < 1e-10);
  CHECK(sim.plant().quaternion_drift() > 0);
  // At the end the paper's controller hovers upright again: small tilt, small velocity.
  const size_t last = log.rows() - 1;
  const Eigen::Quaterniond qe(log.at(last, q[0]), log.at(last, q[1]), log.at(last, q[2]),
                              log.at(last, q[3]));
  CHECK(qe.toRotationMatrix()(2, 2) > std::cos(5 * M_PI / 180));
  const LogGroup& v = log.group("v");
  CHECK(Eigen::Vector3d(log.at(last, v[0]), log.at(last, v[1]), log.at(last, v[2])).norm() < 0.5);
}

TEST_CASE("quaternion plant: the paper's loop flies the same on the twin as on the Euler plant",
          "[sim][quaternion]") {
  // Away from the singularity the two plants are the same dynamics in other coordinates; they
  // differ only by how the input is held over a step (u_phi, or the body torque E^-T u_phi).
  Scenario e = ars::sim::testing::moving(5);
  e.plant_base = "euler_zyx";
  Scenario q = e;
  q.plant_base = "quaternion";
  Simulation se(e), sq(q);
  REQUIRE_FALSE(se.run().diverged);
  REQUIRE_FALSE(sq.run().diverged);
  REQUIRE(se.log().rows() == sq.log().rows());
  double dv = 0, dphi = 0, dq = 0, v_scale = 0;
  const LogGroup &v = se.log().group("v"), &phi = se.log().group("attitude"),
                 &joints = se.log().group("q");
  for (size_t r = 0; r < se.log().rows(); ++r) {
    for (int k = 0; k < 3; ++k) {
      dv = std::max(dv, std::abs(se.log().at(r, v[k]) - sq.log().at(r, v[k])));
      dphi = std::max(dphi, std::abs(se.log().at(r, phi[k]) - sq.log().at(r, phi[k])));
      v_scale = std::max(v_scale, std::abs(se.log().at(r, v[k])));
    }
    for (int j = 0; j < 5; ++j)
      dq = std::max(dq, std::abs(se.log().at(r, joints[j]) - sq.log().at(r, joints[j])));
  }
  INFO("max differences: v " << dv << " m/s (of " << v_scale << "), attitude " << dphi
                             << " rad, joints " << dq << " rad");
  CHECK(v_scale > 0.1);
  CHECK(dv < 1e-4);
  CHECK(dphi < 1e-4);
  CHECK(dq < 1e-4);
  CHECK(sq.plant().quaternion_drift() < 1e-12);
}

TEST_CASE("quaternion plant: the default plant of a scenario file", "[sim][quaternion][scenario]") {
  const std::string head = "name: x\nduration: 1\nreferences: {v_x: {amplitude: 0}}\n";
  // Not said: the model's quaternion twin (reference_quat is built in).
  const Scenario d = ars::sim::parse_scenario(head, "x.yaml");
  CHECK(d.plant_base == "quaternion");
  CHECK(d.plant_name() == "reference_quat");
  Simulation sim(d);
  CHECK(sim.plant().integrated()->base_kind == ARS_BASE_QUATERNION);
  CHECK(sim.plant().integrated() != sim.plant().kernels());
  // The Euler plant stays selectable: the model itself.
  const Scenario e = ars::sim::parse_scenario(head + "plant: {base: euler_zyx}\n", "x.yaml");
  CHECK(e.plant_base == "euler_zyx");
  Simulation se(e);
  CHECK(se.plant().integrated() == se.plant().kernels());
  CHECK(se.plant().integrated()->base_kind == ARS_BASE_EULER_ZYX);
}

TEST_CASE("quaternion plant: the scenario keys' errors", "[sim][quaternion][scenario]") {
  const std::string head = "name: x\nduration: 1\nreferences: {v_x: {amplitude: 0}}\n";
  CHECK_THAT(error_of(head + "plant: {base: rodrigues}\n"),
             Catch::Contains("x.yaml:4: plant.base: expected euler_zyx or quaternion, found "
                             "'rodrigues'"));
  CHECK_THAT(error_of(head + "plant: {base: quaternion, model: reference}\n"),
             Catch::Contains("plant.model: expected 'reference' on the quaternion base"));
  CHECK_THAT(error_of(head + "plant: {base: quaternion, model: nothing}\n"),
             Catch::Contains("expected the quaternion-base model 'nothing' of 'reference'"));
  CHECK_THAT(error_of(head + "plant: {base: euler_zyx}\nflip: {start: 0.5}\n"),
             Catch::Contains("flip: expected plant: {base: quaternion}"));
  CHECK(error_of(head + "flip: {start: 0.5}\n") == "(no error)");  // the default plant
  CHECK_THAT(error_of(head + "model: reference_quat\n"),
             Catch::Contains("model: expected a model on the Euler-angle base"));
  CHECK(error_of(head + "plant: {base: quaternion}\nflip: {start: 0.5}\n") == "(no error)");
}
