// The 1 kHz loop never allocates: plant, sensors, controller and the log row. Global
// operator new is replaced in this test binary and counts while a flag is set.
#include "helpers.hpp"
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
