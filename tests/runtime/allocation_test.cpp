// A control step never allocates: global operator new is replaced in this test binary and
// counts allocations while a flag is set.
#include "runtime/backstepping.hpp"

#include "reference.h"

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

TEST_CASE("10000 control steps allocate nothing", "[backstepping][allocation]") {
  using namespace ars::runtime;
  BacksteppingController c(Model(ars_reference_kernels()), Gains::paper_velocity_control());
  Measurement m(5);
  m.q << 0, -0.8, 1.0, -0.6, 0;
  Reference r(5);
  c.reset(m);
  // The counter works: a deliberate allocation is seen.
  counting = true;
  { auto* p = new double[4]; delete[] p; }
  counting = false;
  REQUIRE(allocations == 1);
  allocations = 0;

  counting = true;
  for (int k = 0; k < 10000; ++k) {
    r.v_W(0) = 0.3 * std::sin(1e-3 * k);
    r.q_dot(2) = 0.2 * std::cos(1e-3 * k);
    m.v_W(0) = 0.9 * r.v_W(0);
    m.omega_B(1) = 0.01 * std::sin(2e-3 * k);
    c.step(m, r);
  }
  counting = false;
  CHECK(allocations == 0);
  CHECK(c.state().u_bar.allFinite());
}
