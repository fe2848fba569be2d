// The gain structs: the paper's presets and validate()'s messages.
#include "runtime/gains.hpp"

#include <catch2/catch.hpp>

using ars::runtime::Gains;

TEST_CASE("the velocity-control preset is the paper's section V.A gain set", "[gains]") {
  const Gains g = Gains::paper_velocity_control();
  CHECK(g.outer.k1 == 3);
  CHECK(g.outer.alpha1 == 5);
  CHECK(g.outer.k2 == 10);
  CHECK(g.outer.alpha2 == 5);
  // K_r = 10 diag(I3, 100 I5), alpha_r = 5 diag(1, 1, 1, 500, 500, 2500, 2500, 500)
  Eigen::VectorXd K(8), a(8);
  K << 10, 10, 10, 1000, 1000, 1000, 1000, 1000;
  a << 5, 5, 5, 2500, 2500, 12500, 12500, 2500;
  CHECK(g.inner.K_r == K);
  CHECK(g.inner.alpha_r == a);
  CHECK(g.check(5).empty());
}

TEST_CASE("the visual-servo preset is the paper's section V.B gain set", "[gains]") {
  const Gains g = Gains::paper_visual_servo();
  CHECK(g.outer.k1 == 1);
  CHECK(g.outer.alpha1 == 1);
  CHECK(g.outer.k2 == 10);
  CHECK(g.outer.alpha2 == 3);
  Eigen::VectorXd K(8), a(8);
  K << 10, 10, 10, 100, 200, 100, 100, 100;
  a << 1, 1, 1, 10, 10, 10, 10, 10;
  CHECK(g.inner.K_r == K);
  CHECK(g.inner.alpha_r == a);
}

TEST_CASE("validate() names the gain, what it expected and what it found", "[gains]") {
  Gains g = Gains::paper_velocity_control();
  CHECK(g.check(4) == "inner.K_r: expected 7 entries (3 + 4 joints), found 8");
  g.outer.k2 = -1;
  CHECK(g.check(5) == "outer.k2: expected a finite gain > 0, found -1");
  CHECK_THROWS_WITH(g.validate(5), "outer.k2: expected a finite gain > 0, found -1");
  g = Gains::paper_velocity_control();
  g.inner.alpha_r(6) = -2;
  CHECK(g.check(5) == "inner.alpha_r[6]: expected a finite gain >= 0, found -2");
}

TEST_CASE("without_integral() zeroes exactly the integral gains", "[gains]") {
  const Gains g = Gains::paper_velocity_control().without_integral();
  CHECK(g.outer.alpha1 == 0);
  CHECK(g.outer.alpha2 == 0);
  CHECK(g.inner.alpha_r.isZero());
  CHECK(g.outer.k1 == 3);
  CHECK(g.inner.K_r(3) == 1000);
  CHECK(g.check(5).empty());
}
