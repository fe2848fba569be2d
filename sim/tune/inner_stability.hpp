// The discrete-time stability of the inner loop of eq. (27) (attitude rates and joint rates)
// under model error, as a constraint on K_r and alpha_r (docs/tuning.md, "The inner loop at the
// control rate").
//
// With the controller's model (Schur complement S_m of B's translation block, the A^-1 of (25))
// and the plant's (S_t), (27) gives the plant eta_dot = M v + (bias mismatch, coupling),
//    M = G^-1 S_t^-1 S_m G,  G = diag(T^-1 R_WS, I_n),  v = -K_r eta_tilde - alpha_r sigma_r,
// M = I for an exact model. The controller samples at dt and holds tau, so with the
// configuration frozen over a step the error and its integral evolve as
//    [eta_tilde; sigma_r]_{k+1} = Phi [eta_tilde; sigma_r]_k,
//    Phi = [ I - dt M K_r   -dt M alpha_r ]
//          [ dt I            I            ],
// exactly (the rate is the integral of a constant acceleration over the step). The loop is
// stable when the spectral radius rho(Phi) < 1. The constraint asks it with a gain margin mu:
// rho(Phi with M replaced by (1 + mu) M) <= 1, for the worst cases of M over the workspace
// (the configurations (38) samples, its attitudes and payload masses) and over the vertices of
// the scenario's model error (every body's mass, centre-of-mass and inertia factor at
// 1 +- fraction).
#pragma once

#include "ars_kernels.h"
#include "runtime/gains.hpp"
#include "sim/model_error.hpp"
#include "sim/tune/stability_bound.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace ars::tune {

/// Phi of the sampled inner loop: [[I - dt M K, -dt M alpha], [dt I, I]], (2r)x(2r) for an rxr
/// M and diagonals K, alpha of size r.
Eigen::MatrixXd inner_loop_map(const Eigen::MatrixXd& M, const Eigen::VectorXd& K,
                               const Eigen::VectorXd& alpha, double dt);

/// rho(Phi) and its exact derivatives by each diagonal entry of K and alpha: for the dominant
/// eigenvalue lambda (simple), d lambda = w^H dPhi v / (w^H v), d|lambda| = Re(conj(lambda)
/// d lambda) / |lambda|.
struct SpectralRadius {
  double rho = 0;
  Eigen::VectorXd d_K, d_alpha;
};
SpectralRadius inner_loop_radius(const Eigen::MatrixXd& M, const Eigen::VectorXd& K,
                                 const Eigen::VectorXd& alpha, double dt, bool derivatives);

/// The `count` largest moduli of Phi's eigenvalues, one per complex-conjugate pair (those with
/// Im >= 0), largest first, each with its derivatives (rho = that modulus). The spectral radius
/// is a max, not smooth where two moduli cross; as constraints, the sorted moduli each <= 1
/// give Ipopt the gradient of every eigenvalue that reaches the unit circle. count <= r.
std::vector<SpectralRadius> inner_loop_moduli(const Eigen::MatrixXd& M, const Eigen::VectorXd& K,
                                              const Eigen::VectorXd& alpha, double dt, int count,
                                              bool derivatives);

/// The loop's gain matrix M = G^-1 S_t^-1 S_m G at configuration xi (rates zero), with the
/// plant's parameters theta_true and the controller's theta_model; R_BS: the camera frame in
/// the body (the controller's (17)). (3+n)x(3+n).
Eigen::MatrixXd inner_loop_gain(const ars_kernels* kernels, const Eigen::VectorXd& theta_true,
                                const Eigen::VectorXd& theta_model, const Eigen::VectorXd& xi,
                                const Eigen::Matrix3d& R_BS);

/// One worst case the constraint keeps: a configuration, attitude and payload, a vertex of the
/// model error, and its M.
struct InnerCase {
  Eigen::MatrixXd M;
  Eigen::VectorXd q;
  Eigen::Vector3d rpy = Eigen::Vector3d::Zero();
  double payload = 0;
  std::vector<sim::BodyError> error;  ///< the vertex (factors 1 +- fraction per body)
  std::string probe;                  ///< which probe gains found it
};

/// How the worst cases are searched.
struct InnerOptions {
  double fraction = 0;  ///< the model error (the largest of the scenarios')
  double dt = 1e-3;     ///< control period, s
  double margin = 0.2;  ///< gain margin mu: rho is evaluated with (1 + mu) M
  int cases = 4;        ///< configurations kept per probe
  Eigen::Matrix3d R_BS = Eigen::Vector3d(-1, 1, -1).asDiagonal();
};

/// The constraint: rho of every kept case <= 1 at the gains.
struct InnerStability {
  std::vector<InnerCase> cases;
  double dt = 1e-3, margin = 0.2, fraction = 0;
  std::string sampling;  ///< one line: how the cases were found

  /// Constraint rows per case: the r = 3 + n largest eigenvalue moduli (inner_loop_moduli).
  int rows_per_case() const { return cases.empty() ? 0 : static_cast<int>(cases[0].M.rows()); }
  /// rho of each case with (1 + margin) M (empty without cases).
  std::vector<double> values(const runtime::InnerGains& g) const;
  /// The rows of case c: its sorted eigenvalue moduli with their derivatives by K_r and alpha_r.
  std::vector<SpectralRadius> rows(size_t c, const runtime::InnerGains& g, bool derivatives) const;
  /// The largest value (0 without cases).
  double worst(const runtime::InnerGains& g) const;
  /// Every value <= 1.
  bool hold(const runtime::InnerGains& g) const;
};

/// The worst cases over the workspace of `options` (the configurations evaluate_workspace
/// samples, without its compass refinement) x attitudes x payloads x the model error's vertices:
/// for each probe gain set, a greedy sign-flip search for the worst vertex (largest rho) at the
/// scenarios' configurations, all configurations ranked by rho over the vertices found, then at
/// the `cases` worst ones a greedy vertex search and a compass search in q (steps 0.2 rad halved
/// to 1e-3 rad). theta: the model's default (true) parameters.
InnerStability find_inner_cases(
    const ars_kernels* kernels, const Eigen::VectorXd& theta, const WorkspaceOptions& workspace,
    const InnerOptions& options,
    const std::vector<std::pair<std::string, runtime::InnerGains>>& probes);

}  // namespace ars::tune
