#include "sim/tune/stability_bound.hpp"

#include "runtime/geometry.hpp"

#include "sim/rng.hpp"

#include <fmt/format.h>

#include <Eigen/SVD>

#include <algorithm>
#include <cmath>
#include <limits>
#include <stdexcept>

namespace ars::tune {

using runtime::skew;

namespace {

Eigen::Matrix3d pseudo_inverse(const Eigen::Matrix3d& A) {
  Eigen::JacobiSVD<Eigen::Matrix3d> svd(A, Eigen::ComputeFullU | Eigen::ComputeFullV);
  const Eigen::Vector3d s = svd.singularValues();
  const double cutoff = 1e-12 * std::max(1.0, s(0));
  Eigen::Vector3d s_inv = Eigen::Vector3d::Zero();
  for (int i = 0; i < 3; ++i)
    if (s(i) > cutoff) s_inv(i) = 1 / s(i);
  return svd.matrixV() * s_inv.asDiagonal() * svd.matrixU().transpose();
}

}  // namespace

Eigen::Matrix3d thrust_rate_matrix(const Eigen::Matrix3d& R_WB, const Eigen::Matrix3d& T) {
  // F_dot = u R_WB (omega_B_dot x e3) + eps3 = -u [R_WB e3]x T phi_ddot + eps3, eq. (33)
  return -skew(R_WB.col(2)) * T;
}

double spectral_norm(const Eigen::MatrixXd& M) {
  if (M.size() == 0) return 0;
  Eigen::JacobiSVD<Eigen::MatrixXd> svd(M);
  return svd.singularValues()(0);
}

BoundTerms bound_terms(const Eigen::MatrixXd& B, const Eigen::Matrix3d& A, double g) {
  if (B.rows() < 6 || B.cols() != B.rows())
    throw std::invalid_argument(
        fmt::format("bound_terms: expected a square B of size >= 6, found "
                    "{}x{}",
                    B.rows(), B.cols()));
  const Eigen::Matrix3d B11 = B.block<3, 3>(0, 0);
  const Eigen::Matrix3d B12 = B.block<3, 3>(0, 3);
  BoundTerms t;
  t.u = spectral_norm(B11) * g;  // hover thrust u ~ |B11| g
  t.B12_norm = spectral_norm(B12);
  t.B12_Aplus = spectral_norm(B12 * pseudo_inverse(A));
  t.beta = t.B12_Aplus / t.u;
  t.k = t.B12_norm > 0 ? spectral_norm(B11) / t.B12_norm : std::numeric_limits<double>::infinity();
  return t;
}

std::vector<JointRange> joint_ranges(const ars_kernels* kernels) {
  const int n = kernels->num_joints;
  Eigen::VectorXd lower(n), upper(n), velocity(n);
  kernels->joint_limits(lower.data(), upper.data(), velocity.data());
  std::vector<JointRange> joints;
  for (int i = 0; i < n; ++i) joints.push_back({kernels->joint_names[i], lower(i), upper(i)});
  return joints;
}

std::string WorkspaceOptions::check(int num_joints) const {
  if (static_cast<int>(joints.size()) != num_joints)
    return fmt::format("stability.joints: expected {} joint ranges, found {}", num_joints,
                       joints.size());
  for (const JointRange& j : joints)
    if (!(j.lower <= j.upper) || !std::isfinite(j.lower) || !std::isfinite(j.upper))
      return fmt::format("stability.joints.{}: expected lower <= upper, found [{}, {}]", j.name,
                         j.lower, j.upper);
  if (samples < 0) return fmt::format("stability.samples: expected >= 0, found {}", samples);
  if (attitudes.empty()) return "stability.attitudes: expected at least one attitude, found none";
  for (const Eigen::Vector3d& a : attitudes)
    if (std::abs(a(1)) >= 1.5)
      return fmt::format("stability.attitudes: expected |pitch| < 1.5 rad, found {}", a(1));
  if (payload_masses.empty()) return "stability.payload_masses: expected at least one mass";
  for (double m : payload_masses)
    if (!(m >= 0)) return fmt::format("stability.payload_masses: expected >= 0 kg, found {}", m);
  for (const Eigen::VectorXd& q : extra_configurations)
    if (q.size() != num_joints)
      return fmt::format("stability: expected configurations of {} joints, found {}", num_joints,
                         q.size());
  return {};
}

std::vector<Eigen::VectorXd> workspace_configurations(const WorkspaceOptions& options,
                                                      long* grid_size) {
  const int n = static_cast<int>(options.joints.size());
  // The configurations: a grid over the joint box (per joint its lower and upper limit, the
  // midpoint, and 0 when inside: the stretched arm, where the centre of mass is farthest from
  // the UAV origin), the extras, then uniform draws.
  std::vector<Eigen::VectorXd> qs;
  Eigen::VectorXd lo(n), hi(n);
  for (int j = 0; j < n; ++j) lo(j) = options.joints[j].lower, hi(j) = options.joints[j].upper;
  std::vector<std::vector<double>> levels(n);
  long grid = 1;
  for (int j = 0; j < n; ++j) {
    levels[j] = {lo(j), hi(j), 0.5 * (lo(j) + hi(j))};
    if (lo(j) < 0 && hi(j) > 0 && std::abs(0.5 * (lo(j) + hi(j))) > 1e-12) levels[j].push_back(0);
    if (lo(j) == hi(j)) levels[j] = {lo(j)};
    grid *= static_cast<long>(levels[j].size());
  }
  if (grid > 1000000)
    throw std::invalid_argument("evaluate_workspace: too many joints for the grid");
  for (long cell = 0; cell < grid; ++cell) {
    Eigen::VectorXd q(n);
    long rest = cell;
    for (int j = 0; j < n; ++j) {
      const long size = static_cast<long>(levels[j].size());
      q(j) = levels[j][static_cast<size_t>(rest % size)];
      rest /= size;
    }
    qs.push_back(q);
  }
  for (const Eigen::VectorXd& q : options.extra_configurations) qs.push_back(q);
  sim::Rng rng(options.seed);
  for (int s = 0; s < options.samples; ++s) {
    Eigen::VectorXd q(n);
    for (int j = 0; j < n; ++j) q(j) = lo(j) + (hi(j) - lo(j)) * rng.uniform();
    qs.push_back(q);
  }

  if (grid_size) *grid_size = grid;
  return qs;
}

WorkspaceBound evaluate_workspace(const ars_kernels* kernels, const Eigen::VectorXd& theta,
                                  const WorkspaceOptions& options) {
  const int n = kernels->num_joints, dof = kernels->dof;
  if (std::string m = options.check(n); !m.empty()) throw std::invalid_argument(m);
  if (theta.size() != kernels->num_params)
    throw std::invalid_argument(fmt::format("evaluate_workspace: expected {} parameters, found {}",
                                            kernels->num_params, theta.size()));
  const int payload_index = kernels->params.payload_mass, gravity_index = kernels->params.gravity;

  long grid = 0;
  const std::vector<Eigen::VectorXd> qs = workspace_configurations(options, &grid);
  Eigen::VectorXd lo(n), hi(n);
  for (int j = 0; j < n; ++j) lo(j) = options.joints[j].lower, hi(j) = options.joints[j].upper;

  WorkspaceBound w;
  w.g = theta(gravity_index);
  w.beta = -1;
  w.k = std::numeric_limits<double>::infinity();
  w.u_min = std::numeric_limits<double>::infinity();
  w.u_max = 0;
  Eigen::VectorXd th = theta, xi = Eigen::VectorXd::Zero(dof);
  Eigen::MatrixXd B(dof, dof);
  Eigen::Matrix3d R_WB, T;
  for (double payload : options.payload_masses) {
    th(payload_index) = payload;
    for (const Eigen::Vector3d& rpy : options.attitudes) {
      xi.segment<3>(3) = rpy;
      kernels->body_rotation(xi.data(), R_WB.data());
      kernels->euler_rate_matrix(xi.data(), T.data());
      const Eigen::Matrix3d A = thrust_rate_matrix(R_WB, T);
      for (const Eigen::VectorXd& q : qs) {
        xi.tail(n) = q;
        kernels->mass_matrix(th.data(), xi.data(), B.data());
        const BoundTerms t = bound_terms(B, A, w.g);
        ++w.configurations;
        w.u_min = std::min(w.u_min, t.u), w.u_max = std::max(w.u_max, t.u);
        if (t.beta > w.beta)
          w.beta = t.beta, w.q_beta = q, w.rpy_beta = rpy, w.payload_beta = payload;
        if (t.k < w.k) w.k = t.k, w.q_k = q, w.rpy_k = rpy, w.payload_k = payload;
      }
    }
  }
  // Refine both worst cases by a compass search inside the joint box (steps 0.2 rad halved
  // down to 1e-4 rad): the sampled worst case is then a local extremum, not a grid artefact.
  long refined = 0;
  auto refine = [&](Eigen::VectorXd q, const Eigen::Vector3d& rpy, double payload, bool beta) {
    th(payload_index) = payload;
    xi.segment<3>(3) = rpy;
    kernels->body_rotation(xi.data(), R_WB.data());
    kernels->euler_rate_matrix(xi.data(), T.data());
    const Eigen::Matrix3d A = thrust_rate_matrix(R_WB, T);
    auto score = [&](const Eigen::VectorXd& qq) {
      xi.tail(n) = qq;
      kernels->mass_matrix(th.data(), xi.data(), B.data());
      const BoundTerms t = bound_terms(B, A, w.g);
      ++refined;
      return beta ? t.beta : -t.k;
    };
    double best = score(q);
    for (double step = 0.2; step >= 1e-4; step *= 0.5) {
      bool improved = true;
      while (improved) {
        improved = false;
        for (int j = 0; j < n; ++j)
          for (double dir : {1.0, -1.0}) {
            Eigen::VectorXd trial = q;
            trial(j) = std::clamp(q(j) + dir * step, lo(j), hi(j));
            if (trial(j) == q(j)) continue;
            const double v = score(trial);
            if (v > best + 1e-15 * std::abs(best)) best = v, q = trial, improved = true;
          }
      }
    }
    if (beta && best > w.beta) w.beta = best, w.q_beta = q;
    if (!beta && -best < w.k) w.k = -best, w.q_k = q;
  };
  refine(w.q_beta, w.rpy_beta, w.payload_beta, true);
  refine(w.q_k, w.rpy_k, w.payload_k, false);
  w.configurations += refined;

  w.sampling = fmt::format(
      "{} joint configurations (a grid of {} over the joint-limit box: each joint at its limits, "
      "midpoint and 0; {} given; {} uniform draws with seed {}) x {} attitude(s) x {} payload "
      "mass(es), then a compass search from each worst case ({} more points)",
      qs.size(), grid, options.extra_configurations.size(), options.samples, options.seed,
      options.attitudes.size(), options.payload_masses.size(), refined);
  return w;
}

const char* StabilityConstraints::name(int i) {
  static const char* names[kCount] = {"38a: alpha1 (1/u)|B12 A^+| < 1",
                                      "38b: [k1(k1+k2)+alpha1] (1/u)|B12 A^+| < 1",
                                      "condensed: 0 < k1(k1+k2)+alpha1 < 2 k g"};
  return names[i];
}

std::array<double, StabilityConstraints::kCount> StabilityConstraints::values(
    const runtime::OuterGains& gains) const {
  const double c = gain_combination(gains);
  return {gains.alpha1 * beta, c * beta, c / (2 * k * g)};
}

std::array<std::array<double, 3>, StabilityConstraints::kCount> StabilityConstraints::jacobian(
    const runtime::OuterGains& gains) const {
  // d c / d (k1, alpha1, k2) with c = k1 (k1 + k2) + alpha1
  const std::array<double, 3> dc = {2 * gains.k1 + gains.k2, 1.0, gains.k1};
  std::array<std::array<double, 3>, kCount> J{};
  J[0] = {0, beta, 0};
  for (int j = 0; j < 3; ++j) J[1][j] = dc[j] * beta, J[2][j] = dc[j] / (2 * k * g);
  return J;
}

std::array<double, StabilityConstraints::kCount> StabilityConstraints::slacks(
    const runtime::OuterGains& gains) const {
  std::array<double, kCount> s = values(gains);
  for (double& x : s) x = 1 - x;
  return s;
}

bool StabilityConstraints::hold(const runtime::OuterGains& gains) const {
  if (!(gain_combination(gains) > 0)) return false;
  for (double s : slacks(gains))
    if (!(s >= margin)) return false;
  return true;
}

}  // namespace ars::tune
