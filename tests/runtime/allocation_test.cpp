// A control step never allocates: global operator new is replaced in this test binary and
// counts allocations while a flag is set.
#include "runtime/backstepping.hpp"

#include "reference.h"

#include "support/count_allocations.hpp"

#include <catch2/catch.hpp>

using ars::test::allocations;
using ars::test::counting;

TEST_CASE("10000 control steps allocate nothing", "[backstepping][allocation]") {
  using namespace ars::runtime;
  BacksteppingController c(Model(ars_reference_kernels()), Gains::paper_velocity_control());
  Measurement m(5);
  m.q << 0, -0.8, 1.0, -0.6, 0;
  Reference r(5);
  c.reset(m);
  // The counter works: a deliberate allocation is seen.
  counting = true;
  {
    auto* p = new double[4];
    delete[] p;
  }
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
