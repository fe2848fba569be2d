// The expression graph: sharing, folding, and both differentiation modes against finite
// differences.
#include "symbolic/derivatives.hpp"
#include "symbolic/graph.hpp"

#include <catch2/catch.hpp>

#include <cmath>
#include <random>

using namespace ars::gen::sym;

TEST_CASE("graph: one node per distinct subexpression", "[graph]") {
  Graph g;
  const Id x = g.variable(Input::kXi, 0), y = g.variable(Input::kXi, 1);
  CHECK(g.mul(x, y) == g.mul(y, x));
  CHECK(g.add(x, y) == g.add(y, x));
  CHECK(g.sin(x) == g.sin(x));
  CHECK(g.variable(Input::kXi, 0) == x);
  CHECK(g.variable(Input::kXiDot, 0) != x);
  CHECK(g.sub(x, y) != g.sub(y, x));
}

TEST_CASE("graph: structural zeros, ones and signs fold at construction", "[graph]") {
  Graph g;
  const Id x = g.variable(Input::kXi, 0), y = g.variable(Input::kXi, 1);
  CHECK(g.mul(x, g.zero()) == g.zero());
  CHECK(g.mul(g.one(), x) == x);
  CHECK(g.add(x, g.zero()) == x);
  CHECK(g.sub(x, x) == g.zero());
  CHECK(g.neg(g.neg(x)) == x);
  CHECK(g.add(x, g.neg(y)) == g.sub(x, y));
  CHECK(g.mul(g.constant(-1.0), x) == g.neg(x));
  CHECK(g.mul(g.neg(x), g.neg(y)) == g.mul(x, y));
  CHECK(g.is_constant(g.mul(g.constant(2.0), g.constant(3.5)), 7.0));
  // sin^2 + cos^2 of one angle, bare or scaled, is the scale.
  const Id s = g.sin(x), c = g.cos(x);
  CHECK(g.add(g.mul(s, s), g.mul(c, c)) == g.one());
  CHECK(g.add(g.mul(y, g.mul(s, s)), g.mul(y, g.mul(c, c))) == y);
  // ... but not of two different angles.
  const Id cy = g.cos(y);
  CHECK(g.add(g.mul(s, s), g.mul(cy, cy)) != g.one());
}

namespace {
// A random expression over 3 variables, built with every operation.
Id random_expression(Graph& g, std::mt19937_64& rng, int depth) {
  std::uniform_int_distribution<int> pick(0, depth <= 0 ? 1 : 8);
  switch (pick(rng)) {
    case 0:
      return g.variable(Input::kXi, std::uniform_int_distribution<int>(0, 2)(rng));
    case 1:
      return g.constant(std::uniform_real_distribution<double>(-2.0, 2.0)(rng));
    case 2:
      return g.add(random_expression(g, rng, depth - 1), random_expression(g, rng, depth - 1));
    case 3:
      return g.sub(random_expression(g, rng, depth - 1), random_expression(g, rng, depth - 1));
    case 4:
    case 5:
      return g.mul(random_expression(g, rng, depth - 1), random_expression(g, rng, depth - 1));
    case 6:
      return g.neg(random_expression(g, rng, depth - 1));
    case 7:
      return g.sin(random_expression(g, rng, depth - 1));
    default:
      return g.cos(random_expression(g, rng, depth - 1));
  }
}
}  // namespace

TEST_CASE("graph: forward and reverse derivatives equal central differences",
          "[graph][derivatives]") {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 40; ++trial) {
    Graph g;
    const Id f = random_expression(g, rng, 6);
    std::vector<Id> vars = {g.variable(Input::kXi, 0), g.variable(Input::kXi, 1),
                            g.variable(Input::kXi, 2)};
    const std::vector<Id> grad = gradient(g, f, vars);
    double x[3] = {0.3, -0.7, 1.1};
    const double h = 1e-6;  // central differences: error O(h^2) ~ 1e-12 times the 3rd derivative
    for (int k = 0; k < 3; ++k) {
      const std::vector<Id> dir = forward_derivative(g, {f}, {{vars[k], g.one()}});
      double xp[3] = {x[0], x[1], x[2]}, xm[3] = {x[0], x[1], x[2]};
      xp[k] += h, xm[k] -= h;
      const double fd = (evaluate(g, {f}, {nullptr, xp, nullptr})[0] -
                         evaluate(g, {f}, {nullptr, xm, nullptr})[0]) /
                        (2 * h);
      const double fwd = evaluate(g, {dir[0]}, {nullptr, x, nullptr})[0];
      const double rev = evaluate(g, {grad[k]}, {nullptr, x, nullptr})[0];
      INFO("trial " << trial << ", variable " << k);
      CHECK(fwd == Approx(fd).margin(1e-6).epsilon(1e-6));
      CHECK(rev == Approx(fwd).margin(1e-12).epsilon(1e-12));
    }
  }
}

TEST_CASE("graph: a seeded reverse sweep equals the chain rule through the seeded nodes",
          "[graph][derivatives]") {
  // f = F(y1, y2) with y1 = sin(x0) x1, y2 = x0 + x1 and dF/dy = (y2, y1), i.e. F = y1 y2.
  Graph g;
  const Id x0 = g.variable(Input::kXi, 0), x1 = g.variable(Input::kXi, 1);
  const Id y1 = g.mul(g.sin(x0), x1), y2 = g.add(x0, x1);
  const std::vector<Id> seeded = gradient(g, {{y1, y2}, {y2, y1}}, {x0, x1});
  const std::vector<Id> direct = gradient(g, g.mul(y1, y2), {x0, x1});
  const double x[2] = {0.4, -1.3};
  for (int k = 0; k < 2; ++k)
    CHECK(evaluate(g, {seeded[k]}, {nullptr, x, nullptr})[0] ==
          Approx(evaluate(g, {direct[k]}, {nullptr, x, nullptr})[0]).epsilon(1e-14));
}
