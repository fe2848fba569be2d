// The 1 kHz loop never allocates: plant, sensors, controller and the log row. Global
// operator new is replaced in this test binary and counts while a flag is set.
#include "helpers.hpp"
#include "sim/simulation.hpp"

#include <catch2/catch.hpp>

#include <atomic>
#include <cstdlib>
#include <new>

namespace {
std::atomic<bool> counting{false};
std::atomic<long> allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  if (counting) ++allocations;
  if (void* p = std::malloc(size ? size : 1)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) { return operator new(size); }
void* operator new(std::size_t size, const std::nothrow_t&) noexcept {
  if (counting) ++allocations;
  return std::malloc(size ? size : 1);
}
void* operator new[](std::size_t size, const std::nothrow_t& t) noexcept { return operator new(size, t); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }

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
