#include "symbolic/base_parameters.hpp"

#include <Eigen/Dense>
#include <fmt/format.h>

#include <cmath>
#include <cstdlib>
#include <random>
#include <stdexcept>

namespace ars::gen::sym {

BaseParameters find_base_parameters(const Graph& g, const std::vector<Id>& Y, int nv,
                                    const std::vector<Inputs>& states, double tolerance) {
  const int np = static_cast<int>(Y.size()) / nv;
  const int S = static_cast<int>(states.size());
  Eigen::MatrixXd A(S * nv, np);
  for (int s = 0; s < S; ++s) {
    const std::vector<double> y = evaluate(g, Y, states[s]);
    for (int j = 0; j < np; ++j)
      for (int i = 0; i < nv; ++i) A(s * nv + i, j) = y[static_cast<size_t>(i + nv * j)];
  }
  BaseParameters bp;
  bp.samples = S;
  bp.tolerance = tolerance;
  const double scale = A.colwise().norm().maxCoeff();

  // Columns in theta's order against the kept ones (modified Gram-Schmidt, twice).
  Eigen::MatrixXd Q(A.rows(), 0);
  bp.smallest_kept = INFINITY;
  for (int j = 0; j < np; ++j) {
    Eigen::VectorXd r = A.col(j);
    for (int pass = 0; pass < 2; ++pass)
      for (int k = 0; k < Q.cols(); ++k) r -= Q.col(k).dot(r) * Q.col(k);
    const double rel = r.norm() / scale;
    if (rel > tolerance) {
      bp.independent.push_back(j);
      Q.conservativeResize(Eigen::NoChange, Q.cols() + 1);
      Q.col(Q.cols() - 1) = r / r.norm();
      bp.smallest_kept = std::min(bp.smallest_kept, rel);
    } else {
      bp.dependent.push_back(j);
      bp.largest_dropped = std::max(bp.largest_dropped, rel);
    }
  }
  Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(A);
  qr.setThreshold(tolerance);
  bp.numeric_rank = static_cast<int>(qr.rank());
  if (bp.numeric_rank != static_cast<int>(bp.independent.size()))
    throw std::logic_error(fmt::format(
        "base parameters: {} independent columns in order but numeric rank {} (tolerance {})",
        bp.independent.size(), bp.numeric_rank, tolerance));

  // Y_dep = Y_b K by least squares (exact up to rounding), K rounded to 12 digits.
  const int r = static_cast<int>(bp.independent.size());
  const int d = static_cast<int>(bp.dependent.size());
  Eigen::MatrixXd Yb(A.rows(), r), Yd(A.rows(), d);
  for (int k = 0; k < r; ++k) Yb.col(k) = A.col(bp.independent[k]);
  for (int k = 0; k < d; ++k) Yd.col(k) = A.col(bp.dependent[k]);
  const Eigen::MatrixXd K = Yb.colPivHouseholderQr().solve(Yd);
  bp.K.resize(static_cast<size_t>(r * d));
  for (int c = 0; c < d; ++c)
    for (int i = 0; i < r; ++i) {
      double k = K(i, c);
      k = std::abs(k) < 1e-10 ? 0.0 : std::strtod(fmt::format("{:.12g}", k).c_str(), nullptr);
      bp.K[static_cast<size_t>(i + r * c)] = k;
    }
  return bp;
}

BaseParameters find_base_parameters(const Graph& g, const std::vector<Id>& Y, int nq, int nv,
                                    const std::vector<double>& theta, int samples,
                                    std::uint64_t seed, double tolerance, int unit_quaternion) {
  std::mt19937_64 rng(seed);
  auto uniform = [&] { return -1.5 + 3.0 * (static_cast<double>(rng() >> 11) * 0x1.0p-53); };
  std::vector<std::vector<double>> xi(samples), xi_dot(samples), xi_ddot(samples);
  std::vector<Inputs> states;
  for (int s = 0; s < samples; ++s) {
    for (int i = 0; i < nq; ++i) xi[s].push_back(uniform());
    if (unit_quaternion >= 0) {
      double* q = xi[s].data() + unit_quaternion;
      const double norm = std::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
      for (int k = 0; k < 4; ++k) q[k] /= norm;
    }
    for (int i = 0; i < nv; ++i) xi_dot[s].push_back(uniform());
    for (int i = 0; i < nv; ++i) xi_ddot[s].push_back(uniform());
    states.push_back({theta.data(), xi[s].data(), xi_dot[s].data(), nullptr, xi_ddot[s].data()});
  }
  return find_base_parameters(g, Y, nv, states, tolerance);
}

std::vector<std::string> BaseParameters::names(const std::vector<std::string>& theta_names) const {
  const int r = static_cast<int>(independent.size());
  std::vector<std::string> out;
  for (int i = 0; i < r; ++i) {
    std::string s = theta_names[static_cast<size_t>(independent[i])];
    for (size_t c = 0; c < dependent.size(); ++c) {
      const double k = K[static_cast<size_t>(i + r * static_cast<int>(c))];
      if (k == 0.0) continue;
      const std::string& name = theta_names[static_cast<size_t>(dependent[c])];
      if (k == 1.0)
        s += " + " + name;
      else if (k == -1.0)
        s += " - " + name;
      else
        s += fmt::format(" {} {:.12g}*{}", k < 0 ? "-" : "+", std::abs(k), name);
    }
    out.push_back(s);
  }
  return out;
}

std::vector<Id> base_parameter_map(Graph& g, const BaseParameters& bp,
                                   const std::vector<Id>& theta) {
  const int r = static_cast<int>(bp.independent.size());
  std::vector<Id> out;
  for (int i = 0; i < r; ++i) {
    Id s = theta[static_cast<size_t>(bp.independent[i])];
    for (size_t c = 0; c < bp.dependent.size(); ++c) {
      const double k = bp.K[static_cast<size_t>(i + r * static_cast<int>(c))];
      if (k != 0.0) s = g.add(s, g.mul(g.constant(k), theta[static_cast<size_t>(bp.dependent[c])]));
    }
    out.push_back(s);
  }
  return out;
}

}  // namespace ars::gen::sym
