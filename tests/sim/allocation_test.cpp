// The 1 kHz loop never allocates: plant, sensors, controller and the log row. Global
// operator new is replaced in this test binary and counts while a flag is set.
#include "helpers.hpp"
#include "sim/scenario.hpp"
#include "sim/simulation.hpp"

#include "support/count_allocations.hpp"

#include <catch2/catch.hpp>

using ars::test::allocations;
using ars::test::counting;

TEST_CASE("5000 closed-loop steps (with noise, model error, an event, the log) allocate nothing",
          "[simulation][allocation]") {
  ars::sim::Scenario s = ars::sim::testing::moving(5);
  s.noise.velocity = 0.05;
  s.noise.angular_velocity = 0.08;
  s.model_error = 0.3;
  s.events.push_back({1.0, 0.15});
  ars::sim::Simulation sim(s);
  REQUIRE(sim.step());  // the first row (checked against the columns) before counting
  counting = true;
  ::operator delete(::operator new(16));
  counting = false;
  REQUIRE(allocations == 1);
  allocations = 0;
  counting = true;
  long steps = 0;
  while (sim.step()) ++steps;
  counting = false;
  CHECK(steps > 4990);
  CHECK(allocations == 0);
  CHECK_FALSE(sim.outcome().diverged);
}

TEST_CASE("the visual-servo loop (camera frames, servo updates, 1 kHz control) allocates nothing",
          "[simulation][allocation][visual_servo]") {
  for (bool fast : {false, true}) {
    ars::sim::Scenario s =
        ars::sim::load_scenario(ARS_SOURCE_DIR "/scenarios/fig5_visual_servo_robust.yaml");
    s.duration = 8;  // 3 s of warm-up, then 5 s of servo: 125 camera frames
    s.visual_servo.warmup = 3;
    s.visual_servo.options.fast_compensation = fast;
    ars::sim::Simulation sim(s);
    REQUIRE(sim.step());
    allocations = 0;
    counting = true;
    long steps = 0;
    while (sim.step()) ++steps;
    counting = false;
    INFO("fast compensation " << fast);
    CHECK(steps > 7990);
    CHECK(allocations == 0);
    REQUIRE(sim.camera() != nullptr);
    CHECK(sim.camera()->frames() >= 124);
    CHECK(sim.servo()->state().used_points == 4);
  }
}
