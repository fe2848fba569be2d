// The paper's stability condition on the outer-loop gains (appendix, eqs. (31)-(38)) evaluated
// from a generated model over sampled arm configurations of the workspace.
//
// How this file reads the paper (docs/tuning.md, "The bound (38)"):
//
//  * A is the 3x3 matrix of eq. (33), F_dot = u A phi_b_ddot + eps3, NOT the A of eq. (25).
//    With F = d/dt (u R_WB e3) = R_WB (u wy, -u wx, u_dot) (eq. (14)) and omega_B = R_WB^T T
//    phi_dot, the only term of F_dot in phi_b_ddot is u R_WB (omega_B_dot x e3) with omega_B_dot =
//    R_WB^T T phi_b_ddot + (terms in phi_b_dot), hence
//        A = -R_WB [e3]x R_WB^T T(phi) = -[R_WB e3]x T(phi),
//    everything else (u_dot, products of rates) is in eps3. At hover (phi = 0) A = -[e3]x, rank 2,
//    and its pseudo-inverse is A^+ = A^T = [e3]x (A is a partial isometry there).
//  * |.| is the spectral norm (the induced 2-norm, the largest singular value). It is the norm
//    that makes the paper's "u ~ |B11| g at hover" exact: B11 = m I3 so |B11|_2 = m and u = m g.
//    (The paper's "|A|_F = 2" is not what the model gives: |A|_F = sqrt(2), |A|_2 = |A^+|_2 = 1;
//    its condensed form 2 k g corresponds to |A^+| = 1/2 and is kept as the paper states it.)
//  * B12 is rows 0-2, columns 3-5 of B (translation x Euler angles), u = |B11|_2 g the hover
//    thrust, k = |B11|_2 / |B12|_2.
//  * At hover B12 = -[s]x with s the first moment of mass about the UAV origin (in W), so
//    |B12 A^+|_2 = |B12|_2 = |s| and (1/u)|B12 A^+| = |c|/g with c the offset of the system's
//    centre of mass from the UAV origin: (38) reads k1 (k1 + k2) + alpha1 < g / |c|, and the
//    paper's condensed form reads the same with 2 g / |c|.
//
// The conditions, each enforced with a safety margin m in [0, 1) as value <= 1 - m:
//    form (38a)   alpha1 beta                   < 1,   beta = max over samples of (1/u)|B12 A^+|_2
//    form (38b)   [k1 (k1 + k2) + alpha1] beta  < 1
//    condensed    [k1 (k1 + k2) + alpha1] / (2 k g) < 1 (and > 0),  k = min over samples
#pragma once

#include "ars_kernels.h"
#include "runtime/gains.hpp"

#include <Eigen/Core>

#include <array>
#include <cstdint>
#include <string>
#include <vector>

namespace ars::tune {

/// A of eq. (33): F_dot = u A phi_b_ddot + eps3, A = -[R_WB e3]x T(phi).
/// R_WB, T: 3x3 (T with omega_W = T phi_dot, the kernels' euler_rate_matrix).
Eigen::Matrix3d thrust_rate_matrix(const Eigen::Matrix3d& R_WB, const Eigen::Matrix3d& T);

/// The spectral norm (largest singular value) of a matrix.
double spectral_norm(const Eigen::MatrixXd& M);

/// The configuration-dependent terms of (38) at one configuration.
struct BoundTerms {
  double u = 0;          ///< hover thrust |B11|_2 g, N
  double B12_norm = 0;   ///< |B12|_2, kg m
  double B12_Aplus = 0;  ///< |B12 A^+|_2, kg m
  double beta = 0;       ///< (1/u) |B12 A^+|_2, s^2 (the factor of (38a), (38b))
  double k = 0;          ///< |B11|_2 / |B12|_2, 1/m (the paper's k)
};

/// The terms of (38) from a mass matrix and the A of (33).
/// B: (6+n)x(6+n) (any n >= 0), B11 = B(0:3, 0:3), B12 = B(0:3, 3:6); A: 3x3; g: gravity, m/s^2.
/// A^+ is the Moore-Penrose pseudo-inverse (SVD, singular values below 1e-12 |A| dropped).
BoundTerms bound_terms(const Eigen::MatrixXd& B, const Eigen::Matrix3d& A, double g);

/// A revolute joint's range, rad.
struct JointRange {
  std::string name;
  double lower = 0, upper = 0;
};

/// The joints' position limits of a generated model, from its kernel table (joint_limits,
/// joint_names): the description's, their one source in the model.
std::vector<JointRange> joint_ranges(const ars_kernels* kernels);

/// How the workspace is sampled.
struct WorkspaceOptions {
  std::vector<JointRange> joints;  ///< one per joint (joint_ranges of the model)
  int samples = 4096;              ///< uniform draws inside the joint box (fixed seed)
  std::uint64_t seed = 1;          ///< seed of the draws (ars::sim::Rng)
  /// UAV attitudes (roll, pitch, yaw), rad: the paper's derivation is at hover, (0, 0, 0).
  std::vector<Eigen::Vector3d> attitudes{Eigen::Vector3d::Zero()};
  /// Payload masses at the end effector, kg (0 and the grasped masses of the scenarios).
  std::vector<double> payload_masses{0.0};
  /// Configurations always included besides the draws (e.g. the scenarios' initial q).
  std::vector<Eigen::VectorXd> extra_configurations;

  /// Empty when usable with `num_joints` joints, else one line.
  std::string check(int num_joints) const;
};

/// The worst case of (38)'s terms over the sampled workspace.
struct WorkspaceBound {
  double beta = 0;              ///< max (1/u)|B12 A^+|_2
  double k = 0;                 ///< min |B11|_2 / |B12|_2
  double g = 0;                 ///< gravity of the model, m/s^2
  double u_min = 0, u_max = 0;  ///< range of the hover thrust over the payloads, N
  Eigen::VectorXd q_beta, q_k;  ///< the configurations attaining them
  Eigen::Vector3d rpy_beta = Eigen::Vector3d::Zero(), rpy_k = Eigen::Vector3d::Zero();
  double payload_beta = 0, payload_k = 0;  ///< payload masses attaining them, kg
  long configurations = 0;                 ///< number of (q, attitude, payload) points evaluated
  std::string sampling;                    ///< one line saying how the workspace was sampled
};

/// The joint configurations evaluate_workspace() evaluates before its refinement, in order: the
/// grid over the joint box, the extra configurations, the uniform draws. `grid_size` (may be
/// null) receives the grid's size. Throws std::invalid_argument for a grid above 10^6 points.
std::vector<Eigen::VectorXd> workspace_configurations(const WorkspaceOptions& options,
                                                      long* grid_size);

/// Evaluates bound_terms() at: a grid over the joint box (each joint at its lower and upper
/// limit, its midpoint, and 0 when inside: the stretched arm), the extra configurations and
/// `samples` uniform draws (fixed seed), each at every attitude and payload mass, with the
/// model's parameters `theta` (num_params x 1; the payload entry is replaced); then refines the
/// worst beta and the worst k by a compass search in q within the limits (steps 0.2 rad halved
/// to 1e-4 rad). Returns the worst case (largest beta, smallest k). Throws
/// std::invalid_argument on bad options.
WorkspaceBound evaluate_workspace(const ars_kernels* kernels, const Eigen::VectorXd& theta,
                                  const WorkspaceOptions& options);

/// The three forms of (38) as functions of the outer gains, with a margin.
struct StabilityConstraints {
  static constexpr int kCount = 3;
  double beta = 0;    ///< worst (1/u)|B12 A^+|_2, s^2
  double k = 0;       ///< worst |B11|_2/|B12|_2, 1/m
  double g = 9.81;    ///< m/s^2
  double margin = 0;  ///< each value must be <= 1 - margin

  /// "38a: alpha1 (1/u)|B12 A^+| < 1", ... (index 0, 1, 2).
  static const char* name(int i);
  /// The normalised values (each must be < 1): alpha1 beta, [k1(k1+k2)+alpha1] beta,
  /// [k1(k1+k2)+alpha1]/(2 k g).
  std::array<double, kCount> values(const runtime::OuterGains& g) const;
  /// d value_i / d (k1, alpha1, k2), row i.
  std::array<std::array<double, 3>, kCount> jacobian(const runtime::OuterGains& g) const;
  /// Slack of each form: 1 - value (the form holds with the margin when slack >= margin).
  std::array<double, kCount> slacks(const runtime::OuterGains& g) const;
  /// True when every form holds with the margin and k1(k1+k2)+alpha1 > 0.
  bool hold(const runtime::OuterGains& g) const;
  /// The limit of k1(k1+k2)+alpha1 each form implies with the margin: (1-m)/beta, (1-m) 2 k g.
  double limit_b() const { return (1 - margin) / beta; }
  double limit_condensed() const { return (1 - margin) * 2 * k * g; }
  /// The limit of alpha1 that form (38a) implies with the margin.
  double limit_a() const { return (1 - margin) / beta; }
};

/// k1 (k1 + k2) + alpha1, the combination bounded by (38b) and the condensed form.
inline double gain_combination(const runtime::OuterGains& g) {
  return g.k1 * (g.k1 + g.k2) + g.alpha1;
}

}  // namespace ars::tune
