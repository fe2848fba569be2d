#include "sim/tune/inner_stability.hpp"

#include <fmt/format.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <Eigen/LU>

#include <algorithm>
#include <cmath>
#include <complex>
#include <stdexcept>

namespace ars::tune {

Eigen::MatrixXd inner_loop_map(const Eigen::MatrixXd& M, const Eigen::VectorXd& K,
                               const Eigen::VectorXd& alpha, double dt) {
  const Eigen::Index r = M.rows();
  if (M.cols() != r || K.size() != r || alpha.size() != r)
    throw std::invalid_argument(fmt::format(
        "inner_loop_map: expected a square M and diagonals of its size, found {}x{}, {}, {}",
        M.rows(), M.cols(), K.size(), alpha.size()));
  Eigen::MatrixXd Phi(2 * r, 2 * r);
  Phi.topLeftCorner(r, r) = Eigen::MatrixXd::Identity(r, r) - dt * M * K.asDiagonal();
  Phi.topRightCorner(r, r) = -dt * M * alpha.asDiagonal();
  Phi.bottomLeftCorner(r, r) = dt * Eigen::MatrixXd::Identity(r, r);
  Phi.bottomRightCorner(r, r) = Eigen::MatrixXd::Identity(r, r);
  return Phi;
}

std::vector<SpectralRadius> inner_loop_moduli(const Eigen::MatrixXd& M, const Eigen::VectorXd& K,
                                              const Eigen::VectorXd& alpha, double dt, int count,
                                              bool derivatives) {
  const Eigen::MatrixXd Phi = inner_loop_map(M, K, alpha, dt);
  const Eigen::Index r = M.rows();
  if (count < 1 || count > r)
    throw std::invalid_argument(
        fmt::format("inner_loop_moduli: expected 1 <= count <= {}, found {}", r, count));
  Eigen::EigenSolver<Eigen::MatrixXd> es(Phi, derivatives);
  const Eigen::VectorXcd lambda = es.eigenvalues();
  // One eigenvalue per conjugate pair (EigenSolver gives real ones an exact zero imaginary
  // part), sorted by modulus.
  std::vector<Eigen::Index> order;
  for (Eigen::Index i = 0; i < lambda.size(); ++i)
    if (lambda(i).imag() >= 0) order.push_back(i);
  std::stable_sort(order.begin(), order.end(), [&](Eigen::Index a, Eigen::Index b) {
    return std::abs(lambda(a)) > std::abs(lambda(b));
  });
  std::vector<SpectralRadius> out(static_cast<size_t>(count));
  Eigen::MatrixXcd V, Vinv;
  if (derivatives) V = es.eigenvectors(), Vinv = V.inverse();
  const Eigen::MatrixXcd Mc = M.cast<std::complex<double>>();
  for (int j = 0; j < count; ++j) {
    const Eigen::Index k = order[static_cast<size_t>(j)];
    SpectralRadius& o = out[static_cast<size_t>(j)];
    o.rho = std::abs(lambda(k));
    if (!derivatives) continue;
    // dPhi / dK_i = -dt (M e_i in the top rows) e_i^T (left columns), for alpha_i the right
    // columns; with V the right eigenvectors and the rows of V^-1 the left ones,
    // d lambda_k = (V^-1 dPhi V)_kk = -dt ((V^-1)_{k,top} M e_i) V_{i,k} (resp. V_{r+i,k}).
    const Eigen::RowVectorXcd wM = Vinv.row(k).head(r) * Mc;
    const std::complex<double> lk = lambda(k);
    o.d_K.resize(r), o.d_alpha.resize(r);
    for (Eigen::Index i = 0; i < r; ++i) {
      const std::complex<double> dK = -dt * wM(i) * V(i, k);
      const std::complex<double> dA = -dt * wM(i) * V(r + i, k);
      o.d_K(i) = (std::conj(lk) * dK).real() / o.rho;
      o.d_alpha(i) = (std::conj(lk) * dA).real() / o.rho;
    }
  }
  return out;
}

SpectralRadius inner_loop_radius(const Eigen::MatrixXd& M, const Eigen::VectorXd& K,
                                 const Eigen::VectorXd& alpha, double dt, bool derivatives) {
  return inner_loop_moduli(M, K, alpha, dt, 1, derivatives).front();
}

namespace {

// S = B_rr - B_rt B_tt^-1 B_tr: the r block's effective inertia (A^-1 of (25)).
Eigen::MatrixXd schur_rotational(const Eigen::MatrixXd& B) {
  const Eigen::Index r = B.rows() - 3;
  const Eigen::Matrix3d Btt = B.topLeftCorner<3, 3>();
  return B.bottomRightCorner(r, r) -
         B.bottomLeftCorner(r, 3) * Btt.inverse() * B.topRightCorner(3, r);
}

}  // namespace

Eigen::MatrixXd inner_loop_gain(const ars_kernels* kernels, const Eigen::VectorXd& theta_true,
                                const Eigen::VectorXd& theta_model, const Eigen::VectorXd& xi,
                                const Eigen::Matrix3d& R_BS) {
  const int dof = kernels->dof, r = dof - 3;
  Eigen::MatrixXd Bt(dof, dof), Bm(dof, dof);
  kernels->mass_matrix(theta_true.data(), xi.data(), Bt.data());
  kernels->mass_matrix(theta_model.data(), xi.data(), Bm.data());
  const Eigen::MatrixXd St = schur_rotational(Bt), Sm = schur_rotational(Bm);
  Eigen::Matrix3d R_WB, T;
  kernels->body_rotation(xi.data(), R_WB.data());
  kernels->euler_rate_matrix(xi.data(), T.data());
  Eigen::MatrixXd G = Eigen::MatrixXd::Identity(r, r);
  G.topLeftCorner<3, 3>() = T.inverse() * R_WB * R_BS;  // phi_dot = T^-1 R_WS omega_S
  const Eigen::MatrixXd StinvSm = St.ldlt().solve(Sm);
  return G.inverse() * StinvSm * G;
}

std::vector<double> InnerStability::values(const runtime::InnerGains& g) const {
  std::vector<double> v;
  for (size_t c = 0; c < cases.size(); ++c)
    v.push_back(inner_loop_radius((1 + margin) * cases[c].M, g.K_r, g.alpha_r, dt, false).rho);
  return v;
}

std::vector<SpectralRadius> InnerStability::rows(size_t c, const runtime::InnerGains& g,
                                                 bool derivatives) const {
  return inner_loop_moduli((1 + margin) * cases.at(c).M, g.K_r, g.alpha_r, dt, rows_per_case(),
                           derivatives);
}

double InnerStability::worst(const runtime::InnerGains& g) const {
  double w = 0;
  for (double v : values(g)) w = std::max(w, v);
  return w;
}

bool InnerStability::hold(const runtime::InnerGains& g) const {
  for (double v : values(g))
    if (!(v <= 1)) return false;
  return true;
}

InnerStability find_inner_cases(
    const ars_kernels* kernels, const Eigen::VectorXd& theta, const WorkspaceOptions& workspace,
    const InnerOptions& options,
    const std::vector<std::pair<std::string, runtime::InnerGains>>& probes) {
  const int n = kernels->num_joints, dof = kernels->dof;
  if (std::string m = workspace.check(n); !m.empty()) throw std::invalid_argument(m);
  if (!(options.margin >= 0) || !(options.dt > 0) || options.cases < 1)
    throw std::invalid_argument("find_inner_cases: expected margin >= 0, dt > 0, cases >= 1");
  const ars_parameter_layout& layout = kernels->params;
  const int bodies = layout.num_bodies, payload_index = layout.payload_mass;
  const double f = options.fraction;
  const std::vector<Eigen::VectorXd> qs = workspace_configurations(workspace, nullptr);
  Eigen::VectorXd lo(n), hi(n);
  for (int j = 0; j < n; ++j) lo(j) = workspace.joints[j].lower, hi(j) = workspace.joints[j].upper;

  // The model's parameters at a vertex (the controller never knows the payload).
  using Vertex = std::vector<sim::BodyError>;
  auto model_theta = [&](const Vertex& v) {
    Eigen::VectorXd th = theta;
    th(payload_index) = 0;
    sim::apply_body_errors(th, layout, v);
    return th;
  };
  auto xi_at = [&](const Eigen::VectorXd& q, const Eigen::Vector3d& rpy) {
    Eigen::VectorXd xi = Eigen::VectorXd::Zero(dof);
    xi.segment<3>(3) = rpy;
    xi.tail(n) = q;
    return xi;
  };
  auto true_theta = [&](double payload) {
    Eigen::VectorXd th = theta;
    th(payload_index) = payload;
    return th;
  };
  long evaluations = 0;
  auto score = [&](const runtime::InnerGains& g, const Eigen::VectorXd& q,
                   const Eigen::Vector3d& rpy, double payload, const Eigen::VectorXd& th_model) {
    ++evaluations;
    const Eigen::MatrixXd M =
        inner_loop_gain(kernels, true_theta(payload), th_model, xi_at(q, rpy), options.R_BS);
    return inner_loop_radius((1 + options.margin) * M, g.K_r, g.alpha_r, options.dt, false).rho;
  };
  // Greedy sign flips from `v`: each of the 3 x bodies factors in turn, kept when rho grows.
  auto worst_vertex = [&](const runtime::InnerGains& g, const Eigen::VectorXd& q,
                          const Eigen::Vector3d& rpy, double payload, Vertex v, double& best) {
    best = score(g, q, rpy, payload, model_theta(v));
    if (f == 0) return v;
    for (bool improved = true; improved;) {
      improved = false;
      for (int b = 0; b < bodies; ++b)
        for (int field = 0; field < 3; ++field) {
          Vertex t = v;
          double& x = field == 0 ? t[b].mass : field == 1 ? t[b].com : t[b].inertia;
          x = 2 - x;  // 1 + f <-> 1 - f
          const double s = score(g, q, rpy, payload, model_theta(t));
          if (s > best + 1e-12) best = s, v = t, improved = true;
        }
    }
    return v;
  };
  const Vertex all_plus(static_cast<size_t>(bodies), sim::BodyError{1 + f, 1 + f, 1 + f});
  const Vertex all_minus(static_cast<size_t>(bodies), sim::BodyError{1 - f, 1 - f, 1 - f});
  auto same = [](const Vertex& a, const Vertex& b) {
    for (size_t i = 0; i < a.size(); ++i)
      if (a[i].mass != b[i].mass || a[i].com != b[i].com || a[i].inertia != b[i].inertia)
        return false;
    return true;
  };

  InnerStability out;
  out.dt = options.dt, out.margin = options.margin, out.fraction = f;
  for (const auto& [probe_name, g] : probes) {
    if (g.K_r.size() != dof - 3 || g.alpha_r.size() != dof - 3)
      throw std::invalid_argument("find_inner_cases: probe gains of the wrong size");
    // Vertices: the greedy worst from all +f and all -f at the given configurations.
    std::vector<Vertex> vertices;
    auto add_vertex = [&](const Vertex& v) {
      for (const Vertex& u : vertices)
        if (same(u, v)) return;
      vertices.push_back(v);
    };
    std::vector<Eigen::VectorXd> seeds = workspace.extra_configurations;
    if (seeds.empty()) seeds.push_back(qs.front());
    for (const Eigen::VectorXd& q : seeds)
      for (double payload : workspace.payload_masses)
        for (const Vertex& start : {all_plus, all_minus}) {
          double s = 0;
          add_vertex(worst_vertex(g, q, workspace.attitudes.front(), payload, start, s));
        }
    // Rank every (q, attitude, payload) by its worst rho over those vertices.
    struct Ranked {
      double rho;
      size_t q;
      size_t attitude, payload, vertex;
    };
    std::vector<Ranked> ranked;
    std::vector<Eigen::VectorXd> models;
    for (const Vertex& v : vertices) models.push_back(model_theta(v));
    for (size_t p = 0; p < workspace.payload_masses.size(); ++p)
      for (size_t a = 0; a < workspace.attitudes.size(); ++a)
        for (size_t i = 0; i < qs.size(); ++i) {
          Ranked best{-1, i, a, p, 0};
          for (size_t v = 0; v < vertices.size(); ++v) {
            const double s =
                score(g, qs[i], workspace.attitudes[a], workspace.payload_masses[p], models[v]);
            if (s > best.rho) best.rho = s, best.vertex = v;
          }
          ranked.push_back(best);
        }
    std::sort(ranked.begin(), ranked.end(),
              [](const Ranked& x, const Ranked& y) { return x.rho > y.rho; });
    // Refine the worst: vertex, then a compass search in q, then the vertex again.
    int kept = 0;
    for (const Ranked& rk : ranked) {
      if (kept >= options.cases) break;
      const Eigen::Vector3d rpy = workspace.attitudes[rk.attitude];
      const double payload = workspace.payload_masses[rk.payload];
      Eigen::VectorXd q = qs[rk.q];
      double best = 0;
      Vertex v = worst_vertex(g, q, rpy, payload, vertices[rk.vertex], best);
      Eigen::VectorXd th_m = model_theta(v);
      for (double step = 0.2; step >= 1e-3; step *= 0.5)
        for (bool improved = true; improved;) {
          improved = false;
          for (int j = 0; j < n; ++j)
            for (double dir : {1.0, -1.0}) {
              Eigen::VectorXd t = q;
              t(j) = std::clamp(q(j) + dir * step, lo(j), hi(j));
              if (t(j) == q(j)) continue;
              const double s = score(g, t, rpy, payload, th_m);
              if (s > best + 1e-12) best = s, q = t, improved = true;
            }
        }
      v = worst_vertex(g, q, rpy, payload, v, best);
      // Skip a case already kept (the refinements of two grid points may meet).
      bool duplicate = false;
      for (const InnerCase& c : out.cases)
        if (same(c.error, v) && (c.q - q).norm() < 1e-6 && c.payload == payload &&
            (c.rpy - rpy).norm() < 1e-12)
          duplicate = true;
      if (duplicate) continue;
      InnerCase c;
      c.M = inner_loop_gain(kernels, true_theta(payload), model_theta(v), xi_at(q, rpy),
                            options.R_BS);
      c.q = q, c.rpy = rpy, c.payload = payload, c.error = v, c.probe = probe_name;
      out.cases.push_back(c);
      ++kept;
    }
  }
  out.sampling = fmt::format(
      "{} joint configurations x {} attitude(s) x {} payload mass(es) x the model error's "
      "vertices (fraction {:.3g}, greedy sign-flip search), {} probe gain set(s), {} cases kept "
      "({} evaluations)",
      qs.size(), workspace.attitudes.size(), workspace.payload_masses.size(), f, probes.size(),
      out.cases.size(), evaluations);
  return out;
}

}  // namespace ars::tune
