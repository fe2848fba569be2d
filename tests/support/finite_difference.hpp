// Sixth-order central differences, the numeric derivatives every oracle and test uses.
//
// The seven-point stencil
//   f'(0) ~ [45 (f(h) - f(-h)) - 9 (f(2h) - f(-2h)) + (f(3h) - f(-3h))] / (60 h)
// has a truncation error of h^6 / 140 |f^(7)| and a rounding error of about 1.8 eps |f| / h.
// The functions here are trigonometric polynomials of unit-scale angles (rad) and linear in
// positions (m), with |f^(7)| up to ~2^7 |f| (energies are quadratic in rotation entries). At
// h = 5e-3 the truncation is ~1e-14 |f| and the rounding ~1e-13 |f|: measured, oracle and
// MuJoCo agree to ~2e-13. The plain O(h^2) central difference is at best ~1e-10 (h ~ 6e-6),
// the fourth-order stencil ~7e-13 (h ~ 1e-3). kStep is that step.
//
// The error is relative to |f|, not to |f'|: a derivative much smaller than f / (1 rad) (a
// small Coriolis force from a large kinetic energy) is known only to ~1e-13 |f| absolute.
#pragma once

#include <Eigen/Core>

#include <type_traits>
#include <utility>

namespace ars::test {

inline constexpr double kStep = 5e-3;

// d/dt f(t) at t = 0 for a function of one real variable returning a double or any Eigen
// type (evaluated into its plain type).
template <class F>
auto derivative(F&& f, double h = kStep) {
  using Result = std::decay_t<decltype(std::declval<F&>()(0.0))>;
  const Result d1 = f(h) - f(-h), d2 = f(2 * h) - f(-2 * h), d3 = f(3 * h) - f(-3 * h);
  return Result((45.0 * d1 - 9.0 * d2 + d3) / (60.0 * h));
}

// d/dt f(x + t v) at t = 0: the derivative of f along v. The step is taken on t, so with v of
// unit scale the step in x is about h.
template <class F>
auto directional_derivative(F&& f, const Eigen::VectorXd& x, const Eigen::VectorXd& v,
                            double h = kStep) {
  return derivative([&](double t) { return f(Eigen::VectorXd(x + t * v)); }, h);
}

// Gradient of a scalar function, one coordinate at a time.
template <class F>
Eigen::VectorXd gradient(F&& f, const Eigen::VectorXd& x, double h = kStep) {
  Eigen::VectorXd grad(x.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    grad[i] = directional_derivative(f, x, Eigen::VectorXd::Unit(x.size(), i), h);
  return grad;
}

// Jacobian (column j = df/dx_j) of a vector function.
template <class F>
Eigen::MatrixXd jacobian(F&& f, const Eigen::VectorXd& x, double h = kStep) {
  Eigen::MatrixXd J;
  for (Eigen::Index j = 0; j < x.size(); ++j) {
    const Eigen::VectorXd column =
        directional_derivative(f, x, Eigen::VectorXd::Unit(x.size(), j), h);
    if (j == 0) J.resize(column.size(), x.size());
    J.col(j) = column;
  }
  return J;
}

}  // namespace ars::test
